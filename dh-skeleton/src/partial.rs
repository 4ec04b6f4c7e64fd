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
//! order: the moving frames' origins equal `fk_batch`'s bit for bit for the
//! same poses (tested). No `unsafe`, no allocation in the batched call.

use glam::{Affine3A, Mat3A, Vec3, Vec3A};

use crate::batch::{
    first_non_finite, frame_lanes, root_lanes, step, write_lanes, BatchLengths, BatchPositions,
    Group, LaneAffine, PoseBatch, LANES, MAX_TRANSPOSED_ANGLES, ZERO,
};
use crate::compiled::{Src, MAX_LIVE_TRANSFORMS};
use crate::error::Error;
use crate::spec::FrameKind;
use crate::tree::{check_len, KinematicTree};

/// The frames of a tree that depend on a set of angles, made by
/// [`KinematicTree::moving_frames`]: the frames driven by one of the angles
/// and all their descendants, in table order. Output row `k` of
/// [`KinematicTree::fk_batch_moving`] is frame [`frames()[k]`](Self::frames).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MovingFrames {
    /// The moving angles, ascending, without repeats.
    angles: Vec<usize>,
    /// The moving frames, ascending.
    frames: Vec<usize>,
    /// Per moving frame, the frame (that does not move) whose reference
    /// transform its parent's slot is loaded from: a subtree's first frame.
    loads: Vec<Option<usize>>,
    /// Output row of each frame of the tree, `None` for a frame that does
    /// not move.
    rows: Vec<Option<usize>>,
    /// The angles the moving frames read, ascending.
    read_angles: Vec<usize>,
    /// The angles that frames that do not move read, ascending: the poses
    /// must keep the reference's values of these.
    fixed_angles: Vec<usize>,
    /// The shape of the tree it was made for.
    n_angles: usize,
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
    /// [`Error::AngleIndexOutOfRange`] for an index `>= n_angles`.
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
        let loads = frames
            .iter()
            .map(|&f| specs[f].parent.filter(|&p| !moves[p]))
            .collect();
        let mut rows = vec![None; specs.len()];
        for (k, &f) in frames.iter().enumerate() {
            rows[f] = Some(k);
        }
        Ok(MovingFrames {
            angles: set,
            frames,
            loads,
            rows,
            read_angles: sorted_set(read),
            fixed_angles: sorted_set(fixed),
            n_angles,
        })
    }

    /// Every frame's transform of the one pose in `pose` (its angles hold
    /// `n_angles` values, its lengths and roots one pose's), computed by the
    /// batched path's kernels as [`fk_batch`](Self::fk_batch) computes them:
    /// the reference of [`fk_batch_moving`](Self::fk_batch_moving). Allocates
    /// the result.
    ///
    /// # Errors
    /// As [`fk_batch`](Self::fk_batch) for a batch of one pose:
    /// [`Error::WrongLength`], [`Error::NonFiniteInput`].
    pub fn frame_transforms(&self, pose: &PoseBatch<'_>) -> Result<FrameTransforms, Error> {
        self.check_batch(pose, 1)?;
        let (na, nl) = (self.n_angles(), self.n_lengths());
        let (BatchLengths::Shared(lengths) | BatchLengths::PerPose(lengths)) = pose.lengths;
        let idx = [0; LANES];
        let mut g = Group {
            angles: [ZERO; MAX_TRANSPOSED_ANGLES],
            transposed: na <= MAX_TRANSPOSED_ANGLES,
            idx,
            all_angles: pose.angles,
            n_angles: na,
            lengths: BatchLengths::Shared(lengths),
            n_lengths: nl,
        };
        g.load(idx);
        let mut root = LaneAffine::IDENTITY;
        root_lanes(&mut root, &pose.roots, &idx);
        let mut slots = [LaneAffine::IDENTITY; MAX_LIVE_TRANSFORMS];
        let mut frames = Vec::with_capacity(self.frame_count());
        for c in &self.compiled {
            // As `fk_batch`, but every frame with its axes (a leaf's origin
            // is the same either way).
            let mut own = LaneAffine::IDENTITY;
            let parent = match c.src {
                Src::Root => &root,
                Src::Slot(s) => &slots[s],
            };
            step::<true>(&c.op, parent, &g, &g.sin_cos(&c.op), &mut own);
            frames.push(lane(&own, 0));
            if let Some(d) = c.store {
                slots[d] = own;
            }
        }
        Ok(FrameTransforms {
            frames,
            root: lane(&root, 0),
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
        if moving.rows.len() != self.frame_count() || moving.n_angles != na {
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
        check_len("angles", n * na, angles.len())?;
        if let Some(index) = first_non_finite(angles) {
            return Err(Error::NonFiniteInput {
                what: "angles",
                index,
            });
        }
        for (pose, row) in angles.chunks_exact(na.max(1)).enumerate() {
            for &angle in &moving.fixed_angles {
                if row[angle].to_bits() != reference.angles[angle].to_bits() {
                    return Err(Error::DiffersFromReference { pose, angle });
                }
            }
        }
        if n == 0 || moving.frames.is_empty() {
            return Ok(());
        }
        let root = splat(&reference.root);
        let mut slots = [LaneAffine::IDENTITY; MAX_LIVE_TRANSFORMS];
        let mut leaf = LaneAffine::IDENTITY;
        let mut g = Group {
            angles: [ZERO; MAX_TRANSPOSED_ANGLES],
            transposed: na <= MAX_TRANSPOSED_ANGLES,
            idx: [0; LANES],
            all_angles: angles,
            n_angles: na,
            lengths: BatchLengths::Shared(&reference.lengths),
            n_lengths: nl,
        };
        let (x, y, z) = out.as_mut_slices();
        for start in (0..n).step_by(LANES) {
            let valid = (n - start).min(LANES);
            let idx: [usize; LANES] = std::array::from_fn(|i| start + i.min(valid - 1));
            load_angles(&mut g, idx, &moving.read_angles);
            for (row, (&f, &load)) in moving.frames.iter().zip(&moving.loads).enumerate() {
                let c = &self.compiled[f];
                // A subtree's first frame: its parent's slot gets the
                // reference's transform. In the whole tree's pass that slot
                // holds the parent from the parent to its last child, so no
                // frame between them, moving or not, writes it.
                if let (Some(p), Src::Slot(s)) = (load, c.src) {
                    slots[s] = splat(&reference.frames[p]);
                }
                let t = frame_lanes(c, &root, &mut slots, &mut leaf, &g);
                let at = row * n + start;
                write_lanes(x, at, &t[0], valid);
                write_lanes(y, at, &t[1], valid);
                write_lanes(z, at, &t[2], valid);
            }
        }
        Ok(())
    }
}
