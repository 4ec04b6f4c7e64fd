//! The search itself (paper eqs. 1-2 on the grid): the signal's cell,
//! the 2x2x2 block toward its nearest corner, the rest of the 3x3x3 block,
//! then wider shells, each cell skipped when its box is farther than the
//! current second-best.

use super::{fmin, Grid, DRIFT, G, MARGIN, NEIGHBOURS, NEIGHBOUR_GAPS};
use crate::search::{dist_sq, Best2, Nearest2};

impl<const D: usize> Grid<D> {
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
