//! A depth sensor noise model, applied to a rendered (exact) depth buffer.

use rand::Rng;
use rand_distr::StandardNormal;

use super::body::check_range;
use crate::Error;

/// Parameters of the sensor noise, all lengths in metres.
///
/// The structured-light Kinect v1 measures disparity, so its errors grow with
/// the square of the distance. Khoshelham & Elberink ("Accuracy and resolution
/// of Kinect depth data for indoor mapping applications", *Sensors* 12:1437,
/// 2012) derive and measure:
///
/// - the random error, propagated from the disparity error `sigma_d`:
///   `sigma_z = (m / (f b)) z^2 sigma_d`, growing
///   quadratically to about 4 cm at 5 m; modelled here as axial Gaussian noise
///   with `sigma(z) = a + b z^2` ([`NoiseModel::sigma_a`], [`NoiseModel::sigma_b`]),
///   one standard normal deviate a pixel from `rand_distr::StandardNormal`
///   drawn from the scene's seeded generator;
/// - the depth resolution: disparity is quantised (1/8 pixel), so depth
///   steps grow as `c z^2`, 7 cm at 5 m; modelled by rounding inverse depth
///   `1/z` to multiples of `c` ([`NoiseModel::disparity_step`]).
///
/// Missing readings are modelled as in the Kinect's images: pixels at depth
/// discontinuities, on the far side (the projector's shadow and mixed pixels),
/// are dropped with a probability (a discontinuity is a jump much larger than
/// the depth change on the pixel's other side, see [`NoiseModel::edge_jump`]), a small fraction of pixels drops out at
/// random, and depths outside the working range read 0. Finally the depth is
/// rounded to the image's depth units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseModel {
    /// Constant part `a` of the axial noise `sigma(z) = a + b z^2`, metres.
    pub sigma_a: f32,
    /// Quadratic part `b` of the axial noise, 1/metre.
    pub sigma_b: f32,
    /// Quantisation step of inverse depth `1/z`, 1/metre (0: no disparity
    /// quantisation); the depth step at distance `z` is about `step z^2`.
    pub disparity_step: f32,
    /// A pixel whose 4-neighbour is nearer by more than this, and by more
    /// than twice the depth change towards the opposite neighbour, is on the
    /// far side of a depth edge.
    pub edge_jump: f32,
    /// Probability that a far-side edge pixel reads 0.
    pub edge_dropout: f32,
    /// Probability that any pixel reads 0.
    pub random_dropout: f32,
    /// Depths nearer than this read 0.
    pub min_range: f32,
    /// Depths farther than this read 0.
    pub max_range: f32,
}

impl NoiseModel {
    /// No noise: exact depth, rounded to the depth units only.
    #[must_use]
    pub fn none() -> Self {
        NoiseModel {
            sigma_a: 0.0,
            sigma_b: 0.0,
            disparity_step: 0.0,
            edge_jump: 0.05,
            edge_dropout: 0.0,
            random_dropout: 0.0,
            min_range: 0.0,
            max_range: f32::INFINITY,
        }
    }

    /// A Kinect v1 (structured light), after Khoshelham & Elberink 2012:
    /// `sigma(z) = 0.5 mm + 1.6e-3 z^2` (4 cm at 5 m, their measured random
    /// error), disparity step `1 / (8 f b) = 2.87e-3 /m` with the Kinect's
    /// `f = 580 px` and baseline `b = 7.5 cm` (7 cm depth steps at 5 m), far-side
    /// edge pixels dropped with probability 0.6 at jumps over 5 cm, 0.2 %
    /// random dropouts, range 0.5 to 8 m (the device reports depth to about
    /// 8 m, if noisily).
    #[must_use]
    pub fn kinect_v1() -> Self {
        NoiseModel {
            sigma_a: 0.0005,
            sigma_b: 1.6e-3,
            disparity_step: 1.0 / (8.0 * 580.0 * 0.075),
            edge_jump: 0.05,
            edge_dropout: 0.6,
            random_dropout: 0.002,
            min_range: 0.5,
            max_range: 8.0,
        }
    }

    /// Checks every parameter is finite (but `max_range`, which may be
    /// infinite) and in range.
    pub fn validate(&self) -> Result<(), Error> {
        check_range("noise.sigma_a", self.sigma_a, 0.0, 1.0)?;
        check_range("noise.sigma_b", self.sigma_b, 0.0, 1.0)?;
        check_range("noise.disparity_step", self.disparity_step, 0.0, 1.0)?;
        check_range("noise.edge_jump", self.edge_jump, 0.0, 100.0)?;
        check_range("noise.edge_dropout", self.edge_dropout, 0.0, 1.0)?;
        check_range("noise.random_dropout", self.random_dropout, 0.0, 1.0)?;
        check_range("noise.min_range", self.min_range, 0.0, 1000.0)?;
        if self.max_range.is_nan() || self.max_range <= self.min_range {
            return Err(Error::InvalidParameter {
                name: "noise.max_range",
                reason: format!(
                    "must exceed min_range {}, got {}",
                    self.min_range, self.max_range
                ),
            });
        }
        Ok(())
    }

    /// The axial standard deviation at depth `z`: `a + b z^2` (the
    /// quadratic random error of Khoshelham & Elberink 2012 plus a constant
    /// floor).
    #[must_use]
    pub fn sigma(&self, z: f32) -> f32 {
        self.sigma_a + self.sigma_b * z * z
    }

    /// Whether a pixel of depth `z` is on the far side of a depth edge towards
    /// neighbour `near`: that neighbour is nearer by more than `edge_jump` and
    /// by more than twice the depth change towards the opposite neighbour
    /// `opposite`, so a surface seen at a grazing angle (a far floor, whose
    /// depth grows steadily row by row) is not an edge. Pixels on the image
    /// border are not edges across it.
    fn is_edge(&self, z: f32, near: Option<f32>, opposite: Option<f32>) -> bool {
        let (Some(near), Some(opposite)) = (near, opposite) else {
            return false;
        };
        let jump = z - near;
        let beyond = if opposite.is_finite() {
            (opposite - z).abs()
        } else {
            0.0
        };
        jump > self.edge_jump && jump > 2.0 * beyond
    }

    /// Turns an exact depth buffer (metres, `INFINITY` where no surface was
    /// hit) into raw depth units of `depth_scale` metres, 0 for no reading.
    pub(crate) fn apply(
        &self,
        z: &[f32],
        width: usize,
        depth_scale: f64,
        rng: &mut impl Rng,
    ) -> Vec<u16> {
        let height = z.len() / width.max(1);
        let mut out = vec![0u16; z.len()];
        for v in 0..height {
            for u in 0..width {
                let i = v * width + u;
                let zi = z[i];
                if !zi.is_finite() {
                    continue;
                }
                // one 32-bit draw gives the two dropout uniforms (16 bits each)
                let bits: u32 = rng.random();
                let edge_draw = (bits >> 16) as f32 / 65536.0;
                let drop_draw = (bits & 0xFFFF) as f32 / 65536.0;
                let gauss: f32 = rng.sample(StandardNormal);
                let left = (u > 0).then(|| z[i - 1]);
                let right = (u + 1 < width).then(|| z[i + 1]);
                let up = (v > 0).then(|| z[i - width]);
                let down = (v + 1 < height).then(|| z[i + width]);
                let edge = self.is_edge(zi, left, right)
                    || self.is_edge(zi, right, left)
                    || self.is_edge(zi, up, down)
                    || self.is_edge(zi, down, up);
                if (edge && edge_draw < self.edge_dropout) || drop_draw < self.random_dropout {
                    continue;
                }
                let mut d = zi + gauss * self.sigma(zi);
                if self.disparity_step > 0.0 && d > 0.0 {
                    let w = (1.0 / d / self.disparity_step).round() * self.disparity_step;
                    d = if w > 0.0 { 1.0 / w } else { f32::INFINITY };
                }
                if !(d >= self.min_range && d <= self.max_range) {
                    continue;
                }
                let units = (f64::from(d) / depth_scale).round();
                if units >= 1.0 && units <= f64::from(u16::MAX) {
                    out[i] = units as u16;
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_pcg::Pcg64Mcg;

    #[test]
    fn no_noise_rounds_to_units() {
        let z = vec![1.0, 2.0004, f32::INFINITY, 3.0];
        let out = NoiseModel::none().apply(&z, 4, 0.001, &mut Pcg64Mcg::seed_from_u64(1));
        assert_eq!(out, vec![1000, 2000, 0, 3000]);
    }

    #[test]
    fn kinect_noise_has_the_modelled_spread_and_steps() {
        let mut m = NoiseModel::kinect_v1();
        m.random_dropout = 0.0;
        m.disparity_step = 0.0;
        let z = vec![3.0f32; 20_000];
        let out = m.apply(&z, 200, 0.0001, &mut Pcg64Mcg::seed_from_u64(7));
        let d: Vec<f64> = out.iter().map(|&u| f64::from(u) * 0.0001).collect();
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        let sd = (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / d.len() as f64).sqrt();
        let expect = f64::from(m.sigma(3.0));
        assert!((mean - 3.0).abs() < 0.001, "{mean}");
        assert!((sd - expect).abs() < 0.05 * expect, "{sd} vs {expect}");
        // disparity quantisation alone: few distinct depths, steps near c z^2
        let q = NoiseModel {
            disparity_step: NoiseModel::kinect_v1().disparity_step,
            ..NoiseModel::none()
        };
        let z: Vec<f32> = (0..1000).map(|i| 3.0 + i as f32 * 1e-4).collect();
        let mut out = q.apply(&z, 1000, 0.0001, &mut Pcg64Mcg::seed_from_u64(7));
        out.dedup();
        let step = f64::from(out[2] - out[1]) * 0.0001;
        assert!(
            (step - f64::from(q.disparity_step) * 9.0).abs() < 0.004,
            "{step}"
        );
    }

    /// The axial noise is Gaussian with `sigma(z) = a + b z^2` at every
    /// depth: its standard deviation within 3 % of the model's, and the
    /// share of readings within one and two deviations of the true depth
    /// that of a normal distribution (68.3 % and 95.4 %; a uniform error of
    /// the same spread would give 57.7 % and 100 %).
    #[test]
    fn axial_noise_is_gaussian_with_the_stated_sigma() {
        let m = NoiseModel {
            disparity_step: 0.0,
            random_dropout: 0.0,
            ..NoiseModel::kinect_v1()
        };
        for (seed, depth) in [(1u64, 1.0f32), (2, 3.0), (3, 5.0)] {
            let z = vec![depth; 40_000];
            let out = m.apply(&z, 200, 0.0001, &mut Pcg64Mcg::seed_from_u64(seed));
            let err: Vec<f64> = out
                .iter()
                .map(|&u| f64::from(u) * 0.0001 - f64::from(depth))
                .collect();
            let n = err.len() as f64;
            let mean = err.iter().sum::<f64>() / n;
            let sd = (err.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / n).sqrt();
            let sigma = f64::from(m.sigma(depth));
            assert!(mean.abs() < 0.05 * sigma, "z {depth}: mean {mean}");
            assert!(
                (sd / sigma - 1.0).abs() < 0.03,
                "z {depth}: sd {sd} vs {sigma}"
            );
            let within = |k: f64| err.iter().filter(|e| e.abs() <= k * sigma).count() as f64 / n;
            let (one, two) = (within(1.0), within(2.0));
            assert!(
                (one - 0.683).abs() < 0.015,
                "z {depth}: {one} within 1 sigma"
            );
            assert!(
                (two - 0.954).abs() < 0.008,
                "z {depth}: {two} within 2 sigma"
            );
        }
    }

    #[test]
    fn far_side_of_an_edge_drops_out() {
        let m = NoiseModel {
            edge_dropout: 1.0,
            ..NoiseModel::none()
        };
        // a near column at u = 2 in front of a far wall
        let z: Vec<f32> = (0..25)
            .map(|i| if i % 5 == 2 { 1.0 } else { 3.0 })
            .collect();
        let out = m.apply(&z, 5, 0.001, &mut Pcg64Mcg::seed_from_u64(3));
        for v in 0..5 {
            assert_eq!(&out[v * 5..v * 5 + 5], &[3000, 0, 1000, 0, 3000]);
        }
    }

    #[test]
    fn a_grazing_surface_is_not_an_edge() {
        let m = NoiseModel {
            edge_dropout: 1.0,
            ..NoiseModel::none()
        };
        // a far floor: depth grows 10 cm a row, smoothly
        let z: Vec<f32> = (0..25).map(|i| 3.0 + (i / 5) as f32 * 0.1).collect();
        let out = m.apply(&z, 5, 0.001, &mut Pcg64Mcg::seed_from_u64(3));
        assert!(out.iter().all(|&d| d > 0), "{out:?}");
    }

    #[test]
    fn parameters_are_validated() {
        assert!(NoiseModel::kinect_v1().validate().is_ok());
        assert!(NoiseModel::none().validate().is_ok());
        let bad = [
            NoiseModel {
                sigma_b: -1.0,
                ..NoiseModel::none()
            },
            NoiseModel {
                edge_dropout: 1.5,
                ..NoiseModel::none()
            },
            NoiseModel {
                random_dropout: f32::NAN,
                ..NoiseModel::none()
            },
            NoiseModel {
                min_range: 2.0,
                max_range: 1.0,
                ..NoiseModel::none()
            },
        ];
        for m in bad {
            assert!(
                matches!(m.validate(), Err(Error::InvalidParameter { .. })),
                "{m:?}"
            );
        }
    }
}
