//! The fitness of a skeleton against one frame's evidence (the paper's
//! eqs. 22–25, read as ERRATA items 14–16 say).
//!
//! The *data term* is the paper's: every GNG node `g` is scored against the
//! nearest link of the skeleton, each link a cylinder, and the weighted scores
//! are summed (eq. 22). Three forms of the per-node score `d(g)` (eq. 23):
//!
//! - [`FitnessForm::Literal`]: eq. 23 as printed, `exp(-|g - j|^2 / 2 sigma^2)`
//!   with `j` the nearest *joint*, `tau` when that joint is farther than `K`.
//!   It is a similarity that is then minimised, so it rewards skeletons that
//!   keep away from the nodes; kept only to show that (ERRATA 14).
//! - [`FitnessForm::Axis`]: ERRATA 14's reading, `r` the distance from `g` to
//!   the nearest link's axis segment, `d = 1 - exp(-r^2 / 2 sigma^2)` inside
//!   the cylinder of radius `K`, `tau` outside.
//! - [`FitnessForm::Surface`] (default): as `Axis`, but with `r` replaced by
//!   `|r - rho|`, `rho` the link's body radius. A depth camera sees the skin,
//!   not the bone; the `Axis` form pulls every bone onto the visible surface,
//!   a bias of the body's half-thickness (about 10 cm at the trunk). The
//!   cylinder is then `rho + K` wide.
//!
//! The *coverage term* (ERRATA 16) penalises links where there is no body:
//! points sampled along each link are projected into the image; a sample that
//! falls outside the person's silhouette costs its distance to the silhouette
//! (from a distance transform of the mask), and a sample that floats in front
//! of the observed surface costs half that gap. Both are interpolated between
//! the silhouette's cells, so that the term has no steps where a sample
//! crosses from one cell to the next (the mask's zero set is then half a
//! cell inside its edge). Without it a limb may be parked
//! anywhere the data term does not look. A sample beyond the image border,
//! where the silhouette reaches that border, is unobserved and costs
//! nothing (the person goes on out of the picture).
//!
//! The *collision term* (beyond the paper) penalises a body that passes
//! through itself: an arm inside the trunk, one leg through the other. A
//! limb the nodes do not pin down otherwise hides inside the trunk at no
//! cost; measured in `benches/BENCHMARKS.md`.
//!
//! The *stance term* (beyond the paper): when the evidence says the person
//! stands on the floor ([`Evidence::with_ground`]: the foreground reaches
//! down to the floor cut), the lower of the two ankles must be at ankle
//! height above the floor
//! ([`ANKLE_HEIGHT`](crate::anthropometry::ANKLE_HEIGHT)). The foreground's
//! floor cut removes the soles and the data term is nearly blind to how far
//! a leg reaches down, so without it the supporting foot floats (measured
//! in `benches/BENCHMARKS.md`). Only the feet can satisfy it, so a hand put
//! on the floor (as in a bend) does not.
//!
//! Node weights (eqs. 24–25, ERRATA 15): uniform, the literal degree, or its
//! inverse ([`NodeWeighting`]).
//!
//! # How the parts fit
//!
//! - `params`: [`FitnessParams`], checked by [`FitnessParams::check`] into
//!   one [`FitnessParamsError`] variant per invariant;
//! - `silhouette` and `distance`: the [`Silhouette`] and its distance
//!   transform; `evidence`: the GNG nodes, their weights and the silhouette
//!   as one frame's [`Evidence`];
//! - `segments`: a pose's links as cylinders, and each node's nearest one;
//! - `terms`: one file a term (data, coverage, collision, stance, the
//!   printed eq. 23);
//! - `model`: the [`Term`] interface and the one composition, which sums
//!   the terms in a fixed order, computes them cheapest [`Stage`] first and
//!   abandons at the limit; `compose` runs the fitness's own terms through
//!   it, whole ([`cost`]) or partial ([`cost_partial`]), and [`CostModel`]
//!   (the checked form of the constants) adds terms from outside;
//! - `support`: per-link support for confidence ([`link_support`]);
//! - `reference`: the plain fitness the fast path is tested against
//!   ([`reference_terms`]);
//! - `simd`: every vector instruction, behind safe functions.
//!
//! # Adding a term
//!
//! Implement [`Term`] (its [`Stage`] and its value for a [`Candidate`]) and
//! pass it to [`CostModel::cost_with`]; a term that adds up its value in
//! steps may stop once [`Bound::reached`] says so:
//!
//! ```
//! use posture::body::BodyModel;
//! use posture::fitness::{
//!     Abandon, Bound, Candidate, CostModel, Evidence, FitnessParams, NodeWeighting, Scratch,
//!     Stage, Term,
//! };
//! use glam::Vec3;
//!
//! /// Keeps the head (joint 0) at least 1 m in front of the camera.
//! struct HeadInFront;
//!
//! impl Term for HeadInFront {
//!     fn stage(&self) -> Stage {
//!         Stage::Joints
//!     }
//!     fn value(&mut self, at: &Candidate<'_>, _: &Bound<'_>) -> f32 {
//!         (1.0 - at.points[0].z).max(0.0)
//!     }
//! }
//!
//! let body = BodyModel::new(Vec3::NEG_Y);
//! let model = CostModel::new(&FitnessParams::default(), &body)?;
//! let mut points = vec![Vec3::new(0.0, 0.0, 3.0); body.point_count()];
//! points[0].z = 0.5;
//! let ev = Evidence::new(&[Vec3::new(0.0, 0.0, 3.0)], &[2], NodeWeighting::Uniform, None)?;
//! let mut scratch = Scratch::default();
//! let own = model.cost(1.7, &points, &ev, &mut scratch);
//! let with = model.cost_with(&mut [&mut HeadInFront], 1.7, &points, &ev, &mut scratch, Abandon::NEVER);
//! assert_eq!(with, own + 0.5);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod compose;
mod distance;
mod evidence;
mod model;
mod params;
mod reference;
mod segments;
mod silhouette;
mod simd;
mod support;
mod terms;
#[cfg(test)]
mod test_support;

pub use compose::{cost, cost_partial, CostModel, PartialBase, Scratch};
pub(crate) use compose::{cost_below, cost_partial_below};
pub use evidence::Evidence;
pub use model::{Abandon, Bound, Candidate, Stage, Term};
pub use params::{
    FitnessForm, FitnessParams, FitnessParamsError, NodeWeighting, MAX_SAMPLES_PER_LINK,
};
pub use reference::{
    reference_terms, ReferenceEvidence, ReferenceTerms, COVERAGE_TOLERANCE, DATA_TOLERANCE,
};
pub use silhouette::Silhouette;
pub use support::{link_support, LinkSupport};
