//! What `posture track` writes (issue 21, item 2 and 3): joints with their
//! confidence, frames.csv, run.json, the overlay pictures, smoothing.

mod common;

use std::fs;
use std::path::Path;

use common::{json_lines, ok, posture, render, temp};

fn track(seq: &Path, out: &Path, extra: &[&str]) -> Vec<serde_json::Value> {
    let mut args = vec![
        "track".to_string(),
        seq.display().to_string(),
        "--out".into(),
        out.display().to_string(),
        "-q".into(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    json_lines(&ok(&args))
}

fn rows(path: &Path) -> Vec<Vec<String>> {
    fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn track_writes_confidence_frames_run_json_and_overlays() {
    let base = temp("outputs");
    let seq = base.join("seq");
    render(&seq, 16, 0);
    // frames 10 and 11: nobody (the background), so they are no_person
    for f in [10, 11] {
        fs::copy(
            seq.join("background.png"),
            seq.join(format!("depth/{f:06}.png")),
        )
        .unwrap();
    }
    let out = base.join("out");
    let line = &track(&seq, &out, &["--overlay"])[0];
    let joints = rows(&out.join("joints.csv"));
    assert_eq!(joints[0].join(","), "frame,joint,x,y,z,confidence");
    for r in &joints[1..] {
        let c: f32 = r[5].parse().unwrap();
        assert!((0.0..=1.0).contains(&c), "{r:?}");
    }
    // the sequence reader takes the new layout
    let read = posture::read_joints_csv(&out.join("joints.csv")).unwrap();
    assert_eq!(read.len() * 16, joints.len() - 1);

    let frames = rows(&out.join("frames.csv"));
    assert_eq!(frames[0].join(","), "frame,time_s,status,cost,confidence");
    assert_eq!(frames.len(), 17);
    let status: Vec<&str> = frames[1..].iter().map(|r| r[2].as_str()).collect();
    assert_eq!(&status[10..12], &["no_person", "no_person"]);
    assert_eq!(frames[11][3], "", "no fit, no cost");
    // times from the sequence's frame rate (the clip's, about 30 fps)
    let run: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let fps = run["fps"].as_f64().unwrap();
    assert!((fps - 30.0).abs() < 0.01, "{fps}");
    let t: f64 = frames[4][1].parse().unwrap();
    assert!((t - 3.0 / fps).abs() < 1e-6, "{t}");
    // a frame has joint rows exactly when it has a fit; lost frames are
    // listed as such, and the summary counts them
    let with_joints: std::collections::BTreeSet<usize> = read.iter().map(|r| r.0).collect();
    for (i, s) in status.iter().enumerate() {
        assert_eq!(with_joints.contains(&i), *s != "no_person", "frame {i} {s}");
    }
    let lost = status.iter().filter(|s| **s == "lost").count();
    assert_eq!(line["lost_frames"], lost);

    assert_eq!(run["floor"]["source"], "sequence.json");
    let thigh = run["link_lengths_m"]["thigh"].as_f64().unwrap();
    assert!((0.3..0.6).contains(&thigh), "{thigh}");
    assert_eq!(run["frames"]["no_person"], 2);

    let pictures = fs::read_dir(out.join("overlay")).unwrap().count();
    assert_eq!(pictures, 16);
    assert!(out.join("overlay/000015.png").is_file());

    // a second run without --overlay, with --force: no overlay left of the first
    track(&seq, &out, &["--force"]);
    assert!(!out.join("overlay").exists());
    fs::remove_dir_all(&base).unwrap();
}

#[test]
fn smoothing_changes_the_joints_not_the_statuses_and_is_checked() {
    let base = temp("smooth");
    let seq = base.join("seq");
    render(&seq, 12, 20);
    let (a, b) = (base.join("a"), base.join("b"));
    track(&seq, &a, &[]);
    track(&seq, &b, &["--smooth", "--smooth-min-cutoff", "0.5"]);
    let ja = posture::read_joints_csv(&a.join("joints.csv")).unwrap();
    let jb = posture::read_joints_csv(&b.join("joints.csv")).unwrap();
    assert_eq!(ja.len(), jb.len());
    // the first frame passes unfiltered; later ones move
    assert_eq!(ja[0], jb[0]);
    assert_ne!(ja[ja.len() - 1], jb[jb.len() - 1]);
    let status = |d: &Path| -> Vec<String> {
        rows(&d.join("frames.csv"))
            .into_iter()
            .map(|r| r[2].clone())
            .collect()
    };
    assert_eq!(status(&a), status(&b));
    let run: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(b.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["smoothing"]["min_cutoff_hz"], 0.5);
    // a bad setting is a usage error before any work
    let o = posture(&[
        "track",
        seq.to_str().unwrap(),
        "--out",
        base.join("c").to_str().unwrap(),
        "--smooth",
        "--smooth-beta=-1",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("smooth-beta"));
    assert!(!base.join("c").join("joints.csv").exists());
    // --overlay without --out in evaluate is refused
    let o = posture(&["evaluate", seq.to_str().unwrap(), "--overlay", "-q"]);
    assert_eq!(o.status.code(), Some(2));
    fs::remove_dir_all(&base).unwrap();
}
