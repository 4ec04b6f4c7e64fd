//! A growing uniform grid for the nearest-node search, after Fišer, Faigl
//! & Kulich (2013), "Growing neural gas efficiently", Neurocomputing 104,
//! section 4: cubic cells over the bounding box of the nodes, rebuilt finer
//! as the network grows.
//!
//! Sizing: the cell edge is chosen so that the *occupied* cells hold about
//! `nodes_per_cell` nodes on average (first from the box volume, then
//! refined by counting occupied cells, since GNG nodes of a depth image lie
//! on a surface and leave most of the box empty).
//!
//! Only the first `min(D, 3)` coordinates are gridded; distances use all
//! `D`, and the search bounds use the gridded ones only (a lower bound of
//! the full distance), so the result stays exact for any `D`. Cells on the
//! border of the grid also hold everything beyond it (positions are
//! clamped), so a node may wander off the box; when too many have, the grid
//! is rebuilt.
//!
//! Layout: per cell a count, and the first `K` node indices inline in one
//! flat array (one 16-byte run per cell); further entries spill into a
//! per-cell vector. Positions are read from the network's own array.
//!
//! Lazy binning: a node is re-binned only once it has drifted (summed
//! L-infinity steps) more than `DRIFT` cell edges since it was last binned,
//! and every search bound is widened by that much, so the result stays
//! exact while the many tiny moves of the winner's neighbours (eq. 6) cost
//! nothing here.
//!
//! The search visits the signal's cell, then its 26 (or 8, or 2)
//! neighbours, skipping each whose box is farther than the current
//! second-best, then wider shells while any unvisited cell could still
//! hold something closer.

mod query;
#[cfg(test)]
mod tests;

const G: usize = 3;

/// Flag bit of `Grid::home`: the node lies off the grid's box.
const OUTSIDE: u32 = 1 << 31;

/// `min` without NaN handling (no NaN reaches the search).
#[inline(always)]
fn fmin(a: f32, b: f32) -> f32 {
    if b < a {
        b
    } else {
        a
    }
}

/// How far (in cell edges) a node may drift before it is re-binned.
const DRIFT: f32 = 0.06;

/// Relative safety margin on every search bound (positions are binned
/// with rounding).
const MARGIN: f32 = 1.0 - 1e-5;

/// The 26 neighbour offsets: 6 faces, 12 edges, 8 corners.
const NEIGHBOURS: [(isize, isize, isize); 26] = {
    let mut out = [(0isize, 0isize, 0isize); 26];
    let mut k = 0;
    let mut nonzero = 1;
    while nonzero <= 3 {
        let mut z = -1isize;
        while z <= 1 {
            let mut y = -1isize;
            while y <= 1 {
                let mut x = -1isize;
                while x <= 1 {
                    let nz = (x != 0) as usize + (y != 0) as usize + (z != 0) as usize;
                    if nz == nonzero {
                        out[k] = (x, y, z);
                        k += 1;
                    }
                    x += 1;
                }
                y += 1;
            }
            z += 1;
        }
        nonzero += 1;
    }
    out
};

/// For each neighbour, which of `[lo_x, hi_x, lo_y, hi_y, lo_z, hi_z, 0]`
/// add up to its gap.
const NEIGHBOUR_GAPS: [[u8; 3]; 26] = {
    let mut out = [[6u8; 3]; 26];
    let mut k = 0;
    while k < 26 {
        let (x, y, z) = NEIGHBOURS[k];
        let o = [x, y, z];
        let mut j = 0;
        while j < 3 {
            out[k][j] = match o[j] {
                0 => 6,
                -1 => 2 * j as u8,
                _ => 2 * j as u8 + 1,
            };
            j += 1;
        }
        k += 1;
    }
    out
};

/// The grid; see the module docs.
#[derive(Debug, Clone)]
pub(crate) struct Grid<const D: usize> {
    /// Number of gridded coordinates, `min(D, 3)`.
    g: usize,
    origin: [f32; G],
    cell: f32,
    inv: f32,
    dims: [usize; G],
    /// `dims - 1`, as `i32`.
    max: [i32; G],
    stride: [usize; G],
    /// Flat index offsets of the 26 neighbours (see [`NEIGHBOURS`]).
    nb_off: [isize; 26],
    count: Vec<u32>,
    inline: Vec<u32>,
    spill: Vec<Vec<u32>>,
    /// Per node: how far it moved since it was binned.
    drift: Vec<f32>,
    /// `DRIFT` times the cell edge.
    max_drift: f32,
    /// Per node: its cell, with [`OUTSIDE`] set if it lies off the box.
    home: Vec<u32>,
    outside: usize,
    built_for: usize,
    nodes_per_cell: f32,
}

impl<const D: usize> Grid<D> {
    /// Node indices kept inline per cell.
    const K: usize = 4;

    /// Builds a grid over the given node positions.
    pub fn build(pos: &[[f32; D]], nodes_per_cell: f32) -> Self {
        let g = D.min(G);
        let n = pos.len();
        let mut lo = [0.0f32; G];
        let mut hi = [0.0f32; G];
        if n > 0 {
            lo = [f32::INFINITY; G];
            hi = [f32::NEG_INFINITY; G];
            for p in pos {
                for j in 0..g {
                    lo[j] = lo[j].min(p[j]);
                    hi[j] = hi[j].max(p[j]);
                }
            }
        }
        let max_ext = (0..g).map(|j| hi[j] - lo[j]).fold(0.0f32, f32::max);
        let target = ((n as f32 / nodes_per_cell).ceil() as usize).max(1);
        let mut grid = Grid {
            g,
            origin: lo,
            cell: 1.0,
            inv: 1.0,
            dims: [1; G],
            max: [0; G],
            stride: [1; G],
            nb_off: [0; 26],
            count: Vec::new(),
            inline: Vec::new(),
            spill: Vec::new(),
            home: Vec::with_capacity(n),
            drift: Vec::with_capacity(n),
            max_drift: 0.0,
            outside: 0,
            built_for: n.max(1),
            nodes_per_cell,
        };
        if max_ext > 0.0 && target > 1 {
            // Pad the box a little so nodes on its faces are inside.
            let pad = max_ext * 0.01;
            let mut ext = [0.0f32; G];
            let mut live = 0;
            let mut vol = 1.0f64;
            for j in 0..g {
                grid.origin[j] = lo[j] - pad;
                let e = hi[j] - lo[j];
                if e > max_ext * 1e-3 {
                    ext[j] = e + 2.0 * pad;
                    vol *= f64::from(ext[j]);
                    live += 1;
                }
            }
            let max_cells = (16 * n).max(64);
            let mut s = (vol / target as f64).powf(1.0 / f64::from(live)) as f32;
            let mut counts = Vec::new();
            for round in 0..4 {
                // the cell edge `s`, coarsened until the cell count is sane
                loop {
                    let mut total = 1usize;
                    for j in 0..g {
                        grid.dims[j] = if ext[j] > 0.0 {
                            ((ext[j] / s).ceil() as usize).max(1)
                        } else {
                            1
                        };
                        total = total.saturating_mul(grid.dims[j]);
                    }
                    if total <= max_cells {
                        break;
                    }
                    s *= 1.1;
                }
                grid.set_cell(s);
                if round == 3 {
                    break;
                }
                // occupancy of the non-empty cells
                counts.clear();
                counts.resize(grid.dims.iter().product(), 0u32);
                let mut occupied = 0usize;
                for p in pos {
                    let c = grid.cell_of(p).0;
                    occupied += usize::from(counts[c] == 0);
                    counts[c] += 1;
                }
                let m = n as f32 / occupied.max(1) as f32;
                if m <= nodes_per_cell * 1.25 {
                    break;
                }
                s *= (nodes_per_cell / m).sqrt();
            }
        }
        grid.set_cell(grid.cell);
        let total: usize = grid.dims.iter().product();
        grid.count = vec![0; total];
        // unused inline slots hold node 0, a valid index (masked out)
        grid.inline = vec![0; total * Self::K];
        grid.spill = vec![Vec::new(); total];
        for (i, p) in pos.iter().enumerate() {
            grid.add(i as u32, p);
        }
        grid
    }

    fn set_cell(&mut self, s: f32) {
        self.cell = s;
        self.inv = 1.0 / s;
        self.max_drift = DRIFT * s;
        self.stride = [1, self.dims[0], self.dims[0] * self.dims[1]];
        self.max = std::array::from_fn(|j| self.dims[j] as i32 - 1);
        for (k, &(x, y, z)) in NEIGHBOURS.iter().enumerate() {
            self.nb_off[k] = x + y * self.stride[1] as isize + z * self.stride[2] as isize;
        }
    }

    /// Whether the grid no longer fits the network (grown, shrunk, or
    /// more than about 1/16 of the nodes off the box: tracked clouds move,
    /// and the clamped border cells then fill up) and should be rebuilt.
    pub fn stale(&self, n: usize) -> bool {
        n > 2 * self.built_for || 4 * n < self.built_for || 16 * self.outside > n + 16
    }

    /// The density the grid was built with.
    pub fn nodes_per_cell(&self) -> f32 {
        self.nodes_per_cell
    }

    #[inline(always)]
    fn cell_of(&self, p: &[f32; D]) -> (usize, [usize; G], bool) {
        let mut c = [0usize; G];
        let mut out = false;
        for j in 0..self.g {
            let t = (p[j] - self.origin[j]) * self.inv;
            // truncation is floor for t >= 0; t < 0 clamps to cell 0
            let k = t as i32;
            out |= (t < 0.0) | (k > self.max[j]);
            c[j] = k.max(0).min(self.max[j]) as usize;
        }
        let flat = c[0] + self.stride[1] * c[1] + self.stride[2] * c[2];
        (flat, c, out)
    }

    #[inline(always)]
    fn entry_mut(&mut self, cell: usize, slot: usize) -> &mut u32 {
        if slot < Self::K {
            &mut self.inline[cell * Self::K + slot]
        } else {
            &mut self.spill[cell][slot - Self::K]
        }
    }

    fn push(&mut self, cell: usize, e: u32) -> u32 {
        let slot = self.count[cell] as usize;
        if slot < Self::K {
            self.inline[cell * Self::K + slot] = e;
        } else {
            self.spill[cell].push(e);
        }
        self.count[cell] += 1;
        slot as u32
    }

    /// Registers node `i` (the next index) at `p`.
    pub fn add(&mut self, i: u32, p: &[f32; D]) {
        debug_assert_eq!(i as usize, self.home.len());
        let (cell, _, out) = self.cell_of(p);
        self.push(cell, i);
        self.outside += usize::from(out);
        self.home.push(cell as u32 | if out { OUTSIDE } else { 0 });
        self.drift.push(0.0);
    }

    /// The slot of node `i` in `cell`.
    #[inline(always)]
    fn find(&self, cell: usize, i: u32) -> usize {
        let n = self.count[cell] as usize;
        let base = cell * Self::K;
        for (k, &e) in self.inline[base..base + n.min(Self::K)].iter().enumerate() {
            if e == i {
                return k;
            }
        }
        self.spill[cell]
            .iter()
            .position(|&e| e == i)
            .map_or(usize::MAX, |k| k + Self::K)
    }

    /// Takes the entry at `slot` out of `cell` (the cell's last entry fills
    /// the hole).
    fn take(&mut self, cell: usize, slot: usize) {
        let last = self.count[cell] as usize - 1;
        if slot != last {
            let moved = *self.entry_mut(cell, last);
            *self.entry_mut(cell, slot) = moved;
        }
        if last >= Self::K {
            self.spill[cell].pop();
        } else {
            self.inline[cell * Self::K + last] = 0;
        }
        self.count[cell] -= 1;
    }

    /// Node `i` moved to `p`, by at most `step` along any axis.
    #[inline(always)]
    pub fn moved(&mut self, i: u32, p: &[f32; D], step: f32) {
        let d = &mut self.drift[i as usize];
        *d += step;
        if *d > self.max_drift {
            *d = 0.0;
            self.rebin(i, p);
        }
    }

    fn rebin(&mut self, i: u32, p: &[f32; D]) {
        let (cell, _, out) = self.cell_of(p);
        let home = self.home[i as usize];
        let cell0 = (home & !OUTSIDE) as usize;
        let out0 = home & OUTSIDE != 0;
        if out0 != out {
            if out {
                self.outside += 1;
            } else {
                self.outside -= 1;
            }
        }
        if cell0 != cell {
            let slot = self.find(cell0, i);
            self.take(cell0, slot);
            self.push(cell, i);
        }
        self.home[i as usize] = cell as u32 | if out { OUTSIDE } else { 0 };
    }

    /// Node `i` was removed; if `renamed` is `Some(last)`, node `last` was
    /// renumbered to `i` (see `Graph::remove_isolated_node`).
    pub fn removed(&mut self, i: u32, renamed: Option<u32>) {
        let home = self.home[i as usize];
        let cell = (home & !OUTSIDE) as usize;
        let slot = self.find(cell, i);
        self.take(cell, slot);
        self.outside -= usize::from(home & OUTSIDE != 0);
        self.home.swap_remove(i as usize);
        self.drift.swap_remove(i as usize);
        if let Some(last) = renamed {
            let cell = (self.home[i as usize] & !OUTSIDE) as usize;
            let slot = self.find(cell, last);
            *self.entry_mut(cell, slot) = i;
        }
    }
}
