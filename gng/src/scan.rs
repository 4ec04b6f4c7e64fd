//! Vectorisable scans over the per-node error and utility arrays (the
//! search for `q`, the node of largest error, in step 8, and for the node
//! of least utility in GNG-U). Each returns what the plain
//! first-match loop would: ties go to the smallest index.

const LANES: usize = 8;

/// The largest value (`-inf` for an empty slice).
#[inline]
pub(crate) fn max(x: &[f64]) -> f64 {
    let mut m = [f64::NEG_INFINITY; LANES];
    let chunks = x.chunks_exact(LANES);
    let rest = chunks.remainder();
    for c in chunks {
        for k in 0..LANES {
            m[k] = if c[k] > m[k] { c[k] } else { m[k] };
        }
    }
    let mut best = f64::NEG_INFINITY;
    for v in m.into_iter().chain(rest.iter().copied()) {
        if v > best {
            best = v;
        }
    }
    best
}

/// The smallest value (`+inf` for an empty slice).
#[inline]
pub(crate) fn min(x: &[f64]) -> f64 {
    let mut m = [f64::INFINITY; LANES];
    let chunks = x.chunks_exact(LANES);
    let rest = chunks.remainder();
    for c in chunks {
        for k in 0..LANES {
            m[k] = if c[k] < m[k] { c[k] } else { m[k] };
        }
    }
    let mut best = f64::INFINITY;
    for v in m.into_iter().chain(rest.iter().copied()) {
        if v < best {
            best = v;
        }
    }
    best
}

/// Index of the first largest value (0 for an empty slice).
#[inline]
pub(crate) fn argmax(x: &[f64]) -> usize {
    let m = max(x);
    x.iter().position(|&v| v == m).unwrap_or(0)
}

/// Index of the first smallest value (0 for an empty slice).
#[inline]
pub(crate) fn argmin(x: &[f64]) -> usize {
    let m = min(x);
    x.iter().position(|&v| v == m).unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plain_argmax(x: &[f64]) -> usize {
        let mut b = 0;
        for (i, &v) in x.iter().enumerate() {
            if v > x[b] {
                b = i;
            }
        }
        b
    }

    #[test]
    fn matches_plain_loops_with_ties() {
        for n in [1usize, 7, 8, 9, 17, 64, 100] {
            let x: Vec<f64> = (0..n).map(|i| ((i * 37) % 11) as f64).collect();
            assert_eq!(argmax(&x), plain_argmax(&x), "n = {n}");
            let neg: Vec<f64> = x.iter().map(|v| -v).collect();
            assert_eq!(argmin(&neg), plain_argmax(&x), "n = {n}");
        }
        assert_eq!(max(&[]), f64::NEG_INFINITY);
        assert_eq!(argmin(&[]), 0);
    }
}
