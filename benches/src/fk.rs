//! The `fk` line of the report: forward kinematics of the human model
//! (`dh-skeleton`) on its three paths, against the same tree built in the `k`
//! crate (openrr/k 0.32) in the same run.
//!
//! - `reference_ns`: [`KinematicTree::fk_reference`], f64 nalgebra, one pose.
//! - `fast_ns`: [`KinematicTree::fk_fast`], f32 glam, one pose.
//! - `batched_ns_per_pose`: [`KinematicTree::fk_batch`] over [`BATCH`]
//!   poses (per-pose roots, shared lengths), wall time divided by `BATCH`.
//! - `k_ns`: [`KHuman::fk`]: set the 20 joint positions and the root, then
//!   `Chain::update_transforms`, and read the frame origins; f32 like the
//!   fast paths.
//!
//! Every path computes all 32 frame origins of the model (16 joints, rib
//! points, intermediate frames). Inputs are [`POSES`] seeded random poses
//! inside the anatomical limits, cycled through. Times come from a simple
//! `Instant` loop with `black_box`: the 5th percentile of ~0.5 ms rounds
//! (see `time_ns`), so that other processes on a shared machine count as
//! little as possible.

use std::hint::black_box;
use std::time::{Duration, Instant};

use dh_skeleton::glam::{Affine3A, Vec3A};
use dh_skeleton::nalgebra::Matrix4;
use dh_skeleton::{
    BatchLengths, BatchPositions, BatchRoots, FrameKind, HumanModel, KinematicTree, PoseBatch,
    RootPose,
};
use k::nalgebra::{self as na, Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Poses per batched call.
pub const BATCH: usize = 256;
/// Distinct random poses the single-pose benches cycle through.
pub const POSES: usize = 64;

/// Seeded inputs shared by all paths.
#[derive(Debug, Clone)]
pub struct Inputs {
    /// The model.
    pub model: HumanModel,
    /// Angles per pose, f64.
    pub q64: Vec<[f64; 20]>,
    /// The same angles, f32.
    pub q32: Vec<[f32; 20]>,
    /// Default lengths, f64.
    pub l64: [f64; 8],
    /// Default lengths, f32.
    pub l32: [f32; 8],
    /// Root poses.
    pub roots: Vec<RootPose>,
    /// The root poses as f32 affines.
    pub affines: Vec<Affine3A>,
}

impl Inputs {
    /// `n` random poses: angles uniform within the anatomical limits, the
    /// body 2–4 m in front of the camera, any orientation.
    #[must_use]
    pub fn new(n: usize, seed: u64) -> Self {
        let model = HumanModel::new();
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let limits = *model.angle_limits();
        let q32: Vec<[f32; 20]> = (0..n)
            .map(|_| limits.map(|(lo, hi)| rng.random_range(lo..hi) as f32))
            .collect();
        let q64 = q32.iter().map(|q| q.map(f64::from)).collect();
        let roots: Vec<RootPose> = (0..n)
            .map(|_| RootPose {
                translation: [
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(2.0..4.0),
                ],
                rotation: [0; 3].map(|_| rng.random_range(-3.1..3.1)),
            })
            .collect();
        let affines = roots.iter().map(RootPose::affine).collect();
        let l64 = HumanModel::default_lengths();
        let l32 = l64.map(|v| v as f32);
        Inputs {
            model,
            q64,
            q32,
            l64,
            l32,
            roots,
            affines,
        }
    }
}

/// The human tree built in the `k` crate: a node per frame (DH rows as
/// rotational nodes about their z axis, `theta` offset and the previous row's
/// `Tz(d) Tx(a) Rx(alpha)` folded into the node's origin), plus an end node
/// for a DH frame whose origin no child node carries. Lengths are baked in
/// (k has no length parameters); the root pose is the first node's origin.
pub struct KHuman<T: na::RealField> {
    chain: k::Chain<T>,
    root_node: k::Node<T>,
    root_local: Isometry3<T>,
    movable: Vec<(k::Node<T>, usize)>,
    /// For each frame, its node's index in `update_transforms`' output.
    frame_node: Vec<usize>,
}

/// A rigid 4x4 transform (dh-skeleton's nalgebra) as an isometry (k's).
fn iso_of(m: &Matrix4<f64>) -> Isometry3<f64> {
    let r = na::Rotation3::from_matrix_unchecked(na::Matrix3::from_fn(|i, j| m[(i, j)]));
    Isometry3::from_parts(
        Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

impl<T: na::RealField + Copy + k::SubsetOf<f64> + k::SupersetOf<f64>> KHuman<T> {
    /// Builds the tree for lengths `l`; `None` if the table is not of the
    /// supported form (one parentless fixed first frame, angle signs +-1).
    #[must_use]
    pub fn new(tree: &KinematicTree, l: &[f64]) -> Option<Self> {
        let frames = tree.frames();
        let q0 = vec![0.0; tree.n_angles()];
        let mut has_dh_child = vec![false; frames.len()];
        for f in frames {
            if let (Some(p), FrameKind::Dh(_)) = (f.parent, &f.kind) {
                has_dh_child[p] = true;
            }
        }
        // attach[i]: the node a child of frame i hangs from, and the
        // transform still to apply after it (a DH row's Tz Tx Rx).
        let mut attach: Vec<(k::Node<T>, Isometry3<f64>)> = Vec::with_capacity(frames.len());
        let mut movable = Vec::new();
        let mut carrier: Vec<String> = Vec::with_capacity(frames.len());
        let mut dh_children_node: Vec<Option<String>> = vec![None; frames.len()];
        let mut root = None;
        for (i, f) in frames.iter().enumerate() {
            let (parent, pending) = match f.parent {
                Some(p) => (Some(attach[p].0.clone()), attach[p].1),
                None if i == 0 => (None, Isometry3::identity()),
                None => return None,
            };
            let name = format!("f{i}");
            match &f.kind {
                FrameKind::Fixed { .. } => {
                    let local = iso_of(&f.local_transform(&q0, l)?);
                    let node = k::NodeBuilder::new()
                        .name(&name)
                        .origin(na::convert(pending * local))
                        .into_node();
                    if let Some(p) = &parent {
                        node.set_parent(p);
                    } else {
                        root = Some((node.clone(), local));
                    }
                    attach.push((node, Isometry3::identity()));
                    carrier.push(name);
                }
                FrameKind::Dh(row) => {
                    let k_angle = row.angle?;
                    if (row.sign.abs() - 1.0).abs() > 0.0 {
                        return None;
                    }
                    let parent = parent?;
                    let axis = na::Unit::new_normalize(Vector3::new(
                        T::zero(),
                        T::zero(),
                        na::convert(row.sign),
                    ));
                    let offset = Isometry3::rotation(Vector3::z() * row.offset);
                    let node = k::NodeBuilder::new()
                        .name(&name)
                        .joint_type(k::JointType::Rotational { axis })
                        .origin(na::convert(pending * offset))
                        .into_node();
                    node.set_parent(&parent);
                    movable.push((node.clone(), k_angle));
                    let [_, d, a, alpha] = row.resolve(&q0, l)?;
                    let trailing = Isometry3::from_parts(
                        Translation3::new(a, 0.0, d),
                        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha),
                    );
                    if has_dh_child[i] {
                        attach.push((node, trailing));
                        carrier.push(String::new()); // filled by the first DH child
                    } else {
                        let end_name = format!("e{i}");
                        let end = k::NodeBuilder::new()
                            .name(&end_name)
                            .origin(na::convert(trailing))
                            .into_node();
                        end.set_parent(&node);
                        attach.push((end, Isometry3::identity()));
                        carrier.push(end_name);
                    }
                    if let Some(p) = f.parent {
                        if dh_children_node[p].is_none() {
                            dh_children_node[p] = Some(name);
                        }
                    }
                }
            }
        }
        for (i, c) in carrier.iter_mut().enumerate() {
            if c.is_empty() {
                *c = dh_children_node[i].clone()?;
            }
        }
        let (root_node, root_local) = root?;
        let chain = k::Chain::from_root(root_node.clone());
        let names: Vec<String> = chain.iter().map(|n| n.joint().name.clone()).collect();
        let frame_node = carrier
            .iter()
            .map(|c| names.iter().position(|n| n == c))
            .collect::<Option<Vec<_>>>()?;
        Some(KHuman {
            chain,
            root_node,
            root_local: na::convert(root_local),
            movable,
            frame_node,
        })
    }

    /// The root pose in k's form (precomputed once per pose, like the
    /// affines the fast path takes).
    #[must_use]
    pub fn root_iso(&self, root: &RootPose) -> Isometry3<T> {
        let iso: Isometry3<T> = na::convert(iso_of(&root.matrix()));
        iso * self.root_local
    }

    /// One FK: sets the root and the joint positions, updates the transforms
    /// and writes each frame's origin.
    pub fn fk(&self, q: &[T], root: &Isometry3<T>, out: &mut [[T; 3]]) {
        self.root_node.set_origin(*root);
        for (node, k) in &self.movable {
            node.set_joint_position_unchecked(q[*k]);
        }
        let world = self.chain.update_transforms();
        for (o, &n) in out.iter_mut().zip(&self.frame_node) {
            let t = world[n].translation.vector;
            *o = [t.x, t.y, t.z];
        }
    }
}

/// Everything a measurement needs, built once.
pub struct Setup {
    /// The inputs.
    pub inputs: Inputs,
    /// The `k` tree, f32.
    pub k32: KHuman<f32>,
    /// The roots in `k`'s form.
    pub k_roots: Vec<Isometry3<f32>>,
    /// Batched angles, pose-major, `BATCH` poses.
    pub batch_q: Vec<f32>,
    /// Batched roots.
    pub batch_roots: Vec<Affine3A>,
    /// Batched output.
    pub batch_out: BatchPositions,
    /// Reference output.
    pub ref_out: Vec<Matrix4<f64>>,
    /// Fast output.
    pub fast_out: Vec<Vec3A>,
    /// `k` output.
    pub k_out: Vec<[f32; 3]>,
}

impl Setup {
    /// Seeded setup.
    ///
    /// # Panics
    /// If the human table cannot be built in `k` (it can; pinned by a test).
    #[must_use]
    pub fn new(seed: u64) -> Self {
        let inputs = Inputs::new(BATCH.max(POSES), seed);
        let tree = inputs.model.tree();
        let n = tree.frame_count();
        let k32 = KHuman::<f32>::new(tree, &inputs.l64).expect("the human tree fits k");
        let k_roots = inputs.roots.iter().map(|r| k32.root_iso(r)).collect();
        let batch_q = inputs.q32[..BATCH].iter().flatten().copied().collect();
        let batch_roots = inputs.affines[..BATCH].to_vec();
        Setup {
            k32,
            k_roots,
            batch_q,
            batch_roots,
            batch_out: BatchPositions::new(n, BATCH),
            ref_out: vec![Matrix4::zeros(); n],
            fast_out: vec![Vec3A::ZERO; n],
            k_out: vec![[0.0; 3]; n],
            inputs,
        }
    }

    /// One reference FK of pose `i % POSES`.
    pub fn reference(&mut self, i: usize) {
        let p = i % POSES;
        let inp = &self.inputs;
        let r = inp.model.tree().fk_reference(
            &inp.q64[p],
            &inp.l64,
            &inp.roots[p].matrix(),
            &mut self.ref_out,
        );
        black_box(r.is_ok());
        black_box(&self.ref_out);
    }

    /// One fast FK of pose `i % POSES`.
    pub fn fast(&mut self, i: usize) {
        let p = i % POSES;
        let inp = &self.inputs;
        let r =
            inp.model
                .tree()
                .fk_fast(&inp.q32[p], &inp.l32, &inp.affines[p], &mut self.fast_out);
        black_box(r.is_ok());
        black_box(&self.fast_out);
    }

    /// One batched FK of `BATCH` poses.
    pub fn batched(&mut self) {
        let batch = PoseBatch {
            angles: black_box(&self.batch_q),
            lengths: BatchLengths::Shared(&self.inputs.l32),
            roots: BatchRoots::PerPose(&self.batch_roots),
        };
        let r = self
            .inputs
            .model
            .tree()
            .fk_batch(&batch, &mut self.batch_out);
        black_box(r.is_ok());
        black_box(&self.batch_out);
    }

    /// One `k` FK of pose `i % POSES`.
    pub fn k(&mut self, i: usize) {
        let p = i % POSES;
        self.k32.fk(
            black_box(&self.inputs.q32[p]),
            &self.k_roots[p],
            &mut self.k_out,
        );
        black_box(&self.k_out);
    }
}

/// Nanoseconds per call of `f`: the 5th percentile over short rounds
/// (about 0.5 ms each) filling `budget`. On a shared machine most rounds
/// are preempted at some point; the low percentile is the speed of an
/// uncontended core, and the same for every path in the run.
fn time_ns(budget: Duration, mut f: impl FnMut(usize)) -> f64 {
    const ROUND: Duration = Duration::from_micros(500);
    // warm up and calibrate the calls per round
    let start = Instant::now();
    let mut calls = 0usize;
    while start.elapsed() < ROUND * 4 {
        f(calls);
        calls += 1;
    }
    let per_round = (calls / 4).max(1);
    let mut means = Vec::new();
    let start = Instant::now();
    while start.elapsed() < budget || means.len() < 20 {
        let t = Instant::now();
        for i in 0..per_round {
            f(i);
        }
        means.push(t.elapsed().as_nanos() as f64 / per_round as f64);
    }
    means.sort_by(f64::total_cmp);
    means[means.len() / 20]
}

/// Measures and returns the report's JSON line; `quick` keeps it under a
/// few seconds.
#[must_use]
pub fn report(quick: bool) -> Option<serde_json::Value> {
    let budget = Duration::from_millis(if quick { 400 } else { 2500 });
    let mut s = Setup::new(2);
    let reference = time_ns(budget, |i| s.reference(i));
    let fast = time_ns(budget, |i| s.fast(i));
    let batched = time_ns(budget, |_| s.batched()) / BATCH as f64;
    let k_ns = time_ns(budget, |i| s.k(i));
    let round = |v: f64| (v * 10.0).round() / 10.0;
    Some(serde_json::json!({
        "bench": "fk",
        "reference_ns": round(reference),
        "fast_ns": round(fast),
        "batched_ns_per_pose": round(batched),
        "k_ns": round(k_ns),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The baseline computes the same thing: k's frame origins equal the
    /// reference FK's, and the batched output equals the fast path's.
    #[test]
    fn k_tree_and_batch_agree_with_the_reference() {
        let mut s = Setup::new(5);
        let k64 = KHuman::<f64>::new(s.inputs.model.tree(), &s.inputs.l64).unwrap();
        let mut out64 = vec![[0.0; 3]; s.inputs.model.tree().frame_count()];
        s.batched();
        for p in 0..8 {
            s.reference(p);
            s.k(p);
            s.fast(p);
            k64.fk(
                &s.inputs.q64[p],
                &k64.root_iso(&s.inputs.roots[p]),
                &mut out64,
            );
            for f in 0..s.ref_out.len() {
                let r = s.ref_out[f].column(3);
                let k32 = s.k_out[f];
                for c in 0..3 {
                    assert!((r[c] - out64[f][c]).abs() < 1e-9, "k f64 frame {f}");
                    assert!((r[c] - f64::from(k32[c])).abs() < 1e-4, "k f32 frame {f}");
                }
                let b = s.batch_out.point(f, p).unwrap();
                assert!((b - dh_skeleton::glam::Vec3::from(s.fast_out[f])).length() < 1e-5);
            }
        }
    }
}
