//! `posture track --bvh` (issue 21, item 4): a rendered clip is tracked and
//! exported, the export is rendered again by `posture render`, and the
//! joints of that render agree with the tracked ones.

mod common;

use std::fs;

use common::{ok, render, temp};
use posture::{read_joints_csv, Joint, JointSet};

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
    // that and nothing else: a wrong bone, length or angle is centimetres.
    let mut worst = 0.0f32;
    for i in 0..16 {
        for (a, b) in distances(&tracked, i).iter().zip(distances(&rendered, i)) {
            worst = worst.max((a - b).abs());
        }
    }
    assert!(worst < 1e-3, "joints differ by up to {worst} m");
    fs::remove_dir_all(&base).unwrap();
}
