//! The learning step: GNG (Fritzke 1995) as the paper's steps 0-10 with
//! the corrections of ERRATA 1-4, the utility criterion of GNG-U (Fritzke
//! 1997, ERRATA 5-6) and the GNG-U2 changes (Toda et al. 2016, ERRATA 7).
//!
//! Lazy decay (Fišer, Faigl & Kulich 2013, section 5): instead of
//! multiplying every error by `1 - beta` after each signal (eq. 12), the
//! network keeps one global factor `s` and stores `E_i / s`; decaying all
//! nodes is `s *= 1 - beta`, adding `x` to a node is `stored += x / s`.
//! When `s` gets tiny the stored values are folded back (`stored *= s,
//! s = 1`). Utilities use their own factor (`chi`).

use crate::graph::{Graph, ADJ_INLINE};
use crate::params::{GngParams, Inherit, Insertion, Metric, Search};
use crate::search::{grid::Grid, linear::Soa, Nearest2};
use crate::{scan, GngError};

/// Coordinates beyond this magnitude are rejected, so that squared
/// distances stay finite in `f32`.
pub const COORD_LIMIT: f32 = 1e9;

/// Fold the lazy factor back into the stored values below this.
const RESCALE_BELOW: f64 = 1e-150;

/// A Growing Neural Gas over points in `R^D`: GNG, GNG-U or GNG-U2
/// depending on its [`GngParams`].
///
/// ```
/// use rand::SeedableRng;
/// let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
/// let mut net = gng::Gng2::new(gng::GngParams::fritzke_1995()).unwrap();
/// for k in 0..1000 {
///     let t = k as f32 * 0.01;
///     net.step(&[t.cos(), t.sin()], &mut rng).unwrap();
/// }
/// assert!(net.node_count() >= 2);
/// assert!(net.nodes().all(|n| n.degree() > 0));
/// ```
#[derive(Debug, Clone)]
pub struct Gng<const D: usize> {
    pub(crate) params: GngParams,
    pub(crate) weights: [f32; D],
    pub(crate) weighted: bool,
    pub(crate) graph: Graph<D>,
    pub(crate) index: Index<D>,
    pub(crate) err_scale: f64,
    pub(crate) util_scale: f64,
    /// `1 / err_scale` and `1 / util_scale`, kept alongside.
    err_inv: f64,
    util_inv: f64,
    err_keep: f64,
    util_keep: f64,
    /// `1 / err_keep`, `1 / util_keep`.
    err_grow: f64,
    util_grow: f64,
    since_insert: usize,
    since_check: usize,
    pub(crate) signals: u64,
    pub(crate) inserted: u64,
    pub(crate) removed: u64,
    scratch: Vec<u32>,
}

/// Eqs. 5-6: moves node `i` by `eps` of its distance to `v`, and tells the
/// search structure.
#[inline(always)]
fn move_node<const D: usize>(
    pos: &mut [[f32; D]],
    index: &mut Index<D>,
    i: u32,
    v: &[f32; D],
    eps: f32,
) {
    let p = &mut pos[i as usize];
    let mut step = 0.0f32;
    for j in 0..D {
        let d = eps * (v[j] - p[j]);
        p[j] += d;
        step = step.max(d.abs());
    }
    match index {
        Index::Linear(s) => s.moved(i, p),
        Index::Grid(g) => g.moved(i, p, step),
    }
}

/// The search structure in use, kept in step with the graph.
#[derive(Debug, Clone)]
pub(crate) enum Index<const D: usize> {
    Linear(Soa<D>),
    Grid(Box<Grid<D>>),
}

/// GNG over 2-D points.
pub type Gng2 = Gng<2>;
/// GNG over 3-D points.
pub type Gng3 = Gng<3>;

pub(crate) fn check_signal<const D: usize>(v: &[f32; D]) -> Result<(), GngError> {
    for (coord, &value) in v.iter().enumerate() {
        if !value.is_finite() {
            return Err(GngError::NonFiniteSignal { coord, value });
        }
        if value.abs() > COORD_LIMIT {
            return Err(GngError::CoordinateTooLarge {
                point: None,
                coord,
                value,
                limit: COORD_LIMIT,
            });
        }
    }
    Ok(())
}

pub(crate) fn check_points<const D: usize>(points: &[[f32; D]]) -> Result<(), GngError> {
    if points.is_empty() {
        return Err(GngError::EmptyPointSet);
    }
    // fast path: one vectorisable pass (NaN and infinities fail `<=` too)
    let ok = points
        .as_flattened()
        .iter()
        .fold(true, |ok, x| ok & (x.abs() <= COORD_LIMIT));
    if ok {
        return Ok(());
    }
    for (point, p) in points.iter().enumerate() {
        for (coord, &value) in p.iter().enumerate() {
            if !value.is_finite() {
                return Err(GngError::NonFinitePoint {
                    point,
                    coord,
                    value,
                });
            }
            if value.abs() > COORD_LIMIT {
                return Err(GngError::CoordinateTooLarge {
                    point: Some(point),
                    coord,
                    value,
                    limit: COORD_LIMIT,
                });
            }
        }
    }
    Ok(())
}

/// Applies an [`Inherit`] rule to the values of `q` and `f`.
pub(crate) fn inherit(rule: Inherit, q: f64, f: f64) -> f64 {
    match rule {
        Inherit::CopyQ => q,
        Inherit::Mean => (q + f) * 0.5,
        Inherit::ScaledSum(k) => f64::from(k) * (q + f),
    }
}

/// The accumulated quantity for a weighted squared distance (ERRATA 1, 7b).
#[inline(always)]
pub(crate) fn accumulate(metric: Metric, d_sq: f32) -> f64 {
    match metric {
        Metric::SquaredEuclidean => f64::from(d_sq),
        Metric::Euclidean => f64::from(d_sq).sqrt(),
    }
}

impl<const D: usize> Gng<D> {
    /// An empty network with validated parameters (`D = 0` is an error).
    pub fn new(params: GngParams) -> Result<Self, GngError> {
        params.validate(D)?;
        let weights: [f32; D] = match &params.weights {
            Some(w) => std::array::from_fn(|j| w[j]),
            None => [1.0; D],
        };
        let weighted = weights.iter().any(|&w| w != 1.0);
        let err_keep = 1.0 - f64::from(params.beta);
        let util_keep = 1.0 - params.utility.map_or(0.0, |u| f64::from(u.chi));
        Ok(Gng {
            params,
            weights,
            weighted,
            graph: Graph::new(),
            index: Index::Linear(Soa::build(&[])),
            err_scale: 1.0,
            util_scale: 1.0,
            err_inv: 1.0,
            util_inv: 1.0,
            err_keep,
            util_keep,
            err_grow: 1.0 / err_keep,
            util_grow: 1.0 / util_keep,
            since_insert: 0,
            since_check: 0,
            signals: 0,
            inserted: 0,
            removed: 0,
            scratch: Vec::new(),
        })
    }

    /// The parameters the network was built with.
    #[must_use]
    pub fn params(&self) -> &GngParams {
        &self.params
    }

    /// Learning signals processed so far (seeding signals not counted).
    #[must_use]
    pub fn signals(&self) -> u64 {
        self.signals
    }

    /// Nodes inserted so far (the two seed nodes not counted).
    #[must_use]
    pub fn inserted(&self) -> u64 {
        self.inserted
    }

    /// Nodes removed so far (isolated after edge ageing, or by utility).
    #[must_use]
    pub fn removed(&self) -> u64 {
        self.removed
    }

    /// Whether the grid search is in use right now.
    #[must_use]
    pub fn uses_grid(&self) -> bool {
        matches!(self.index, Index::Grid(_))
    }

    pub(crate) fn true_error(&self, i: u32) -> f64 {
        self.graph.error[i as usize] * self.err_scale
    }

    pub(crate) fn true_utility(&self, i: u32) -> f64 {
        self.graph.utility[i as usize] * self.util_scale
    }

    /// One signal. On an empty network the first two signals only seed the
    /// two initial nodes (step 0) and are not counted as learning signals;
    /// after that, steps 1-9 run. The step itself is deterministic; `rng`
    /// is taken so that every entry point has the same shape (and for
    /// variants that need randomness), [`Gng::train`] uses it to draw
    /// signals.
    pub fn step<R: rand::Rng + ?Sized>(
        &mut self,
        signal: &[f32; D],
        _rng: &mut R,
    ) -> Result<(), GngError> {
        check_signal(signal)?;
        if self.graph.len() < 2 {
            self.seed(signal);
        } else {
            self.learn(signal);
        }
        Ok(())
    }

    /// Step 0: adds a seed node at `p`, connecting it to the first one.
    pub(crate) fn seed(&mut self, p: &[f32; D]) {
        let i = self.add_node(p, 0.0, 0.0);
        if i == 1 {
            self.graph.add_edge(0, 1);
        }
        self.sync_search();
    }

    fn add_node(&mut self, p: &[f32; D], stored_err: f64, stored_util: f64) -> u32 {
        let i = self.graph.add_node(p, stored_err, stored_util);
        match &mut self.index {
            Index::Linear(s) => s.add(p),
            Index::Grid(g) => g.add(i, p),
        }
        i
    }

    fn remove_isolated(&mut self, i: u32) {
        let moved = self.graph.remove_isolated_node(i);
        match &mut self.index {
            Index::Linear(s) => s.removed(i),
            Index::Grid(g) => g.removed(i, moved),
        }
        self.removed += 1;
    }

    /// Keeps the search structure in line with the node count.
    pub(crate) fn sync_search(&mut self) {
        let n = self.graph.len();
        let want = match self.params.search {
            Search::Linear => None,
            Search::Grid { nodes_per_cell } => Some(nodes_per_cell),
            Search::Auto {
                grid_from,
                nodes_per_cell,
            } => {
                let on = if self.uses_grid() {
                    2 * n >= grid_from
                } else {
                    n >= grid_from
                };
                on.then_some(nodes_per_cell)
            }
        };
        let pos = &self.graph.pos;
        match (want, &self.index) {
            (None, Index::Grid(_)) => self.index = Index::Linear(Soa::build(pos)),
            (Some(npc), Index::Linear(_)) => {
                self.index = Index::Grid(Box::new(Grid::build(pos, npc)))
            }
            (Some(npc), Index::Grid(g)) if g.stale(n) || g.nodes_per_cell() != npc => {
                self.index = Index::Grid(Box::new(Grid::build(pos, npc)));
            }
            _ => {}
        }
    }

    #[inline]
    pub(crate) fn nearest2(&self, v: &[f32; D]) -> Nearest2 {
        match &self.index {
            Index::Grid(g) => g.nearest2(v, &self.weights, &self.graph.pos),
            Index::Linear(s) => s.nearest2(v, &self.weights, self.weighted),
        }
    }

    /// Steps 1-9 for one signal (the network has at least two nodes).
    pub(crate) fn learn(&mut self, v: &[f32; D]) {
        // Step 2, eqs. 1-2.
        let Nearest2 { i1, d1, i2, d2 } = self.nearest2(v);
        let (s1, s2) = (i1, i2);
        // Step 3, eq. 3: connect the winners, age 0.
        match self.graph.find_edge(s1, s2) {
            Some(e) => self.graph.edges[e as usize].age = 0,
            None => {
                self.graph.add_edge(s1, s2);
            }
        }
        // Step 4, eq. 4 as corrected (ERRATA 1); GNG-U utility (ERRATA 5).
        let metric = self.params.metric;
        let e1 = accumulate(metric, d1);
        self.graph.error[s1 as usize] += e1 * self.err_inv;
        if self.params.utility.is_some() {
            let e2 = accumulate(metric, d2);
            self.graph.utility[s1 as usize] += (e2 - e1) * self.util_inv;
        }
        // Step 5, eqs. 5-6, and step 6, eq. 7: move the winner and its
        // neighbours, age the winner's edges (ERRATA 2: g1, not s1).
        let (eps_b, eps_n) = (self.params.eps_b, self.params.eps_n);
        let age_max = self.params.age_max;
        move_node(&mut self.graph.pos, &mut self.index, s1, v, eps_b);
        let list = self.graph.adj[s1 as usize];
        let mut stale = false;
        for k in 0..list.len as usize {
            let a = if k < ADJ_INLINE {
                list.inline[k]
            } else {
                self.graph.adj_at(s1, k)
            };
            move_node(&mut self.graph.pos, &mut self.index, a.node, v, eps_n);
            let e = &mut self.graph.edges[a.edge as usize];
            e.age += 1;
            stale |= e.age > age_max;
        }
        // Step 7: drop edges older than age_max, then nodes left alone.
        if stale {
            self.prune_edges(s1);
        }
        self.signals += 1;
        // Step 8: insertion (ERRATA 3, 4).
        self.since_insert += 1;
        if self.since_insert >= self.params.lambda {
            self.since_insert = 0;
            self.insert();
        }
        // GNG-U / GNG-U2: utility removal (ERRATA 6, 7c).
        if let Some(u) = self.params.utility {
            self.since_check += 1;
            if self.since_check >= u.kappa {
                self.since_check = 0;
                self.utility_check(f64::from(u.k));
            }
        }
        // Step 9, eq. 12, lazily.
        self.decay();
    }

    fn prune_edges(&mut self, s1: u32) {
        let age_max = self.params.age_max;
        let mut lonely = std::mem::take(&mut self.scratch);
        lonely.clear();
        let mut k = 0;
        while k < self.graph.degree(s1) {
            let a = self.graph.adj_at(s1, k);
            if self.graph.edges[a.edge as usize].age > age_max {
                self.graph.remove_edge(a.edge);
                if self.graph.degree(a.node) == 0 {
                    lonely.push(a.node);
                }
                // the swap-removal put another entry at k
            } else {
                k += 1;
            }
        }
        if self.graph.degree(s1) == 0 {
            lonely.push(s1);
        }
        self.remove_lonely(&mut lonely);
        self.scratch = lonely;
    }

    /// Removes the given edgeless nodes, highest index first, so the
    /// renumbering is the same in every implementation.
    fn remove_lonely(&mut self, lonely: &mut [u32]) {
        lonely.sort_unstable_by(|a, b| b.cmp(a));
        for &i in lonely.iter() {
            self.remove_isolated(i);
        }
        if !lonely.is_empty() {
            self.sync_search();
        }
    }

    fn argmax_error(&self) -> u32 {
        scan::argmax(&self.graph.error) as u32
    }

    /// Step 8: a node between the largest-error node `q` and its
    /// largest-error neighbour `f` (eq. 8), errors cut by `alpha` (eqs.
    /// 9-10), the new error by rule (eq. 11, ERRATA 4).
    fn insert(&mut self) {
        if self.graph.len() >= self.params.max_nodes {
            return;
        }
        let q = self.argmax_error();
        if let Insertion::ErrorThreshold(t) = self.params.insertion {
            if self.true_error(q) <= f64::from(t) {
                return;
            }
        }
        let mut f = u32::MAX;
        let mut fe = f64::NEG_INFINITY;
        for a in self.graph.adj_iter(q) {
            let e = self.graph.error[a.node as usize];
            if e > fe || (e == fe && a.node < f) {
                fe = e;
                f = a.node;
            }
        }
        if f == u32::MAX {
            return; // cannot happen with the edge invariant; stay safe
        }
        let pq = self.graph.position(q);
        let pf = self.graph.position(f);
        let pr: [f32; D] = std::array::from_fn(|j| (pq[j] + pf[j]) * 0.5);
        let keep = 1.0 - f64::from(self.params.alpha);
        let eq = self.graph.error[q as usize] * keep;
        let ef = self.graph.error[f as usize] * keep;
        self.graph.error[q as usize] = eq;
        self.graph.error[f as usize] = ef;
        let er = inherit(self.params.new_node_error, eq, ef);
        let ur = match self.params.utility {
            Some(u) => inherit(
                u.new_node_utility,
                self.graph.utility[q as usize],
                self.graph.utility[f as usize],
            ),
            None => 0.0,
        };
        let r = self.add_node(&pr, er, ur);
        if let Some(e) = self.graph.find_edge(q, f) {
            self.graph.remove_edge(e);
        }
        self.graph.add_edge(q, r);
        self.graph.add_edge(f, r);
        self.inserted += 1;
        self.sync_search();
    }

    /// Removes the least-useful node `l` if `E_max > k U_l` (ERRATA 6),
    /// unless fewer than two nodes would be left.
    fn utility_check(&mut self, k: f64) {
        let n = self.graph.len();
        if n <= 2 {
            return;
        }
        let e_max = scan::max(&self.graph.error) * self.err_scale;
        let u_l = scan::min(&self.graph.utility) * self.util_scale;
        if e_max <= k * u_l {
            return;
        }
        let l = scan::argmin(&self.graph.utility);
        let l = l as u32;
        let alone = self
            .graph
            .adj_iter(l)
            .filter(|a| self.graph.degree(a.node) == 1)
            .count();
        if n - 1 - alone < 2 {
            return;
        }
        let mut lonely = std::mem::take(&mut self.scratch);
        lonely.clear();
        while self.graph.degree(l) > 0 {
            let a = self.graph.adj_at(l, self.graph.degree(l) - 1);
            self.graph.remove_edge(a.edge);
            if self.graph.degree(a.node) == 0 {
                lonely.push(a.node);
            }
        }
        lonely.push(l);
        self.remove_lonely(&mut lonely);
        self.scratch = lonely;
    }

    fn decay(&mut self) {
        self.err_scale *= self.err_keep;
        if self.err_scale < RESCALE_BELOW {
            let s = self.err_scale;
            self.graph.error.iter_mut().for_each(|e| *e *= s);
            self.err_scale = 1.0;
            self.err_inv = 1.0;
        } else {
            self.err_inv *= self.err_grow;
        }
        if self.params.utility.is_some() {
            self.util_scale *= self.util_keep;
            if self.util_scale < RESCALE_BELOW {
                let s = self.util_scale;
                self.graph.utility.iter_mut().for_each(|u| *u *= s);
                self.util_scale = 1.0;
                self.util_inv = 1.0;
            } else {
                self.util_inv *= self.util_grow;
            }
        }
    }
}
