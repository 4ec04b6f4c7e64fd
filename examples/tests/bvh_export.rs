//! `posture track --bvh` (issue 21, item 4): a rendered clip is tracked and
//! exported, the export is rendered again by `posture render`, and the
//! joints of that render agree with the tracked ones.

mod common;

use std::fs;

use common::{ok, render, temp};
use posture::{read_joints_csv, Joint, JointSet};
use posture_examples::draw::BONES;

/// Every distance between a joint of frame `i` and a joint of frame `i` or
/// of frame 0: the configuration up to a rigid motion (the render puts its
/// own camera, so only such distances are comparable).
fn distances(frames: &[(usize, JointSet)], i: usize) -> Vec<f32> {
    let get = |f: usize, j: Joint| frames[f].1.get(j).unwrap();
    let mut out = Vec::new();
    for a in Joint::ALL {
        for b in Joint::ALL {
            out.push(get(i, a).distance(get(i, b)));
            out.push(get(i, a).distance(get(0, b)));
        }
    }
    out
}

/// How far frame `i`'s bone lengths are from the median over the run, the
/// one length a BVH holds per bone, summed over the bones: a bound on how
/// far any joint of frame `i` can move from its tracked place when the
/// export keeps every bone's direction (the tracker refines the body's
/// lengths every few tracked frames, by millimetres).
fn length_change(frames: &[(usize, JointSet)], i: usize) -> f32 {
    let len = |f: usize, (a, b): (Joint, Joint)| {
        frames[f]
            .1
            .get(a)
            .unwrap()
            .distance(frames[f].1.get(b).unwrap())
    };
    BONES
        .iter()
        .map(|&bone| {
            let mut all: Vec<f32> = (0..frames.len()).map(|f| len(f, bone)).collect();
            all.sort_by(f32::total_cmp);
            (len(i, bone) - all[all.len() / 2]).abs()
        })
        .sum()
}

#[test]
fn an_exported_motion_renders_back_to_the_tracked_joints() {
    let base = temp("bvh");
    let seq = base.join("seq");
    render(&seq, 16, 0);
    let out = base.join("out");
    ok(&[
        "track",
        seq.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--bvh",
        "-q",
    ]);
    let text = fs::read_to_string(out.join("motion.bvh")).unwrap();
    assert!(text.starts_with("HIERARCHY\nROOT Hips\n"));
    assert!(text.contains("MOTION\nFrames: 16\n"));
    let back = base.join("back");
    // every frame of the export, no T-pose before it, every joint
    ok(&[
        "render",
        out.join("motion.bvh").to_str().unwrap(),
        "--out",
        back.to_str().unwrap(),
        "--step",
        "1",
        "--hold",
        "0",
        "--blend",
        "0",
        "--truth",
        "all",
        "--width",
        "160",
        "--height",
        "120",
        "--focal",
        "142.855",
    ]);
    let tracked = read_joints_csv(&out.join("joints.csv")).unwrap();
    let rendered = read_joints_csv(&back.join("joints.csv")).unwrap();
    assert_eq!(tracked.len(), 16, "every frame has a fit");
    assert_eq!(rendered.len(), 16);
    // The export reproduces the joints to its six decimals of cm and degrees
    // (under 0.2 mm, posture-synth's own round-trip test); the render moves
    // them rigidly into its camera and writes f32. 1 mm leaves room for
    // that; beyond it, only a frame whose lengths differ from the run's
    // median may differ, each joint by at most the sum of those length
    // changes (so a distance between two joints by twice the larger of
    // frame i's and frame 0's). A wrong bone or angle is centimetres.
    let base_change = length_change(&tracked, 0);
    for i in 0..16 {
        let allowed = 1e-3 + 2.0 * length_change(&tracked, i).max(base_change);
        let mut worst = 0.0f32;
        for (a, b) in distances(&tracked, i).iter().zip(distances(&rendered, i)) {
            worst = worst.max((a - b).abs());
        }
        assert!(
            worst < allowed,
            "frame {i}: joints differ by up to {worst} m (allowed {allowed})"
        );
    }
    fs::remove_dir_all(&base).unwrap();
}
