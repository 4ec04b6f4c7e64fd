//! Linear scan over the per-axis coordinate arrays, in chunks the compiler
//! vectorises: the distances of a chunk are computed together, and the
//! chunk is only inspected one by one when one of them beats the current
//! second-best.

use super::Nearest2;

const CHUNK: usize = 16;

/// Nearest and second-nearest of `v` among all nodes.
pub(crate) fn nearest2<const D: usize>(
    coords: &[Vec<f32>; D],
    v: &[f32; D],
    w: &[f32; D],
    weighted: bool,
) -> Nearest2 {
    if weighted {
        scan::<D, true>(coords, v, w)
    } else {
        scan::<D, false>(coords, v, w)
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
