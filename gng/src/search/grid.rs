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

use super::{dist_sq, Best2, Nearest2};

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
    /// too many nodes off the box) and should be rebuilt.
    pub fn stale(&self, n: usize) -> bool {
        n > 2 * self.built_for || 4 * n < self.built_for || 4 * self.outside > n + 16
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

    #[inline(always)]
    fn scan_cell(
        &self,
        cell: usize,
        v: &[f32; D],
        w: &[f32; D],
        pos: &[[f32; D]],
        best: &mut Best2,
    ) {
        let n = self.count[cell] as usize;
        let base = cell * Self::K;
        let inline = &self.inline[base..base + Self::K];
        // all K slots, the unused ones masked: no branch on the count
        for (s, &e) in inline.iter().enumerate() {
            let d = dist_sq(v, &pos[e as usize], w);
            best.offer_masked(d, e, s < n);
        }
        if n > Self::K {
            for &e in &self.spill[cell] {
                best.offer(dist_sq(v, &pos[e as usize], w), e);
            }
        }
    }

    /// Squared, weighted, conservative gap from `v` to the cell at offset
    /// `o` from `c0` along axis `j` (0 for `o = 0`).
    #[inline(always)]
    fn gap_sq(&self, j: usize, c0: usize, o: isize, v: f32, w: f32, slack: f32) -> f32 {
        let gap = match o.cmp(&0) {
            std::cmp::Ordering::Equal => return 0.0,
            std::cmp::Ordering::Less => {
                v - (self.origin[j] + (c0 as isize + o + 1) as f32 * self.cell)
            }
            std::cmp::Ordering::Greater => {
                self.origin[j] + (c0 as isize + o) as f32 * self.cell - v
            }
        };
        let t = (gap - slack).max(0.0) * w;
        t * t
    }

    /// Exact nearest and second-nearest node of `v`.
    pub fn nearest2(&self, v: &[f32; D], w: &[f32; D], pos: &[[f32; D]]) -> Nearest2 {
        let mut best = Best2::empty();
        if pos.is_empty() {
            return best.finish();
        }
        // The signal's cell and its offset `f` in it, in cell units; gaps
        // to neighbouring cells follow from `f` (minus the slack, in cell
        // units, for binning rounding and drift), squared and weighted.
        let su = 1e-3 + DRIFT;
        let mut c0 = [0usize; G];
        let mut lo1 = [f32::INFINITY; G];
        let mut hi1 = [f32::INFINITY; G];
        let mut near = [f32::INFINITY; G];
        let mut far = [f32::INFINITY; G];
        let mut outer = [f32::INFINITY; G];
        let mut o = [0isize; G];
        for j in 0..self.g {
            let t = (v[j] - self.origin[j]) * self.inv;
            let c = (t as i32).max(0).min(self.max[j]);
            let f = t - c as f32;
            let sw = self.cell * w[j];
            let sq = |gap: f32| {
                let g = if gap > su { (gap - su) * sw } else { 0.0 };
                g * g
            };
            // computed unconditionally, then selected (no branches on `f`)
            let (lo, hi) = (sq(f), sq(1.0 - f));
            let (out_up, out_down) = (sq(2.0 - f), sq(1.0 + f));
            let max = self.max[j];
            lo1[j] = if c > 0 { lo } else { f32::INFINITY };
            hi1[j] = if c < max { hi } else { f32::INFINITY };
            let up = f >= 0.5;
            near[j] = if up { hi1[j] } else { lo1[j] };
            far[j] = if up { lo1[j] } else { hi1[j] };
            let outer_ok = if up { c + 2 <= max } else { c >= 2 };
            let ou = if up { out_up } else { out_down };
            outer[j] = if outer_ok { ou } else { f32::INFINITY };
            let st = self.stride[j] as isize;
            o[j] = if up { st } else { -st };
            c0[j] = c as usize;
        }
        let flat0 = c0[0] + self.stride[1] * c0[1] + self.stride[2] * c0[2];
        // Shell 0, then the 2x2x2 block of cells toward the corner of the
        // signal's cell it is nearest to: everything outside the block is
        // at least half a cell away.
        self.scan_cell(flat0, v, w, pos, &mut best);
        let block = [
            (near[0], o[0]),
            (near[1], o[1]),
            (near[0] + near[1], o[0] + o[1]),
            (near[2], o[2]),
            (near[0] + near[2], o[0] + o[2]),
            (near[1] + near[2], o[1] + o[2]),
            (near[0] + near[1] + near[2], o[0] + o[1] + o[2]),
        ];
        for (lb, off) in block {
            if lb == f32::INFINITY || lb * MARGIN > best.d2() {
                continue;
            }
            let cell = (flat0 as isize + off) as usize;
            if self.count[cell] != 0 {
                self.scan_cell(cell, v, w, pos, &mut best);
            }
        }
        let mut bound = f32::INFINITY;
        for j in 0..self.g {
            bound = fmin(fmin(bound, far[j]), outer[j]);
        }
        if bound == f32::INFINITY || best.d2() < bound * MARGIN {
            return best.finish();
        }
        // the rest of shell 1, faces first, then edges, then corners; a
        // missing neighbour (off the grid) has an infinite gap
        let gaps = [lo1[0], hi1[0], lo1[1], hi1[1], lo1[2], hi1[2], 0.0];
        for (k, ix) in NEIGHBOUR_GAPS.iter().enumerate() {
            let (x, y, z) = NEIGHBOURS[k];
            let dir = |j: usize| o[j].signum();
            if (x == 0 || x == dir(0)) && (y == 0 || y == dir(1)) && (z == 0 || z == dir(2)) {
                continue; // in the block
            }
            let lb = gaps[ix[0] as usize] + gaps[ix[1] as usize] + gaps[ix[2] as usize];
            if lb == f32::INFINITY || lb * MARGIN > best.d2() {
                continue;
            }
            let cell = (flat0 as isize + self.nb_off[k]) as usize;
            if self.count[cell] != 0 {
                self.scan_cell(cell, v, w, pos, &mut best);
            }
        }
        // wider shells (rare)
        let slack = self.cell * su;
        let mut wg = [1.0f32; G];
        let mut vg = [0.0f32; G];
        wg[..self.g].copy_from_slice(&w[..self.g]);
        vg[..self.g].copy_from_slice(&v[..self.g]);
        let mut r = 1usize;
        loop {
            let mut lo = [0usize; G];
            let mut hi = [0usize; G];
            let mut bound = f32::INFINITY;
            for j in 0..G {
                lo[j] = c0[j].saturating_sub(r);
                hi[j] = (c0[j] + r).min(self.dims[j] - 1);
                if j < self.g {
                    if lo[j] > 0 {
                        let o = lo[j] as isize - c0[j] as isize - 1;
                        bound = bound.min(self.gap_sq(j, c0[j], o, vg[j], wg[j], slack));
                    }
                    if hi[j] + 1 < self.dims[j] {
                        let o = (hi[j] + 1 - c0[j]) as isize;
                        bound = bound.min(self.gap_sq(j, c0[j], o, vg[j], wg[j], slack));
                    }
                }
            }
            if bound == f32::INFINITY || best.d2() < bound * MARGIN {
                return best.finish();
            }
            r += 1;
            self.shell(r, &c0, &vg, &wg, slack, v, w, pos, &mut best);
        }
    }

    /// Visits the cells at Chebyshev distance exactly `r` from `c0`.
    #[allow(clippy::too_many_arguments)]
    fn shell(
        &self,
        r: usize,
        c0: &[usize; G],
        vg: &[f32; G],
        wg: &[f32; G],
        slack: f32,
        v: &[f32; D],
        w: &[f32; D],
        pos: &[[f32; D]],
        best: &mut Best2,
    ) {
        let ri = r as isize;
        let range = |j: usize| -> (isize, isize) {
            let lo = -(c0[j].min(r) as isize);
            let hi = (self.dims[j] - 1 - c0[j]).min(r) as isize;
            (lo, hi)
        };
        let (zl, zh) = range(2);
        let (yl, yh) = range(1);
        let (xl, xh) = range(0);
        for dz in zl..=zh {
            let gz = if self.g > 2 {
                self.gap_sq(2, c0[2], dz, vg[2], wg[2], slack)
            } else {
                0.0
            };
            for dy in yl..=yh {
                let gy = if self.g > 1 {
                    self.gap_sq(1, c0[1], dy, vg[1], wg[1], slack)
                } else {
                    0.0
                };
                if (gz + gy) * MARGIN > best.d2() {
                    continue;
                }
                let edge = dz.abs() == ri || dy.abs() == ri;
                let row = (c0[2] as isize + dz) as usize * self.stride[2]
                    + (c0[1] as isize + dy) as usize * self.stride[1];
                let mut visit = |dx: isize| {
                    let gx = self.gap_sq(0, c0[0], dx, vg[0], wg[0], slack);
                    let cell = row + (c0[0] as isize + dx) as usize;
                    if (gz + gy + gx) * MARGIN <= best.d2() && self.count[cell] != 0 {
                        self.scan_cell(cell, v, w, pos, best);
                    }
                };
                if edge {
                    for dx in xl..=xh {
                        visit(dx);
                    }
                } else {
                    if xl == -ri {
                        visit(-ri);
                    }
                    if xh == ri {
                        visit(ri);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::linear::Soa;
    use rand::{Rng, SeedableRng};

    fn brute<const D: usize>(pos: &[[f32; D]], v: &[f32; D], w: &[f32; D]) -> Nearest2 {
        let mut b = Nearest2::empty();
        for (i, p) in pos.iter().enumerate() {
            b.offer_in_order(dist_sq(v, p, w), i as u32);
        }
        b
    }

    /// Random nodes that move, appear and disappear (with the engine's
    /// renumbering); every query, also far outside the box, must match the
    /// brute-force scan and the linear back end exactly.
    fn churn<const D: usize>(seed: u64, w: [f32; D], npc: f32) {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
        let mut pos: Vec<[f32; D]> = (0..300)
            .map(|_| std::array::from_fn(|j| rng.random::<f32>() * (1.0 + j as f32)))
            .collect();
        // a few exact duplicates to exercise the tie-break
        pos[7] = pos[3];
        pos[11] = pos[3];
        let mut grid = Grid::build(&pos, npc);
        for round in 0..3000 {
            let v: [f32; D] = std::array::from_fn(|_| rng.random::<f32>() * 5.0 - 2.0);
            let v = if round % 97 == 0 { pos[3] } else { v };
            let want = brute(&pos, &v, &w);
            assert_eq!(grid.nearest2(&v, &w, &pos), want, "round {round}");
            assert_eq!(Soa::build(&pos).nearest2(&v, &w, true), want);
            match rng.random_range(0..10) {
                0 if pos.len() > 3 => {
                    let i = rng.random_range(0..pos.len());
                    let last = pos.len() - 1;
                    pos.swap_remove(i);
                    grid.removed(i as u32, (i != last).then_some(last as u32));
                }
                1 => {
                    let p: [f32; D] = std::array::from_fn(|_| rng.random::<f32>() * 3.0 - 1.0);
                    pos.push(p);
                    grid.add((pos.len() - 1) as u32, &p);
                }
                _ => {
                    let i = rng.random_range(0..pos.len());
                    let eps = if rng.random_bool(0.5) { 0.05 } else { 0.5 };
                    let mut step = 0.0f32;
                    for j in 0..D {
                        let d = eps * (v[j] - pos[i][j]);
                        pos[i][j] += d;
                        step = step.max(d.abs());
                    }
                    grid.moved(i as u32, &pos[i], step);
                }
            }
        }
    }

    #[test]
    fn grid_equals_brute_force_2d() {
        churn::<2>(1, [1.0, 1.0], 2.0);
        churn::<2>(2, [0.5, 3.0], 0.5);
    }

    #[test]
    fn grid_equals_brute_force_3d() {
        churn::<3>(3, [1.0, 1.0, 1.0], 2.0);
        churn::<3>(4, [2.0, 1.0, 0.25], 6.0);
    }

    #[test]
    fn grid_equals_brute_force_1d_and_5d() {
        churn::<1>(5, [1.0], 2.0);
        churn::<5>(6, [1.0, 1.0, 1.0, 4.0, 0.1], 2.0);
    }

    #[test]
    fn degenerate_boxes() {
        // all nodes on a line in 3-D, and all at one point
        let line: Vec<[f32; 3]> = (0..50).map(|i| [i as f32 * 0.1, 0.0, 0.0]).collect();
        let g = Grid::build(&line, 2.0);
        let w = [1.0; 3];
        for v in [[0.33, 0.0, 0.0], [2.0, 5.0, -1.0], [-3.0, 0.0, 0.1]] {
            assert_eq!(g.nearest2(&v, &w, &line), brute(&line, &v, &w));
        }
        let same = vec![[1.0f32, 2.0, 3.0]; 5];
        let g = Grid::build(&same, 2.0);
        let v = [0.0, 0.0, 0.0];
        let r = g.nearest2(&v, &w, &same);
        assert_eq!((r.i1, r.i2), (0, 1));
    }
}
