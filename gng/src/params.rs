//! Parameters of the GNG family and their validation.
//!
//! One parameter struct covers the three variants; which one runs is a
//! matter of settings, not of types:
//!
//! | variant | source | `utility` | `metric` |
//! |---|---|---|---|
//! | GNG | Fritzke 1995 | `None` | `SquaredEuclidean` |
//! | GNG-U | Fritzke 1997 | `Some(..)`, `kappa = lambda` | `SquaredEuclidean` |
//! | GNG-U2 | Toda et al. 2016 | `Some(..)`, `kappa = 10` | `Euclidean` (+ `weights`) |
//!
//! **Rate convention.** Every decay in this crate is written as the fraction
//! *removed*, as the paper writes eqs. 9, 10 and 12 (`E <- E - alpha E`,
//! `E <- E - beta E`). Fritzke (1995) and Fišer et al. (2013) write the
//! fraction *kept* (`E <- alpha E`, `E <- d E`); their presets below are
//! converted (Fišer's `alpha = 0.95, beta = 0.9995` become `alpha = 0.05,
//! beta = 0.0005`).

use crate::GngError;

/// Which distance the error and utility accumulators add up.
///
/// The winner search is the same for both (it minimises the weighted
/// Euclidean distance, so squaring does not change the order).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Metric {
    /// `E_g1 += ||v - w_g1||^2` (Fritzke 1995, 1997; ERRATA 1, 5).
    SquaredEuclidean,
    /// `E_g1 += ||w * (v - h_g1)||` (Toda et al. 2016; ERRATA 7b).
    Euclidean,
}

/// How a node inserted between `q` and `f` gets its error (or utility),
/// always computed from the values of `q` and `f` *after* they were decreased
/// by `alpha` (paper eqs. 9-11).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Inherit {
    /// The new value of `q` (Fritzke 1995: "initialize the error variable of
    /// r with the new value of the error variable of q"; for the utility,
    /// Fritzke's simulator copies `U_q`, ERRATA 7).
    CopyQ,
    /// `(x_q + x_f) / 2` (Fišer et al. 2013 code, Toda et al. 2016).
    Mean,
    /// `factor * (x_q + x_f)`; the paper's literal eq. 11 is
    /// `ScaledSum(0.1)` (ERRATA 4).
    ScaledSum(f32),
}

/// When a node is inserted (ERRATA 3). Insertion is only ever attempted
/// every `lambda` signals and only while the network has fewer than
/// `max_nodes` nodes.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Insertion {
    /// Insert every `lambda` signals (Fritzke 1995).
    Periodic,
    /// Every `lambda` signals, insert only if the largest error `E_q`
    /// exceeds this threshold (the paper's literal step 8; with
    /// `lambda = 1` the threshold is checked after every signal).
    ErrorThreshold(f32),
}

/// The utility extension: GNG-U (Fritzke 1997) and GNG-U2 (Toda et al. 2016).
///
/// The utility of the winner grows by how much the error would grow without
/// it: `U_g1 += d(v, w_g2) - d(v, w_g1)` (ERRATA 5), with `d` the chosen
/// [`Metric`]. Every `kappa` signals the node `l` of least utility is removed
/// if `E_max > k * U_l` (ERRATA 6, 7c), unless that would leave fewer than
/// two nodes.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct UtilityParams {
    /// The removal constant `k` (> 0): a node goes when the largest error is
    /// more than `k` times its utility.
    pub k: f32,
    /// Signals between two utility checks (>= 1). GNG-U checks when it
    /// inserts (`kappa = lambda`), GNG-U2 every 10 signals.
    pub kappa: usize,
    /// Utility decay per signal, the fraction removed: `U <- U - chi U`
    /// (in `[0, 1]`). GNG-U uses `chi = beta`.
    pub chi: f32,
    /// How a new node's utility is set. `ScaledSum(0.0)` gives it none (then
    /// it is usually the next one removed).
    pub new_node_utility: Inherit,
}

/// How the nearest and second-nearest nodes are found. Every back end is
/// exact and breaks ties the same way (smaller distance, then smaller dense
/// node index), so all of them produce the identical graph for a seed.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Search {
    /// Scan all nodes (coordinates laid out per axis for SIMD).
    Linear,
    /// A uniform grid over (up to) the first three coordinates that grows
    /// with the network (Fišer, Faigl & Kulich 2013, "growing uniform
    /// grid").
    Grid {
        /// Target mean number of nodes per *occupied* grid cell (> 0); the
        /// grid is rebuilt finer when the network outgrows it.
        nodes_per_cell: f32,
    },
    /// Linear scan below `grid_from` nodes, grid from there on.
    Auto {
        /// Node count from which the grid is used.
        grid_from: usize,
        /// As in [`Search::Grid`].
        nodes_per_cell: f32,
    },
}

impl Search {
    /// The default: linear scan for small networks, grid from 96 nodes
    /// with about 5 nodes per occupied cell (the fastest settings measured
    /// on `bench/human20k.txt`, growth and tracking; see
    /// `benches/BENCHMARKS.md`).
    pub const AUTO: Search = Search::Auto {
        grid_from: 96,
        nodes_per_cell: 5.0,
    };
}

/// Parameters of a GNG, GNG-U or GNG-U2 network. Start from a preset and
/// change fields:
///
/// ```
/// let mut p = gng::GngParams::toda_2016();
/// p.max_nodes = 150;
/// let net = gng::Gng3::new(p).unwrap();
/// assert_eq!(net.node_count(), 0);
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct GngParams {
    /// Largest number of nodes (>= 2); no insertion beyond it.
    pub max_nodes: usize,
    /// Signals between two insertion attempts (>= 1).
    pub lambda: usize,
    /// The insertion rule (ERRATA 3).
    pub insertion: Insertion,
    /// Learning rate of the winner, eq. 5 (`eta_1`, Fritzke's `eps_b`), in `[0, 1]`.
    pub eps_b: f32,
    /// Learning rate of the winner's neighbours, eq. 6 (`eta_2`, `eps_n`), in `[0, 1]`.
    pub eps_n: f32,
    /// Edges older than this are removed (step 7; >= 1).
    pub age_max: u32,
    /// Fraction of `E_q` and `E_f` removed at an insertion, eqs. 9-10, in `[0, 1]`.
    pub alpha: f32,
    /// Fraction of every error removed after each signal, eq. 12, in `[0, 1]`.
    pub beta: f32,
    /// The new node's error (eq. 11, ERRATA 4).
    pub new_node_error: Inherit,
    /// What the error and utility accumulate (squared or plain distance).
    pub metric: Metric,
    /// Optional per-coordinate distance weights `w` (GNG-U2's
    /// `||w * (v - h)||`, ERRATA 7a); length `D`, each in `(0, 1e6]`.
    /// `None` means all ones (plain Euclidean distance).
    pub weights: Option<Vec<f32>>,
    /// The utility extension (GNG-U / GNG-U2), `None` for plain GNG.
    pub utility: Option<UtilityParams>,
    /// The nearest-node search back end (no effect on results).
    pub search: Search,
}

impl GngParams {
    /// Fritzke (1995), "A growing neural gas network learns topologies",
    /// NIPS 7: `lambda = 100, eps_b = 0.2, eps_n = 0.006, age_max = 50`,
    /// `alpha = 0.5`, `d = 0.995` (so `beta = 0.005`), the new node takes
    /// `E_q`. `max_nodes = 100` (the paper's figures stop near there).
    #[must_use]
    pub fn fritzke_1995() -> Self {
        GngParams {
            max_nodes: 100,
            lambda: 100,
            insertion: Insertion::Periodic,
            eps_b: 0.2,
            eps_n: 0.006,
            age_max: 50,
            alpha: 0.5,
            beta: 0.005,
            new_node_error: Inherit::CopyQ,
            metric: Metric::SquaredEuclidean,
            weights: None,
            utility: None,
            search: Search::AUTO,
        }
    }

    /// GNG-U, Fritzke (1997), "A self-organizing network that can follow
    /// non-stationary distributions", ICANN'97: GNG plus the utility
    /// criterion with `k = 3`, checked when inserting (`kappa = lambda`),
    /// utilities decaying like errors (`chi = beta`), new nodes copying
    /// `U_q`. The other values are the usual slow-adaptation GNG settings of
    /// Fritzke's simulator (`lambda = 100, eps_b = 0.05, eps_n = 0.0006,
    /// alpha = 0.5, beta = 0.0005, age_max = 88`); `max_nodes = 100`.
    #[must_use]
    pub fn fritzke_1997() -> Self {
        GngParams {
            max_nodes: 100,
            lambda: 100,
            insertion: Insertion::Periodic,
            eps_b: 0.05,
            eps_n: 0.0006,
            age_max: 88,
            alpha: 0.5,
            beta: 0.0005,
            new_node_error: Inherit::CopyQ,
            metric: Metric::SquaredEuclidean,
            weights: None,
            utility: Some(UtilityParams {
                k: 3.0,
                kappa: 100,
                chi: 0.0005,
                new_node_utility: Inherit::CopyQ,
            }),
            search: Search::AUTO,
        }
    }

    /// GNG-U2, Toda et al. (2016), "Real-time 3D point cloud segmentation
    /// using growing neural gas with utility" (ERRATA 7): Euclidean
    /// accumulation, `lambda = 300`, utility check every `kappa = 10`
    /// signals with `k = 1000`, `beta = chi = 0.005`, `alpha = 0.5`,
    /// `E_r = (E_q + E_f) / 2`, `eps_b = 0.08`, `eps_n = 0.008`,
    /// `age_max = 88`. The new node's utility is the mean of `U_q` and
    /// `U_f`. `max_nodes = 300` (not given there; the graphs of the posture
    /// paper have 100-300 nodes). Weights: none (set `weights` for e.g.
    /// position + colour).
    #[must_use]
    pub fn toda_2016() -> Self {
        GngParams {
            max_nodes: 300,
            lambda: 300,
            insertion: Insertion::Periodic,
            eps_b: 0.08,
            eps_n: 0.008,
            age_max: 88,
            alpha: 0.5,
            beta: 0.005,
            new_node_error: Inherit::Mean,
            metric: Metric::Euclidean,
            weights: None,
            utility: Some(UtilityParams {
                k: 1000.0,
                kappa: 10,
                chi: 0.005,
                new_node_utility: Inherit::Mean,
            }),
            search: Search::AUTO,
        }
    }

    /// The benchmark parameters of Fišer, Faigl & Kulich (2013), "Growing
    /// neural gas efficiently", Neurocomputing 104: `lambda = 200`,
    /// `eps_b = 0.05`, `eps_n = 0.0006`, `age_max = 200`, their
    /// `alpha = 0.95` and `beta = 0.9995` kept (so 0.05 and 0.0005 removed),
    /// `E_r = (E_q + E_f) / 2` as in their code; `max_nodes = 5000` (the
    /// largest size this crate's benchmark grows to).
    #[must_use]
    pub fn fiser_2013() -> Self {
        GngParams {
            max_nodes: 5000,
            lambda: 200,
            insertion: Insertion::Periodic,
            eps_b: 0.05,
            eps_n: 0.0006,
            age_max: 200,
            alpha: 0.05,
            beta: 0.0005,
            new_node_error: Inherit::Mean,
            metric: Metric::SquaredEuclidean,
            weights: None,
            utility: None,
            search: Search::AUTO,
        }
    }

    /// Checks every rule, returning the first broken one. `dim` is `D`.
    pub(crate) fn validate(&self, dim: usize) -> Result<(), GngError> {
        if dim == 0 {
            return Err(GngError::ZeroDimension);
        }
        if self.max_nodes < 2 {
            return Err(GngError::MaxNodesTooSmall {
                max_nodes: self.max_nodes,
            });
        }
        if self.max_nodes > MAX_NODES_LIMIT {
            return Err(GngError::MaxNodesTooLarge {
                max_nodes: self.max_nodes,
                limit: MAX_NODES_LIMIT,
            });
        }
        if self.lambda == 0 {
            return Err(GngError::ZeroLambda);
        }
        if self.age_max == 0 {
            return Err(GngError::ZeroAgeMax);
        }
        unit_rate("eps_b", self.eps_b)?;
        unit_rate("eps_n", self.eps_n)?;
        unit_rate("alpha", self.alpha)?;
        unit_rate("beta", self.beta)?;
        if let Insertion::ErrorThreshold(t) = self.insertion {
            if !(t.is_finite() && t >= 0.0) {
                return Err(GngError::InvalidInsertionThreshold { threshold: t });
            }
        }
        inherit_ok("new_node_error", self.new_node_error)?;
        if let Some(w) = &self.weights {
            if w.len() != dim {
                return Err(GngError::WeightLengthMismatch {
                    expected: dim,
                    found: w.len(),
                });
            }
            for (index, &value) in w.iter().enumerate() {
                if !(value > 0.0 && value <= WEIGHT_LIMIT) {
                    return Err(GngError::InvalidWeight { index, value });
                }
            }
        }
        if let Some(u) = &self.utility {
            if !(u.k.is_finite() && u.k > 0.0) {
                return Err(GngError::InvalidUtilityK { k: u.k });
            }
            if u.kappa == 0 {
                return Err(GngError::ZeroKappa);
            }
            unit_rate("chi", u.chi)?;
            inherit_ok("new_node_utility", u.new_node_utility)?;
        }
        match self.search {
            Search::Linear => {}
            Search::Grid { nodes_per_cell } | Search::Auto { nodes_per_cell, .. } => {
                if !(nodes_per_cell.is_finite() && nodes_per_cell > 0.0) {
                    return Err(GngError::InvalidGridDensity {
                        value: nodes_per_cell,
                    });
                }
            }
        }
        Ok(())
    }
}

/// Largest distance weight (keeps weighted squared distances finite).
const WEIGHT_LIMIT: f32 = 1e6;

/// Node indices are `u32`; keep well inside.
const MAX_NODES_LIMIT: usize = 1 << 30;

fn unit_rate(name: &'static str, value: f32) -> Result<(), GngError> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(GngError::RateOutOfRange {
            name,
            value,
            min: 0.0,
            max: 1.0,
        })
    }
}

fn inherit_ok(name: &'static str, rule: Inherit) -> Result<(), GngError> {
    match rule {
        Inherit::ScaledSum(factor) if !(factor.is_finite() && factor >= 0.0) => {
            Err(GngError::InvalidInheritFactor { name, factor })
        }
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid() {
        for p in [
            GngParams::fritzke_1995(),
            GngParams::fritzke_1997(),
            GngParams::toda_2016(),
            GngParams::fiser_2013(),
        ] {
            assert_eq!(p.validate(3), Ok(()));
        }
    }

    #[test]
    fn each_rule_has_its_error() {
        let base = GngParams::toda_2016();
        assert_eq!(base.validate(0), Err(GngError::ZeroDimension));
        let mut p = base.clone();
        p.max_nodes = 1;
        assert!(matches!(
            p.validate(3),
            Err(GngError::MaxNodesTooSmall { max_nodes: 1 })
        ));
        let mut p = base.clone();
        p.max_nodes = usize::MAX;
        assert!(matches!(
            p.validate(3),
            Err(GngError::MaxNodesTooLarge { .. })
        ));
        let mut p = base.clone();
        p.lambda = 0;
        assert_eq!(p.validate(3), Err(GngError::ZeroLambda));
        let mut p = base.clone();
        p.age_max = 0;
        assert_eq!(p.validate(3), Err(GngError::ZeroAgeMax));
        for (name, set) in [
            (
                "eps_b",
                (|p: &mut GngParams| p.eps_b = 1.5) as fn(&mut GngParams),
            ),
            ("eps_n", |p| p.eps_n = -0.1),
            ("alpha", |p| p.alpha = f32::NAN),
            ("beta", |p| p.beta = 2.0),
        ] {
            let mut p = base.clone();
            set(&mut p);
            assert!(
                matches!(p.validate(3), Err(GngError::RateOutOfRange { name: n, .. }) if n == name),
                "{name}"
            );
        }
        let mut p = base.clone();
        p.insertion = Insertion::ErrorThreshold(f32::INFINITY);
        assert!(matches!(
            p.validate(3),
            Err(GngError::InvalidInsertionThreshold { .. })
        ));
        let mut p = base.clone();
        p.new_node_error = Inherit::ScaledSum(-1.0);
        assert!(matches!(
            p.validate(3),
            Err(GngError::InvalidInheritFactor { .. })
        ));
        let mut p = base.clone();
        p.weights = Some(vec![1.0, 1.0]);
        assert_eq!(
            p.validate(3),
            Err(GngError::WeightLengthMismatch {
                expected: 3,
                found: 2
            })
        );
        let mut p = base.clone();
        p.weights = Some(vec![1.0, 0.0, 1.0]);
        assert!(matches!(
            p.validate(3),
            Err(GngError::InvalidWeight { index: 1, .. })
        ));
        let mut p = base.clone();
        p.utility.as_mut().unwrap().k = 0.0;
        assert!(matches!(
            p.validate(3),
            Err(GngError::InvalidUtilityK { .. })
        ));
        let mut p = base.clone();
        p.utility.as_mut().unwrap().kappa = 0;
        assert_eq!(p.validate(3), Err(GngError::ZeroKappa));
        let mut p = base.clone();
        p.utility.as_mut().unwrap().chi = 1.01;
        assert!(matches!(
            p.validate(3),
            Err(GngError::RateOutOfRange { name: "chi", .. })
        ));
        let mut p = base.clone();
        p.utility.as_mut().unwrap().new_node_utility = Inherit::ScaledSum(f32::NAN);
        assert!(matches!(
            p.validate(3),
            Err(GngError::InvalidInheritFactor {
                name: "new_node_utility",
                ..
            })
        ));
        let mut p = base;
        p.search = Search::Grid {
            nodes_per_cell: 0.0,
        };
        assert!(matches!(
            p.validate(3),
            Err(GngError::InvalidGridDensity { .. })
        ));
    }
}
