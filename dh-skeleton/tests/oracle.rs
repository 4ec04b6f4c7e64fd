//! Oracles for random tables: the reference FK against hand-multiplied eq. 19
//! matrices, the fast and batched paths against the reference.

mod common;

use std::f64::consts::TAU;

use common::*;
use dh_skeleton::{
    dh_transform, BatchLengths, BatchPositions, BatchRoots, FrameKind, KinematicTree, PoseBatch,
    ResolvedFrame,
};
use glam::{Affine3A, Vec3A};
use nalgebra::{Matrix4, Vector3};
use proptest::prelude::*;

/// World transforms by the hand-written product: walk each frame's ancestry
/// to the root and multiply the local matrices in order.
fn hand_fk(t: &Table, q: &[f64], l: &[f64], root: &Matrix4<f64>) -> Vec<Matrix4<f64>> {
    let value = |p: &dh_skeleton::Param| match *p {
        dh_skeleton::Param::Const(c) => c,
        dh_skeleton::Param::Length { slot, scale } => scale * l[slot],
    };
    let local = |i: usize| -> Matrix4<f64> {
        match &t.frames[i].kind {
            FrameKind::Dh(r) => {
                let theta = r.angle.map_or(r.offset, |k| r.sign * q[k] + r.offset);
                eq19_product(theta, value(&r.d), value(&r.a), r.alpha)
            }
            FrameKind::Fixed {
                rotation,
                translation,
            } => {
                let mut m = Matrix4::identity();
                for i in 0..3 {
                    for j in 0..3 {
                        m[(i, j)] = rotation[i][j];
                    }
                    m[(i, 3)] = value(&translation[i]);
                }
                m
            }
        }
    };
    (0..t.frames.len())
        .map(|i| {
            let mut chain = vec![i];
            while let Some(p) = t.frames[*chain.last().unwrap()].parent {
                chain.push(p);
            }
            chain.iter().rev().fold(*root, |acc, &f| acc * local(f))
        })
        .collect()
}

fn tree_of(t: &Table) -> KinematicTree {
    KinematicTree::new(t.frames.clone(), t.n_angles, t.n_lengths).expect("valid table")
}

fn f32s(v: &[f64]) -> Vec<f32> {
    v.iter().map(|&x| x as f32).collect()
}

fn origin(m: &Matrix4<f64>) -> Vector3<f64> {
    Vector3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)])
}

fn dist(a: Vector3<f64>, b: Vec3A) -> f64 {
    (a - Vector3::new(f64::from(b.x), f64::from(b.y), f64::from(b.z))).norm()
}

/// A table with its inputs.
fn case() -> impl Strategy<Value = (Table, Vec<f64>, Vec<f64>, dh_skeleton::RootPose)> {
    table().prop_flat_map(|t| {
        let (na, nl) = (t.n_angles, t.n_lengths);
        (Just(t), angles(na), lengths(nl), root())
    })
}

proptest! {
    #![proptest_config(config(128, "oracle"))]

    #[test]
    fn dh_transform_is_the_eq19_product(
        theta in -7.0f64..7.0, d in -2.0f64..2.0, a in -2.0f64..2.0, alpha in -7.0f64..7.0
    ) {
        let (m, hand) = (dh_transform(theta, d, a, alpha), eq19_product(theta, d, a, alpha));
        prop_assert!(approx::abs_diff_eq!(m, hand, epsilon = 1e-12), "{m} vs {hand}");
    }

    #[test]
    fn reference_equals_hand_multiplied_matrices((t, q, l, root) in case()) {
        let tree = tree_of(&t);
        let mut out = vec![Matrix4::zeros(); tree.frame_count()];
        tree.fk_reference(&q, &l, &root.matrix(), &mut out).unwrap();
        let hand = hand_fk(&t, &q, &l, &root.matrix());
        for (i, (a, b)) in out.iter().zip(&hand).enumerate() {
            prop_assert!(approx::abs_diff_eq!(a, b, epsilon = 1e-9), "frame {i}: {a} vs {b}");
        }
    }

    #[test]
    fn fast_equals_reference((t, q, l, root) in case()) {
        let tree = tree_of(&t);
        let mut reference = vec![Matrix4::zeros(); tree.frame_count()];
        tree.fk_reference(&q, &l, &root.matrix(), &mut reference).unwrap();
        let mut fast = vec![Vec3A::ZERO; tree.frame_count()];
        tree.fk_fast(&f32s(&q), &f32s(&l), &root.affine(), &mut fast).unwrap();
        for (i, (r, f)) in reference.iter().zip(&fast).enumerate() {
            let e = dist(origin(r), *f);
            prop_assert!(e < 1e-5, "frame {i}: error {e} m");
        }
    }

    #[test]
    fn batched_equals_reference(
        (t, poses, per_pose_lengths, root_mode) in table().prop_flat_map(|t| {
            let (na, nl) = (t.n_angles, t.n_lengths);
            let pose = (angles(na), lengths(nl), root());
            (Just(t), prop::collection::vec(pose, 1..20), any::<bool>(), 0u8..3)
        })
    ) {
        let tree = tree_of(&t);
        let n = poses.len();
        let q: Vec<f32> = poses.iter().flat_map(|p| f32s(&p.0)).collect();
        let l: Vec<f32> = if per_pose_lengths {
            poses.iter().flat_map(|p| f32s(&p.1)).collect()
        } else {
            f32s(&poses[0].1)
        };
        let affines: Vec<Affine3A> = poses.iter().map(|p| p.2.affine()).collect();
        let params: Vec<f32> = poses.iter().flat_map(|p| f32s(&p.2.to_array())).collect();
        let roots = match root_mode {
            0 => BatchRoots::Shared(poses[0].2.affine()),
            1 => BatchRoots::PerPose(&affines),
            _ => BatchRoots::Params(&params),
        };
        let lengths = if per_pose_lengths { BatchLengths::PerPose(&l) } else { BatchLengths::Shared(&l) };
        let mut out = BatchPositions::new(tree.frame_count(), n);
        tree.fk_batch(&PoseBatch { angles: &q, lengths, roots }, &mut out).unwrap();
        for (p, (qp, lp, rp)) in poses.iter().enumerate() {
            let lp = if per_pose_lengths { lp } else { &poses[0].1 };
            let rp = if root_mode == 0 { &poses[0].2 } else { rp };
            let mut reference = vec![Matrix4::zeros(); tree.frame_count()];
            tree.fk_reference(qp, lp, &rp.matrix(), &mut reference).unwrap();
            for (f, r) in reference.iter().enumerate() {
                let b = out.point(f, p).unwrap();
                let e = dist(origin(r), Vec3A::from(b));
                prop_assert!(e < 1e-5, "pose {p} frame {f}: error {e} m");
            }
        }
    }

    #[test]
    fn angles_are_periodic((t, q, l, root) in case(), turns in prop::collection::vec(-2i32..=2, 4)) {
        let tree = tree_of(&t);
        let shifted: Vec<f64> =
            q.iter().zip(&turns).map(|(a, k)| a + TAU * f64::from(*k)).collect();
        let (mut a, mut b) = (vec![Matrix4::zeros(); tree.frame_count()], vec![Matrix4::zeros(); tree.frame_count()]);
        tree.fk_reference(&q, &l, &root.matrix(), &mut a).unwrap();
        tree.fk_reference(&shifted, &l, &root.matrix(), &mut b).unwrap();
        let (mut fa, mut fb) = (vec![Vec3A::ZERO; tree.frame_count()], vec![Vec3A::ZERO; tree.frame_count()]);
        tree.fk_fast(&f32s(&q), &f32s(&l), &root.affine(), &mut fa).unwrap();
        tree.fk_fast(&f32s(&shifted), &f32s(&l), &root.affine(), &mut fb).unwrap();
        for i in 0..tree.frame_count() {
            prop_assert!(approx::abs_diff_eq!(a[i], b[i], epsilon = 1e-9));
            prop_assert!((fa[i] - fb[i]).length() < 1e-5, "frame {i}: {} vs {}", fa[i], fb[i]);
        }
    }

    /// Every link keeps its length: a DH frame sits `sqrt(d^2 + a^2)` from its
    /// parent (Tz(d) along the parent's z, Tx(a) perpendicular to it), a fixed
    /// frame `|t|`, whatever the angles.
    #[test]
    fn link_lengths_do_not_depend_on_angles((t, q, l, root) in case()) {
        let tree = tree_of(&t);
        let mut out = vec![Matrix4::zeros(); tree.frame_count()];
        tree.fk_reference(&q, &l, &root.matrix(), &mut out).unwrap();
        let root_m = root.matrix();
        for (i, f) in t.frames.iter().enumerate() {
            let parent = f.parent.map_or(origin(&root_m), |p| origin(&out[p]));
            let len = (origin(&out[i]) - parent).norm();
            let expected = match tree.resolve(i, &q, &l).unwrap() {
                ResolvedFrame::Dh([_, d, a, _]) => d.hypot(a),
                ResolvedFrame::Fixed(m) => origin(&m).norm(),
            };
            prop_assert!(approx::abs_diff_eq!(len, expected, epsilon = 1e-9), "frame {i}: {len} vs {expected}");
        }
    }
}

/// A tree with more angles than the batched path transposes onto the stack
/// (64) takes its fallback, which must agree too.
#[test]
fn batched_fallback_for_many_angles_agrees_with_fast() {
    use dh_skeleton::{DhRow, FrameSpec, Param};
    let n_angles = 70;
    let frames: Vec<FrameSpec> = (0..n_angles)
        .map(|i| {
            let alpha = [0.0, 1.0, -0.7][i % 3];
            let row = DhRow::revolute(i, 1.0, 0.1, Param::Const(0.01), Param::length(i % 2), alpha);
            FrameSpec::dh(i.checked_sub(1), row)
        })
        .collect();
    let tree = KinematicTree::new(frames, n_angles, 2).unwrap();
    let n = 11;
    let q: Vec<f32> = (0..n * n_angles)
        .map(|i| ((i * 37) % 100) as f32 * 0.05 - 2.5)
        .collect();
    let l = [0.05f32, 0.03];
    let root = Affine3A::from_translation(glam::Vec3::new(0.5, -0.2, 2.0));
    let mut out = BatchPositions::new(tree.frame_count(), n);
    let batch = PoseBatch {
        angles: &q,
        lengths: BatchLengths::Shared(&l),
        roots: BatchRoots::Shared(root),
    };
    tree.fk_batch(&batch, &mut out).unwrap();
    let mut fast = vec![Vec3A::ZERO; tree.frame_count()];
    for p in 0..n {
        tree.fk_fast(&q[p * n_angles..(p + 1) * n_angles], &l, &root, &mut fast)
            .unwrap();
        for (f, v) in fast.iter().enumerate() {
            let b = Vec3A::from(out.point(f, p).unwrap());
            assert!((b - *v).length() < 1e-5, "pose {p} frame {f}: {b} vs {v}");
        }
    }
}
