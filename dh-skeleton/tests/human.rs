//! The human model: golden zero pose, single-angle moves computed by hand,
//! bone lengths, mirror symmetry, and the three FK paths on the real table.

mod common;

use approx::assert_abs_diff_eq;
use common::config;
use dh_skeleton::{
    BatchLengths, BatchPositions, BatchRoots, HumanModel, Joint, PoseBatch, RootPose,
};
use glam::{Affine3A, Vec3, Vec3A};
use nalgebra::Matrix4;
use proptest::prelude::*;

const L: [f32; 8] = [0.20, 0.19, 0.31, 0.25, 0.50, 0.16, 0.42, 0.41];

fn joints(q: &[f32; 20]) -> [Vec3; 16] {
    HumanModel::new().joints(q, &L, &Affine3A::IDENTITY)
}

fn at(j: &[Vec3; 16], joint: Joint) -> Vec3 {
    j[joint.index()]
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).length() < 1e-5
}

fn v(x: f32, y: f32, z: f32) -> Vec3 {
    Vec3::new(x, y, z)
}

#[test]
fn zero_pose_is_the_neutral_standing_skeleton() {
    let [l1, l2, l3, l4, l5, l6, l7, l8] = L;
    let golden = [
        (Joint::CenterShoulder, v(0.0, 0.0, l5)),
        (Joint::LeftShoulder, v(0.0, l2, l5)),
        (Joint::RightShoulder, v(0.0, -l2, l5)),
        (Joint::LeftElbow, v(0.0, l2, l5 - l3)),
        (Joint::LeftHand, v(0.0, l2, l5 - l3 - l4)),
        (Joint::RightElbow, v(0.0, -l2, l5 - l3)),
        (Joint::RightHand, v(0.0, -l2, l5 - l3 - l4)),
        (Joint::CenterTorso, v(0.0, 0.0, l5 / 2.0)),
        (Joint::CenterHip, v(0.0, 0.0, 0.0)),
        (Joint::LeftHip, v(0.0, l6, 0.0)),
        (Joint::LeftKnee, v(0.0, l6, -l7)),
        (Joint::LeftFoot, v(0.0, l6, -l7 - l8)),
        (Joint::RightHip, v(0.0, -l6, 0.0)),
        (Joint::RightKnee, v(0.0, -l6, -l7)),
        (Joint::RightFoot, v(0.0, -l6, -l7 - l8)),
        (Joint::Head, v(0.0, 0.0, l5 + l1)),
    ];
    let j = joints(&[0.0; 20]);
    for (joint, expected) in golden {
        assert!(
            close(at(&j, joint), expected),
            "{joint}: {} vs {expected}",
            at(&j, joint)
        );
    }
    // the rib points
    let model = HumanModel::new();
    let mut out = vec![Vec3A::ZERO; model.tree().frame_count()];
    model
        .tree()
        .fk_fast(&[0.0; 20], &L, &Affine3A::IDENTITY, &mut out)
        .unwrap();
    let ribs = [
        v(0.0, 0.75 * l2, 0.75 * l5),
        v(0.0, -0.75 * l2, 0.75 * l5),
        v(0.0, l6, 0.5 * l5),
        v(0.0, -l6, 0.5 * l5),
    ];
    for ((name, &f), expected) in HumanModel::RIB_NAMES
        .iter()
        .zip(model.rib_frames())
        .zip(ribs)
    {
        assert!(close(Vec3::from(out[f]), expected), "{name}: {}", out[f]);
    }
}

/// Moves one angle (0-based index) by `deg` degrees.
fn moved(index: usize, deg: f32) -> [Vec3; 16] {
    let mut q = [0.0f32; 20];
    q[index] = deg.to_radians();
    joints(&q)
}

#[test]
fn arm_moves_land_where_a_hand_computation_says() {
    let [_, _, l3, l4, ..] = L;
    let arm = l3 + l4;
    let ls = at(&joints(&[0.0; 20]), Joint::LeftShoulder);
    let rs = at(&joints(&[0.0; 20]), Joint::RightShoulder);
    let cases: [(usize, f32, Joint, Vec3); 10] = [
        // shoulder flexion +90: the hand forward (+x); -90: backwards
        (0, 90.0, Joint::LeftHand, ls + v(arm, 0.0, 0.0)),
        (0, -90.0, Joint::LeftHand, ls + v(-arm, 0.0, 0.0)),
        (4, 90.0, Joint::RightHand, rs + v(arm, 0.0, 0.0)),
        // abduction +90: out sideways, away from the body; -90: across it
        (1, 90.0, Joint::LeftHand, ls + v(0.0, arm, 0.0)),
        (1, -90.0, Joint::LeftHand, ls + v(0.0, -arm, 0.0)),
        (5, 90.0, Joint::RightHand, rs + v(0.0, -arm, 0.0)),
        // elbow flexion +90: the forearm forward, the elbow stays
        (3, 90.0, Joint::LeftHand, ls + v(l4, 0.0, -l3)),
        (3, 90.0, Joint::LeftElbow, ls + v(0.0, 0.0, -l3)),
        (7, 90.0, Joint::RightHand, rs + v(l4, 0.0, -l3)),
        // internal rotation of a hanging straight arm does not move the hand
        (2, 90.0, Joint::LeftHand, ls + v(0.0, 0.0, -arm)),
    ];
    for (index, deg, joint, expected) in cases {
        let got = at(&moved(index, deg), joint);
        assert!(
            close(got, expected),
            "q{} = {deg}: {joint} at {got}, expected {expected}",
            index + 1
        );
    }
    // internal rotation with the elbow flexed brings the forearm across the body
    let mut q = [0.0f32; 20];
    q[2] = 90f32.to_radians();
    q[3] = 90f32.to_radians();
    let got = at(&joints(&q), Joint::LeftHand);
    assert!(close(got, ls + v(0.0, -l4, -l3)), "{got}");
    q[6] = q[2];
    q[7] = q[3];
    let got = at(&joints(&q), Joint::RightHand);
    assert!(close(got, rs + v(0.0, l4, -l3)), "{got}");
}

#[test]
fn leg_torso_and_neck_moves_land_where_a_hand_computation_says() {
    let [l1, l2, l3, l4, l5, l6, l7, l8] = L;
    let lh = v(0.0, l6, 0.0);
    let rh = v(0.0, -l6, 0.0);
    let cases: [(usize, f32, Joint, Vec3); 12] = [
        // knee flexion +90: the foot goes backwards (-x)
        (15, 90.0, Joint::LeftFoot, lh + v(-l8, 0.0, -l7)),
        (19, 90.0, Joint::RightFoot, rh + v(-l8, 0.0, -l7)),
        // hip flexion +90: the leg forward
        (12, 90.0, Joint::LeftFoot, lh + v(l7 + l8, 0.0, 0.0)),
        (16, 90.0, Joint::RightKnee, rh + v(l7, 0.0, 0.0)),
        // hip abduction +90: sideways, away from the body
        (13, 90.0, Joint::LeftFoot, lh + v(0.0, l7 + l8, 0.0)),
        (17, 90.0, Joint::RightFoot, rh + v(0.0, -l7 - l8, 0.0)),
        // trunk flexion +90: the upper body forward, the arms hang along it
        (10, 90.0, Joint::CenterShoulder, v(l5, 0.0, 0.0)),
        (10, 90.0, Joint::Head, v(l5 + l1, 0.0, 0.0)),
        (10, 90.0, Joint::LeftHand, v(l5 - l3 - l4, l2, 0.0)),
        // trunk lateral bend +90: to the left
        (11, 90.0, Joint::LeftShoulder, v(0.0, l5, -l2)),
        // neck flexion and lateral bend +90
        (8, 90.0, Joint::Head, v(l1, 0.0, l5)),
        (9, 90.0, Joint::Head, v(0.0, l1, l5)),
    ];
    for (index, deg, joint, expected) in cases {
        let got = at(&moved(index, deg), joint);
        assert!(
            close(got, expected),
            "q{} = {deg}: {joint} at {got}, expected {expected}",
            index + 1
        );
    }
    // the legs do not follow the trunk
    assert!(close(
        at(&moved(10, 90.0), Joint::LeftFoot),
        lh + v(0.0, 0.0, -l7 - l8)
    ));
    // center_torso stays the midpoint of center_hip and center_shoulder
    let j = moved(10, 37.0);
    assert!(close(
        at(&j, Joint::CenterTorso),
        at(&j, Joint::CenterShoulder) / 2.0
    ));
    // hip internal rotation with the knee flexed swings the foot outwards
    let mut q = [0.0f32; 20];
    q[14] = 90f32.to_radians();
    q[15] = 90f32.to_radians();
    let got = at(&joints(&q), Joint::LeftFoot);
    assert!(close(got, lh + v(0.0, l8, -l7)), "{got}");
}

#[test]
fn root_pose_moves_the_whole_skeleton_rigidly() {
    let model = HumanModel::new();
    let q: [f32; 20] = std::array::from_fn(|i| (i as f32 * 0.37).sin());
    let root = RootPose {
        translation: [0.3, -1.2, 2.9],
        rotation: [0.4, -0.7, 2.1],
    };
    let body = model.joints(&q, &L, &Affine3A::IDENTITY);
    let cam = model.joints(&q, &L, &root.affine());
    for (b, c) in body.iter().zip(&cam) {
        assert!(close(root.affine().transform_point3(*b), *c));
    }
}

fn q_strategy() -> impl Strategy<Value = [f32; 20]> {
    prop::array::uniform20(-3.2f32..3.2)
}

fn mirror_q(q: &[f32; 20]) -> [f32; 20] {
    let mut m = *q;
    m[0..4].copy_from_slice(&q[4..8]);
    m[4..8].copy_from_slice(&q[0..4]);
    m[12..16].copy_from_slice(&q[16..20]);
    m[16..20].copy_from_slice(&q[12..16]);
    m[9] = -q[9]; // neck lateral bend
    m[11] = -q[11]; // trunk lateral bend
    m
}

proptest! {
    #![proptest_config(config(128, "human"))]

    #[test]
    fn bone_lengths_equal_the_length_slots(q in q_strategy()) {
        let j = joints(&q);
        let [l1, l2, l3, l4, l5, l6, l7, l8] = L;
        let bones = [
            (Joint::CenterShoulder, Joint::Head, l1),
            (Joint::CenterShoulder, Joint::LeftShoulder, l2),
            (Joint::CenterShoulder, Joint::RightShoulder, l2),
            (Joint::LeftShoulder, Joint::LeftElbow, l3),
            (Joint::RightShoulder, Joint::RightElbow, l3),
            (Joint::LeftElbow, Joint::LeftHand, l4),
            (Joint::RightElbow, Joint::RightHand, l4),
            (Joint::CenterHip, Joint::CenterShoulder, l5),
            (Joint::CenterHip, Joint::CenterTorso, l5 / 2.0),
            (Joint::CenterHip, Joint::LeftHip, l6),
            (Joint::CenterHip, Joint::RightHip, l6),
            (Joint::LeftHip, Joint::LeftKnee, l7),
            (Joint::RightHip, Joint::RightKnee, l7),
            (Joint::LeftKnee, Joint::LeftFoot, l8),
            (Joint::RightKnee, Joint::RightFoot, l8),
        ];
        for (a, b, len) in bones {
            let d = (at(&j, a) - at(&j, b)).length();
            prop_assert!(approx::abs_diff_eq!(d, len, epsilon = 1e-5), "{a}-{b}: {d} vs {len}");
        }
        // shoulders and hips stay square to the torso and the pelvis
        let across = at(&j, Joint::LeftShoulder) - at(&j, Joint::RightShoulder);
        let spine = at(&j, Joint::CenterShoulder) - at(&j, Joint::CenterHip);
        prop_assert!(approx::abs_diff_eq!(across.dot(spine), 0.0, epsilon = 1e-5));
    }

    #[test]
    fn left_and_right_are_mirror_images(q in q_strategy()) {
        let j = joints(&q);
        let m = joints(&mirror_q(&q));
        for joint in Joint::ALL {
            let a = at(&j, joint);
            let b = at(&m, joint.mirrored());
            prop_assert!(close(a, v(b.x, -b.y, b.z)), "{joint}: {a} vs mirrored {b}");
        }
    }

    #[test]
    fn the_three_paths_agree_on_the_human_model(
        qs in prop::collection::vec(q_strategy(), 1..24),
        root in common::root(),
    ) {
        let model = HumanModel::new();
        let tree = model.tree();
        let n = qs.len();
        let flat: Vec<f32> = qs.iter().flatten().copied().collect();
        let mut batch = BatchPositions::new(tree.frame_count(), n);
        let input = PoseBatch {
            angles: &flat,
            lengths: BatchLengths::Shared(&L),
            roots: BatchRoots::Shared(root.affine()),
        };
        tree.fk_batch(&input, &mut batch).unwrap();
        let l64 = L.map(f64::from);
        for (p, q) in qs.iter().enumerate() {
            let mut reference = vec![Matrix4::zeros(); tree.frame_count()];
            tree.fk_reference(&q.map(f64::from), &l64, &root.matrix(), &mut reference).unwrap();
            let mut fast = vec![Vec3A::ZERO; tree.frame_count()];
            tree.fk_fast(q, &L, &root.affine(), &mut fast).unwrap();
            for f in 0..tree.frame_count() {
                let r = reference[f];
                let r = Vec3::new(r[(0, 3)] as f32, r[(1, 3)] as f32, r[(2, 3)] as f32);
                prop_assert!((Vec3::from(fast[f]) - r).length() < 1e-5, "fast, pose {p} frame {f}");
                prop_assert!((batch.point(f, p).unwrap() - r).length() < 1e-5, "batch, pose {p} frame {f}");
            }
        }
    }
}

#[test]
fn model_metadata() {
    let model = HumanModel::new();
    let tree = model.tree();
    assert_eq!(tree.n_angles(), HumanModel::N_ANGLES);
    assert_eq!(tree.n_lengths(), HumanModel::N_LENGTHS);
    let mut frames: Vec<usize> = Joint::ALL.iter().map(|&j| model.joint_frame(j)).collect();
    frames.extend_from_slice(model.rib_frames());
    assert!(frames.iter().all(|&f| f < tree.frame_count()));
    frames.sort_unstable();
    frames.dedup();
    assert_eq!(
        frames.len(),
        16 + model.rib_frames().len(),
        "joint and rib frames are distinct"
    );
    // anatomical limits of human-model.md, in radians
    let lim = model.angle_limits();
    assert_abs_diff_eq!(lim[0].1, std::f64::consts::PI, epsilon = 1e-12); // shoulder flexion up to 180
    assert_abs_diff_eq!(lim[3].0, -5f64.to_radians(), epsilon = 1e-12); // elbow from -5
    assert_abs_diff_eq!(lim[15].1, 140f64.to_radians(), epsilon = 1e-12); // knee up to 140
    assert_eq!(lim[0..4], lim[4..8]);
    assert_eq!(lim[12..16], lim[16..20]);
    // Winter's ratios
    let l = HumanModel::default_lengths();
    assert_abs_diff_eq!(l[2], 0.186 * 1.70, epsilon = 1e-12);
    assert_abs_diff_eq!(l[7], 0.246 * 1.70, epsilon = 1e-12);
    assert_abs_diff_eq!(2.0 * l[1], 0.259 * 1.70, epsilon = 1e-12);
    assert_eq!(HumanModel::average_adult_lengths(2.0)[4], 2.0 * 0.288);
    fn send_sync<T: Send + Sync + Clone>() {}
    send_sync::<HumanModel>();
    send_sync::<dh_skeleton::KinematicTree>();
}
