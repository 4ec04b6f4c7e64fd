//! Exact nearest and second-nearest node search (paper eqs. 1-2).
//!
//! Distances are weighted squared Euclidean, `sum_j (w_j (p_j - v_j))^2`,
//! summed from 0 in coordinate order so that every back end computes the
//! bit-identical value. Ties are broken by the smaller dense node index, so
//! every back end returns the identical pair.

pub(crate) mod grid;
pub(crate) mod linear;
pub(crate) mod tree;

/// The two nearest nodes and their weighted squared distances. With a
/// single node, `i2 == u32::MAX` and `d2 == f32::INFINITY`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Nearest2 {
    pub i1: u32,
    pub d1: f32,
    pub i2: u32,
    pub d2: f32,
}

impl Nearest2 {
    #[inline]
    pub fn empty() -> Self {
        Nearest2 {
            i1: u32::MAX,
            d1: f32::INFINITY,
            i2: u32::MAX,
            d2: f32::INFINITY,
        }
    }

    /// Offers a candidate visited in increasing index order.
    #[inline(always)]
    pub fn offer_in_order(&mut self, d: f32, i: u32) {
        if d < self.d1 {
            self.i2 = self.i1;
            self.d2 = self.d1;
            self.i1 = i;
            self.d1 = d;
        } else if d < self.d2 {
            self.i2 = i;
            self.d2 = d;
        }
    }
}

/// The two best `(distance, index)` pairs for candidates visited in any
/// order, each packed into one `u64` (distance bits high, index low: the
/// distances are non-negative, so their bits order like the values, and
/// one integer comparison orders by distance, then index).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Best2 {
    pub k1: u64,
    pub k2: u64,
}

impl Best2 {
    const NONE: u64 = (0x7f80_0000u64 << 32) | u32::MAX as u64;

    #[inline(always)]
    pub fn empty() -> Self {
        Best2 {
            k1: Self::NONE,
            k2: Self::NONE,
        }
    }

    /// Branch-free (min/max), so unpredictable candidates cost no
    /// mispredictions.
    #[inline(always)]
    pub fn offer(&mut self, d: f32, i: u32) {
        let k = (u64::from(d.to_bits()) << 32) | u64::from(i);
        let lo = self.k1.min(k);
        let hi = self.k1.max(k);
        self.k1 = lo;
        self.k2 = self.k2.min(hi);
    }

    /// As [`Best2::offer`], ignoring the candidate unless `valid`.
    #[inline(always)]
    pub fn offer_masked(&mut self, d: f32, i: u32, valid: bool) {
        let k = (u64::from(d.to_bits()) << 32) | u64::from(i);
        let k = if valid { k } else { u64::MAX };
        let lo = self.k1.min(k);
        let hi = self.k1.max(k);
        self.k1 = lo;
        self.k2 = self.k2.min(hi);
    }

    /// The current second-best distance.
    #[inline(always)]
    pub fn d2(&self) -> f32 {
        f32::from_bits((self.k2 >> 32) as u32)
    }

    #[inline(always)]
    pub fn finish(self) -> Nearest2 {
        Nearest2 {
            i1: self.k1 as u32,
            d1: f32::from_bits((self.k1 >> 32) as u32),
            i2: self.k2 as u32,
            d2: self.d2(),
        }
    }
}

/// Weighted squared distance of one point; the reference form every back
/// end reproduces bit for bit.
#[inline(always)]
pub(crate) fn dist_sq<const D: usize>(v: &[f32; D], p: &[f32; D], w: &[f32; D]) -> f32 {
    let mut s = 0.0f32;
    for j in 0..D {
        let t = w[j] * (p[j] - v[j]);
        s += t * t;
    }
    s
}
