//! Temporal smoothing of the output joints: the One-Euro filter (Casiez,
//! Roussel and Vogel, "1€ Filter: A Simple Speed-based Low-pass Filter for
//! Noisy Input in Interactive Systems", CHI 2012).
//!
//! Each joint is a first-order low-pass filter whose cutoff rises with the
//! joint's speed: `cutoff = min_cutoff + beta * |velocity|`, the velocity
//! itself low-passed at `d_cutoff`. A joint at rest is smoothed hard (little
//! jitter), a fast one lightly (little lag). The filter's smoothing factor
//! for a step of `dt` seconds is `alpha = 1 / (1 + tau / dt)` with `tau = 1 /
//! (2 pi cutoff)` (the paper's eq. for `alpha`). Here a joint is filtered as
//! a 3-D point: one cutoff from the length of its velocity vector, so that
//! the result does not depend on the camera's axes.

use glam::Vec3;

/// What is wrong with the smoothing settings.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SmoothError {
    /// A cutoff frequency that is not finite and positive.
    #[error("--{name} must be a finite frequency above 0 Hz, got {value}")]
    Cutoff {
        /// The option.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A speed coefficient that is not finite and non-negative.
    #[error("--smooth-beta must be finite and at least 0, got {0}")]
    Beta(f64),
}

/// The One-Euro filter's settings, checked by [`OneEuroParams::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OneEuroParams {
    min_cutoff: f64,
    beta: f64,
    d_cutoff: f64,
}

impl OneEuroParams {
    /// Default minimum cutoff (Hz): the cutoff of a joint at rest. The
    /// paper starts its tuning from 1 Hz.
    pub const MIN_CUTOFF: f64 = 1.0;
    /// Default speed coefficient (Hz per m/s): a hand swinging at 2 m/s is
    /// filtered at 3 Hz, 53 ms of lag, instead of 160 ms at rest.
    pub const BETA: f64 = 1.0;
    /// Default cutoff of the velocity's own filter (Hz), the paper's 1 Hz.
    pub const D_CUTOFF: f64 = 1.0;

    /// Checked settings: cutoffs finite and above 0 Hz, `beta` finite and
    /// at least 0.
    pub fn new(min_cutoff: f64, beta: f64, d_cutoff: f64) -> Result<Self, SmoothError> {
        for (name, value) in [
            ("smooth-min-cutoff", min_cutoff),
            ("smooth-d-cutoff", d_cutoff),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(SmoothError::Cutoff { name, value });
            }
        }
        if !(beta.is_finite() && beta >= 0.0) {
            return Err(SmoothError::Beta(beta));
        }
        Ok(OneEuroParams {
            min_cutoff,
            beta,
            d_cutoff,
        })
    }

    /// `(min_cutoff, beta, d_cutoff)`.
    #[must_use]
    pub fn values(&self) -> (f64, f64, f64) {
        (self.min_cutoff, self.beta, self.d_cutoff)
    }
}

impl Default for OneEuroParams {
    fn default() -> Self {
        OneEuroParams {
            min_cutoff: Self::MIN_CUTOFF,
            beta: Self::BETA,
            d_cutoff: Self::D_CUTOFF,
        }
    }
}

/// The smoothing factor of a low-pass step of `dt` seconds at `cutoff` Hz.
fn alpha(cutoff: f64, dt: f64) -> f32 {
    let tau = 1.0 / (2.0 * std::f64::consts::PI * cutoff);
    (1.0 / (1.0 + tau / dt)) as f32
}

/// One point's filter state.
#[derive(Debug, Clone, Copy)]
struct PointState {
    x: Vec3,
    dx: Vec3,
}

/// One-Euro filters over the 16 joints of a run. A frame without a
/// skeleton resets them: the next skeleton starts afresh, unfiltered.
#[derive(Debug, Clone)]
pub struct JointSmoother {
    params: OneEuroParams,
    state: Option<([PointState; 16], f64)>,
}

impl JointSmoother {
    /// Filters with `params`, starting empty.
    #[must_use]
    pub fn new(params: OneEuroParams) -> Self {
        JointSmoother {
            params,
            state: None,
        }
    }

    /// Forgets the past (a frame without a skeleton).
    pub fn reset(&mut self) {
        self.state = None;
    }

    /// Filters the joints of the frame at `time` seconds; the first frame
    /// after a reset (or one not later than the last) is returned as given.
    pub fn filter(&mut self, joints: &[Vec3; 16], time: f64) -> [Vec3; 16] {
        let p = self.params;
        let next = match &self.state {
            Some((prev, t)) if time > *t => {
                let dt = time - t;
                let a_d = alpha(p.d_cutoff, dt);
                std::array::from_fn(|k| {
                    let s = prev[k];
                    let raw_dx = (joints[k] - s.x) / dt as f32;
                    let dx = s.dx.lerp(raw_dx, a_d);
                    let cutoff = p.min_cutoff + p.beta * f64::from(dx.length());
                    let x = s.x.lerp(joints[k], alpha(cutoff, dt));
                    PointState { x, dx }
                })
            }
            _ => joints.map(|x| PointState { x, dx: Vec3::ZERO }),
        };
        self.state = Some((next, time));
        next.map(|s| s.x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_are_checked() {
        assert!(OneEuroParams::new(1.0, 0.0, 1.0).is_ok());
        assert!(matches!(
            OneEuroParams::new(0.0, 1.0, 1.0),
            Err(SmoothError::Cutoff {
                name: "smooth-min-cutoff",
                ..
            })
        ));
        assert!(OneEuroParams::new(1.0, 1.0, f64::NAN).is_err());
        assert_eq!(
            OneEuroParams::new(1.0, -1.0, 1.0),
            Err(SmoothError::Beta(-1.0))
        );
    }

    #[test]
    fn jitter_is_reduced_and_a_still_point_stays_put() {
        let mut s = JointSmoother::new(OneEuroParams::default());
        let mut raw_err = 0.0f32;
        let mut out_err = 0.0f32;
        for i in 0..300 {
            // +-1 cm alternating noise around a still point at 2 m
            let noise = if i % 2 == 0 { 0.01 } else { -0.01 };
            let p = Vec3::new(0.0, 0.0, 2.0 + noise);
            let out = s.filter(&[p; 16], f64::from(i) / 30.0);
            if i > 30 {
                raw_err += noise.abs();
                out_err += (out[3].z - 2.0).abs();
            }
        }
        assert!(out_err < 0.3 * raw_err, "{out_err} vs {raw_err}");
    }

    #[test]
    fn a_fast_move_lags_less_than_a_fixed_filter_would() {
        // a joint moving at 2 m/s: the lag of the One-Euro filter against
        // that of a fixed 1 Hz low-pass (beta = 0)
        let lag = |beta: f64| {
            let mut s = JointSmoother::new(OneEuroParams::new(1.0, beta, 1.0).unwrap());
            let mut last = 0.0;
            for i in 0..90 {
                let t = f64::from(i) / 30.0;
                let x = 2.0 * t as f32;
                last = x - s.filter(&[Vec3::new(x, 0.0, 2.0); 16], t)[0].x;
            }
            last
        };
        let (fixed, adaptive) = (lag(0.0), lag(1.0));
        assert!(
            adaptive > 0.0 && adaptive < 0.5 * fixed,
            "{adaptive} vs {fixed}"
        );
    }

    #[test]
    fn a_reset_starts_afresh() {
        let mut s = JointSmoother::new(OneEuroParams::default());
        s.filter(&[Vec3::ZERO; 16], 0.0);
        s.reset();
        let p = Vec3::new(1.0, 2.0, 3.0);
        assert_eq!(s.filter(&[p; 16], 1.0 / 30.0)[0], p);
    }
}
