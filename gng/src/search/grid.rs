//! A growing uniform grid for the nearest-node search, after Fišer, Faigl
//! & Kulich (2013), "Growing neural gas efficiently", Neurocomputing 104,
//! section 4: cubic cells over the bounding box of the nodes, about
//! `nodes_per_cell` nodes per cell, rebuilt finer as the network grows.
//!
//! Only the first `min(D, 3)` coordinates are gridded; distances use all
//! `D`, and the search bounds use the gridded ones only (a lower bound of
//! the full distance), so the result stays exact for any `D`. Cells on the
//! border of the grid also hold everything beyond it (positions are
//! clamped), so a node may wander off the box; when too many have, the grid
//! is rebuilt. Each cell keeps copies of its nodes' positions, so a search
//! reads contiguous memory.
//!
//! The search visits shells of cells of growing Chebyshev radius around the
//! signal's cell, skips cells whose box is farther than the current
//! second-best, and stops once the second-best is closer than any cell not
//! visited yet.

use super::{dist_sq, Nearest2};

const G: usize = 3;

#[derive(Debug, Clone, Copy)]
struct Entry<const D: usize> {
    pos: [f32; D],
    idx: u32,
}

#[derive(Debug, Clone, Copy)]
struct Loc {
    cell: u32,
    slot: u32,
    outside: bool,
}

/// The grid; see the module docs.
#[derive(Debug, Clone)]
pub(crate) struct Grid<const D: usize> {
    /// Number of gridded coordinates, `min(D, 3)`.
    g: usize,
    origin: [f32; G],
    cell: f32,
    inv: f32,
    dims: [usize; G],
    cells: Vec<Vec<Entry<D>>>,
    loc: Vec<Loc>,
    outside: usize,
    built_for: usize,
    nodes_per_cell: f32,
}

impl<const D: usize> Grid<D> {
    /// Builds a grid over the given node positions (`coords[j][i]`).
    pub fn build(coords: &[Vec<f32>; D], nodes_per_cell: f32) -> Self {
        let g = D.min(G);
        let n = coords.first().map_or(0, Vec::len);
        let mut lo = [0.0f32; G];
        let mut hi = [0.0f32; G];
        for j in 0..g {
            let (mut a, mut b) = (f32::INFINITY, f32::NEG_INFINITY);
            for &x in &coords[j] {
                a = a.min(x);
                b = b.max(x);
            }
            if n == 0 {
                (a, b) = (0.0, 0.0);
            }
            lo[j] = a;
            hi[j] = b;
        }
        let max_ext = (0..g).map(|j| hi[j] - lo[j]).fold(0.0f32, f32::max);
        let target = ((n as f32 / nodes_per_cell).ceil() as usize).max(1);
        let mut origin = [0.0f32; G];
        let mut dims = [1usize; G];
        let mut cell = 1.0f32;
        if max_ext > 0.0 && target > 1 {
            // Pad the box a little so nodes on its faces are inside.
            let pad = max_ext * 0.01;
            let mut ext = [0.0f32; G];
            let mut live = 0;
            let mut vol = 1.0f64;
            for j in 0..g {
                let e = hi[j] - lo[j];
                if e > max_ext * 1e-3 {
                    ext[j] = e + 2.0 * pad;
                    origin[j] = lo[j] - pad;
                    vol *= f64::from(ext[j]);
                    live += 1;
                } else {
                    origin[j] = lo[j] - pad;
                }
            }
            let mut s = (vol / target as f64).powf(1.0 / f64::from(live)) as f32;
            loop {
                let mut total = 1usize;
                for j in 0..g {
                    dims[j] = if ext[j] > 0.0 {
                        ((ext[j] / s).ceil() as usize).max(1)
                    } else {
                        1
                    };
                    total = total.saturating_mul(dims[j]);
                }
                if total <= 4 * target + 64 {
                    break;
                }
                s *= 1.25;
            }
            cell = s;
        } else {
            origin[..g].copy_from_slice(&lo[..g]);
        }
        let total: usize = dims.iter().product();
        let mut grid = Grid {
            g,
            origin,
            cell,
            inv: 1.0 / cell,
            dims,
            cells: vec![Vec::new(); total],
            loc: Vec::with_capacity(n),
            outside: 0,
            built_for: n.max(1),
            nodes_per_cell,
        };
        for i in 0..n {
            let p: [f32; D] = std::array::from_fn(|j| coords[j][i]);
            grid.add(i as u32, &p);
        }
        grid
    }

    /// Whether the grid no longer fits the network (grown, shrunk, or
    /// too many nodes off the box) and should be rebuilt.
    pub fn stale(&self, n: usize) -> bool {
        n > 2 * self.built_for || 4 * n < self.built_for || 4 * self.outside > n + 16
    }

    /// The density the grid was built with.
    pub fn nodes_per_cell(&self) -> f32 {
        self.nodes_per_cell
    }

    #[inline(always)]
    fn axis_cell(&self, j: usize, x: f32) -> (usize, bool) {
        let t = ((x - self.origin[j]) * self.inv).floor();
        let max = self.dims[j] - 1;
        if t < 0.0 {
            (0, true)
        } else if t > max as f32 {
            (max, true)
        } else {
            ((t as usize).min(max), false)
        }
    }

    #[inline(always)]
    fn cell_of(&self, p: &[f32; D]) -> (usize, [usize; G], bool) {
        let mut c = [0usize; G];
        let mut out = false;
        for j in 0..self.g {
            let (cj, o) = self.axis_cell(j, p[j]);
            c[j] = cj;
            out |= o;
        }
        (self.flat(&c), c, out)
    }

    #[inline(always)]
    fn flat(&self, c: &[usize; G]) -> usize {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    /// Registers node `i` (which must be `self.loc.len()`) at `p`.
    pub fn add(&mut self, i: u32, p: &[f32; D]) {
        debug_assert_eq!(i as usize, self.loc.len());
        let (cell, _, out) = self.cell_of(p);
        let slot = self.cells[cell].len() as u32;
        self.cells[cell].push(Entry { pos: *p, idx: i });
        self.loc.push(Loc {
            cell: cell as u32,
            slot,
            outside: out,
        });
        self.outside += usize::from(out);
    }

    fn detach(&mut self, i: u32) {
        let Loc { cell, slot, .. } = self.loc[i as usize];
        let list = &mut self.cells[cell as usize];
        list.swap_remove(slot as usize);
        if let Some(moved) = list.get(slot as usize) {
            self.loc[moved.idx as usize].slot = slot;
        }
    }

    /// Node `i` moved to `p`.
    #[inline]
    pub fn moved(&mut self, i: u32, p: &[f32; D]) {
        let (cell, _, out) = self.cell_of(p);
        let loc = self.loc[i as usize];
        if loc.outside != out {
            if out {
                self.outside += 1;
            } else {
                self.outside -= 1;
            }
        }
        if loc.cell as usize == cell {
            self.cells[cell][loc.slot as usize].pos = *p;
            self.loc[i as usize].outside = out;
            return;
        }
        self.detach(i);
        let slot = self.cells[cell].len() as u32;
        self.cells[cell].push(Entry { pos: *p, idx: i });
        self.loc[i as usize] = Loc {
            cell: cell as u32,
            slot,
            outside: out,
        };
    }

    /// Node `i` was removed and, if `moved_from` is set, the node with that
    /// index was renumbered to `i` (see `Graph::remove_isolated_node`).
    pub fn removed(&mut self, i: u32, moved_from: Option<u32>) {
        self.detach(i);
        if self.loc[i as usize].outside {
            self.outside -= 1;
        }
        self.loc.swap_remove(i as usize);
        if moved_from.is_some() {
            let Loc { cell, slot, .. } = self.loc[i as usize];
            self.cells[cell as usize][slot as usize].idx = i;
        }
    }

    /// Exact nearest and second-nearest node of `v`.
    pub fn nearest2(&self, v: &[f32; D], w: &[f32; D]) -> Nearest2 {
        let mut best = Nearest2::empty();
        let (_, c0, _) = self.cell_of(v);
        let slack = self.cell * 1e-3;
        let mut r = 0usize;
        loop {
            let mut lo = [0usize; G];
            let mut hi = [0usize; G];
            for j in 0..G {
                lo[j] = c0[j].saturating_sub(r);
                hi[j] = (c0[j] + r).min(self.dims[j] - 1);
            }
            for z in lo[2]..=hi[2] {
                let z_edge = z.abs_diff(c0[2]) == r;
                for y in lo[1]..=hi[1] {
                    if z_edge || y.abs_diff(c0[1]) == r {
                        for x in lo[0]..=hi[0] {
                            self.visit(&[x, y, z], v, w, slack, &mut best);
                        }
                    } else {
                        if c0[0] >= r {
                            self.visit(&[c0[0] - r, y, z], v, w, slack, &mut best);
                        }
                        if r > 0 && c0[0] + r < self.dims[0] {
                            self.visit(&[c0[0] + r, y, z], v, w, slack, &mut best);
                        }
                    }
                }
            }
            // Lower bound on the distance to any cell outside the visited box.
            let mut bound = f32::INFINITY;
            for j in 0..self.g {
                if lo[j] > 0 {
                    let face = self.origin[j] + lo[j] as f32 * self.cell;
                    let gap = (v[j] - face - slack).max(0.0) * w[j];
                    bound = bound.min(gap * gap);
                }
                if hi[j] + 1 < self.dims[j] {
                    let face = self.origin[j] + (hi[j] + 1) as f32 * self.cell;
                    let gap = (face - v[j] - slack).max(0.0) * w[j];
                    bound = bound.min(gap * gap);
                }
            }
            if bound == f32::INFINITY {
                return best; // every cell visited
            }
            if best.d2 < bound * (1.0 - 1e-5) {
                return best;
            }
            r += 1;
        }
    }

    #[inline(always)]
    fn visit(&self, c: &[usize; G], v: &[f32; D], w: &[f32; D], slack: f32, best: &mut Nearest2) {
        let list = &self.cells[self.flat(c)];
        if list.is_empty() {
            return;
        }
        if best.i2 != u32::MAX {
            // Skip the cell if its box is farther than the second-best.
            let mut lb = 0.0f32;
            for j in 0..self.g {
                let a = if c[j] == 0 {
                    f32::NEG_INFINITY
                } else {
                    self.origin[j] + c[j] as f32 * self.cell
                };
                let b = if c[j] + 1 == self.dims[j] {
                    f32::INFINITY
                } else {
                    self.origin[j] + (c[j] + 1) as f32 * self.cell
                };
                let gap = ((a - v[j]).max(v[j] - b) - slack).max(0.0) * w[j];
                lb += gap * gap;
            }
            if lb * (1.0 - 1e-5) > best.d2 {
                return;
            }
        }
        for e in list {
            best.offer_any(dist_sq(v, &e.pos, w), e.idx);
        }
    }
}
