//! The synthetic depth camera on the real CMU clips: parsing, the joint
//! mapping, rendering against ground truth, noise determinism, error paths.

use std::path::{Path, PathBuf};

use glam::Vec3;
use posture::{Joint, JointSet, Sequence};
use posture_synth::{
    render_sequence, rerender_sequence, BodyShape, Bvh, CameraPlacement, Error, GroundTruth,
    NoiseModel, RenderConfig, SyntheticScene, EXAMPLE_BVH,
};

/// The CMU clips folder, or `None` (with a notice) when the data is absent.
fn cmu_dir() -> Option<PathBuf> {
    let base = std::env::var_os("POSTURE_DATA_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"));
    let dir = base.join("cmu-mocap");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "notice: {} not found, skipping the CMU clip tests",
            dir.display()
        );
        None
    }
}

fn clips() -> Vec<(String, Bvh)> {
    let Some(dir) = cmu_dir() else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for name in ["001_08", "002_01", "002_02", "002_06", "007_01", "007_12"] {
        let path = dir.join(format!("{name}.bvh"));
        out.push((
            name.to_owned(),
            Bvh::load(&path).unwrap_or_else(|e| panic!("{e}")),
        ));
    }
    out
}

fn get(j: &JointSet, joint: Joint) -> Vec3 {
    j.get(joint)
        .unwrap_or_else(|| panic!("{} missing", joint.name()))
}

/// Horizontal (x, z) part of a world-frame vector (Y up).
fn flat(v: Vec3) -> Vec3 {
    Vec3::new(v.x, 0.0, v.z)
}

/// The person's forward direction in the BVH world: (left hip - right hip) x up.
fn forward(j: &JointSet) -> Vec3 {
    flat(get(j, Joint::LeftHip) - get(j, Joint::RightHip))
        .cross(Vec3::Y)
        .normalize()
}

fn no_noise() -> RenderConfig {
    RenderConfig {
        noise: NoiseModel::none(),
        ..RenderConfig::default()
    }
}

#[test]
fn every_clip_parses_into_a_rigid_skeleton() {
    for (name, bvh) in clips() {
        assert!(
            bvh.frame_count() > 100,
            "{name}: {} frames",
            bvh.frame_count()
        );
        assert!((bvh.frame_time() - 1.0 / 60.0).abs() < 1e-5, "{name}");
        assert!(bvh.joint_count() > 90, "{name}");
        let first = bvh.world_joints(0).unwrap();
        let last = bvh.world_joints(bvh.frame_count() - 1).unwrap();
        assert!(
            first
                .joints
                .iter()
                .all(|p| p.is_some_and(|p| p.is_finite())),
            "{name}"
        );
        // bone lengths do not change with the motion: the kinematics are
        // right (the hand, at the palm, turns with the wrist: not a bone)
        let bones = [
            (Joint::LeftShoulder, Joint::LeftElbow),
            (Joint::RightShoulder, Joint::RightElbow),
            (Joint::LeftHip, Joint::LeftKnee),
            (Joint::RightKnee, Joint::RightFoot),
            (Joint::LeftHip, Joint::RightHip),
        ];
        for (a, b) in bones {
            let l0 = (get(&first, a) - get(&first, b)).length();
            let l1 = (get(&last, a) - get(&last, b)).length();
            assert!(
                (l0 - l1).abs() < 0.002,
                "{name}: {}-{} {l0} vs {l1}",
                a.name(),
                b.name()
            );
            assert!(
                l0 > 0.15 && l0 < 0.6,
                "{name}: {}-{} {l0}",
                a.name(),
                b.name()
            );
        }
        assert!(bvh.world_joints(bvh.frame_count()).is_err());
    }
}

#[test]
fn left_is_the_persons_left() {
    for (name, bvh) in clips() {
        let j0 = bvh.world_joints(1).unwrap();
        let f = forward(&j0);
        if name == "002_06" {
            // bend over: at the lowest head the head is ahead of the hips
            let lowest = (0..bvh.frame_count())
                .map(|i| bvh.world_joints(i).unwrap())
                .min_by(|a, b| get(a, Joint::Head).y.total_cmp(&get(b, Joint::Head).y))
                .unwrap();
            let lean = flat(get(&lowest, Joint::Head) - get(&lowest, Joint::CenterHip));
            assert!(lean.dot(forward(&lowest)) > 0.2, "{name}: {lean:?}");
        } else if name != "001_08" {
            // the walks: the hips travel forward
            let end = bvh.world_joints(bvh.frame_count() - 1).unwrap();
            let travel = flat(get(&end, Joint::CenterHip) - get(&j0, Joint::CenterHip));
            assert!(travel.length() > 2.0, "{name}: {travel:?}");
            assert!(
                travel.normalize().dot(f) > 0.8,
                "{name}: travel {travel:?} forward {f:?}"
            );
        }
    }
}

#[test]
fn the_stored_t_pose_has_human_proportions() {
    let Some((_, bvh)) = clips().into_iter().find(|(n, _)| n == "007_12") else {
        return;
    };
    // 007_12's frame 0 is a stored T-pose
    let j = bvh.world_joints(0).unwrap();
    for joint in Joint::ALL {
        let p = get(&j, joint);
        println!("{:16} {:7.3} {:7.3} {:7.3}", joint.name(), p.x, p.y, p.z);
    }
    let shoulders = (get(&j, Joint::LeftShoulder) - get(&j, Joint::RightShoulder)).length();
    let span = (get(&j, Joint::LeftHand) - get(&j, Joint::RightHand)).length();
    let height = get(&j, Joint::Head).y - get(&j, Joint::LeftFoot).y;
    assert!(
        (0.33..0.45).contains(&shoulders),
        "shoulder width {shoulders}"
    );
    assert!((1.2..1.6).contains(&span), "wrist-to-wrist span {span}");
    assert!(
        (1.55..1.85).contains(&height),
        "ankle to head centre {height}"
    );
    // arms horizontal, left hand on the person's left of the right hand
    assert!((get(&j, Joint::LeftHand).y - get(&j, Joint::LeftShoulder).y).abs() < 0.05);
    let left = get(&j, Joint::LeftHand) - get(&j, Joint::RightHand);
    assert!(left.dot(Vec3::Y.cross(forward(&j))) > 1.0, "{left:?}");
}

#[test]
fn every_scene_starts_with_a_t_pose_facing_the_camera() {
    for (name, bvh) in clips() {
        let cfg = RenderConfig {
            max_frames: Some(40),
            ..no_noise()
        };
        let scene = SyntheticScene::new(&bvh, &cfg).unwrap();
        assert_eq!(scene.tpose_frames(), 30, "{name}");
        assert_eq!(scene.source_frame(29), None);
        // 007_12 stores its T-pose as a detached frame 0, which is skipped
        let first = if name == "007_12" { 1 } else { 0 };
        assert_eq!(scene.source_frame(30), Some(first), "{name}");
        assert_eq!(scene.source_frame(31), Some(first + 2), "{name}");
        let j = scene.joints(0).unwrap();
        // camera frame: facing the camera, the left hand is on the image's right
        let (lh, rh) = (get(&j, Joint::LeftHand), get(&j, Joint::RightHand));
        assert!(lh.x - rh.x > 1.2, "{name}: {lh:?} {rh:?}");
        assert!(
            (lh.y - get(&j, Joint::LeftShoulder).y).abs() < 0.01,
            "{name}"
        );
        // standing upright, 3 m away, feet on the floor
        let hip = get(&j, Joint::CenterHip);
        assert!((hip.z - 3.0).abs() < 0.1, "{name}: {hip:?}");
        let foot = get(&j, Joint::LeftFoot);
        let above = scene.floor_plane().height(foot);
        assert!(
            (0.03..0.12).contains(&above),
            "{name}: ankle {above} m above the floor"
        );
        assert!(get(&j, Joint::Head).y < get(&j, Joint::CenterShoulder).y - 0.15);
        assert!(scene.joints_in_view(0).unwrap(), "{name}");
        // the T-pose's joints are those of the motion's first frame, rearranged:
        // same upper-arm length
        let m = scene.joints(30).unwrap();
        let arm = |s: &JointSet| (get(s, Joint::LeftShoulder) - get(s, Joint::LeftElbow)).length();
        assert!((arm(&j) - arm(&m)).abs() < 1e-4, "{name}");
    }
}

#[test]
fn rendered_depth_at_a_joint_is_within_the_body_radius() {
    for (name, bvh) in clips() {
        let scene = SyntheticScene::new(&bvh, &no_noise()).unwrap();
        let k = scene.intrinsics();
        let frames = [0, scene.tpose_frames() + 10, scene.frame_count() / 2];
        for i in frames {
            let f = scene.render(i).unwrap();
            let mut near = 0;
            for joint in Joint::ALL {
                let p = get(&f.joints, joint);
                let Some((u, v)) = k.project(p) else { continue };
                if u < 0.0 || v < 0.0 {
                    continue; // out of view (`get` checks the other sides)
                }
                let (u, v) = (u.round() as u32, v.round() as u32);
                let Some(d) = f.depth.get(u, v).filter(|d| *d > 0) else {
                    continue;
                };
                let z = f64::from(d) * k.depth_scale;
                let jz = f64::from(p.z);
                // every joint lies inside the body: the surface is never behind it
                assert!(
                    z <= jz + 0.02,
                    "{name} frame {i} {}: surface {z} behind {jz}",
                    joint.name()
                );
                // and at most a trunk radius (0.10 m) plus the spine's offset
                // from the joints' midline (a few cm) in front of it
                if z >= jz - 0.15 {
                    near += 1;
                }
            }
            if i == 0 {
                // the T-pose hides no joint
                assert_eq!(near, 16, "{name} T-pose");
            } else if scene.joints_in_view(i).unwrap() {
                assert!(
                    near >= 10,
                    "{name} frame {i}: only {near} joints unoccluded"
                );
            }
        }
    }
}

#[test]
fn noise_is_seeded_and_order_free() {
    let bvh = Bvh::parse(EXAMPLE_BVH).unwrap();
    let cfg = RenderConfig {
        seed: 11,
        tpose_hold: 1,
        tpose_blend: 1,
        ..RenderConfig::default()
    };
    let a = SyntheticScene::new(&bvh, &cfg).unwrap();
    let b = SyntheticScene::new(&bvh, &cfg).unwrap();
    let last = a.frame_count() - 1;
    let later = b.render(last).unwrap();
    assert_eq!(a.render(0).unwrap(), b.render(0).unwrap());
    assert_eq!(a.render(last).unwrap(), later);
    assert_eq!(a.background(), b.background());
    let c = SyntheticScene::new(&bvh, &RenderConfig { seed: 12, ..cfg }).unwrap();
    assert_ne!(a.render(0).unwrap().depth, c.render(0).unwrap().depth);
    assert_ne!(a.render(0).unwrap().depth, a.render(1).unwrap().depth);
    // the noise-free image differs from the noisy one, the joints do not
    let clean = SyntheticScene::new(
        &bvh,
        &RenderConfig {
            noise: NoiseModel::none(),
            ..cfg
        },
    )
    .unwrap();
    let (n, q) = (a.render(0).unwrap(), clean.render(0).unwrap());
    assert_ne!(n.depth, q.depth);
    assert_eq!(n.joints, q.joints);
    let missing = |d: &posture::DepthImage| d.data().iter().filter(|&&x| x == 0).count();
    assert!(missing(&n.depth) > missing(&q.depth));
}

#[test]
fn bad_bvh_inputs_give_typed_errors_with_lines() {
    let line = |e: Error| match e {
        Error::Bvh { line, .. } => line,
        other => panic!("expected a BVH error, got {other}"),
    };
    // truncated after the frame header and 1 of 3 frames
    let lines: Vec<&str> = EXAMPLE_BVH.lines().collect();
    let n = lines.len();
    let truncated = lines[..n - 2].join("\n");
    assert_eq!(line(Bvh::parse(&truncated).unwrap_err()), n - 1);
    // a channel count that does not match the names listed
    let bad = EXAMPLE_BVH.replacen(
        "CHANNELS 3 Zrotation Xrotation Yrotation",
        "CHANNELS 4 Zrotation Xrotation Yrotation",
        1,
    );
    let first_joint_channels = lines.iter().position(|l| l.contains("CHANNELS 3")).unwrap() + 1;
    assert_eq!(
        line(Bvh::parse(&bad).unwrap_err()),
        first_joint_channels + 1
    );
    // a non-numeric value in the last frame
    let bad = EXAMPLE_BVH
        .trim_end()
        .rsplit_once(' ')
        .map(|(a, _)| format!("{a} oops\n"))
        .unwrap();
    assert_eq!(line(Bvh::parse(&bad).unwrap_err()), n);
    // a real clip cut in the middle of its motion
    if let Some(dir) = cmu_dir() {
        let text = std::fs::read_to_string(dir.join("007_12.bvh")).unwrap();
        let cut: Vec<&str> = text.lines().take(700).collect();
        let e = Bvh::parse(&cut.join("\n")).unwrap_err();
        assert!(e.to_string().contains("frames declared"), "{e}");
        assert_eq!(line(e), 701);
    }
    // missing file and a skeleton that is not a human
    assert!(matches!(
        Bvh::load(Path::new("/no/such/clip.bvh")),
        Err(Error::Io { .. })
    ));
    let stick = "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n\
                 End Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n";
    let bvh = Bvh::parse(stick).unwrap();
    assert!(matches!(bvh.world_joints(0), Err(Error::BvhBones { .. })));
    assert!(matches!(
        SyntheticScene::new(&bvh, &RenderConfig::default()),
        Err(Error::BvhBones { .. })
    ));
    // bad configs
    let bvh = Bvh::parse(EXAMPLE_BVH).unwrap();
    let bad = RenderConfig {
        start_frame: 3,
        ..RenderConfig::default()
    };
    assert!(matches!(
        SyntheticScene::new(&bvh, &bad),
        Err(Error::InvalidParameter { .. })
    ));
    let bad = RenderConfig {
        noise: NoiseModel {
            edge_dropout: 2.0,
            ..NoiseModel::none()
        },
        ..RenderConfig::default()
    };
    assert!(matches!(
        SyntheticScene::new(&bvh, &bad),
        Err(Error::InvalidParameter { .. })
    ));
}

#[test]
fn varied_cameras_and_bodies_give_different_views() {
    let bvh = match clips().into_iter().find(|(n, _)| n == "002_06") {
        Some((_, b)) => b,
        None => Bvh::parse(EXAMPLE_BVH).unwrap(),
    };
    let base = RenderConfig {
        max_frames: Some(31),
        ..no_noise()
    };
    let placements = [
        CameraPlacement::default(),
        CameraPlacement {
            distance: 2.5,
            height: 0.6,
            yaw_deg: 0.0,
            pitch_deg: -5.0,
        },
        CameraPlacement {
            distance: 4.0,
            height: 1.8,
            yaw_deg: 35.0,
            pitch_deg: 15.0,
        },
        CameraPlacement {
            distance: 3.0,
            height: 1.0,
            yaw_deg: 90.0,
            pitch_deg: 3.0,
        },
        CameraPlacement {
            distance: 3.0,
            height: 1.0,
            yaw_deg: 180.0,
            pitch_deg: 3.0,
        },
    ];
    let mut images = Vec::new();
    for cam in placements {
        let scene = SyntheticScene::new(
            &bvh,
            &RenderConfig {
                camera: cam,
                ..base
            },
        )
        .unwrap();
        let floor = scene.floor_plane();
        // the camera stands `height` above the floor
        assert!(
            (floor.height(Vec3::ZERO) - cam.height).abs() < 1e-4,
            "{cam:?}"
        );
        let j = scene.joints(0).unwrap();
        let hip = get(&j, Joint::CenterHip);
        let (lh, rh) = (get(&j, Joint::LeftHand), get(&j, Joint::RightHand));
        match cam.yaw_deg as i32 {
            0 => assert!(lh.x > rh.x + 1.0),
            180 => assert!(lh.x < rh.x - 1.0),
            // from the subject's left the left hand is nearer
            90 => assert!(lh.z < rh.z - 1.0),
            _ => {}
        }
        // horizontal distance to the hip is the placement's distance
        let horizontal = hip - floor.normal() * floor.normal().dot(hip);
        assert!(
            (horizontal.length() - cam.distance).abs() < 0.05,
            "{cam:?}: {hip:?}"
        );
        assert!(scene.joints_in_view(0).unwrap(), "{cam:?}");
        images.push(scene.render(30).unwrap().depth);
    }
    for i in 0..images.len() {
        for k in i + 1..images.len() {
            assert_ne!(images[i], images[k], "views {i} and {k}");
        }
    }
    // a bigger body spans more: arm span scales with height_scale
    let span = |h: f32| {
        let body = BodyShape {
            height_scale: h,
            girth_scale: 1.0,
        };
        let scene = SyntheticScene::new(&bvh, &RenderConfig { body, ..base }).unwrap();
        let j = scene.joints(0).unwrap();
        (get(&j, Joint::LeftHand) - get(&j, Joint::RightHand)).length()
    };
    assert!((span(1.2) / span(1.0) - 1.2).abs() < 1e-3);
    let pixels = |g: f32| {
        let body = BodyShape {
            height_scale: 1.0,
            girth_scale: g,
        };
        let scene = SyntheticScene::new(
            &bvh,
            &RenderConfig {
                body,
                wall: None,
                floor: false,
                ..base
            },
        )
        .unwrap();
        scene
            .render(0)
            .unwrap()
            .depth
            .data()
            .iter()
            .filter(|&&d| d > 0)
            .count()
    };
    assert!(pixels(1.3) > pixels(1.0) + 200);
}

#[test]
fn render_sequence_writes_a_readable_folder() {
    let bvh = match clips().into_iter().find(|(n, _)| n == "007_12") {
        Some((_, b)) => b,
        None => Bvh::parse(EXAMPLE_BVH).unwrap(),
    };
    let dir = std::env::temp_dir().join(format!("posture-synth-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let cfg = RenderConfig {
        max_frames: Some(34),
        seed: 5,
        ..RenderConfig::default()
    };
    let summary = render_sequence(&bvh, &cfg, &dir).unwrap();
    let seq = Sequence::open(&dir).unwrap();
    assert_eq!(seq.frame_count(), summary.frames);
    assert_eq!(summary.tpose_frames, 30.min(summary.frames));
    // the clip's rate over the frame step: 30 fps for 007_12 (60 Hz, every
    // second frame), 15 for the bundled example when the data is absent
    let fps = 1.0 / (bvh.frame_time() * cfg.frame_step as f64);
    assert!((seq.meta().fps.unwrap() - fps).abs() < 0.01);
    let floor = seq.meta().floor_plane().unwrap().unwrap();
    assert!((floor.height(Vec3::ZERO) - 1.0).abs() < 1e-3);
    assert!(seq.background().is_some());
    let truth = seq.ground_truth().unwrap();
    assert_eq!(truth.len(), summary.frames);
    assert!(truth.iter().all(|j| j.joints.iter().all(Option::is_some)));
    let scene = SyntheticScene::new(&bvh, &cfg).unwrap();
    let frame = scene.render(summary.frames - 1).unwrap();
    assert_eq!(seq.read_frame(summary.frames - 1).unwrap(), frame.depth);
    for (a, b) in truth[summary.frames - 1]
        .joints
        .iter()
        .zip(frame.joints.joints)
    {
        assert!((a.unwrap() - b.unwrap()).length() < 1e-3);
    }
    // the writer refuses to mix with an existing sequence
    assert!(render_sequence(&bvh, &cfg, &dir).is_err());
    // ... unless asked to replace it: fewer frames leave none of the old
    let shorter = RenderConfig {
        max_frames: Some(31),
        ..cfg
    };
    let again = rerender_sequence(&bvh, &shorter, &dir).unwrap();
    assert_eq!(again.frames, 31);
    assert_eq!(Sequence::open(&dir).unwrap().frame_count(), 31);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn ground_truth_holds_the_joints_in_view_unless_asked_for_all() {
    let bvh = Bvh::parse(EXAMPLE_BVH).unwrap();
    // 0.8 m away the image spans about +-0.34 m vertically: the head and
    // the feet are out of view, the hips in it
    let near = RenderConfig {
        camera: CameraPlacement {
            distance: 0.8,
            ..CameraPlacement::default()
        },
        max_frames: Some(3),
        ..no_noise()
    };
    let scene = SyntheticScene::new(&bvh, &near).unwrap();
    let k = scene.intrinsics();
    let all = SyntheticScene::new(
        &bvh,
        &RenderConfig {
            truth: GroundTruth::All,
            ..near
        },
    )
    .unwrap();
    for i in 0..scene.frame_count() {
        let seen = scene.truth(i).unwrap();
        let every = all.truth(i).unwrap();
        assert_eq!(every, scene.joints(i).unwrap());
        assert!(every.joints.iter().all(Option::is_some));
        assert!(!scene.joints_in_view(i).unwrap());
        assert!(seen.get(Joint::CenterHip).is_some(), "frame {i}");
        assert!(seen.get(Joint::Head).is_none(), "frame {i}");
        assert!(seen.get(Joint::LeftFoot).is_none(), "frame {i}");
        for (s, e) in seen.joints.iter().zip(every.joints) {
            if let Some(p) = s {
                assert_eq!(Some(*p), e);
                let (u, v) = k.project(*p).unwrap();
                assert!(u >= 0.0 && v >= 0.0 && u < 320.0 && v < 240.0);
            } else {
                let (u, v) = k.project(e.unwrap()).map_or((-1.0, -1.0), |uv| uv);
                assert!(!(u >= 0.0 && v >= 0.0 && u < 320.0 && v < 240.0));
            }
        }
    }
}
