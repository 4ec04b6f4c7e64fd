//! The batched path for poses that differ from one reference pose only in
//! some angles: only the frames that depend on those angles are computed.
//!
//! A search that moves one limb at a time (a hierarchical particle swarm)
//! evaluates hundreds of poses in which every frame but the limb's keeps the
//! same transform. [`KinematicTree::moving_frames`] finds the frames that
//! depend on a set of angles (those driven by one of them, and all their
//! descendants); [`KinematicTree::frame_transforms`] computes every frame's
//! transform of a reference pose once; [`KinematicTree::fk_batch_moving`]
//! then computes only the moving frames of a batch of poses. Each moving
//! frame whose parent does not move starts from the reference's stored
//! transform of that parent (or the reference's root), and each frame is
//! then computed by the same standard-DH kernel (Denavit & Hartenberg 1955;
//! the seed paper's eq. 19, expanded as in `fast.rs`) or fixed-frame step as
//! in [`KinematicTree::fk_batch`], on the same [`LANES`] lanes, in the same
//! order. The reference's transforms are computed one pose at a time by the
//! scalar path's step, whose products and sums are the lane kernels' in the
//! same order, and its root as the batched path makes it. So the moving
//! frames' origins equal `fk_batch`'s bit for bit for the same poses
//! (tested on random tables and the human model). The moving frames get
//! slots of their own, so a call sets up as few lane transforms as they
//! need. No `unsafe`, no allocation in the batched call.

use glam::{Affine3A, Mat3A, Vec3, Vec3A};

use crate::batch::{
    first_non_finite, frame_lanes, root_lanes, write_lanes, BatchLengths, BatchPositions, Group,
    LaneAffine, PoseBatch, LANES, MAX_TRANSPOSED_ANGLES, ZERO,
};
use crate::compiled::{CompiledFrame, Src, MAX_LIVE_TRANSFORMS};
use crate::error::Error;
use crate::fast::step as fast_step;
use crate::spec::FrameKind;
use crate::tree::{check_len, KinematicTree};

/// The frames of a tree that depend on a set of angles, made by
/// [`KinematicTree::moving_frames`]: the frames driven by one of the angles
/// and all their descendants, in table order. Output row `k` of
/// [`KinematicTree::fk_batch_moving`] is frame [`frames()[k]`](Self::frames).
#[derive(Debug, Clone, PartialEq)]
pub struct MovingFrames {
    /// The moving angles, ascending, without repeats.
    angles: Vec<usize>,
    /// The moving frames, ascending.
    frames: Vec<usize>,
    /// Per moving frame, its compiled step with slots of its own.
    ops: Vec<MovingOp>,
    /// How many slots `ops` use.
    slot_count: usize,
    /// Output row of each frame of the tree, `None` for a frame that does
    /// not move.
    rows: Vec<Option<usize>>,
    /// The angles the moving frames read, ascending.
    read_angles: Vec<usize>,
    /// The angles that frames that do not move read, ascending: the poses
    /// must keep the reference's values of these.
    fixed_angles: Vec<usize>,
    /// Per angle, whether it is in `fixed_angles`.
    fixed_mask: Vec<bool>,
    /// The shape of the tree it was made for (with `rows.len()` frames).
    n_angles: usize,
    n_lengths: usize,
}

/// One moving frame's step: the tree's compiled frame with slots numbered
/// among the moving frames only (so that few need setting up per call).
#[derive(Debug, Clone, Copy, PartialEq)]
struct MovingOp {
    frame: CompiledFrame,
    /// For a subtree's first frame, whose parent does not move: that
    /// parent, whose reference transform is put in the source slot first.
    load: Option<usize>,
}

impl MovingFrames {
    /// The moving angles (indices into a pose's angles), ascending, without
    /// repeats.
    #[must_use]
    pub fn angles(&self) -> &[usize] {
        &self.angles
    }

    /// The moving frames (indices into the table), ascending.
    #[must_use]
    pub fn frames(&self) -> &[usize] {
        &self.frames
    }

    /// Number of moving frames (the `n_frames` of the output of
    /// [`KinematicTree::fk_batch_moving`]).
    #[must_use]
    pub fn frame_count(&self) -> usize {
        self.frames.len()
    }

    /// The output row of table frame `frame`, `None` if it does not move
    /// (or is out of range).
    #[must_use]
    pub fn row(&self, frame: usize) -> Option<usize> {
        self.rows.get(frame).copied().flatten()
    }

    /// Whether table frame `frame` moves.
    #[must_use]
    pub fn contains(&self, frame: usize) -> bool {
        self.row(frame).is_some()
    }

    /// The angles that drive frames that do not move, ascending: the poses
    /// given to [`KinematicTree::fk_batch_moving`] must hold the reference's
    /// values of these.
    #[must_use]
    pub fn fixed_angles(&self) -> &[usize] {
        &self.fixed_angles
    }
}

/// Every frame's transform (frame to camera) of one pose, as the batched
/// path computes it, with the pose's angles, lengths and root: the
/// reference of [`KinematicTree::fk_batch_moving`]. Made by
/// [`KinematicTree::frame_transforms`].
#[derive(Debug, Clone, PartialEq)]
pub struct FrameTransforms {
    frames: Vec<Affine3A>,
    root: Affine3A,
    angles: Vec<f32>,
    lengths: Vec<f32>,
}

impl FrameTransforms {
    /// Number of frames.
    #[must_use]
    pub fn frame_count(&self) -> usize {
        self.frames.len()
    }

    /// The transform of `frame` (frame to camera), `None` if out of range.
    #[must_use]
    pub fn frame(&self, frame: usize) -> Option<Affine3A> {
        self.frames.get(frame).copied()
    }

    /// The origin of `frame`, `None` if out of range; bit for bit the
    /// point [`KinematicTree::fk_batch`] gives for this pose.
    #[must_use]
    pub fn origin(&self, frame: usize) -> Option<Vec3> {
        self.frames.get(frame).map(|a| Vec3::from(a.translation))
    }

    /// The root transform (body frame to camera frame).
    #[must_use]
    pub fn root(&self) -> Affine3A {
        self.root
    }

    /// The pose's angles (radians).
    #[must_use]
    pub fn angles(&self) -> &[f32] {
        &self.angles
    }

    /// The pose's link lengths (metres).
    #[must_use]
    pub fn lengths(&self) -> &[f32] {
        &self.lengths
    }
}

/// `a` on every lane.
fn splat(a: &Affine3A) -> LaneAffine {
    let cols = [a.matrix3.x_axis, a.matrix3.y_axis, a.matrix3.z_axis];
    let mut out = LaneAffine::IDENTITY;
    for (c, col) in cols.iter().enumerate() {
        out.r[c] = [[col.x; LANES], [col.y; LANES], [col.z; LANES]];
    }
    out.t = [
        [a.translation.x; LANES],
        [a.translation.y; LANES],
        [a.translation.z; LANES],
    ];
    out
}

/// Lane `i` of `a`.
fn lane(a: &LaneAffine, i: usize) -> Affine3A {
    let col = |c: usize| Vec3A::new(a.r[c][0][i], a.r[c][1][i], a.r[c][2][i]);
    Affine3A {
        matrix3: Mat3A::from_cols(col(0), col(1), col(2)),
        translation: Vec3A::new(a.t[0][i], a.t[1][i], a.t[2][i]),
    }
}

/// Transposes only the angles `which` of the group's poses `idx` to lanes.
fn load_angles(g: &mut Group<'_>, idx: [usize; LANES], which: &[usize]) {
    g.idx = idx;
    if g.transposed {
        let na = g.n_angles;
        for (i, &p) in idx.iter().enumerate() {
            let row = &g.all_angles[p * na..(p + 1) * na];
            for &k in which {
                g.angles[k][i] = row[k];
            }
        }
    }
}

/// Sorted, without repeats.
fn sorted_set(mut v: Vec<usize>) -> Vec<usize> {
    v.sort_unstable();
    v.dedup();
    v
}

impl KinematicTree {
    /// The frames that depend on the angles `angles` (indices into a pose's
    /// angles, in any order, repeats allowed): every DH frame driven by one
    /// of them, and all descendants of those. An empty set moves no frame.
    ///
    /// # Errors
    /// [`Error::AngleIndexOutOfRange`] for an index `>= n_angles`. (The
    /// moving frames need at most as many slots as the whole tree, which
    /// [`KinematicTree::new`] checked, so [`Error::TooManyLiveTransforms`]
    /// does not occur.)
    pub fn moving_frames(&self, angles: &[usize]) -> Result<MovingFrames, Error> {
        let n_angles = self.n_angles();
        if let Some(&angle) = angles.iter().find(|&&a| a >= n_angles) {
            return Err(Error::AngleIndexOutOfRange { angle, n_angles });
        }
        let set = sorted_set(angles.to_vec());
        let specs = self.frames();
        let mut moves = vec![false; specs.len()];
        let (mut read, mut fixed) = (Vec::new(), Vec::new());
        for (i, spec) in specs.iter().enumerate() {
            let angle = match &spec.kind {
                FrameKind::Dh(row) => row.angle,
                FrameKind::Fixed { .. } => None,
            };
            let driven = angle.is_some_and(|k| set.binary_search(&k).is_ok());
            // Parents come first (validated), so `moves[p]` is final.
            moves[i] = driven || spec.parent.is_some_and(|p| moves[p]);
            if let Some(k) = angle {
                if moves[i] {
                    read.push(k);
                } else {
                    fixed.push(k);
                }
            }
        }
        let frames: Vec<usize> = (0..specs.len()).filter(|&i| moves[i]).collect();
        let (ops, slot_count) = self.moving_ops(&frames, &moves)?;
        let mut rows = vec![None; specs.len()];
        for (k, &f) in frames.iter().enumerate() {
            rows[f] = Some(k);
        }
        Ok(MovingFrames {
            angles: set,
            frames,
            ops,
            slot_count,
            rows,
            read_angles: sorted_set(read),
            fixed_mask: (0..n_angles).map(|k| fixed.contains(&k)).collect(),
            fixed_angles: sorted_set(fixed),
            n_angles,
            n_lengths: self.n_lengths(),
        })
    }

    /// The compiled steps of the moving frames `frames` (`moves[f]` for
    /// each frame of the table), their slots allocated as `compile` does
    /// (a frame's own slot before its source's is released, so the two
    /// differ), and the number of slots.
    fn moving_ops(
        &self,
        frames: &[usize],
        moves: &[bool],
    ) -> Result<(Vec<MovingOp>, usize), Error> {
        let specs = self.frames();
        let mut last_child: Vec<Option<usize>> = vec![None; specs.len()];
        for &f in frames {
            if let Some(p) = specs[f].parent.filter(|&p| moves[p]) {
                last_child[p] = Some(f);
            }
        }
        let mut slot_of: Vec<Option<usize>> = vec![None; specs.len()];
        let (mut free, mut count) = (Vec::new(), 0usize);
        let mut alloc = |free: &mut Vec<usize>| {
            free.pop().unwrap_or_else(|| {
                count += 1;
                count - 1
            })
        };
        let mut ops = Vec::with_capacity(frames.len());
        for &f in frames {
            let c = self.compiled[f];
            // (source, frame to load into it, slot released after the step)
            let (src, load, release) = match specs[f].parent {
                None => (Src::Root, None, None),
                Some(p) if moves[p] => {
                    // A parent has a child (this frame), so it has a slot.
                    let s = slot_of[p].unwrap_or_default();
                    (Src::Slot(s), None, (last_child[p] == Some(f)).then_some(s))
                }
                Some(p) => {
                    let s = alloc(&mut free);
                    (Src::Slot(s), Some(p), Some(s))
                }
            };
            let store = c.store.map(|_| alloc(&mut free));
            free.extend(release);
            slot_of[f] = store;
            ops.push(MovingOp {
                frame: CompiledFrame { src, store, ..c },
                load,
            });
        }
        // At most the whole tree's live transforms (checked at construction)
        // are live here, but say so rather than index past the buffer.
        if count > MAX_LIVE_TRANSFORMS {
            return Err(Error::TooManyLiveTransforms {
                frame: frames.last().copied().unwrap_or_default(),
                max: MAX_LIVE_TRANSFORMS,
            });
        }
        Ok((ops, count))
    }

    /// Every frame's transform of the one pose in `pose` (its angles hold
    /// `n_angles` values, its lengths and roots one pose's): the reference of
    /// [`fk_batch_moving`](Self::fk_batch_moving). The root is made as
    /// [`fk_batch`](Self::fk_batch) makes it and each frame by the fast
    /// path's step (every frame with its axes), whose operations are the
    /// batched kernels' lane by lane: the origins are `fk_batch`'s for this
    /// pose bit for bit (tested). Allocates the result.
    ///
    /// # Errors
    /// As [`fk_batch`](Self::fk_batch) for a batch of one pose:
    /// [`Error::WrongLength`], [`Error::NonFiniteInput`].
    pub fn frame_transforms(&self, pose: &PoseBatch<'_>) -> Result<FrameTransforms, Error> {
        self.check_batch(pose, 1)?;
        let (BatchLengths::Shared(lengths) | BatchLengths::PerPose(lengths)) = pose.lengths;
        // The root as the batched path makes it (lane 0 of a group).
        let mut root = LaneAffine::IDENTITY;
        root_lanes(&mut root, &pose.roots, &[0; LANES]);
        let root = lane(&root, 0);
        // The frames by the scalar path's step (`fk_fast`'s), every frame
        // with its axes: the batched kernels' products and sums, lane by
        // lane, in the same order, so the same bits.
        let mut frames: Vec<Affine3A> = Vec::with_capacity(self.frame_count());
        for (c, spec) in self.compiled.iter().zip(self.frames()) {
            // Parents come first (validated), so `frames[p]` exists.
            let parent = spec
                .parent
                .and_then(|p| frames.get(p).copied())
                .unwrap_or(root);
            let (matrix3, translation) = fast_step(&c.op, &parent, pose.angles, lengths, true);
            frames.push(Affine3A {
                matrix3,
                translation,
            });
        }
        Ok(FrameTransforms {
            frames,
            root,
            angles: pose.angles.to_vec(),
            lengths: lengths.to_vec(),
        })
    }

    /// The batched path for only the frames in `moving`: the origin of each
    /// moving frame for `out.n_poses()` poses whose angles are `angles`
    /// (`n_poses * n_angles`, pose-major, as in [`PoseBatch`]), with the
    /// lengths and root of `reference`. Row `k` of `out` (made for
    /// [`moving.frame_count()`](MovingFrames::frame_count) frames) is frame
    /// [`moving.frames()[k]`](MovingFrames::frames).
    ///
    /// Only the moving frames are computed: a moving frame whose parent
    /// does not move starts from `reference`'s transform of that parent,
    /// then every moving frame is computed by `fk_batch`'s kernels (the
    /// eq. 19 DH rows of Denavit & Hartenberg 1955, fixed frames) in table
    /// order, [`LANES`] poses at a time. The origins are bit for bit those
    /// of [`fk_batch`](Self::fk_batch) for the same poses (with
    /// `reference`'s lengths and root), which the poses' checked agreement
    /// with `reference` on [`moving.fixed_angles()`](MovingFrames::fixed_angles)
    /// guarantees. Allocates nothing.
    ///
    /// ```
    /// use dh_skeleton::{
    ///     BatchLengths, BatchPositions, BatchRoots, HumanModel, Joint, PoseBatch, RootPose,
    /// };
    ///
    /// let model = HumanModel::new();
    /// let tree = model.tree();
    /// let l = HumanModel::default_lengths().map(|v| v as f32);
    /// let root = RootPose { translation: [0.0, 0.0, 2.5], rotation: [0.0, 0.0, 0.3] }.affine();
    /// let mut q = [0.1f32; HumanModel::N_ANGLES];
    /// let reference = tree
    ///     .frame_transforms(&PoseBatch {
    ///         angles: &q,
    ///         lengths: BatchLengths::Shared(&l),
    ///         roots: BatchRoots::Shared(root),
    ///     })
    ///     .unwrap();
    ///
    /// // The left arm's four angles move: its four DH frames, not its base.
    /// let moving = tree.moving_frames(&[0, 1, 2, 3]).unwrap();
    /// assert_eq!(moving.frames(), &[9, 10, 11, 12]);
    ///
    /// // Eleven poses that bend the left elbow further and further.
    /// let n = 11;
    /// let mut angles = Vec::new();
    /// for p in 0..n {
    ///     q[3] = 0.1 * p as f32;
    ///     angles.extend_from_slice(&q);
    /// }
    /// let mut out = BatchPositions::new(moving.frame_count(), n);
    /// tree.fk_batch_moving(&moving, &reference, &angles, &mut out).unwrap();
    ///
    /// // The same points as the whole tree's batched FK, bit for bit.
    /// let mut all = BatchPositions::new(tree.frame_count(), n);
    /// let batch = PoseBatch {
    ///     angles: &angles,
    ///     lengths: BatchLengths::Shared(&l),
    ///     roots: BatchRoots::Shared(root),
    /// };
    /// tree.fk_batch(&batch, &mut all).unwrap();
    /// let hand = model.joint_frame(Joint::LeftHand);
    /// let row = moving.row(hand).unwrap();
    /// for p in 0..n {
    ///     assert_eq!(out.point(row, p), all.point(hand, p));
    /// }
    /// ```
    ///
    /// # Errors
    /// [`Error::TreeMismatch`] if `moving` or `reference` was made for a tree
    /// of another shape; [`Error::WrongLength`] if `out` was not made for
    /// `moving.frame_count()` frames (`"output"`) or `angles` does not hold
    /// `out.n_poses()` poses; [`Error::NonFiniteInput`] for a NaN or
    /// infinite angle; [`Error::DiffersFromReference`] if a pose's angle in
    /// `moving.fixed_angles()` is not bit for bit the reference's.
    pub fn fk_batch_moving(
        &self,
        moving: &MovingFrames,
        reference: &FrameTransforms,
        angles: &[f32],
        out: &mut BatchPositions,
    ) -> Result<(), Error> {
        let (na, nl) = (self.n_angles(), self.n_lengths());
        if moving.rows.len() != self.frame_count()
            || moving.n_angles != na
            || moving.n_lengths != nl
        {
            return Err(Error::TreeMismatch {
                what: "moving frames",
            });
        }
        if reference.frames.len() != self.frame_count()
            || reference.angles.len() != na
            || reference.lengths.len() != nl
        {
            return Err(Error::TreeMismatch { what: "reference" });
        }
        let n = out.n_poses();
        check_len("output", moving.frame_count(), out.n_frames())?;
        // (`n * na` cannot overflow for angles that exist; a product past
        // usize is a wrong length too.)
        check_len("angles", n.saturating_mul(na), angles.len())?;
        if let Some(index) = first_non_finite(angles) {
            return Err(Error::NonFiniteInput {
                what: "angles",
                index,
            });
        }
        for (pose, row) in angles.chunks_exact(na.max(1)).enumerate() {
            // A branch-free pass first (vectorised), the angle only on failure.
            let same =
                |(a, (r, &fixed)): (&f32, (&f32, &bool))| !fixed || a.to_bits() == r.to_bits();
            let pairs = || {
                row.iter()
                    .zip(reference.angles.iter().zip(&moving.fixed_mask))
            };
            if !pairs().fold(true, |acc, p| acc & same(p)) {
                let angle = pairs().position(|p| !same(p)).unwrap_or_default();
                return Err(Error::DiffersFromReference { pose, angle });
            }
        }
        if n == 0 || moving.frames.is_empty() {
            return Ok(());
        }
        let ctx = MovingRun {
            ops: &moving.ops,
            reference,
            angles,
            read_angles: &moving.read_angles,
            na,
            nl,
        };
        // As few slots set up per call as the moving frames need.
        match moving.slot_count {
            0..=2 => ctx.run::<2>(out),
            3..=4 => ctx.run::<4>(out),
            5..=8 => ctx.run::<8>(out),
            _ => ctx.run::<MAX_LIVE_TRANSFORMS>(out),
        }
        Ok(())
    }
}

/// The inputs of one [`KinematicTree::fk_batch_moving`] call, checked.
struct MovingRun<'a> {
    ops: &'a [MovingOp],
    reference: &'a FrameTransforms,
    angles: &'a [f32],
    read_angles: &'a [usize],
    na: usize,
    nl: usize,
}

impl MovingRun<'_> {
    /// The moving frames' origins into `out`, with `N` slots (at least the
    /// ops' slot count).
    fn run<const N: usize>(&self, out: &mut BatchPositions) {
        let n = out.n_poses();
        let root = splat(&self.reference.root);
        let mut slots = [LaneAffine::IDENTITY; N];
        let mut leaf = LaneAffine::IDENTITY;
        let mut g = Group {
            angles: [ZERO; MAX_TRANSPOSED_ANGLES],
            transposed: self.na <= MAX_TRANSPOSED_ANGLES,
            idx: [0; LANES],
            all_angles: self.angles,
            n_angles: self.na,
            lengths: BatchLengths::Shared(&self.reference.lengths),
            n_lengths: self.nl,
        };
        let (x, y, z) = out.as_mut_slices();
        for start in (0..n).step_by(LANES) {
            let valid = (n - start).min(LANES);
            let idx: [usize; LANES] = std::array::from_fn(|i| start + i.min(valid - 1));
            load_angles(&mut g, idx, self.read_angles);
            for (row, op) in self.ops.iter().enumerate() {
                // A subtree's first frame starts from the reference's
                // transform of its parent.
                if let (Some(p), Src::Slot(s)) = (op.load, op.frame.src) {
                    slots[s] = splat(&self.reference.frames[p]);
                }
                let t = frame_lanes(&op.frame, &root, &mut slots, &mut leaf, &g);
                let at = row * n + start;
                write_lanes(x, at, &t[0], valid);
                write_lanes(y, at, &t[1], valid);
                write_lanes(z, at, &t[2], valid);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::{DhRow, FrameSpec, HumanModel, KinematicTree, Param};

    #[test]
    fn slots_are_numbered_among_the_moving_frames() {
        let model = HumanModel::new();
        let tree = model.tree();
        // A limb is a chain under a base that does not move: the base's
        // transform and one frame at a time.
        for first in [0, 4, 12, 16] {
            let m = tree
                .moving_frames(&[first, first + 1, first + 2, first + 3])
                .unwrap();
            assert_eq!(m.slot_count, 2);
            assert_eq!(m.ops.iter().filter(|op| op.load.is_some()).count(), 1);
        }
        // Every frame of a chain waiting for a leaf child: all live at once.
        let mut frames: Vec<FrameSpec> = (0..12usize)
            .map(|i| {
                let row = DhRow::revolute(0, 1.0, 0.0, Param::ZERO, Param::length(0), 0.5);
                FrameSpec::dh(i.checked_sub(1), row)
            })
            .collect();
        for i in (0..12).rev() {
            let row = DhRow::revolute(0, 1.0, 0.0, Param::ZERO, Param::length(0), 0.5);
            frames.push(FrameSpec::dh(Some(i), row));
        }
        let tree = KinematicTree::new(frames, 1, 1).unwrap();
        let m = tree.moving_frames(&[0]).unwrap();
        assert!(m.slot_count > 8, "{}", m.slot_count);
        assert!(m.ops.iter().all(|op| op.load.is_none()));
    }
}
