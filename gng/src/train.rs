//! Training on a point set (signals drawn uniformly from it, the paper's
//! `p(v)` of step 1), stopping rules, and the quantisation error.

use crate::gng::{check_points, Gng};
use crate::GngError;

/// When [`Gng::train`] stops.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Stop {
    /// After this many learning signals (0 is allowed: it only seeds an
    /// empty network).
    Signals(usize),
    /// Once the network has at least this many nodes (at most
    /// `max_nodes`). Gives up, with `reached == false`, after
    /// `NODES_SIGNAL_BUDGET * n * lambda` signals (the node count may never
    /// get there with a threshold insertion rule or utility removals).
    Nodes(usize),
    /// Once the quantisation error on the training points is at most
    /// `target`, or after `max_signals` signals. The error is measured every
    /// `max(points.len(), lambda)` signals (so measuring costs no more than
    /// training) and once at the end.
    QuantisationError {
        /// The target mean squared distance.
        target: f32,
        /// The signal budget.
        max_signals: usize,
    },
}

/// How many `n * lambda` signals [`Stop::Nodes`] may spend.
pub const NODES_SIGNAL_BUDGET: usize = 16;

/// What a call to [`Gng::train`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub struct TrainSummary {
    /// Learning signals processed in this call.
    pub signals: usize,
    /// Node count at the end.
    pub nodes: usize,
    /// Nodes inserted in this call.
    pub inserted: u64,
    /// Nodes removed in this call.
    pub removed: u64,
    /// Whether the stopping rule was met (always `true` for `Signals`).
    pub reached: bool,
    /// The last measured quantisation error (only for
    /// `Stop::QuantisationError`).
    pub quantisation_error: Option<f32>,
}

impl<const D: usize> Gng<D> {
    /// Trains on `points`, drawing each signal uniformly at random from
    /// them, until `stop`. An empty network is first seeded with two
    /// distinct random points (step 0; the same point twice if there is only
    /// one). The network is kept between calls: for tracking, call again
    /// with the next frame's points.
    pub fn train<R: rand::Rng + ?Sized>(
        &mut self,
        points: &[[f32; D]],
        stop: Stop,
        rng: &mut R,
    ) -> Result<TrainSummary, GngError> {
        check_points(points)?;
        match stop {
            Stop::Nodes(n) if n > self.params.max_nodes => {
                return Err(GngError::StopAboveMaxNodes {
                    nodes: n,
                    max_nodes: self.params.max_nodes,
                })
            }
            Stop::QuantisationError { target, .. } if !(target.is_finite() && target >= 0.0) => {
                return Err(GngError::InvalidQuantisationTarget { target })
            }
            _ => {}
        }
        let len = points.len();
        if self.graph.len() == 0 {
            let a = rng.random_range(0..len);
            let b = if len > 1 {
                let b = rng.random_range(0..len - 1);
                b + usize::from(b >= a)
            } else {
                a
            };
            self.seed(&points[a]);
            self.seed(&points[b]);
        } else if self.graph.len() == 1 {
            let a = rng.random_range(0..len);
            self.seed(&points[a]);
        }
        // Frames move: refit the grid if the nodes have left it.
        self.sync_search();
        let (ins0, rem0) = (self.inserted, self.removed);
        let mut signals = 0usize;
        let mut reached = true;
        let mut qe = None;
        match stop {
            Stop::Signals(n) => {
                self.learn_sampled(points, n, rng);
                signals = n;
            }
            Stop::Nodes(n) => {
                let budget = NODES_SIGNAL_BUDGET
                    .saturating_mul(n)
                    .saturating_mul(self.params.lambda);
                while self.graph.len() < n {
                    if signals >= budget {
                        reached = false;
                        break;
                    }
                    let i = rng.random_range(0..len);
                    self.learn(&points[i]);
                    signals += 1;
                }
            }
            Stop::QuantisationError {
                target,
                max_signals,
            } => {
                let every = len.max(self.params.lambda);
                let mut e = self.quantisation_error(points)?;
                while e > target && signals < max_signals {
                    let chunk = every.min(max_signals - signals);
                    self.learn_sampled(points, chunk, rng);
                    signals += chunk;
                    e = self.quantisation_error(points)?;
                }
                reached = e <= target;
                qe = Some(e);
            }
        }
        Ok(TrainSummary {
            signals,
            nodes: self.graph.len(),
            inserted: self.inserted - ins0,
            removed: self.removed - rem0,
            reached,
            quantisation_error: qe,
        })
    }

    /// `n` learning steps on signals drawn uniformly from `points`. The next
    /// signal is drawn and loaded one step ahead, so its (cache-missing)
    /// load overlaps the current step; the RNG is used exactly as by a
    /// plain loop.
    fn learn_sampled<R: rand::Rng + ?Sized>(&mut self, points: &[[f32; D]], n: usize, rng: &mut R) {
        if n == 0 {
            return;
        }
        let len = points.len();
        let mut next = points[rng.random_range(0..len)];
        for k in 1..=n {
            let v = next;
            if k < n {
                next = points[rng.random_range(0..len)];
            }
            self.learn(&v);
        }
    }

    /// Mean over `points` of the squared (weighted) distance to the nearest
    /// node: the quantisation error the benchmark reports. The nearest
    /// nodes come from [`Gng::nearest_nodes`]'s choice of structure (a k-d
    /// tree for many points); the value is the same bit for bit whichever
    /// answers.
    pub fn quantisation_error(&self, points: &[[f32; D]]) -> Result<f32, GngError> {
        check_points(points)?;
        let mut sum = 0.0f64;
        self.for_each_nearest(points, crate::Lookup::Auto, |_, d| sum += f64::from(d))?;
        Ok((sum / points.len() as f64) as f32)
    }
}
