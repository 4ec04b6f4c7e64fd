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

#[test]
fn in_between_postures_get_the_nearer_label() {
    // A depth camera's skeleton rarely holds the textbook poses: the knees of
    // a standing person read bent, a perch leaves the hips high, and a pick-up
    // from the floor bends the knees as well as the back. Each of these fell
    // into `other` under the earlier thresholds (knee flexion only; sitting
    // below 0.42 H; bending above 0.38 H).
    let scene = Scene::default();
    let soft_knees = Pose {
        hip: 0.55 * H,
        torso: 8.0,
        thigh: [18.0, 12.0],
        knee: [45.0, 48.0],
    };
    let perched = Pose {
        hip: 0.50 * H,
        torso: 12.0,
        thigh: [60.0, 55.0],
        knee: [55.0, 60.0],
    };
    let squat_pick_up = Pose {
        hip: 0.34 * H,
        torso: 45.0,
        thigh: [40.0, 35.0],
        knee: [70.0, 75.0],
    };
    for (pose, want) in [
        (soft_knees, Label::Standing),
        (perched, Label::Sitting),
        (squat_pick_up, Label::Bending),
    ] {
        let (got, f) = label_in(&scene, &pose);
        assert_eq!(got, want, "{pose:?}: {f:?}");
    }
    // the thigh limit of standing is what lets the soft knees stand
    let knee_only = PostureRules {
        standing_max_thigh_inclination_deg: 1.0,
        ..PostureRules::default()
    };
    let c = knee_only.classify(&scene.skeleton(&soft_knees), &scene.floor());
    assert_eq!(c.label, Label::Other, "{:?}", c.features);
}
