//! Linear scan over the per-axis coordinate arrays, in chunks the compiler
//! vectorises: the distances of a chunk are computed together, and the
//! chunk is only inspected one by one when one of them beats the current
//! second-best.

use super::Nearest2;

const CHUNK: usize = 16;

/// A copy of the node positions, one array per axis.
#[derive(Debug, Clone)]
pub(crate) struct Soa<const D: usize> {
    coords: [Vec<f32>; D],
}

impl<const D: usize> Soa<D> {
    /// Copies the given positions.
    pub fn build(pos: &[[f32; D]]) -> Self {
        Soa {
            coords: std::array::from_fn(|j| pos.iter().map(|p| p[j]).collect()),
        }
    }

    /// Appends node `i` (the next index) at `p`.
    #[inline]
    pub fn add(&mut self, p: &[f32; D]) {
        for j in 0..D {
            self.coords[j].push(p[j]);
        }
    }

    /// Node `i` moved to `p`.
    #[inline(always)]
    pub fn moved(&mut self, i: u32, p: &[f32; D]) {
        for j in 0..D {
            self.coords[j][i as usize] = p[j];
        }
    }

    /// Node `i` was removed, the last one moved into its place.
    pub fn removed(&mut self, i: u32) {
        for j in 0..D {
            self.coords[j].swap_remove(i as usize);
        }
    }

    /// Nearest and second-nearest of `v` among all nodes.
    #[inline]
    pub fn nearest2(&self, v: &[f32; D], w: &[f32; D], weighted: bool) -> Nearest2 {
        if weighted {
            scan::<D, true>(&self.coords, v, w)
        } else {
            scan::<D, false>(&self.coords, v, w)
        }
    }
}

#[inline(always)]
fn scan<const D: usize, const W: bool>(
    coords: &[Vec<f32>; D],
    v: &[f32; D],
    w: &[f32; D],
) -> Nearest2 {
    let n = coords.first().map_or(0, Vec::len);
    let mut best = Nearest2::empty();
    let full = n - n % CHUNK;
    let mut start = 0;
    while start < full {
        let mut buf = [0.0f32; CHUNK];
        for j in 0..D {
            let c = &coords[j][start..start + CHUNK];
            let (vj, wj) = (v[j], w[j]);
            for k in 0..CHUNK {
                let t = if W { wj * (c[k] - vj) } else { c[k] - vj };
                buf[k] += t * t;
            }
        }
        let mut any = false;
        for &d in &buf {
            any |= d < best.d2;
        }
        if any {
            for (k, &d) in buf.iter().enumerate() {
                best.offer_in_order(d, (start + k) as u32);
            }
        }
        start += CHUNK;
    }
    for i in full..n {
        let mut d = 0.0f32;
        for j in 0..D {
            let t = if W {
                w[j] * (coords[j][i] - v[j])
            } else {
                coords[j][i] - v[j]
            };
            d += t * t;
        }
        best.offer_in_order(d, i as u32);
    }
    best
}
