//! Per-link support of a fitted pose, for per-joint confidence.

use glam::Vec3;

use super::segments::{fill_segments, Segments, OUTSIDE};
use super::{Evidence, FitnessForm, FitnessParams};
use crate::body::BodyModel;

/// Per-link support of a pose: the share of nodes whose nearest link it is
/// and their mean score (lower is better).
#[derive(Debug, Clone, PartialEq)]
pub struct LinkSupport {
    /// Number of nodes whose nearest cylinder is the link.
    pub nodes: Vec<usize>,
    /// Mean coverage penalty of the link's samples (metres;
    /// [`FitnessParams::samples_per_link`] of them).
    pub coverage: Vec<f32>,
}

/// Computes [`LinkSupport`] for a pose (used for per-joint confidence).
#[must_use]
pub fn link_support(
    params: &FitnessParams,
    body: &BodyModel,
    body_height: f32,
    points: &[Vec3],
    ev: &Evidence,
) -> LinkSupport {
    let surface = FitnessParams {
        form: FitnessForm::Surface,
        ..*params
    };
    let mut segs = Segments::default();
    fill_segments(&surface, body.links(), body_height, points, &mut segs);
    let mut nodes = vec![0usize; body.links().len()];
    for i in 0..ev.node_count() {
        let g = ev.at(i);
        let mut best = (OUTSIDE, usize::MAX);
        for (k, seg) in segs.iter().enumerate() {
            let e = seg.score_distance(g);
            if e < best.0 {
                best = (e, k);
            }
        }
        if let Some(c) = nodes.get_mut(best.1) {
            *c += 1;
        }
    }
    let coverage = body
        .links()
        .iter()
        .map(|l| {
            let rho = l.kind.radius_ratio() * body_height;
            let (a, b) = (points[l.from], points[l.to]);
            let n = params.samples_per_link.max(1);
            (0..n)
                .map(|k| {
                    ev.silhouette
                        .penalty(a + (b - a) * ((k as f32 + 0.5) / n as f32), rho)
                })
                .sum::<f32>()
                / n as f32
        })
        .collect();
    LinkSupport { nodes, coverage }
}
