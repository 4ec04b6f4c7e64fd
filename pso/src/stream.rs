//! The solver's internal random stream for the iteration loop: wyrand
//! (Wang Yi 2019, the generator of `wyhash` v4, also Go's runtime and the
//! `fastrand` crate), seeded once per run from the caller's RNG.
//!
//! Its state advances by one addition, so consecutive words do not wait on
//! each other, and each 64-bit word yields the two attraction weights `r1`,
//! `r2` of one dimension (32 bits each). The caller's generator still decides
//! everything: the same seed gives the same run.

use rand::Rng;

/// Bits of `1.0f64`.
const ONE: u64 = 0x3FF0_0000_0000_0000;

/// wyrand state.
#[derive(Debug, Clone)]
pub(crate) struct Stream {
    state: u64,
}

impl Stream {
    /// Seeds the stream with one word from `rng`.
    pub(crate) fn from_rng<R: Rng + ?Sized>(rng: &mut R) -> Self {
        Self {
            state: rng.next_u64(),
        }
    }

    /// The next 64-bit word.
    #[inline(always)]
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0xa076_1d64_78bd_642f);
        let t = u128::from(self.state) * u128::from(self.state ^ 0xe703_7ed1_a0b4_28db);
        ((t >> 64) as u64) ^ (t as u64)
    }

    /// Fills `out` with fresh words.
    #[inline]
    pub(crate) fn fill(&mut self, out: &mut [u64]) {
        for w in out {
            *w = self.next_u64();
        }
    }
}

/// The low 32 bits of `u` as a uniform in `[0, 1)`.
#[inline(always)]
pub(crate) fn unit_low(u: u64) -> f64 {
    f64::from_bits(((u & 0xFFFF_FFFF) << 20) | ONE) - 1.0
}

/// The high 32 bits of `u` as a uniform in `[0, 1)`.
#[inline(always)]
pub(crate) fn unit_high(u: u64) -> f64 {
    f64::from_bits(((u >> 12) & 0x000F_FFFF_FFF0_0000) | ONE) - 1.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_cover_the_half_open_interval() {
        assert_eq!(unit_low(0), 0.0);
        assert_eq!(unit_high(0), 0.0);
        assert_eq!(unit_low(u64::MAX), 1.0 - 2f64.powi(-32));
        assert_eq!(unit_high(u64::MAX), 1.0 - 2f64.powi(-32));
        assert_eq!(unit_low(1 << 31), 0.5);
        assert_eq!(unit_high(1 << 63), 0.5);
        assert_eq!(unit_low(1 << 63), 0.0);
        assert_eq!(unit_high(1 << 31), 0.0);
    }

    #[test]
    fn stream_is_roughly_uniform() {
        // mean and the share below 1/4 of 40,000 weights: loose 6-sigma bands
        let mut s = Stream { state: 1 };
        let (mut sum, mut low, n) = (0.0, 0usize, 20_000);
        for _ in 0..n {
            let u = s.next_u64();
            for r in [unit_low(u), unit_high(u)] {
                sum += r;
                low += usize::from(r < 0.25);
            }
        }
        let m = 2.0 * f64::from(n);
        assert!((sum / m - 0.5).abs() < 6.0 * (1.0 / 12.0 / m).sqrt());
        let share = low as f64 / m;
        assert!((share - 0.25).abs() < 6.0 * (0.25 * 0.75 / m).sqrt());
    }
}
