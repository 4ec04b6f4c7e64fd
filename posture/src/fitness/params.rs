//! The fitness's constants ([`FitnessParams`]) and their check, one error
//! variant per invariant ([`FitnessParamsError`]), as `gng` and `pso` check
//! theirs.

use crate::Error;

/// Which form of eq. 23 scores a node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FitnessForm {
    /// Eq. 23 as printed (nearest joint, similarity): for comparison only.
    Literal,
    /// ERRATA 14: distance to the nearest link axis.
    Axis,
    /// Distance to the nearest link's surface, `|r - rho|` (default).
    Surface,
}

/// How GNG nodes are weighted in eq. 22.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NodeWeighting {
    /// Every node weighs 1.
    Uniform,
    /// Eqs. 24–25 as printed: a node weighs its number of edges.
    Degree,
    /// The text's intent (ERRATA 15): nodes with fewer edges (silhouette,
    /// limbs) weigh more, `1 / degree`.
    InverseDegree,
}

impl NodeWeighting {
    /// The weight of a node with `degree` edges (eqs. 24-25, ERRATA 15); a
    /// node without edges weighs as one with one by the inverse degree.
    #[inline]
    #[must_use]
    pub fn weight(self, degree: usize) -> f32 {
        match self {
            NodeWeighting::Uniform => 1.0,
            NodeWeighting::Degree => degree as f32,
            NodeWeighting::InverseDegree => 1.0 / degree.max(1) as f32,
        }
    }
}

/// Constants of the fitness; every length in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitnessParams {
    /// Form of the per-node score.
    pub form: FitnessForm,
    /// Node weighting.
    pub weighting: NodeWeighting,
    /// `sigma` of eq. 23: the scale of the Gaussian, about the sensor noise
    /// plus GNG quantisation (default 0.04 m).
    pub sigma: f32,
    /// `K` of eq. 23: how far beyond the surface (or the axis, for
    /// [`FitnessForm::Axis`] and [`FitnessForm::Literal`]) a node still
    /// counts as on the link (default 0.12 m).
    pub cutoff: f32,
    /// `tau` of eq. 23: the score of a node outside every cylinder. Larger
    /// than any in-cylinder score (which is below 1); default 1.5.
    pub tau: f32,
    /// Weight of the coverage term relative to the mean node score
    /// (ERRATA 16); 0 disables it. Default 1.0.
    pub coverage_weight: f32,
    /// Scale of the coverage penalty: a sample this far (metres) from the
    /// silhouette or in front of the surface costs 1 (default 0.05 m).
    pub coverage_scale: f32,
    /// Samples per link for the coverage term (default 5; 3 measured
    /// 0.15-0.2 cm worse once the silhouette is interpolated,
    /// `benches/BENCHMARKS.md`, session 10).
    pub samples_per_link: usize,
    /// Weight of the collision term (arms inside the trunk, one leg
    /// through the other; see the module docs); a penetration of
    /// `coverage_scale` costs this much. 0 disables it. Default 0.1.
    pub collision_weight: f32,
    /// Weight of the stance term (see the module docs): the lower ankle
    /// `coverage_scale` away from ankle height, beyond a 2 cm tolerance,
    /// costs this much. 0 disables it. Default 0.03.
    pub stance_weight: f32,
}

impl Default for FitnessParams {
    fn default() -> Self {
        FitnessParams {
            form: FitnessForm::Surface,
            weighting: NodeWeighting::InverseDegree,
            sigma: 0.04,
            cutoff: 0.12,
            tau: 1.5,
            coverage_weight: 1.0,
            coverage_scale: 0.05,
            samples_per_link: 5,
            collision_weight: 0.1,
            stance_weight: 0.03,
        }
    }
}

impl FitnessParams {
    /// The paper's fitness as printed (eq. 23 literal, degree weights, no
    /// coverage term).
    #[must_use]
    pub fn paper_literal() -> Self {
        FitnessParams {
            form: FitnessForm::Literal,
            weighting: NodeWeighting::Degree,
            coverage_weight: 0.0,
            collision_weight: 0.0,
            stance_weight: 0.0,
            ..FitnessParams::default()
        }
    }

    /// Checks every constant, naming the first that is out of range. The
    /// checked form is the [`CostModel`](super::CostModel), built by
    /// [`CostModel::new`](super::CostModel::new).
    pub fn check(&self) -> Result<(), FitnessParamsError> {
        use FitnessParamsError as E;
        // finite and > 0, or >= 0 where zero switches a term off
        let pos = |v: f32| v.is_finite() && v > 0.0;
        let weight = |v: f32| v.is_finite() && v >= 0.0;
        let checks = [
            (pos(self.sigma), E::Sigma(self.sigma)),
            (pos(self.cutoff), E::Cutoff(self.cutoff)),
            (pos(self.tau), E::Tau(self.tau)),
            (
                pos(self.coverage_scale),
                E::CoverageScale(self.coverage_scale),
            ),
            (
                weight(self.collision_weight),
                E::CollisionWeight(self.collision_weight),
            ),
            (
                weight(self.stance_weight),
                E::StanceWeight(self.stance_weight),
            ),
            (
                weight(self.coverage_weight),
                E::CoverageWeight(self.coverage_weight),
            ),
            (
                (1..=MAX_SAMPLES_PER_LINK).contains(&self.samples_per_link),
                E::SamplesPerLink(self.samples_per_link),
            ),
        ];
        match checks.into_iter().find(|(ok, _)| !ok) {
            Some((_, e)) => Err(e),
            None => Ok(()),
        }
    }

    /// [`FitnessParams::check`] into the crate's [`Error`].
    pub fn validate(&self) -> Result<(), Error> {
        Ok(self.check()?)
    }
}

/// The most coverage samples a link may have.
pub const MAX_SAMPLES_PER_LINK: usize = 16;

/// A [`FitnessParams`] constant out of its range: the variant names the
/// constant and holds the value given.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FitnessParamsError {
    /// `sigma` is not finite and > 0.
    #[error("fitness sigma must be finite and > 0, got {0}")]
    Sigma(f32),
    /// `cutoff` (`K`) is not finite and > 0.
    #[error("fitness cutoff K must be finite and > 0, got {0}")]
    Cutoff(f32),
    /// `tau` is not finite and > 0.
    #[error("fitness tau must be finite and > 0, got {0}")]
    Tau(f32),
    /// `coverage_scale` is not finite and > 0.
    #[error("fitness coverage_scale must be finite and > 0, got {0}")]
    CoverageScale(f32),
    /// `collision_weight` is not finite and >= 0.
    #[error("fitness collision_weight must be finite and >= 0, got {0}")]
    CollisionWeight(f32),
    /// `stance_weight` is not finite and >= 0.
    #[error("fitness stance_weight must be finite and >= 0, got {0}")]
    StanceWeight(f32),
    /// `coverage_weight` is not finite and >= 0.
    #[error("fitness coverage_weight must be finite and >= 0, got {0}")]
    CoverageWeight(f32),
    /// `samples_per_link` is 0 or above [`MAX_SAMPLES_PER_LINK`].
    #[error("fitness samples_per_link must be 1..=16, got {0}")]
    SamplesPerLink(usize),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_constant_out_of_range_is_named() {
        let ok = FitnessParams::default();
        assert_eq!(ok.check(), Ok(()));
        assert_eq!(FitnessParams::paper_literal().check(), Ok(()));
        let with = |f: &dyn Fn(&mut FitnessParams)| {
            let mut p = ok;
            f(&mut p);
            p.check()
        };
        use FitnessParamsError as E;
        assert_eq!(with(&|p| p.sigma = 0.0), Err(E::Sigma(0.0)));
        assert_eq!(with(&|p| p.cutoff = -1.0), Err(E::Cutoff(-1.0)));
        assert_eq!(with(&|p| p.tau = f32::INFINITY), Err(E::Tau(f32::INFINITY)));
        assert_eq!(
            with(&|p| p.coverage_scale = 0.0),
            Err(E::CoverageScale(0.0))
        );
        assert_eq!(
            with(&|p| p.collision_weight = -0.5),
            Err(E::CollisionWeight(-0.5))
        );
        assert!(matches!(
            with(&|p| p.stance_weight = f32::NAN),
            Err(E::StanceWeight(v)) if v.is_nan()
        ));
        assert_eq!(
            with(&|p| p.coverage_weight = -1.0),
            Err(E::CoverageWeight(-1.0))
        );
        assert_eq!(with(&|p| p.samples_per_link = 0), Err(E::SamplesPerLink(0)));
        assert_eq!(
            with(&|p| p.samples_per_link = 17),
            Err(E::SamplesPerLink(17))
        );
        // zero switches a term off: allowed
        assert_eq!(with(&|p| p.coverage_weight = 0.0), Ok(()));
        assert!(matches!(
            with(&|p| p.sigma = -1.0).map_err(Error::from),
            Err(Error::Fitness(E::Sigma(_)))
        ));
    }
}
