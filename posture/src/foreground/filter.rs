//! The median filter on a binary mask (paper, section 4: "we also applied the
//! median filter to reduce [the noise]").
//!
//! The median of a `k x k` window of booleans is true exactly when more than
//! half of the `k^2` values are true (a majority vote), so the filter is a box
//! count compared with `k^2 / 2`. The box count is separable: a horizontal
//! running sum, then a vertical one, O(1) per pixel whatever `k`. Pixels
//! outside the image count as false (so the filter never grows the mask past
//! the border). [`median_filter_reference`] is the plain definition (sort the
//! window, take the middle value), for testing the fast path.

/// The fast majority-vote median filter of a `width x height` row-major mask
/// with a `size x size` window (`size` odd, 1 copies; an even size acts as
/// the next odd one, and sizes above 15 as 15). `scratch`
/// is resized as needed and can be reused across calls, so that the filter
/// allocates nothing in steady state. Panics only if `mask` or `out` is shorter than
/// `width * height` (an internal invariant of the callers).
pub fn median_filter(
    mask: &[bool],
    width: usize,
    height: usize,
    size: usize,
    out: &mut [bool],
    scratch: &mut Vec<u8>,
) {
    let n = width * height;
    if size <= 1 {
        out[..n].copy_from_slice(&mask[..n]);
        return;
    }
    // the window is 2r+1 wide; at most 15 so that box counts fit a u8
    let r = (size / 2).min(7);
    let k = 2 * r + 1;
    let majority = (k * k / 2) as u8;
    scratch.clear();
    scratch.resize(n + width, 0);
    let (scratch, col) = scratch.split_at_mut(n);
    // horizontal sums over [u - r, u + r]
    for v in 0..height {
        let row = &mask[v * width..(v + 1) * width];
        let hs = &mut scratch[v * width..(v + 1) * width];
        let mut acc: u8 = 0;
        for &b in row.iter().take(r.min(width)) {
            acc += u8::from(b);
        }
        for u in 0..width {
            if u + r < width {
                acc += u8::from(row[u + r]);
            }
            hs[u] = acc;
            if u >= r {
                acc -= u8::from(row[u - r]);
            }
        }
    }
    // vertical sums of the horizontal sums, column blocks row by row
    for v in 0..r.min(height) {
        for (c, &h) in col.iter_mut().zip(&scratch[v * width..(v + 1) * width]) {
            *c += h;
        }
    }
    for v in 0..height {
        if v + r < height {
            let add = &scratch[(v + r) * width..(v + r + 1) * width];
            for (c, &h) in col.iter_mut().zip(add) {
                *c += h;
            }
        }
        let o = &mut out[v * width..(v + 1) * width];
        for (o, &c) in o.iter_mut().zip(col.iter()) {
            *o = c > majority;
        }
        if v >= r {
            let sub = &scratch[(v - r) * width..(v - r + 1) * width];
            for (c, &h) in col.iter_mut().zip(sub) {
                *c -= h;
            }
        }
    }
}

/// The reference median filter: for each pixel, the `size x size` window
/// (outside the image: false) is sorted and its middle value taken.
#[must_use]
pub fn median_filter_reference(
    mask: &[bool],
    width: usize,
    height: usize,
    size: usize,
) -> Vec<bool> {
    let r = (size / 2) as isize;
    let mut out = vec![false; width * height];
    let mut window = Vec::with_capacity(size * size);
    for v in 0..height as isize {
        for u in 0..width as isize {
            window.clear();
            for dv in -r..=r {
                for du in -r..=r {
                    let (x, y) = (u + du, v + dv);
                    let inside = x >= 0 && y >= 0 && x < width as isize && y < height as isize;
                    window.push(inside && mask[y as usize * width + x as usize]);
                }
            }
            window.sort_unstable();
            out[v as usize * width + u as usize] = window[window.len() / 2];
        }
    }
    out
}
