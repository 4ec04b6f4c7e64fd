//! What the tracker returns for a frame: the fit, its status and the
//! per-joint confidence.

use glam::Vec3;

use crate::body::{BodyModel, N_ANGLES, N_LENGTHS, N_ROOT};
use crate::fitness::{link_support, Evidence, FitnessParams, LinkSupport};
use crate::Skeleton;

/// What the tracker did in a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrackStatus {
    /// The initial step ran (lengths estimated) in this frame.
    Initialised,
    /// The pose was predicted from the previous frame.
    Tracked,
    /// The person was found again after being lost.
    Reacquired,
    /// The fit failed (cost above `lost_cost`); the skeleton is the best guess.
    Lost,
    /// Too few nodes: no person in view.
    NoPerson,
}

impl TrackStatus {
    /// Whether the frame has a trusted skeleton.
    #[must_use]
    pub fn is_tracked(self) -> bool {
        matches!(
            self,
            TrackStatus::Initialised | TrackStatus::Tracked | TrackStatus::Reacquired
        )
    }
}

/// One frame's fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// What happened.
    pub status: TrackStatus,
    /// The 20 angles (radians).
    pub angles: [f32; N_ANGLES],
    /// The root parameters.
    pub root: [f32; N_ROOT],
    /// The link lengths (metres).
    pub lengths: [f32; N_LENGTHS],
    /// The fitted points (16 joints, then rib points), camera frame.
    pub points: Vec<Vec3>,
    /// The best cost.
    pub cost: f32,
    /// Fitness evaluations spent.
    pub evaluations: usize,
    /// Per-joint confidence in `[0, 1]`, indexed by [`crate::Joint::index`]:
    /// for each link, the share of the nodes it explains (a quarter of an
    /// even split over the links counts as full) times `exp(-coverage /
    /// 5 cm)` of its mean coverage penalty; each joint takes the best of its
    /// links; halved for a lost fit, all zero without a person.
    pub confidence: [f32; 16],
}

impl Fit {
    /// The fitted skeleton (camera frame, metres) in the sequence format's
    /// joints ([`BodyModel::skeleton_joints`]: the hands at the palms), when
    /// a person was fitted (also for a [`TrackStatus::Lost`] fit: then it is
    /// the best guess). `body` is the tracker's ([`super::Tracker::body`]).
    #[must_use]
    pub fn skeleton(&self, body: &BodyModel) -> Option<Skeleton> {
        if self.status == TrackStatus::NoPerson || self.points.len() < body.point_count() {
            return None;
        }
        Some(Skeleton {
            joints: body.skeleton_joints(&self.points),
        })
    }
}

/// Mean coverage penalty (metres) at which a link's confidence has fallen
/// to 1/e.
const COVERAGE_SCALE: f32 = 0.05;

/// Share of an even split of the nodes over the links that counts as full
/// support for a link.
const SUPPORT_SHARE: f32 = 0.25;

/// Per-joint confidence of a fit of status `status` whose fitted points
/// are `points` against `ev`: for each link, the share of an even split of
/// the nodes it explains ([`SUPPORT_SHARE`] of it counts as full) times
/// `exp(-coverage / 5 cm)`, its mean coverage penalty; each joint takes the
/// best of its links; halved for a lost fit, zero without a person. `known`
/// is the support when a search already computed it for these points.
pub(super) fn confidence(
    fitness: &FitnessParams,
    body: &BodyModel,
    height: f32,
    status: TrackStatus,
    points: &[Vec3],
    ev: &Evidence,
    known: Option<&LinkSupport>,
) -> [f32; 16] {
    let mut conf = [0.0f32; 16];
    if status == TrackStatus::NoPerson || ev.node_count() == 0 {
        return conf;
    }
    let computed;
    let support = match known {
        Some(s) => s,
        None => {
            computed = link_support(fitness, body, height, points, ev);
            &computed
        }
    };
    let expected = (ev.node_count() as f32 / body.links().len() as f32 * SUPPORT_SHARE).max(1.0);
    for (k, l) in body.links().iter().enumerate() {
        let s = (support.nodes[k] as f32 / expected).min(1.0)
            * (-support.coverage[k] / COVERAGE_SCALE).exp();
        for idx in [l.from, l.to] {
            if idx < 16 {
                conf[idx] = conf[idx].max(s);
            }
        }
    }
    let overall = if status.is_tracked() { 1.0 } else { 0.5 };
    conf.iter_mut().for_each(|c| *c *= overall);
    conf
}
