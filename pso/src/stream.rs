//! The solver's internal random stream for the iteration loop: [`LANES`]
//! independent xoshiro256++ generators (Blackman & Vigna 2021, "Scrambled
//! linear pseudorandom number generators", ACM TOMS 47(4)) advanced in
//! lock-step, seeded once per run from the caller's RNG.
//!
//! One step of all lanes yields one 64-bit word per lane, and each word the
//! two attraction weights `r1`, `r2` of one dimension (32 bits each), so one
//! step serves [`LANES`] dimensions. The lanes use only shifts, rotations,
//! additions and xors, which the compiler runs side by side in vector
//! registers inside the update kernel. The caller's generator still decides
//! everything: the same seed gives the same run.

use rand::Rng;

/// Number of lock-step generators (dimensions served per step).
pub(crate) const LANES: usize = 4;

/// Bits of `1.0f64`.
const ONE: u64 = 0x3FF0_0000_0000_0000;

/// [`LANES`] xoshiro256++ states, word-major (`s[w][lane]`).
#[derive(Debug, Clone)]
pub(crate) struct Stream {
    s: [[u64; LANES]; 4],
}

impl Stream {
    /// Seeds every lane from `rng` (`4 * LANES` words). An all-zero lane
    /// (the one state xoshiro must avoid) gets a fixed non-zero word.
    pub(crate) fn from_rng<R: Rng + ?Sized>(rng: &mut R) -> Self {
        let mut s = [[0u64; LANES]; 4];
        for word in &mut s {
            for v in word.iter_mut() {
                *v = rng.next_u64();
            }
        }
        for lane in 0..LANES {
            if (0..4).all(|w| s[w][lane] == 0) {
                s[0][lane] = 0x9E37_79B9_7F4A_7C15;
            }
        }
        Self { s }
    }

    /// One step of every lane: the next word of each.
    #[inline(always)]
    pub(crate) fn next(&mut self) -> [u64; LANES] {
        let [s0, s1, s2, s3] = &mut self.s;
        let mut out = [0u64; LANES];
        for l in 0..LANES {
            out[l] = s0[l]
                .wrapping_add(s3[l])
                .rotate_left(23)
                .wrapping_add(s0[l]);
            let t = s1[l] << 17;
            s2[l] ^= s0[l];
            s3[l] ^= s1[l];
            s1[l] ^= s2[l];
            s0[l] ^= s3[l];
            s2[l] ^= t;
            s3[l] = s3[l].rotate_left(45);
        }
        out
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
    fn each_lane_is_the_reference_xoshiro256plusplus() {
        // the scalar algorithm as published, on lane-specific states
        let mut stream = Stream {
            s: [
                [1, 5, 9, 13],
                [2, 6, 10, 14],
                [3, 7, 11, 15],
                [4, 8, 12, 16],
            ],
        };
        let mut scalar: Vec<[u64; 4]> = (0..LANES)
            .map(|l| {
                [
                    4 * l as u64 + 1,
                    4 * l as u64 + 2,
                    4 * l as u64 + 3,
                    4 * l as u64 + 4,
                ]
            })
            .collect();
        for step in 0..20 {
            let got = stream.next();
            for (l, s) in scalar.iter_mut().enumerate() {
                let expected = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
                let t = s[1] << 17;
                s[2] ^= s[0];
                s[3] ^= s[1];
                s[1] ^= s[2];
                s[0] ^= s[3];
                s[2] ^= t;
                s[3] = s[3].rotate_left(45);
                assert_eq!(got[l], expected, "step {step} lane {l}");
            }
        }
        // the first output for the state {1, 2, 3, 4}: rotl(1 + 4, 23) + 1
        let mut first = Stream {
            s: [[1; LANES], [2; LANES], [3; LANES], [4; LANES]],
        };
        assert_eq!(first.next()[0], 41_943_041);
    }

    #[test]
    fn an_all_zero_seed_is_repaired() {
        struct Zero;
        impl rand::RngCore for Zero {
            fn next_u32(&mut self) -> u32 {
                0
            }
            fn next_u64(&mut self) -> u64 {
                0
            }
            fn fill_bytes(&mut self, dst: &mut [u8]) {
                dst.fill(0);
            }
        }
        let mut s = Stream::from_rng(&mut Zero);
        let words: Vec<[u64; LANES]> = (0..4).map(|_| s.next()).collect();
        assert!(words.iter().flatten().any(|&w| w != 0));
    }

    #[test]
    fn weights_are_roughly_uniform() {
        // mean and the share below 1/4 of 80,000 weights: 6-sigma bands
        let mut s = Stream {
            s: [
                [1, 5, 9, 13],
                [2, 6, 10, 14],
                [3, 7, 11, 15],
                [4, 8, 12, 16],
            ],
        };
        let (mut sum, mut low, steps) = (0.0, 0usize, 10_000);
        for _ in 0..steps {
            for u in s.next() {
                for r in [unit_low(u), unit_high(u)] {
                    sum += r;
                    low += usize::from(r < 0.25);
                }
            }
        }
        let m = (2 * LANES * steps) as f64;
        // six standard deviations of the mean of m uniform draws
        approx::assert_abs_diff_eq!(sum / m, 0.5, epsilon = 6.0 * (1.0 / 12.0 / m).sqrt());
        let share = low as f64 / m;
        approx::assert_abs_diff_eq!(share, 0.25, epsilon = 6.0 * (0.25 * 0.75 / m).sqrt());
    }
}
