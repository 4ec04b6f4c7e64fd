//! Adding a term to the fitness: a term defined here, outside the fitness's
//! files, run through the cost model with the fitness's own terms.

use glam::Vec3;
use posture::body::{BodyModel, N_ANGLES};
use posture::fitness::{
    cost_partial, Abandon, Bound, Candidate, CostModel, Evidence, FitnessParams,
    FitnessParamsError, NodeWeighting, PartialBase, Scratch, Stage, Term,
};

/// A made-up term: the fitted joints' mean kept within `radius` of the
/// nodes' centroid, `weight` per metre beyond. It reads only the joints, so
/// it is computed with the cheapest terms.
struct NearCentroid {
    radius: f32,
    weight: f32,
}

impl NearCentroid {
    fn of(&self, points: &[Vec3], ev: &Evidence) -> f32 {
        let Some(c) = ev.centroid() else {
            return 0.0;
        };
        let mean = points[..16].iter().copied().sum::<Vec3>() / 16.0;
        self.weight * (mean.distance(c) - self.radius).max(0.0)
    }
}

impl Term for NearCentroid {
    fn stage(&self) -> Stage {
        Stage::Joints
    }

    fn value(&mut self, at: &Candidate<'_>, _: &Bound<'_>) -> f32 {
        self.of(at.points, at.evidence)
    }
}

/// A term that adds up one joint at a time (each joint's height below the
/// first, in metres) and stops once the bound says the total is reached.
/// Computed last; `calls` counts how often it ran, `joints` how many
/// joints it added.
#[derive(Default)]
struct Progressive {
    calls: usize,
    joints: usize,
}

impl Term for Progressive {
    fn stage(&self) -> Stage {
        Stage::Samples
    }

    fn value(&mut self, at: &Candidate<'_>, bound: &Bound<'_>) -> f32 {
        self.calls += 1;
        let mut sum = 0.0f32;
        for p in &at.points[1..16] {
            sum += (p.y - at.points[0].y).abs();
            self.joints += 1;
            if bound.reached(sum) {
                break;
            }
        }
        sum
    }
}

/// A body in its zero pose 3 m in front of the camera, its fitted points,
/// and nodes a few centimetres off its joints.
fn scene() -> (BodyModel, Vec<Vec3>, Evidence) {
    let body = BodyModel::new(Vec3::NEG_Y);
    let lengths = dh_skeleton::HumanModel::average_adult_lengths(1.75).map(|v| v as f32);
    let root = [0.0, 0.0, 3.0, 0.0, 0.0, 0.0];
    let mut points = vec![Vec3::ZERO; body.point_count()];
    body.points(
        &[0.0; N_ANGLES],
        &lengths,
        &root,
        &mut Vec::new(),
        &mut points,
    );
    let nodes: Vec<Vec3> = (0..64)
        .map(|i| points[i % 16] + Vec3::new(0.03 * (i as f32).sin(), 0.02, -0.04))
        .collect();
    let degrees: Vec<usize> = (0..nodes.len()).map(|i| 1 + i % 4).collect();
    let ev = Evidence::new(&nodes, &degrees, NodeWeighting::InverseDegree, None).unwrap();
    (body, points, ev)
}

#[test]
fn an_extra_term_adds_its_value_to_the_fitness() {
    let (body, points, ev) = scene();
    let model = CostModel::new(&FitnessParams::default(), &body).unwrap();
    let mut scratch = Scratch::default();
    let own = model.cost(1.75, &points, &ev, &mut scratch);
    assert!(own > 0.0);
    // Nothing added: the fitness itself.
    let none = model.cost_with(&mut [], 1.75, &points, &ev, &mut scratch, Abandon::NEVER);
    assert_eq!(none.to_bits(), own.to_bits());
    // The extra term's slot follows the fitness's own: the total is the
    // fitness plus the term, bit for bit.
    let mut near = NearCentroid {
        radius: 0.0,
        weight: 2.0,
    };
    let v = near.of(&points, &ev);
    assert!(v > 0.0);
    let with = model.cost_with(
        &mut [&mut near],
        1.75,
        &points,
        &ev,
        &mut scratch,
        Abandon::NEVER,
    );
    assert_eq!(with.to_bits(), (own + v).to_bits());
    // The same for the partial cost (only the left arm moves).
    let params = *model.params();
    let base = PartialBase::new(&params, &body, 1.75, &points, &ev, &body.limb_links(0));
    let part = cost_partial(&params, 1.75, &points, &ev, &mut scratch, &base);
    let part_with = model.cost_partial_with(
        &mut [&mut near],
        1.75,
        &points,
        &ev,
        &mut scratch,
        &base,
        Abandon::NEVER,
    );
    assert_eq!(part_with.to_bits(), (part + v).to_bits());
}

#[test]
fn terms_are_computed_cheapest_first_and_abandoned_at_the_limit() {
    let (body, points, ev) = scene();
    let model = CostModel::new(&FitnessParams::default(), &body).unwrap();
    let mut scratch = Scratch::default();
    let own = model.cost(1.75, &points, &ev, &mut scratch);
    // No limit: the progressive term runs over every joint.
    let mut all = Progressive::default();
    let exact = model.cost_with(
        &mut [&mut all],
        1.75,
        &points,
        &ev,
        &mut scratch,
        Abandon::NEVER,
    );
    assert_eq!((all.calls, all.joints), (1, 15));
    assert!(exact > own);
    // A limit the fitness's own terms already reach: the last stage (and
    // with it the extra term) is never computed, and the value returned is
    // a lower bound of the cost at least the limit.
    let mut skipped = Progressive::default();
    let stop = Abandon {
        prior: 0.0,
        limit: 0.5 * own,
    };
    let v = model.cost_with(&mut [&mut skipped], 1.75, &points, &ev, &mut scratch, stop);
    assert_eq!(skipped.calls, 0);
    assert!(v >= stop.limit && v <= exact, "{v}");
    // A limit between the fitness and the total: the extra term starts and
    // stops part way.
    let mut partway = Progressive::default();
    let stop = Abandon {
        prior: 0.0,
        limit: own + 0.3 * (exact - own),
    };
    let v = model.cost_with(&mut [&mut partway], 1.75, &points, &ev, &mut scratch, stop);
    assert_eq!(partway.calls, 1);
    assert!(partway.joints < 15, "{} joints", partway.joints);
    assert!(v >= stop.limit && v <= exact, "{v}");
}

#[test]
fn the_cost_model_is_built_from_checked_constants() {
    let body = BodyModel::new(Vec3::NEG_Y);
    let bad = FitnessParams {
        sigma: -0.01,
        ..FitnessParams::default()
    };
    assert_eq!(
        CostModel::new(&bad, &body).map(|_| ()),
        Err(FitnessParamsError::Sigma(-0.01))
    );
}
