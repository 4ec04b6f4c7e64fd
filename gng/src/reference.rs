//! A plain reference implementation: the same algorithm as [`Gng`] written
//! as directly as the paper states it (section 3.1, steps 0-10 with ERRATA
//! 1-7), with a linear nearest-node scan, an edge list scanned for
//! neighbours, and eager error decay (every error multiplied by
//! `1 - beta` after every signal, eq. 12).
//!
//! It exists as the oracle for the tests (the fast engine must produce the
//! same graph for a seed, with errors equal within float tolerance) and as
//! the benchmark's naive baseline. It consumes the RNG exactly like
//! [`Gng`], numbers nodes the same way (removal moves the last node into
//! the hole, several removals highest index first) and breaks ties the same
//! way (smaller distance or larger error, then smaller index).
//!
//! Lazy and eager decay round differently, so two errors that are equal
//! in exact arithmetic (e.g. copies of `E_q` decayed in another order, or
//! nodes that never move) may compare the other way here; on generic
//! inputs the two implementations give the same graph.
//!
//! [`Gng`]: crate::Gng

use crate::gng::{accumulate, check_points, check_signal, inherit};
use crate::params::{GngParams, Insertion};
use crate::search::{dist_sq, Nearest2};
use crate::train::NODES_SIGNAL_BUDGET;
use crate::{GngError, Stop};

/// A node of the reference network.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefNode<const D: usize> {
    /// Reference vector.
    pub position: [f32; D],
    /// Accumulated error (eagerly decayed).
    pub error: f64,
    /// Utility (eagerly decayed).
    pub utility: f64,
}

/// An edge of the reference network (indices into `nodes`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RefEdge {
    /// One end.
    pub a: usize,
    /// The other end.
    pub b: usize,
    /// Age.
    pub age: u32,
}

/// The reference GNG / GNG-U / GNG-U2; see the module docs.
#[derive(Debug, Clone)]
pub struct ReferenceGng<const D: usize> {
    params: GngParams,
    weights: [f32; D],
    /// The nodes, in the same order as the fast engine's dense order.
    pub nodes: Vec<RefNode<D>>,
    /// The edges, in no particular order.
    pub edges: Vec<RefEdge>,
    since_insert: usize,
    since_check: usize,
    signals: u64,
}

impl<const D: usize> ReferenceGng<D> {
    /// An empty network (same validation as [`crate::Gng::new`]).
    pub fn new(params: GngParams) -> Result<Self, GngError> {
        params.validate(D)?;
        let weights = match &params.weights {
            Some(w) => std::array::from_fn(|j| w[j]),
            None => [1.0; D],
        };
        Ok(ReferenceGng {
            params,
            weights,
            nodes: Vec::new(),
            edges: Vec::new(),
            since_insert: 0,
            since_check: 0,
            signals: 0,
        })
    }

    /// Learning signals processed.
    #[must_use]
    pub fn signals(&self) -> u64 {
        self.signals
    }

    /// One signal; seeds an empty network like [`crate::Gng::step`].
    pub fn step<R: rand::Rng + ?Sized>(
        &mut self,
        signal: &[f32; D],
        _rng: &mut R,
    ) -> Result<(), GngError> {
        check_signal(signal)?;
        if self.nodes.len() < 2 {
            self.seed(signal);
        } else {
            self.learn(signal);
        }
        Ok(())
    }

    fn seed(&mut self, p: &[f32; D]) {
        self.nodes.push(RefNode {
            position: *p,
            error: 0.0,
            utility: 0.0,
        });
        if self.nodes.len() == 2 {
            self.edges.push(RefEdge { a: 0, b: 1, age: 0 });
        }
    }

    /// Trains like [`crate::Gng::train`] (same RNG use, same stopping
    /// rules); returns the number of learning signals.
    pub fn train<R: rand::Rng + ?Sized>(
        &mut self,
        points: &[[f32; D]],
        stop: Stop,
        rng: &mut R,
    ) -> Result<usize, GngError> {
        check_points(points)?;
        let len = points.len();
        if self.nodes.is_empty() {
            let a = rng.random_range(0..len);
            let b = if len > 1 {
                let b = rng.random_range(0..len - 1);
                b + usize::from(b >= a)
            } else {
                a
            };
            self.seed(&points[a]);
            self.seed(&points[b]);
        } else if self.nodes.len() == 1 {
            let a = rng.random_range(0..len);
            self.seed(&points[a]);
        }
        let mut signals = 0usize;
        match stop {
            Stop::Signals(n) => {
                for _ in 0..n {
                    let i = rng.random_range(0..len);
                    self.learn(&points[i]);
                }
                signals = n;
            }
            Stop::Nodes(n) => {
                let budget = NODES_SIGNAL_BUDGET
                    .saturating_mul(n)
                    .saturating_mul(self.params.lambda);
                while self.nodes.len() < n && signals < budget {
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
                while self.quantisation_error(points)? > target && signals < max_signals {
                    let chunk = every.min(max_signals - signals);
                    for _ in 0..chunk {
                        let i = rng.random_range(0..len);
                        self.learn(&points[i]);
                    }
                    signals += chunk;
                }
            }
        }
        Ok(signals)
    }

    /// Mean squared (weighted) distance of the points to their nearest node.
    pub fn quantisation_error(&self, points: &[[f32; D]]) -> Result<f32, GngError> {
        check_points(points)?;
        if self.nodes.is_empty() {
            return Err(GngError::EmptyNetwork);
        }
        let sum: f64 = points.iter().map(|p| f64::from(self.nearest2(p).d1)).sum();
        Ok((sum / points.len() as f64) as f32)
    }

    fn nearest2(&self, v: &[f32; D]) -> Nearest2 {
        let mut best = Nearest2::empty();
        for (i, n) in self.nodes.iter().enumerate() {
            best.offer_in_order(dist_sq(v, &n.position, &self.weights), i as u32);
        }
        best
    }

    fn find_edge(&self, a: usize, b: usize) -> Option<usize> {
        self.edges
            .iter()
            .position(|e| (e.a == a && e.b == b) || (e.a == b && e.b == a))
    }

    fn degree(&self, i: usize) -> usize {
        self.edges.iter().filter(|e| e.a == i || e.b == i).count()
    }

    fn move_towards(&mut self, i: usize, v: &[f32; D], eps: f32) {
        let p = &mut self.nodes[i].position;
        for j in 0..D {
            let d = eps * (v[j] - p[j]);
            p[j] += d;
        }
    }

    fn learn(&mut self, v: &[f32; D]) {
        // Step 2.
        let Nearest2 { i1, d1, i2, d2 } = self.nearest2(v);
        let (s1, s2) = (i1 as usize, i2 as usize);
        // Step 3.
        match self.find_edge(s1, s2) {
            Some(e) => self.edges[e].age = 0,
            None => self.edges.push(RefEdge {
                a: s1,
                b: s2,
                age: 0,
            }),
        }
        // Step 4 (+ utility).
        let metric = self.params.metric;
        let e1 = accumulate(metric, d1);
        self.nodes[s1].error += e1;
        if self.params.utility.is_some() {
            self.nodes[s1].utility += accumulate(metric, d2) - e1;
        }
        // Step 5.
        self.move_towards(s1, v, self.params.eps_b);
        let neighbours: Vec<usize> = self
            .edges
            .iter()
            .filter_map(|e| {
                if e.a == s1 {
                    Some(e.b)
                } else if e.b == s1 {
                    Some(e.a)
                } else {
                    None
                }
            })
            .collect();
        for &nb in &neighbours {
            self.move_towards(nb, v, self.params.eps_n);
        }
        // Steps 6-7.
        for e in &mut self.edges {
            if e.a == s1 || e.b == s1 {
                e.age += 1;
            }
        }
        let age_max = self.params.age_max;
        self.edges.retain(|e| e.age <= age_max);
        let mut lonely: Vec<usize> = neighbours
            .iter()
            .copied()
            .chain(std::iter::once(s1))
            .filter(|&i| self.degree(i) == 0)
            .collect();
        self.remove_nodes(&mut lonely);
        self.signals += 1;
        // Step 8.
        self.since_insert += 1;
        if self.since_insert >= self.params.lambda {
            self.since_insert = 0;
            self.insert();
        }
        // Utility criterion.
        if let Some(u) = self.params.utility {
            self.since_check += 1;
            if self.since_check >= u.kappa {
                self.since_check = 0;
                self.utility_check(f64::from(u.k));
            }
        }
        // Step 9, eq. 12.
        let keep = 1.0 - f64::from(self.params.beta);
        let ukeep = 1.0 - self.params.utility.map_or(0.0, |u| f64::from(u.chi));
        for n in &mut self.nodes {
            n.error *= keep;
            if self.params.utility.is_some() {
                n.utility *= ukeep;
            }
        }
    }

    /// Removes edgeless nodes, highest index first, each replaced by the
    /// last node.
    fn remove_nodes(&mut self, idx: &mut [usize]) {
        idx.sort_unstable_by(|a, b| b.cmp(a));
        for &i in idx.iter() {
            let last = self.nodes.len() - 1;
            self.nodes.swap_remove(i);
            for e in &mut self.edges {
                if e.a == last {
                    e.a = i;
                }
                if e.b == last {
                    e.b = i;
                }
            }
        }
    }

    fn argmax_error(&self) -> usize {
        let mut best = 0;
        for (i, n) in self.nodes.iter().enumerate() {
            if n.error > self.nodes[best].error {
                best = i;
            }
        }
        best
    }

    fn insert(&mut self) {
        if self.nodes.len() >= self.params.max_nodes {
            return;
        }
        let q = self.argmax_error();
        if let Insertion::ErrorThreshold(t) = self.params.insertion {
            if self.nodes[q].error <= f64::from(t) {
                return;
            }
        }
        let mut f: Option<usize> = None;
        for e in &self.edges {
            let other = if e.a == q {
                e.b
            } else if e.b == q {
                e.a
            } else {
                continue;
            };
            f = match f {
                Some(cur)
                    if self.nodes[cur].error > self.nodes[other].error
                        || (self.nodes[cur].error == self.nodes[other].error && cur < other) =>
                {
                    Some(cur)
                }
                _ => Some(other),
            };
        }
        let Some(f) = f else { return };
        let (pq, pf) = (self.nodes[q].position, self.nodes[f].position);
        let keep = 1.0 - f64::from(self.params.alpha);
        self.nodes[q].error *= keep;
        self.nodes[f].error *= keep;
        let (eq, ef) = (self.nodes[q].error, self.nodes[f].error);
        let utility = match self.params.utility {
            Some(u) => inherit(
                u.new_node_utility,
                self.nodes[q].utility,
                self.nodes[f].utility,
            ),
            None => 0.0,
        };
        self.nodes.push(RefNode {
            position: std::array::from_fn(|j| (pq[j] + pf[j]) * 0.5),
            error: inherit(self.params.new_node_error, eq, ef),
            utility,
        });
        let r = self.nodes.len() - 1;
        if let Some(e) = self.find_edge(q, f) {
            self.edges.swap_remove(e);
        }
        self.edges.push(RefEdge { a: q, b: r, age: 0 });
        self.edges.push(RefEdge { a: f, b: r, age: 0 });
    }

    fn utility_check(&mut self, k: f64) {
        let n = self.nodes.len();
        if n <= 2 {
            return;
        }
        let mut l = 0;
        for (i, node) in self.nodes.iter().enumerate() {
            if node.utility < self.nodes[l].utility {
                l = i;
            }
        }
        let e_max = self.nodes[self.argmax_error()].error;
        if e_max <= k * self.nodes[l].utility {
            return;
        }
        let neighbours: Vec<usize> = self
            .edges
            .iter()
            .filter_map(|e| {
                if e.a == l {
                    Some(e.b)
                } else if e.b == l {
                    Some(e.a)
                } else {
                    None
                }
            })
            .collect();
        let alone = neighbours.iter().filter(|&&x| self.degree(x) == 1).count();
        if n - 1 - alone < 2 {
            return;
        }
        self.edges.retain(|e| e.a != l && e.b != l);
        let mut gone: Vec<usize> = neighbours
            .into_iter()
            .filter(|&x| self.degree(x) == 0)
            .chain(std::iter::once(l))
            .collect();
        self.remove_nodes(&mut gone);
    }
}
