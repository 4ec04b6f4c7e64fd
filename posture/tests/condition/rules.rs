//! Posture rules on hand-built skeletons.

use super::body::*;
use posture::{Label, PostureRules};

fn label_in(scene: &Scene, pose: &Pose) -> (Label, posture::PostureFeatures) {
    let c = PostureRules::default().classify(&scene.skeleton(pose), &scene.floor());
    (c.label, c.features)
}

#[test]
fn each_pose_gets_its_label_from_any_camera() {
    let cases = [
        (STANDING, Label::Standing),
        (SEATED, Label::Sitting),
        (FLOOR_SITTING, Label::Sitting),
        (SQUAT, Label::Sitting),
        (STOOP, Label::Bending),
        (PRONE, Label::Lying),
        (SUPINE, Label::Lying),
        (KNEELING, Label::Other),
        (ALL_FOURS, Label::Other),
    ];
    let scenes = [
        Scene::default(),
        Scene {
            tilt_deg: 30.0,
            camera_height: 2.2,
            yaw_deg: 40.0,
            ..Scene::default()
        },
        Scene {
            tilt_deg: 10.0,
            distance: 4.5,
            yaw_deg: -100.0,
            ..Scene::default()
        },
    ];
    for scene in &scenes {
        for (pose, want) in &cases {
            let (got, f) = label_in(scene, pose);
            assert_eq!(got, *want, "{pose:?} in {scene:?}: {f:?}");
        }
    }
}

#[test]
fn features_measure_the_pose() {
    let scene = Scene {
        tilt_deg: 25.0,
        ..Scene::default()
    };
    let (_, f) = label_in(&scene, &STANDING);
    assert!(
        f.body_height_measured && (f.body_height - H).abs() < 1e-3,
        "{f:?}"
    );
    assert!((f.torso_inclination_deg - 3.0).abs() < 0.01, "{f:?}");
    let head = 0.53 * H + 3.0f32.to_radians().cos() * 0.418 * H;
    assert!((f.hip_height - 0.53 * H).abs() < 1e-4 && (f.head_height - head).abs() < 1e-4);
    assert!((f.left_knee_flexion_deg - 5.0).abs() < 0.05);
    assert!(f.thigh_inclination_deg < 0.05);
    let (_, f) = label_in(&scene, &SEATED);
    assert!((f.left_knee_flexion_deg - 90.0).abs() < 0.05, "{f:?}");
    assert!((f.thigh_inclination_deg - 90.0).abs() < 0.05);
    assert!((f.hip_fraction() - 0.30).abs() < 1e-4);
}

#[test]
fn walking_is_standing() {
    let scene = Scene::default();
    for phase in 0..12 {
        let s = (phase as f32 * std::f32::consts::TAU / 12.0).sin();
        let pose = Pose {
            hip: 0.52 * H + 0.02 * s.abs(),
            torso: 4.0,
            thigh: [20.0 * s, -20.0 * s],
            knee: [5.0 + 30.0 * (1.0 + s), 5.0 + 30.0 * (1.0 - s)],
        };
        assert_eq!(label_in(&scene, &pose).0, Label::Standing, "{pose:?}");
    }
}

#[test]
fn thresholds_move_the_boundaries() {
    // a deep stoop with low hips is bending by default, lying-like only when
    // the hip limit of lying is raised above it
    let scene = Scene::default();
    let low_stoop = Pose {
        hip: 0.40 * H,
        torso: 88.0,
        thigh: [30.0, 30.0],
        knee: [40.0, 40.0],
    };
    assert_eq!(label_in(&scene, &low_stoop).0, Label::Bending);
    let rules = PostureRules {
        bending_min_hip: 0.45,
        ..PostureRules::default()
    };
    let c = rules.classify(&scene.skeleton(&low_stoop), &scene.floor());
    assert_eq!(c.label, Label::Other, "{:?}", c.features);
    // a person of implausible size falls back to the default stature
    let mut s = scene.skeleton(&STANDING);
    for j in &mut s.joints {
        *j *= 3.0;
    }
    let f = PostureRules::default().features(&s, &scene.floor());
    assert!(!f.body_height_measured && f.body_height == 1.70);
}
