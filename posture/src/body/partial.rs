//! The fitted points of poses that differ from a template only in some
//! angles (one limb searched at a time): the forward kinematics of only the
//! frames those angles move ([`KinematicTree::fk_batch_moving`]), the other
//! points copied from the template.
//!
//! [`KinematicTree::fk_batch_moving`]: dh_skeleton::KinematicTree::fk_batch_moving

use dh_skeleton::{
    BatchLengths, BatchPositions, BatchRoots, FrameTransforms, MovingFrames, PoseBatch,
};
use glam::{Affine3A, Vec3};

use super::{
    extremity, forward_of, BodyModel, PointsBatch, EXTREMITY_JOINTS, FIRST_RIB_POINT, N_ANGLES,
    N_LENGTHS, N_ROOT,
};
use crate::{Error, Joint};

/// A template pose prepared for [`BodyModel::points_batch_partial`]: its
/// frames, its fitted points and which of them move when only the given
/// angles change. Made by [`BodyModel::partial_pose`], for that body (its
/// base orientation is in the template's root).
#[derive(Debug, Clone)]
pub struct PartialPose {
    moving: MovingFrames,
    reference: FrameTransforms,
    lengths: [f32; N_LENGTHS],
    root: [f32; N_ROOT],
    /// The template's root transform.
    tf: Affine3A,
    /// The body's forward direction in it.
    forward: Vec3,
    /// The template's points as FK gives them (before
    /// [`BodyModel::finish_points`]).
    raw: Vec<Vec3>,
    /// The template's fitted points.
    finished: Vec<Vec3>,
    /// `(point, row of the moving frames' output)` of each point that moves.
    moving_points: Vec<(usize, usize)>,
    /// Whether a point the rib inset reads moves (then the whole of
    /// `finish_points` is run).
    ribs_move: bool,
    /// Which extremity points move.
    extremities_move: [bool; 4],
}

impl PartialPose {
    /// The angles that may differ from the template (ascending).
    #[must_use]
    pub fn angles(&self) -> &[usize] {
        self.moving.angles()
    }

    /// The template's fitted points (as [`BodyModel::points`] gives them).
    #[must_use]
    pub fn template_points(&self) -> &[Vec3] {
        &self.finished
    }
}

impl BodyModel {
    /// The template pose `q`, `lengths`, `root` prepared for poses that
    /// differ from it only in the angles `angles` (e.g. one limb's).
    ///
    /// # Errors
    /// [`Error::Skeleton`] for an angle index out of range
    /// ([`dh_skeleton::Error::AngleIndexOutOfRange`]) or a non-finite
    /// template ([`dh_skeleton::Error::NonFiniteInput`]).
    pub fn partial_pose(
        &self,
        angles: &[usize],
        q: &[f32; N_ANGLES],
        lengths: &[f32; N_LENGTHS],
        root: &[f32; N_ROOT],
    ) -> Result<PartialPose, Error> {
        let tree = self.model.tree();
        let moving = tree.moving_frames(angles)?;
        let tf = self.root_transform(root);
        // The root as `points_batch` gives it to the batched FK.
        let reference = tree.frame_transforms(&PoseBatch {
            angles: q,
            lengths: BatchLengths::PerPose(lengths),
            roots: BatchRoots::PerPose(std::slice::from_ref(&tf)),
        })?;
        let mut raw = Vec::with_capacity(self.point_frames.len());
        let mut moving_points = Vec::new();
        for (point, &f) in self.point_frames.iter().enumerate() {
            // Frames of the table: both are in range.
            raw.push(reference.origin(f).unwrap_or(Vec3::NAN));
            if let Some(row) = moving.row(f) {
                moving_points.push((point, row));
            }
        }
        let mut finished = raw.clone();
        finished.resize(self.point_count(), Vec3::ZERO);
        self.finish_points(&tf, &mut finished);
        let moves = |j: Joint| moving_points.iter().any(|&(p, _)| p == j.index());
        let ribs_move = moves(Joint::CenterShoulder)
            || moves(Joint::CenterHip)
            || moving_points.iter().any(|&(p, _)| p >= FIRST_RIB_POINT);
        let extremities_move = EXTREMITY_JOINTS.map(|(end, middle)| moves(end) || moves(middle));
        Ok(PartialPose {
            moving,
            reference,
            lengths: *lengths,
            root: *root,
            tf,
            forward: forward_of(&tf),
            raw,
            finished,
            moving_points,
            ribs_move,
            extremities_move,
        })
    }

    /// [`BodyModel::points_batch`] for poses with the lengths and root of
    /// `partial`'s template and the angles `angles[i]`, which differ from
    /// the template's only in [`PartialPose::angles`]: the batched FK of
    /// only the frames those angles move
    /// ([`KinematicTree::fk_batch_moving`]), the other points copied from
    /// the template, and of the points FK does not give directly only those
    /// that depend on a moving point recomputed. Pose `i`'s fitted points go
    /// to `points[i * point_count ..]` (resized to hold them all). The
    /// points equal `points_batch`'s bit for bit (tested). If a pose differs
    /// from the template in an angle that drives a frame the moving angles
    /// do not move (see `MovingFrames::fixed_angles`), or has a non-finite
    /// angle, every pose is computed whole, one at a time, as
    /// `points_batch` does for non-finite input (the same points).
    ///
    /// [`KinematicTree::fk_batch_moving`]: dh_skeleton::KinematicTree::fk_batch_moving
    pub fn points_batch_partial(
        &self,
        partial: &PartialPose,
        angles: &[[f32; N_ANGLES]],
        scratch: &mut PointsBatch,
        points: &mut Vec<Vec3>,
    ) {
        let n = angles.len();
        let tree = self.model.tree();
        let per = self.point_count();
        if !self.start_batch(angles, scratch, points) {
            return;
        }
        let rows = partial.moving.frame_count();
        if scratch.moving.n_frames() != rows || scratch.moving.n_poses() != n {
            scratch.moving = BatchPositions::new(rows, n);
        }
        let fk = tree.fk_batch_moving(
            &partial.moving,
            &partial.reference,
            &scratch.angles,
            &mut scratch.moving,
        );
        if fk.is_err() {
            let mut fk = Vec::new();
            for (q, pose) in angles.iter().zip(points.chunks_exact_mut(per)) {
                self.points(q, &partial.lengths, &partial.root, &mut fk, pose);
            }
            return;
        }
        let (xs, ys, zs) = scratch.moving.as_slices();
        let e = self.first_extra;
        for (i, pose) in points.chunks_exact_mut(per).enumerate() {
            if partial.ribs_move {
                pose[..e].copy_from_slice(&partial.raw);
            } else {
                pose.copy_from_slice(&partial.finished);
            }
            for &(p, row) in &partial.moving_points {
                let k = row * n + i;
                pose[p] = Vec3::new(xs[k], ys[k], zs[k]);
            }
            if partial.ribs_move {
                self.finish_points(&partial.tf, pose);
            } else {
                for (k, _) in partial.extremities_move.iter().enumerate().filter(|m| *m.1) {
                    pose[e + k] = extremity(k, partial.forward, pose);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dh_skeleton::HumanModel;

    /// A fixed sequence in `[-0.5, 0.5)`.
    fn sequence(seed: u32) -> impl FnMut() -> f32 {
        let mut state = seed;
        move || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (state >> 8) as f32 / (1u32 << 24) as f32 - 0.5
        }
    }

    fn bits(points: &[Vec3]) -> Vec<[u32; 3]> {
        points
            .iter()
            .map(|p| p.to_array().map(f32::to_bits))
            .collect()
    }

    /// Each limb, the neck, the trunk (which moves the rib points and the
    /// whole upper body) and two limbs at once, for batch sizes around the
    /// lane count: bit for bit `points_batch`'s points.
    #[test]
    fn partial_points_equal_the_whole_batch_bit_for_bit() {
        let body = BodyModel::new(Vec3::new(0.0, -1.0, 0.2).normalize());
        let base = HumanModel::default_lengths().map(|v| v as f32);
        let mut next = sequence(5);
        let sets: [&[usize]; 7] = [
            &[0, 1, 2, 3],
            &[4, 5, 6, 7],
            &[12, 13, 14, 15],
            &[16, 17, 18, 19],
            &[8, 9],
            &[10, 11],
            &[3, 19],
        ];
        for (s, set) in sets.iter().enumerate() {
            let q: [f32; N_ANGLES] = std::array::from_fn(|_| next() * 1.5);
            let lengths: [f32; N_LENGTHS] = std::array::from_fn(|k| base[k] * (1.0 + 0.2 * next()));
            let root = [next(), next(), 3.0 + next(), next() * 6.0, next(), next()];
            let partial = body.partial_pose(set, &q, &lengths, &root).unwrap();
            assert_eq!(partial.angles().len(), set.len());
            let mut one = vec![Vec3::ZERO; body.point_count()];
            body.points(&q, &lengths, &root, &mut Vec::new(), &mut one);
            assert_eq!(bits(partial.template_points()), bits(&one), "set {s}");
            for n in [1, 7, 8, 11, 37] {
                let angles: Vec<[f32; N_ANGLES]> = (0..n)
                    .map(|_| {
                        let mut a = q;
                        for &k in *set {
                            a[k] = next() * 2.5;
                        }
                        a
                    })
                    .collect();
                let mut scratch = PointsBatch::default();
                // The partial points against the whole batch's, bit for bit.
                let mut check = |angles: &[[f32; N_ANGLES]], what: &str| {
                    let (mut whole, mut part) = (Vec::new(), Vec::new());
                    let (ls, rs) = (vec![lengths; n], vec![root; n]);
                    body.points_batch(angles, &ls, &rs, &mut scratch, &mut whole);
                    body.points_batch_partial(&partial, angles, &mut scratch, &mut part);
                    assert_eq!(bits(&part), bits(&whole), "set {s}, {n} poses{what}");
                };
                check(&angles, "");
                // A pose that differs elsewhere, or a non-finite one: every
                // pose computed whole, the same points again.
                let mut other = angles.clone();
                let k = (0..N_ANGLES).find(|k| !set.contains(k)).unwrap();
                other[n - 1][k] += 0.25;
                check(&other, ", one moved elsewhere");
                other[0][set[0]] = f32::NAN;
                check(&other, ", a NaN");
            }
        }
        let partial = body
            .partial_pose(
                &[0],
                &[0.0; N_ANGLES],
                &base,
                &[0.0, 0.0, 3.0, 0.0, 0.0, 0.0],
            )
            .unwrap();
        let mut points = vec![Vec3::ZERO; 3];
        body.points_batch_partial(&partial, &[], &mut PointsBatch::default(), &mut points);
        assert!(points.is_empty());
    }

    #[test]
    fn bad_templates_are_errors() {
        let body = BodyModel::new(Vec3::NEG_Y);
        let l = HumanModel::default_lengths().map(|v| v as f32);
        let root = [0.0, 0.0, 3.0, 0.0, 0.0, 0.0];
        let q = [0.0; N_ANGLES];
        assert!(matches!(
            body.partial_pose(&[20], &q, &l, &root),
            Err(Error::Skeleton(dh_skeleton::Error::AngleIndexOutOfRange {
                angle: 20,
                ..
            }))
        ));
        let mut bad = q;
        bad[11] = f32::INFINITY;
        assert!(matches!(
            body.partial_pose(&[0, 1], &bad, &l, &root),
            Err(Error::Skeleton(dh_skeleton::Error::NonFiniteInput {
                what: "angles",
                index: 11
            }))
        ));
    }
}
