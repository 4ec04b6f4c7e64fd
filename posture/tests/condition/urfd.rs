//! The real UR Fall recording fall-01 (Kwolek & Kepski 2014): floor by
//! RANSAC, the person isolated crudely, fall detection on the cloud alone.
//! Read from the shared data folder at test time, never committed.

use std::path::{Path, PathBuf};

use glam::Vec3;
use posture::{
    estimate_floor_seeded, list_raw_frames, read_depth_png, urfd_intrinsics, CloudSummary,
    FallDetector, FallParams, FloorParams, Observation,
};

/// The shared data folder: `$POSTURE_DATA_DIR`, else `<workspace>/../shared/data`.
fn data_dir() -> PathBuf {
    std::env::var_os("POSTURE_DATA_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"))
}

/// Every second pixel in each direction: 320x240 samples.
const STEP: usize = 2;
/// A pixel nearer than the scene behind it by more than this is foreground (m).
const FOREGROUND_MARGIN: f32 = 0.1;

#[test]
fn ur_fall_01_is_detected_from_the_cloud() {
    let dir = data_dir().join("urfd").join("fall-01");
    if !dir.is_dir() {
        eprintln!(
            "NOTICE: {} not found; skipping the UR Fall test",
            dir.display()
        );
        return;
    }
    let k = urfd_intrinsics();
    let (w, h) = (k.width as usize, k.height as usize);
    let frames = list_raw_frames(&dir).unwrap();
    assert_eq!(frames.len(), 98, "fall-01 has frames 002..099");
    // metres per pixel sample; 0 = no reading (0, or 65535: the 6 m clip)
    let depth: Vec<(usize, Vec<f32>)> = frames
        .iter()
        .map(|f| {
            let img = read_depth_png(&f.path).unwrap();
            assert_eq!((img.width() as usize, img.height() as usize), (w, h));
            let d = img.data();
            let mut out = Vec::with_capacity((w / STEP) * (h / STEP));
            for v in (0..h).step_by(STEP) {
                for u in (0..w).step_by(STEP) {
                    let raw = d[v * w + u];
                    let valid = raw > 0 && raw < u16::MAX;
                    out.push(if valid {
                        (f64::from(raw) * k.depth_scale) as f32
                    } else {
                        0.0
                    });
                }
            }
            (f.number as usize, out)
        })
        .collect();
    let (gw, gh) = (w / STEP, h / STEP);
    let point = |i: usize, z: f32| {
        k.back_project(
            ((i % gw) * STEP) as f64,
            ((i / gw) * STEP) as f64,
            f64::from(z),
        )
    };

    // The scene without the person: the farthest reading of each pixel.
    let mut background = vec![0.0f32; gw * gh];
    for (_, d) in &depth {
        for (b, z) in background.iter_mut().zip(d) {
            *b = b.max(*z);
        }
    }
    let scene: Vec<Vec3> = background
        .iter()
        .enumerate()
        .filter(|(_, z)| **z > 0.0)
        .map(|(i, z)| point(i, *z))
        .collect();
    let floor = estimate_floor_seeded(&scene, &FloorParams::default()).unwrap();
    let camera_height = floor.plane.height(Vec3::ZERO);
    eprintln!(
        "floor: {:?}, camera {camera_height:.2} m up, tilt {:.1} deg, {} inliers ({:.0} %), rms {:.3} m",
        floor.plane.coefficients(),
        floor.tilt_deg,
        floor.inliers,
        100.0 * floor.inlier_share,
        floor.rms
    );
    assert!(
        floor.tilt_deg < 25.0,
        "camera 0 looks roughly parallel to the floor: {floor:?}"
    );
    assert!((0.5..2.0).contains(&camera_height), "{floor:?}");

    let mut detector = FallDetector::new(FallParams::default()).unwrap();
    let mut events = Vec::new();
    for (frame, d) in &depth {
        let person = largest_foreground(d, &background, gw, gh);
        let points: Vec<Vec3> = person.iter().map(|&i| point(i, d[i])).collect();
        let cloud = CloudSummary::from_points(&points, &floor.plane);
        if let Some(c) = &cloud {
            if (20..=80).contains(frame) {
                assert!(
                    (1.4..2.1).contains(&c.top_height),
                    "frame {frame}: a standing adult's top: {c:?}"
                );
            }
        }
        let obs = Observation {
            skeleton: None,
            cloud,
            floor: Some(floor.plane),
        };
        let event = detector.update(*frame, &obs);
        if let Some(c) = &cloud {
            eprintln!(
                "{frame:3} n {:5} top {:.2} centroid {:.2} aspect {:.2} {}",
                c.point_count,
                c.top_height,
                c.centroid_height,
                c.aspect,
                if detector.in_progress() {
                    "falling?"
                } else {
                    ""
                }
            );
        }
        events.extend(event);
    }
    let end = detector.finish();
    eprintln!("events {events:?}, at the end {end:?}");
    assert!(
        events
            .iter()
            .all(|e| e.onset_frame >= 80 && e.confirm_frame >= 80),
        "no alarm before frame 80: {events:?}"
    );
    let fall = events
        .iter()
        .chain(end.iter())
        .find(|e| (80..=100).contains(&e.onset_frame));
    assert!(
        fall.is_some(),
        "a fall with onset in 80..=100: {events:?} {end:?}"
    );
}

/// The largest 4-connected set of foreground pixels (nearer than the
/// background by [`FOREGROUND_MARGIN`]) whose neighbours' depths differ by
/// less than 0.1 m.
fn largest_foreground(d: &[f32], background: &[f32], gw: usize, gh: usize) -> Vec<usize> {
    let fg: Vec<bool> = d
        .iter()
        .zip(background)
        .map(|(z, b)| *z > 0.0 && b - z > FOREGROUND_MARGIN)
        .collect();
    let mut label = vec![0u32; d.len()];
    let mut best: Vec<usize> = Vec::new();
    let mut next = 0;
    for seed in 0..d.len() {
        if !fg[seed] || label[seed] != 0 {
            continue;
        }
        next += 1;
        label[seed] = next;
        let mut stack = vec![seed];
        let mut members = Vec::new();
        while let Some(i) = stack.pop() {
            members.push(i);
            let (u, v) = (i % gw, i / gw);
            let mut visit = |j: usize| {
                if fg[j] && label[j] == 0 && (d[j] - d[i]).abs() < 0.1 {
                    label[j] = next;
                    stack.push(j);
                }
            };
            if u > 0 {
                visit(i - 1);
            }
            if u + 1 < gw {
                visit(i + 1);
            }
            if v > 0 {
                visit(i - gw);
            }
            if v + 1 < gh {
                visit(i + gw);
            }
        }
        if members.len() > best.len() {
            best = members;
        }
    }
    best
}
