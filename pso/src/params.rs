//! Solver parameters: a builder ([`PsoParams`]) validated once into a
//! [`Pso`](crate::Pso).

use crate::{Pso, PsoError};

/// How a particle that would leave the box is put back.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Boundary {
    /// Clamp the coordinate to the bound and zero that velocity component
    /// (the "absorbing wall" of Robinson & Rahmat-Samii 2004). The default.
    #[default]
    Clamp,
    /// Mirror the coordinate at the bound and reverse that velocity component
    /// ("reflecting wall", same source); anything still outside after one
    /// reflection is clamped.
    Reflect,
}

/// Which particles inform a particle's social term.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Topology {
    /// Every particle follows the best of the whole swarm ("gbest",
    /// Kennedy & Eberhart 1995). The default.
    #[default]
    Global,
    /// Particle `i` follows the best personal best among particles
    /// `i-k ..= i+k` (indices modulo the swarm size): the "lbest" ring of
    /// Kennedy & Mendes 2002. `k = 1` is the classic three-particle
    /// neighbourhood; `2k + 1 >= particles` is the same as [`Topology::Global`].
    Ring {
        /// Neighbours on each side, at least 1.
        k: usize,
    },
}

/// The largest step per iteration, per dimension.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum VelocityLimit {
    /// `|v_j| <= f * (upper_j - lower_j)`; the default is `f = 0.5`.
    Fraction(f64),
    /// `|v_j| <= limits[j]`, absolute values, one per dimension.
    PerDim(Vec<f64>),
}

impl Default for VelocityLimit {
    fn default() -> Self {
        Self::Fraction(0.5)
    }
}

impl From<f64> for VelocityLimit {
    fn from(fraction: f64) -> Self {
        Self::Fraction(fraction)
    }
}

impl From<Vec<f64>> for VelocityLimit {
    fn from(limits: Vec<f64>) -> Self {
        Self::PerDim(limits)
    }
}

/// Parameters of a particle swarm run. Build with the setters, then
/// [`PsoParams::build`] checks them once into a [`Pso`].
///
/// The velocity update (for particle `i`, dimension `j`, uniform
/// `r1, r2 ~ U[0, 1)` drawn afresh per particle and dimension) is the
/// inertia-weight form of Shi & Eberhart 1998:
///
/// `v <- w v + c1 r1 (pbest - x) + c2 r2 (lbest - x)`, then `|v| <= vmax`,
/// then `x <- x + v` and the [`Boundary`] rule.
///
/// The paper's eq. 20 is the special case `w = 1` ([`PsoParams::paper_eq20`],
/// ERRATA 12); eq. 21 is the position step.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PsoParams {
    pub(crate) particles: usize,
    pub(crate) iterations: usize,
    pub(crate) inertia: f64,
    pub(crate) c1: f64,
    pub(crate) c2: f64,
    pub(crate) velocity_limit: VelocityLimit,
    pub(crate) boundary: Boundary,
    pub(crate) topology: Topology,
    pub(crate) target_cost: Option<f64>,
    pub(crate) stall_iterations: Option<usize>,
}

impl Default for PsoParams {
    /// [`PsoParams::clerc_kennedy_2002`].
    fn default() -> Self {
        Self::clerc_kennedy_2002()
    }
}

impl PsoParams {
    /// The constriction coefficients of Clerc & Kennedy 2002 (`phi = 4.1`):
    /// `w = chi = 0.7298`, `c1 = c2 = chi * phi / 2 = 1.49618`; 40 particles,
    /// 1,000 iterations, velocity limit half the range, [`Boundary::Clamp`],
    /// [`Topology::Global`], no target cost, no stall criterion.
    #[must_use]
    pub fn clerc_kennedy_2002() -> Self {
        Self {
            particles: 40,
            iterations: 1000,
            inertia: 0.7298,
            c1: 1.49618,
            c2: 1.49618,
            velocity_limit: VelocityLimit::default(),
            boundary: Boundary::Clamp,
            topology: Topology::Global,
            target_cost: None,
            stall_iterations: None,
        }
    }

    /// The paper's eq. 20 read literally (ERRATA 12): no inertia weight
    /// (`w = 1`) with the acceleration constants of Kennedy & Eberhart 1995
    /// (`c1 = c2 = 2`). Without inertia the swarm only stays bounded through
    /// the velocity limit, which this preset keeps (half the range); it is
    /// offered for comparison, the default is [`PsoParams::clerc_kennedy_2002`].
    #[must_use]
    pub fn paper_eq20() -> Self {
        Self {
            inertia: 1.0,
            c1: 2.0,
            c2: 2.0,
            ..Self::clerc_kennedy_2002()
        }
    }

    /// Swarm size (at least 1).
    #[must_use]
    pub fn particles(mut self, n: usize) -> Self {
        self.particles = n;
        self
    }

    /// Velocity updates after the initial evaluation (0 evaluates the initial
    /// swarm only).
    #[must_use]
    pub fn iterations(mut self, n: usize) -> Self {
        self.iterations = n;
        self
    }

    /// Inertia weight `w` (finite, `>= 0`).
    #[must_use]
    pub fn inertia(mut self, w: f64) -> Self {
        self.inertia = w;
        self
    }

    /// Cognitive coefficient `c1` (finite, `>= 0`).
    #[must_use]
    pub fn c1(mut self, c1: f64) -> Self {
        self.c1 = c1;
        self
    }

    /// Social coefficient `c2` (finite, `>= 0`).
    #[must_use]
    pub fn c2(mut self, c2: f64) -> Self {
        self.c2 = c2;
        self
    }

    /// Velocity limit: a fraction of each dimension's range (`0.5`) or
    /// absolute per-dimension limits (`vec![..]`).
    #[must_use]
    pub fn velocity_limit(mut self, limit: impl Into<VelocityLimit>) -> Self {
        self.velocity_limit = limit.into();
        self
    }

    /// Boundary rule.
    #[must_use]
    pub fn boundary(mut self, boundary: Boundary) -> Self {
        self.boundary = boundary;
        self
    }

    /// Neighbourhood topology.
    #[must_use]
    pub fn topology(mut self, topology: Topology) -> Self {
        self.topology = topology;
        self
    }

    /// Stop as soon as the best cost is `<= target`.
    #[must_use]
    pub fn target_cost(mut self, target: f64) -> Self {
        self.target_cost = Some(target);
        self
    }

    /// Stop when the best cost has not decreased for `n` iterations.
    #[must_use]
    pub fn stall_iterations(mut self, n: usize) -> Self {
        self.stall_iterations = Some(n);
        self
    }

    /// Swarm size.
    #[must_use]
    pub fn get_particles(&self) -> usize {
        self.particles
    }

    /// Iteration budget.
    #[must_use]
    pub fn get_iterations(&self) -> usize {
        self.iterations
    }

    /// Checks every rule once; the returned solver never re-checks.
    ///
    /// # Errors
    /// [`PsoError::ZeroParticles`], [`PsoError::InvalidInertia`],
    /// [`PsoError::InvalidCoefficient`], [`PsoError::InvalidVelocityLimit`],
    /// [`PsoError::InvalidRingSize`], [`PsoError::InvalidTargetCost`],
    /// [`PsoError::ZeroStallIterations`]. The length of a per-dimension
    /// velocity limit is checked against the problem at run time
    /// ([`PsoError::VelocityLimitLength`]).
    pub fn build(self) -> Result<Pso, PsoError> {
        if self.particles == 0 {
            return Err(PsoError::ZeroParticles);
        }
        if !self.inertia.is_finite() || self.inertia < 0.0 {
            return Err(PsoError::InvalidInertia {
                value: self.inertia,
            });
        }
        for (name, value) in [("c1", self.c1), ("c2", self.c2)] {
            if !value.is_finite() || value < 0.0 {
                return Err(PsoError::InvalidCoefficient { name, value });
            }
        }
        match &self.velocity_limit {
            VelocityLimit::Fraction(f) => {
                if !f.is_finite() || *f <= 0.0 {
                    return Err(PsoError::InvalidVelocityLimit {
                        dim: None,
                        value: *f,
                    });
                }
            }
            VelocityLimit::PerDim(limits) => {
                if let Some((dim, &value)) = limits
                    .iter()
                    .enumerate()
                    .find(|(_, v)| !v.is_finite() || **v <= 0.0)
                {
                    return Err(PsoError::InvalidVelocityLimit {
                        dim: Some(dim),
                        value,
                    });
                }
            }
        }
        if let Topology::Ring { k: 0 } = self.topology {
            return Err(PsoError::InvalidRingSize);
        }
        if self.target_cost.is_some_and(f64::is_nan) {
            return Err(PsoError::InvalidTargetCost);
        }
        if self.stall_iterations == Some(0) {
            return Err(PsoError::ZeroStallIterations);
        }
        Ok(Pso { params: self })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_validate() {
        assert!(PsoParams::clerc_kennedy_2002().build().is_ok());
        assert!(PsoParams::paper_eq20().build().is_ok());
        assert_eq!(PsoParams::default(), PsoParams::clerc_kennedy_2002());
        let p = PsoParams::paper_eq20();
        assert_eq!((p.inertia, p.c1, p.c2), (1.0, 2.0, 2.0));
    }

    #[test]
    fn each_broken_rule_has_its_variant() {
        let base = PsoParams::default;
        assert_eq!(
            base().particles(0).build().unwrap_err(),
            PsoError::ZeroParticles
        );
        assert!(matches!(
            base().inertia(-0.1).build().unwrap_err(),
            PsoError::InvalidInertia { .. }
        ));
        assert!(matches!(
            base().inertia(f64::NAN).build().unwrap_err(),
            PsoError::InvalidInertia { .. }
        ));
        assert_eq!(
            base().c1(f64::INFINITY).build().unwrap_err(),
            PsoError::InvalidCoefficient {
                name: "c1",
                value: f64::INFINITY
            }
        );
        assert_eq!(
            base().c2(-1.0).build().unwrap_err(),
            PsoError::InvalidCoefficient {
                name: "c2",
                value: -1.0
            }
        );
        assert_eq!(
            base().velocity_limit(0.0).build().unwrap_err(),
            PsoError::InvalidVelocityLimit {
                dim: None,
                value: 0.0
            }
        );
        assert_eq!(
            base().velocity_limit(vec![1.0, -2.0]).build().unwrap_err(),
            PsoError::InvalidVelocityLimit {
                dim: Some(1),
                value: -2.0
            }
        );
        assert_eq!(
            base()
                .topology(Topology::Ring { k: 0 })
                .build()
                .unwrap_err(),
            PsoError::InvalidRingSize
        );
        assert_eq!(
            base().target_cost(f64::NAN).build().unwrap_err(),
            PsoError::InvalidTargetCost
        );
        assert_eq!(
            base().stall_iterations(0).build().unwrap_err(),
            PsoError::ZeroStallIterations
        );
    }
}
