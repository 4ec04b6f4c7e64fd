//! The moving-frames path against the whole tree's batched path: for poses
//! that differ from a reference only in some angles, `fk_batch_moving`'s
//! origins equal `fk_batch`'s bit for bit, and `moving_frames` finds exactly
//! the frames whose ancestry reads one of the angles.

mod common;

use common::*;
use dh_skeleton::{
    BatchLengths, BatchPositions, BatchRoots, FrameKind, HumanModel, KinematicTree, MovingFrames,
    PoseBatch, RootPose,
};
use glam::Vec3;
use proptest::prelude::*;

fn bits(v: Vec3) -> [u32; 3] {
    v.to_array().map(f32::to_bits)
}

/// How the roots of the whole batch (and of the reference) are given.
#[derive(Debug, Clone, Copy)]
enum RootMode {
    Shared,
    PerPose,
    Params,
}

/// Checks `fk_batch_moving` against `fk_batch` for `n` poses: the
/// reference `q` with every angle the moving frames read (and only frames
/// that move read) replaced by `vary(pose, angle)`.
fn check_against_whole_batch(
    tree: &KinematicTree,
    set: &[usize],
    q: &[f32],
    l: &[f32],
    root: &RootPose,
    modes: (RootMode, bool),
    n: usize,
    vary: &mut dyn FnMut(usize, usize) -> f32,
) -> Result<MovingFrames, TestCaseError> {
    let (root_mode, per_pose_lengths) = modes;
    let na = tree.n_angles();
    let moving = tree.moving_frames(set).unwrap();
    let mut angles = Vec::with_capacity(n * na);
    for p in 0..n {
        for (k, &v) in q.iter().enumerate() {
            let free = moving.fixed_angles().binary_search(&k).is_err();
            angles.push(if free { vary(p, k) } else { v });
        }
    }
    let affine = root.affine();
    let params: Vec<f32> = root.to_array().iter().map(|&v| v as f32).collect();
    let params_n: Vec<f32> = (0..n).flat_map(|_| params.iter().copied()).collect();
    let affines = vec![affine; n];
    let lengths_n: Vec<f32> = (0..n).flat_map(|_| l.iter().copied()).collect();
    let (one_root, all_roots) = match root_mode {
        RootMode::Shared => (BatchRoots::Shared(affine), BatchRoots::Shared(affine)),
        RootMode::PerPose => (
            BatchRoots::PerPose(&affines[..1]),
            BatchRoots::PerPose(&affines),
        ),
        RootMode::Params => (BatchRoots::Params(&params), BatchRoots::Params(&params_n)),
    };
    let (one_lengths, all_lengths) = if per_pose_lengths {
        (BatchLengths::PerPose(l), BatchLengths::PerPose(&lengths_n))
    } else {
        (BatchLengths::Shared(l), BatchLengths::Shared(l))
    };
    let reference = tree
        .frame_transforms(&PoseBatch {
            angles: q,
            lengths: one_lengths,
            roots: one_root,
        })
        .unwrap();
    let mut part = BatchPositions::new(moving.frame_count(), n);
    tree.fk_batch_moving(&moving, &reference, &angles, &mut part)
        .unwrap();
    let mut whole = BatchPositions::new(tree.frame_count(), n);
    let batch = PoseBatch {
        angles: &angles,
        lengths: all_lengths,
        roots: all_roots,
    };
    tree.fk_batch(&batch, &mut whole).unwrap();
    for (row, &f) in moving.frames().iter().enumerate() {
        prop_assert_eq!(moving.row(f), Some(row));
        for p in 0..n {
            let (a, b) = (part.point(row, p).unwrap(), whole.point(f, p).unwrap());
            prop_assert_eq!(bits(a), bits(b), "frame {} pose {}: {} vs {}", f, p, a, b);
        }
    }
    // The reference's own origins are the whole batch's for its pose.
    let mut one = BatchPositions::new(tree.frame_count(), 1);
    let single = PoseBatch {
        angles: q,
        lengths: one_lengths,
        roots: one_root,
    };
    tree.fk_batch(&single, &mut one).unwrap();
    for f in 0..tree.frame_count() {
        let (a, b) = (reference.origin(f).unwrap(), one.point(f, 0).unwrap());
        prop_assert_eq!(bits(a), bits(b), "reference frame {}", f);
    }
    Ok(moving)
}

/// Whether frame `f` or one of its ancestors is a DH row driven by an angle
/// of `set` (walking the parents, as the definition says).
fn depends(frames: &[dh_skeleton::FrameSpec], set: &[usize], mut f: usize) -> bool {
    loop {
        if let FrameKind::Dh(row) = &frames[f].kind {
            if row.angle.is_some_and(|k| set.contains(&k)) {
                return true;
            }
        }
        match frames[f].parent {
            Some(p) => f = p,
            None => return false,
        }
    }
}

fn root_mode() -> impl Strategy<Value = RootMode> {
    prop_oneof![
        Just(RootMode::Shared),
        Just(RootMode::PerPose),
        Just(RootMode::Params)
    ]
}

proptest! {
    #![proptest_config(config(256, "moving"))]

    #[test]
    fn moving_frames_equal_the_whole_batch_bit_for_bit(
        (t, set, q, l, root, extra) in table().prop_flat_map(|t| {
            let (na, nl) = (t.n_angles, t.n_lengths);
            (
                Just(t),
                prop::collection::vec(0..na, 0..=na + 1),
                angles(na),
                lengths(nl),
                common::root(),
                prop::collection::vec(-7.0f32..7.0, 20 * na),
            )
        }),
        n in 1usize..20,
        modes in (root_mode(), any::<bool>()),
    ) {
        let tree = KinematicTree::new(t.frames.clone(), t.n_angles, t.n_lengths).unwrap();
        let (q, l): (Vec<f32>, Vec<f32>) =
            (q.iter().map(|&v| v as f32).collect(), l.iter().map(|&v| v as f32).collect());
        let na = t.n_angles;
        let moving = check_against_whole_batch(
            &tree, &set, &q, &l, &root, modes, n, &mut |p, k| extra[p * na + k],
        )?;
        // Exactly the frames whose ancestry reads a moving angle.
        let expected: Vec<usize> =
            (0..t.frames.len()).filter(|&f| depends(&t.frames, &set, f)).collect();
        prop_assert_eq!(moving.frames(), &expected[..]);
        let mut sorted = set.clone();
        sorted.sort_unstable();
        sorted.dedup();
        prop_assert_eq!(moving.angles(), &sorted[..]);
    }
}

/// A fixed sequence of angles in `[-1.5, 1.5)`.
fn sequence(seed: u32) -> impl FnMut(usize, usize) -> f32 {
    let mut state = seed;
    move |_, _| {
        state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        ((state >> 8) as f32 / (1u32 << 24) as f32 - 0.5) * 3.0
    }
}

/// The human model's limbs, two limbs at once (two subtrees), the torso
/// (most of the tree) and the neck, for batch sizes around the lane count.
#[test]
fn human_model_subtrees_equal_the_whole_batch() {
    let model = HumanModel::new();
    let tree = model.tree();
    let l = HumanModel::default_lengths().map(|v| v as f32);
    let q: Vec<f32> = (0..HumanModel::N_ANGLES)
        .map(|k| 0.05 * k as f32 - 0.4)
        .collect();
    let root = RootPose {
        translation: [0.2, -0.1, 2.7],
        rotation: [0.1, -0.2, 2.5],
    };
    let sets: [(&[usize], usize); 7] = [
        (&[0, 1, 2, 3], 4),
        (&[4, 5, 6, 7], 4),
        (&[12, 13, 14, 15], 4),
        (&[19, 18, 17, 16], 4),
        (&[0, 1, 2, 3, 12, 13, 14, 15], 8),
        (&[8, 9], 2),
        (&[3], 1),
    ];
    let modes = [
        (RootMode::Params, false),
        (RootMode::PerPose, true),
        (RootMode::Shared, false),
    ];
    for (k, &(set, n_frames)) in sets.iter().enumerate() {
        for (m, &mode) in modes.iter().enumerate() {
            for n in [1, 5, 8, 13, 16, 50] {
                let seed = (k * 100 + m * 10 + n) as u32;
                let moving = check_against_whole_batch(
                    tree,
                    set,
                    &q,
                    &l,
                    &root,
                    mode,
                    n,
                    &mut sequence(seed),
                )
                .unwrap();
                assert_eq!(moving.frame_count(), n_frames, "set {set:?}");
            }
        }
    }
    // The trunk's flexion moves everything above the hips.
    let moving = tree.moving_frames(&[10]).unwrap();
    assert!(moving.contains(model.joint_frame(dh_skeleton::Joint::Head)));
    assert!(!moving.contains(model.joint_frame(dh_skeleton::Joint::LeftKnee)));
    check_against_whole_batch(
        tree,
        &[10],
        &q,
        &l,
        &root,
        (RootMode::Params, false),
        21,
        &mut sequence(7),
    )
    .unwrap();
}

/// A table whose first frame is driven by a moving angle: that subtree
/// starts from the reference's root.
#[test]
fn a_subtree_at_the_root_starts_from_the_reference_root() {
    use dh_skeleton::{DhRow, FrameSpec, Param};
    let row = |k: usize, alpha: f64| {
        DhRow::revolute(k, 1.0, 0.3, Param::length(0), Param::length(1), alpha)
    };
    let frames = vec![
        FrameSpec::dh(None, row(0, 0.7)),
        FrameSpec::dh(Some(0), row(1, std::f64::consts::FRAC_PI_2)),
        FrameSpec::dh(None, row(2, -0.4)),
        FrameSpec::dh(Some(2), row(1, 0.0)),
    ];
    let tree = KinematicTree::new(frames, 3, 2).unwrap();
    let q = [0.3f32, -0.8, 1.1];
    let l = [0.25f32, 0.4];
    let root = RootPose {
        translation: [0.5, 0.1, 2.0],
        rotation: [0.3, -0.6, 1.2],
    };
    let moving = check_against_whole_batch(
        &tree,
        &[0],
        &q,
        &l,
        &root,
        (RootMode::Params, false),
        9,
        &mut sequence(3),
    )
    .unwrap();
    assert_eq!(moving.frames(), &[0, 1]);
    // Angle 1 drives frame 1 (moving) and frame 3 (not): it must stay fixed.
    assert_eq!(moving.fixed_angles(), &[1, 2]);
}

/// A chain whose every frame keeps a leaf child for later: more transforms
/// live at once than the small slot buffers hold.
#[test]
fn many_live_transforms_take_the_large_buffer() {
    use dh_skeleton::{DhRow, FrameSpec, Param};
    let depth = 12;
    let mut frames = Vec::new();
    for i in 0..depth {
        let alpha = [0.4, std::f64::consts::FRAC_PI_2, -1.1][i % 3];
        let row = DhRow::revolute(i % 3, 1.0, 0.2, Param::length(0), Param::length(1), alpha);
        frames.push(FrameSpec::dh(i.checked_sub(1), row));
    }
    for i in (0..depth).rev() {
        let row = DhRow::revolute(3, -1.0, 0.1, Param::length(1), Param::Const(0.05), 0.3);
        frames.push(FrameSpec::dh(Some(i), row));
    }
    let tree = KinematicTree::new(frames, 4, 2).unwrap();
    let q = [0.2f32, -0.4, 0.9, 1.3];
    let l = [0.3f32, 0.2];
    let root = RootPose {
        translation: [0.0, 0.3, 1.5],
        rotation: [-0.2, 0.5, 0.1],
    };
    for set in [&[0usize][..], &[1], &[2, 3], &[3]] {
        for n in [3, 8, 19] {
            check_against_whole_batch(
                &tree,
                set,
                &q,
                &l,
                &root,
                (RootMode::PerPose, false),
                n,
                &mut sequence(n as u32),
            )
            .unwrap();
        }
    }
    assert_eq!(tree.moving_frames(&[0]).unwrap().frame_count(), 2 * depth);
}
