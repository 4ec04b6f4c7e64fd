//! How the tracker picks among candidate fits of a frame: which status a
//! fit gets, which of two searches' fits is kept, when a fit is poor enough
//! for a fresh search, and when a person walks backwards.

use std::collections::VecDeque;

use glam::Vec3;

use super::memory::Candidate;
use super::TrackStatus;

/// Walking counts as backwards when its direction is within about 45
/// degrees of the body's back (cosine).
pub(super) const WALK_BACKWARDS_COS: f32 = 0.7;

/// A fit turned about for walking backwards is kept when it costs at most
/// this multiple of the unturned one (front and back fit about alike).
pub(super) const WALK_FLIP_COST_RATIO: f32 = 1.2;

/// The initial step keeps a standing fit with an average adult's
/// proportions instead of the T-pose fit when it costs less than this share
/// of the T-pose fit's cost (the first frame was no T-pose).
pub(super) const STANDING_START_RATIO: f32 = 0.8;

/// The status of a fit that costs `cost`, found by a search that started
/// as `status`: lost above `lost_cost`.
pub(super) fn judge(status: TrackStatus, cost: f32, lost_cost: f32) -> TrackStatus {
    if cost > lost_cost {
        TrackStatus::Lost
    } else {
        status
    }
}

/// Whether a refit that costs `cost` replaces the kept fit that costs
/// `kept`: only when it costs less (a NaN never does).
pub(super) fn improves(cost: f32, kept: f32) -> bool {
    !(cost.is_nan() || cost >= kept)
}

/// The cheaper of two starts' fits, the first on a tie; the evaluations of
/// both.
pub(super) fn cheaper_start(first: Candidate, second: Candidate) -> Candidate {
    let evaluations = first.evaluations + second.evaluations;
    let mut kept = if second.cost < first.cost {
        second
    } else {
        first
    };
    kept.evaluations = evaluations;
    kept
}

/// Whether the initial step's standing fit (`standing`) replaces its T-pose
/// fit (`tpose`): only when clearly cheaper ([`STANDING_START_RATIO`]).
pub(super) fn standing_beats_tpose(standing: f32, tpose: f32) -> bool {
    standing < STANDING_START_RATIO * tpose
}

/// A fresh fit facing the camera replaces the same fit turned away (see
/// `front.rs`) unless it costs more than this times as much: the two differ
/// by little more than the fitness's noise when the evidence cannot tell
/// front from back, and a refit from the turned pose rarely reaches the
/// cost of the fit it turns (its bent elbows and knees cannot stay where
/// they were). At 1.15, UTKinect people facing the camera stayed fitted
/// turned away for 100 frames and more, their facing refits costing
/// 1.2-4 times as much; at 1.4 the T-pose suite gained 0.11 cm (UTKinect
/// 9.19 -> 9.02 cm, MSR Action3D and CMU unchanged, eight seeds), at 1.8
/// 0.17, but the CMU clips, where people do turn away, lost 0.05
/// (`benches/BENCHMARKS.md`, session 22).
pub(super) const FRONT_COST_RATIO: f32 = 1.4;

/// Two priors say which way a person faces: people mostly face a camera
/// that watches them, and people mostly walk forwards. When they agree, a
/// refit that follows them is kept unless clearly dearer; when they
/// disagree (a person facing the camera while walking away from it, as a
/// Kinect records someone it cannot see from behind, or one walking away
/// with their back to it), neither is trusted over the evidence, and the
/// refit is kept only when it costs less.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Priors {
    /// The priors agree with the refit.
    Agree,
    /// The walk says one way, the camera the other.
    Disagree,
}

impl Priors {
    /// How many times dearer a refit may be and still be kept: `agreed`
    /// when the priors agree, 1 (cheaper only) when they disagree.
    fn ratio(self, agreed: f32) -> f32 {
        match self {
            Priors::Agree => agreed,
            Priors::Disagree => 1.0,
        }
    }
}

/// Whether the facing refit of a fit turned away (`front`) replaces it
/// (`away`): unless clearly dearer ([`FRONT_COST_RATIO`]), or, when the
/// priors disagree, when cheaper.
pub(super) fn front_is_kept(front: f32, away: f32, priors: Priors) -> bool {
    front.is_finite() && front <= priors.ratio(FRONT_COST_RATIO) * away
}

/// Whether a fit turned about for walking backwards (`turned`) replaces the
/// unturned one (`fit`): unless clearly dearer ([`WALK_FLIP_COST_RATIO`]),
/// or, when the priors disagree, when cheaper.
pub(super) fn turned_is_kept(turned: f32, fit: f32, priors: Priors) -> bool {
    turned <= priors.ratio(WALK_FLIP_COST_RATIO) * fit
}

/// A tracked fit's cost against the running mean of good frames'.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct CostCheck {
    /// The fit is poor: above `recover_cost`, or above `recover_ratio`
    /// times the running mean.
    pub poor: bool,
    /// The running mean after this fit (unchanged by a poor fit).
    pub typical: Option<f32>,
}

/// Checks a tracked fit's `cost` against `typical` (the running mean over
/// about ten good frames; `None` before the first).
pub(super) fn check_cost(
    cost: f32,
    typical: Option<f32>,
    recover_cost: f32,
    recover_ratio: f32,
) -> CostCheck {
    let mean = typical.unwrap_or(cost);
    let poor = cost > recover_cost || cost > recover_ratio * mean;
    CostCheck {
        poor,
        typical: if poor {
            typical
        } else {
            Some(mean + 0.1 * (cost - mean))
        },
    }
}

/// How far and where the root positions `walk` (oldest first) moved across
/// the floor (`up` its normal), when at least `limit` metres.
fn walked(walk: &VecDeque<Vec3>, up: Vec3, limit: f32) -> Option<Vec3> {
    let (Some(&first), Some(&last)) = (walk.front(), walk.back()) else {
        return None;
    };
    let d = last - first;
    let d = d - up * d.dot(up);
    (d.length() >= limit).then_some(d)
}

/// Whether the root positions `walk` (oldest first) moved at least `limit`
/// metres across the floor (`up` the floor's normal), in a direction within
/// about 45 degrees of the body's back (`forward` the body's front, across
/// the floor, unit or zero).
pub(super) fn walks_backwards(walk: &VecDeque<Vec3>, up: Vec3, forward: Vec3, limit: f32) -> bool {
    walked(walk, up, limit).is_some_and(|d| forward.dot(d) <= -WALK_BACKWARDS_COS * d.length())
}

/// Whether the root positions `walk` moved at least `limit` metres across
/// the floor within about 45 degrees of the body's front (see
/// [`walks_backwards`]).
pub(super) fn walks_forwards(walk: &VecDeque<Vec3>, up: Vec3, forward: Vec3, limit: f32) -> bool {
    walked(walk, up, limit).is_some_and(|d| forward.dot(d) >= WALK_BACKWARDS_COS * d.length())
}

#[cfg(test)]
mod tests {
    use super::super::memory::Memory;
    use super::*;

    fn cand(cost: f32, evaluations: usize) -> Candidate {
        Memory::default().candidate(
            [0.0; super::super::layout::FULL],
            cost,
            TrackStatus::Tracked,
            evaluations,
        )
    }

    #[test]
    fn a_fit_above_the_lost_cost_is_lost_whatever_its_search() {
        assert_eq!(judge(TrackStatus::Tracked, 0.6, 0.55), TrackStatus::Lost);
        assert_eq!(
            judge(TrackStatus::Reacquired, 0.55, 0.55),
            TrackStatus::Reacquired
        );
        assert_eq!(
            judge(TrackStatus::Initialised, f32::INFINITY, 0.55),
            TrackStatus::Lost
        );
    }

    #[test]
    fn only_a_strictly_cheaper_refit_replaces_the_kept_one() {
        assert!(improves(0.2, 0.3));
        assert!(!improves(0.3, 0.3));
        assert!(!improves(f32::NAN, 0.3));
        assert!(!improves(0.4, 0.3));
    }

    #[test]
    fn the_cheaper_start_is_kept_with_both_starts_evaluations() {
        let k = cheaper_start(cand(0.3, 10), cand(0.2, 7));
        assert_eq!((k.cost, k.evaluations), (0.2, 17));
        let k = cheaper_start(cand(0.3, 10), cand(0.3, 7));
        assert_eq!((k.cost, k.evaluations), (0.3, 17));
        let k = cheaper_start(cand(0.1, 1), cand(0.2, 2));
        assert_eq!((k.cost, k.evaluations), (0.1, 3));
    }

    #[test]
    fn the_ratios_decide_the_standing_start_and_the_turn() {
        assert!(standing_beats_tpose(0.39, 0.5));
        assert!(!standing_beats_tpose(0.41, 0.5));
        assert!(turned_is_kept(0.6, 0.5, Priors::Agree));
        assert!(!turned_is_kept(0.61, 0.5, Priors::Agree));
        assert!(turned_is_kept(0.5, 0.5, Priors::Disagree));
        assert!(!turned_is_kept(0.51, 0.5, Priors::Disagree));
        assert!(front_is_kept(0.69, 0.5, Priors::Agree));
        assert!(!front_is_kept(0.71, 0.5, Priors::Agree));
        assert!(!front_is_kept(0.51, 0.5, Priors::Disagree));
    }

    #[test]
    fn a_poor_fit_leaves_the_running_mean_and_a_good_one_moves_it() {
        let c = check_cost(0.2, None, 0.3, 1.5);
        assert_eq!((c.poor, c.typical), (false, Some(0.2)));
        let c = check_cost(0.35, Some(0.2), 0.3, 1.5);
        assert_eq!((c.poor, c.typical), (true, Some(0.2)));
        // Relative: 0.25 > 1.5 * 0.1.
        let c = check_cost(0.25, Some(0.1), 0.3, 1.5);
        assert!(c.poor);
        let c = check_cost(0.12, Some(0.1), 0.3, 1.5);
        assert!(!c.poor);
        assert!((c.typical.unwrap() - 0.102).abs() < 1e-6);
    }

    #[test]
    fn walking_towards_the_back_over_the_limit_is_backwards() {
        let up = Vec3::Y;
        let forward = Vec3::X;
        let walk = |to: Vec3| VecDeque::from(vec![Vec3::ZERO, to * 0.5, to]);
        assert!(walks_backwards(
            &walk(Vec3::new(-1.0, 0.0, 0.0)),
            up,
            forward,
            0.6
        ));
        // Forwards, sideways, too short, or only up and down: not.
        assert!(!walks_backwards(
            &walk(Vec3::new(1.0, 0.0, 0.0)),
            up,
            forward,
            0.6
        ));
        assert!(!walks_backwards(
            &walk(Vec3::new(0.0, 0.0, 1.0)),
            up,
            forward,
            0.6
        ));
        assert!(!walks_backwards(
            &walk(Vec3::new(-0.5, 0.0, 0.0)),
            up,
            forward,
            0.6
        ));
        assert!(!walks_backwards(
            &walk(Vec3::new(-0.1, 3.0, 0.0)),
            up,
            forward,
            0.6
        ));
        assert!(!walks_backwards(&VecDeque::new(), up, forward, 0.6));
    }

    #[test]
    fn walking_towards_the_front_over_the_limit_is_forwards() {
        let up = Vec3::Y;
        let forward = Vec3::X;
        let walk = |to: Vec3| VecDeque::from(vec![Vec3::ZERO, to]);
        assert!(walks_forwards(
            &walk(Vec3::new(0.8, 0.0, 0.3)),
            up,
            forward,
            0.6
        ));
        assert!(!walks_forwards(
            &walk(Vec3::new(-0.8, 0.0, 0.0)),
            up,
            forward,
            0.6
        ));
        assert!(!walks_forwards(
            &walk(Vec3::new(0.0, 0.0, 0.8)),
            up,
            forward,
            0.6
        ));
        assert!(!walks_forwards(
            &walk(Vec3::new(0.5, 0.0, 0.0)),
            up,
            forward,
            0.6
        ));
        assert!(!walks_forwards(
            &walk(Vec3::new(f32::NAN, 0.0, 0.0)),
            up,
            forward,
            0.6
        ));
    }
}
