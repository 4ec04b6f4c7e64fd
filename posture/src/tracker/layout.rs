//! The layout of the tracker's parameter vector: the 20 angles of the human
//! model, the 6 root parameters (position, then heading and the two tilts),
//! and the 8 link lengths as scale factors of the base lengths. Which
//! angles belong to which limb comes from [`HumanModel`]'s table.

use std::ops::Range;

use dh_skeleton::HumanModel;
use glam::Vec3;

use crate::body::{N_ANGLES, N_LENGTHS, N_ROOT};

/// Index of the root parameters in a full parameter vector.
pub(super) const ROOT: usize = N_ANGLES;
/// Index of the root's heading (rotation about the body's up axis).
pub(super) const HEADING: usize = ROOT + 3;
/// Index of the length scales in a full parameter vector.
pub(super) const SCALES: usize = N_ANGLES + N_ROOT;
/// Length of a full parameter vector: angles, root, length scales.
pub(super) const FULL: usize = N_ANGLES + N_ROOT + N_LENGTHS;

/// A full parameter vector: angles, root, length scales.
pub(super) type Full = [f32; FULL];

/// Number of limbs (left arm, right arm, left leg, right leg).
pub(super) const LIMB_COUNT: usize = HumanModel::LIMB_ANGLES.len();

/// The four angles of limb `li` of [`HumanModel::LIMB_ANGLES`].
const fn limb(li: usize) -> [usize; 4] {
    let r = &HumanModel::LIMB_ANGLES[li];
    assert!(r.end - r.start == 4, "a limb has four angles");
    [r.start, r.start + 1, r.start + 2, r.start + 3]
}

/// The angles of each limb (left arm, right arm, left leg, right leg).
pub(super) const LIMBS: [[usize; 4]; LIMB_COUNT] = [limb(0), limb(1), limb(2), limb(3)];

/// The limbs that are legs (indices into [`LIMBS`]): left, right.
pub(super) const LEGS: [usize; 2] = [2, 3];

/// The trunk's angles: the neck's, then the torso's.
pub(super) const TRUNK_ANGLES: Range<usize> =
    HumanModel::NECK_ANGLES.start..HumanModel::TORSO_ANGLES.end;

/// Length slots that share one scale in the initial step: head (l1),
/// shoulders and arm (l2, l3, l4: a straight arm out to the side shows its
/// reach, not where along it the shoulder and elbow joints lie; alone, the
/// shoulders came out 4 cm narrow and the upper arm as much too long),
/// torso and legs (l5, l7, l8), hip width (l6).
pub(super) const LENGTH_GROUPS: [&[usize]; 4] = [&[0], &[1, 2, 3], &[4, 6, 7], &[5]];

/// What an entry of a full parameter vector is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Slot {
    /// One of the 20 joint angles (radians).
    Angle,
    /// One of the root's three position coordinates (metres).
    Position,
    /// The root's heading (radians).
    Heading,
    /// One of the root's two tilts (radians).
    Tilt,
    /// One of the 8 length scale factors.
    Scale,
}

/// What entry `i` of a full parameter vector is.
pub(super) fn slot(i: usize) -> Slot {
    match i {
        _ if i < ROOT => Slot::Angle,
        _ if i < HEADING => Slot::Position,
        HEADING => Slot::Heading,
        _ if i < SCALES => Slot::Tilt,
        _ => Slot::Scale,
    }
}

/// Each entry of `idx` as a group of its own (the free entries of a search).
pub(super) fn singles(idx: impl IntoIterator<Item = usize>) -> Vec<Vec<usize>> {
    idx.into_iter().map(|i| vec![i]).collect()
}

/// The root's six entries, one group each.
pub(super) fn root_entries() -> Vec<Vec<usize>> {
    singles(ROOT..SCALES)
}

/// The angles, root and lengths (base lengths times the scales) of a full
/// parameter vector.
pub(super) fn split(
    full: &Full,
    base_lengths: &[f32; N_LENGTHS],
) -> ([f32; N_ANGLES], [f32; N_ROOT], [f32; N_LENGTHS]) {
    let mut q = [0.0; N_ANGLES];
    q.copy_from_slice(&full[..N_ANGLES]);
    let mut root = [0.0; N_ROOT];
    root.copy_from_slice(&full[ROOT..ROOT + N_ROOT]);
    let mut l = [0.0; N_LENGTHS];
    for i in 0..N_LENGTHS {
        l[i] = base_lengths[i] * full[SCALES + i];
    }
    (q, root, l)
}

/// The length scales of a full parameter vector.
pub(super) fn scales_of(full: &Full) -> [f32; N_LENGTHS] {
    std::array::from_fn(|i| full[SCALES + i])
}

/// A standing pose (all angles zero, upright) at `root_pos` with the length
/// scales `scales`.
pub(super) fn standing(root_pos: Vec3, scales: &[f32; N_LENGTHS]) -> Full {
    let mut full = [0.0f32; FULL];
    full[ROOT] = root_pos.x;
    full[ROOT + 1] = root_pos.y;
    full[ROOT + 2] = root_pos.z;
    full[SCALES..].copy_from_slice(scales);
    full
}

/// Exchanges the left and right arms' angles (the model's sides mirror
/// each other, so the same angles on the other side are the mirror image).
pub(super) fn swap_arms(full: &mut Full) {
    for (a, b) in LIMBS[0].into_iter().zip(LIMBS[1]) {
        full.swap(a, b);
    }
}

/// Exchanges the left and right legs' angles.
pub(super) fn swap_legs(full: &mut Full) {
    let [left, right] = LEGS.map(|l| LIMBS[l]);
    for (a, b) in left.into_iter().zip(right) {
        full.swap(a, b);
    }
}

/// The T-pose angles: both shoulders abducted 90 degrees, all else zero.
#[must_use]
pub fn tpose_angles() -> [f32; N_ANGLES] {
    let mut q = [0.0f32; N_ANGLES];
    q[LIMBS[0][1]] = std::f32::consts::FRAC_PI_2; // left shoulder abduction
    q[LIMBS[1][1]] = std::f32::consts::FRAC_PI_2; // right shoulder abduction
    q
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limbs_and_the_trunk_hold_every_angle_once() {
        let mut seen = [0usize; N_ANGLES];
        for i in LIMBS.iter().flatten().copied().chain(TRUNK_ANGLES) {
            seen[i] += 1;
        }
        assert_eq!(seen, [1; N_ANGLES]);
        // The left limbs come before the right ones, arms before legs.
        assert!(LIMBS[0][0] < LIMBS[1][0] && LIMBS[1][0] < LIMBS[LEGS[0]][0]);
        assert!(LIMBS[LEGS[0]][0] < LIMBS[LEGS[1]][0]);
    }

    #[test]
    fn each_entry_has_one_slot_and_the_counts_match_the_body() {
        let count = |s: Slot| (0..FULL).filter(|&i| slot(i) == s).count();
        assert_eq!(count(Slot::Angle), N_ANGLES);
        assert_eq!(count(Slot::Position), 3);
        assert_eq!(count(Slot::Heading), 1);
        assert_eq!(count(Slot::Tilt), N_ROOT - 4);
        assert_eq!(count(Slot::Scale), N_LENGTHS);
        assert_eq!(slot(HEADING), Slot::Heading);
        assert_eq!(slot(SCALES), Slot::Scale);
        assert_eq!(slot(SCALES - 1), Slot::Tilt);
    }

    #[test]
    fn split_scales_the_base_lengths_and_keeps_angles_and_root() {
        let mut full = standing(Vec3::new(0.1, -0.2, 2.5), &[1.0; N_LENGTHS]);
        for (i, v) in full.iter_mut().enumerate().take(SCALES) {
            *v += i as f32 * 0.01;
        }
        full[SCALES + 3] = 1.5;
        let base: [f32; N_LENGTHS] = std::array::from_fn(|i| 0.1 + i as f32 * 0.05);
        let (q, root, l) = split(&full, &base);
        assert_eq!(q[..], full[..N_ANGLES]);
        assert_eq!(root[..], full[ROOT..SCALES]);
        assert_eq!(root[2], 2.5 + (ROOT + 2) as f32 * 0.01);
        assert_eq!(l[3], base[3] * 1.5);
        assert_eq!(l[0], base[0]);
    }

    #[test]
    fn swapping_the_legs_exchanges_them_and_twice_is_nothing() {
        let mut full: Full = std::array::from_fn(|i| i as f32);
        let before = full;
        swap_legs(&mut full);
        let [left, right] = LEGS.map(|l| LIMBS[l]);
        for (a, b) in left.into_iter().zip(right) {
            assert_eq!((full[a], full[b]), (before[b], before[a]));
        }
        // The arms, the trunk and the root stay.
        for i in LIMBS[0].into_iter().chain(TRUNK_ANGLES).chain(ROOT..FULL) {
            assert_eq!(full[i], before[i]);
        }
        swap_legs(&mut full);
        assert_eq!(full, before);
    }

    #[test]
    fn the_tpose_abducts_both_shoulders_only() {
        let q = tpose_angles();
        let raised: Vec<usize> = (0..N_ANGLES).filter(|&i| q[i] != 0.0).collect();
        assert_eq!(raised, vec![1, 5]);
    }
}
