//! Parameters of the foreground extraction, with their documented defaults.

use crate::Error;

/// Parameters of [`ForegroundExtractor`](super::ForegroundExtractor).
///
/// The depth-dependent thresholds have the form `t(z) = min + quadratic * z^2`
/// (metres, `z` in metres) because the axial noise and the quantisation step
/// of structured-light and time-of-flight sensors grow with the square of the
/// distance: for Kinect v1 the random error reaches about 4 cm and the depth
/// step about 7 cm at 5 m (Khoshelham & Elberink 2012, "Accuracy and
/// resolution of Kinect depth data for indoor mapping applications",
/// Sensors 12(2)), i.e. a step of about `2.8 mm * z^2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForegroundParams {
    /// Background subtraction: a pixel is foreground when it is closer than
    /// the background by more than `t(z) = bg_threshold_min +
    /// bg_threshold_quadratic * z^2`. Default 0.04 m.
    pub bg_threshold_min: f32,
    /// See `bg_threshold_min`. Default 0.008 m per m^2 (0.07 m at 2.5 m,
    /// 0.24 m at 5 m: about six Kinect v1 noise standard deviations).
    pub bg_threshold_quadratic: f32,
    /// Side of the median (majority-vote) filter on the mask: 1 (off), 3 or 5.
    /// Default 3 (as in the paper, section 4: "we also applied the median
    /// filter").
    pub median_size: usize,
    /// Readings nearer than this (metres) are ignored. Default 0.3 m.
    pub min_depth: f32,
    /// Readings farther than this (metres) are ignored. Default 10 m.
    pub max_depth: f32,
    /// Points less than this high above the floor plane (when one is given)
    /// are removed, as are points below it. Default 0.05 m.
    pub floor_margin: f32,
    /// Connected components: two neighbouring pixels (8-neighbourhood) belong
    /// together when their depths differ by at most `continuity_min +
    /// continuity_quadratic * z^2`, so that a person touching a wall or
    /// standing on the floor is cut from it at the depth step. Default 0.08 m.
    pub continuity_min: f32,
    /// See `continuity_min`. Default 0.01 m per m^2 (0.14 m at 2.5 m).
    pub continuity_quadratic: f32,
    /// The largest component (by metric surface area, each pixel counting
    /// `z^2 / (fx fy)` square metres) is kept only when it is at least this
    /// large; otherwise the foreground is empty (nobody there). Default
    /// 0.05 m^2 (a person seen from the front is about 0.5-0.7 m^2).
    pub min_component_area: f32,
    /// A smaller component at most this far (metres, between bounding
    /// boxes) from the person joins it: a part cut off by a depth step or a
    /// line of missing pixels (default 0.10 m; 0 keeps the largest
    /// component alone).
    pub attach_distance: f32,
    /// The smallest part that may join (square metres, default 0.002: about
    /// a hand).
    pub min_part_area: f32,
    /// Running background built from the sequence: the number of frames
    /// sampled, evenly spaced over the sequence. Default 32.
    pub learn_frames: usize,
    /// Running background: a pixel's background is the farthest depth seen in
    /// at least this many sampled frames (within `t(z)` of each other), so
    /// that a single far outlier does not become the background. Default 2.
    pub learn_support: usize,
    /// Running background, online update: a reading within `t(z)` of the
    /// background pulls it by this fraction (exponential running mean). 0
    /// keeps the learned background fixed (no pull, no replacement). Default
    /// 0.05.
    pub update_rate: f32,
    /// Running background, online update: a pixel whose reading is farther
    /// than the background by more than `t(z)` in this many consecutive
    /// frames takes that reading as its background (the scene revealed behind
    /// a person who stood there while learning). Consecutive, so that a
    /// single far noise spike does not push the background back. Default 3.
    pub reveal_frames: usize,
}

impl Default for ForegroundParams {
    fn default() -> Self {
        ForegroundParams {
            bg_threshold_min: 0.04,
            bg_threshold_quadratic: 0.008,
            median_size: 3,
            min_depth: 0.3,
            max_depth: 10.0,
            floor_margin: 0.05,
            continuity_min: 0.08,
            continuity_quadratic: 0.01,
            min_component_area: 0.05,
            attach_distance: 0.10,
            min_part_area: 0.002,
            learn_frames: 32,
            learn_support: 2,
            update_rate: 0.05,
            reveal_frames: 3,
        }
    }
}

/// A [`ForegroundParams`] setting that breaks one of its invariants.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ForegroundParamsError {
    /// A threshold, depth, margin, area or distance that is negative or not
    /// finite.
    #[error("foreground setting {name} must be finite and non-negative, got {value}")]
    Negative {
        /// The setting.
        name: &'static str,
        /// The value given.
        value: f32,
    },
    /// [`ForegroundParams::max_depth`] not finite or not above
    /// [`ForegroundParams::min_depth`].
    #[error(
        "foreground setting max_depth must be finite and above min_depth {min_depth}, \
         got {max_depth}"
    )]
    MaxDepth {
        /// The nearest depth kept.
        min_depth: f32,
        /// The farthest depth kept, as given.
        max_depth: f32,
    },
    /// [`ForegroundParams::median_size`] other than 1, 3 or 5.
    #[error("foreground setting median_size must be 1, 3 or 5, got {0}")]
    MedianSize(usize),
    /// [`ForegroundParams::learn_frames`] or
    /// [`ForegroundParams::learn_support`] is zero.
    #[error("foreground setting {name} must be at least 1")]
    ZeroCount {
        /// The setting.
        name: &'static str,
    },
    /// [`ForegroundParams::reveal_frames`] outside `1..=255`.
    #[error("foreground setting reveal_frames must be in 1..=255, got {0}")]
    RevealFrames(usize),
    /// [`ForegroundParams::update_rate`] outside `[0, 1]` (or NaN).
    #[error("foreground setting update_rate must be in [0, 1], got {0}")]
    UpdateRate(f32),
}

/// Foreground settings whose invariants hold (made by
/// [`ForegroundParams::check`]); they read as the [`ForegroundParams`] they
/// were checked from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckedForegroundParams(ForegroundParams);

impl std::ops::Deref for CheckedForegroundParams {
    type Target = ForegroundParams;

    fn deref(&self) -> &ForegroundParams {
        &self.0
    }
}

impl ForegroundParams {
    /// Checks every setting into the checked form.
    ///
    /// # Errors
    /// The [`ForegroundParamsError`] of the first setting that breaks its
    /// invariant.
    pub fn check(self) -> Result<CheckedForegroundParams, ForegroundParamsError> {
        use ForegroundParamsError as E;
        for (name, value) in [
            ("bg_threshold_min", self.bg_threshold_min),
            ("bg_threshold_quadratic", self.bg_threshold_quadratic),
            ("min_depth", self.min_depth),
            ("floor_margin", self.floor_margin),
            ("continuity_min", self.continuity_min),
            ("continuity_quadratic", self.continuity_quadratic),
            ("min_component_area", self.min_component_area),
            ("attach_distance", self.attach_distance),
            ("min_part_area", self.min_part_area),
        ] {
            if !value.is_finite() || value < 0.0 {
                return Err(E::Negative { name, value });
            }
        }
        if !self.max_depth.is_finite() || self.max_depth <= self.min_depth {
            return Err(E::MaxDepth {
                min_depth: self.min_depth,
                max_depth: self.max_depth,
            });
        }
        if ![1, 3, 5].contains(&self.median_size) {
            return Err(E::MedianSize(self.median_size));
        }
        if self.learn_frames == 0 {
            return Err(E::ZeroCount {
                name: "learn_frames",
            });
        }
        if self.learn_support == 0 {
            return Err(E::ZeroCount {
                name: "learn_support",
            });
        }
        if self.reveal_frames == 0 || self.reveal_frames > 255 {
            return Err(E::RevealFrames(self.reveal_frames));
        }
        if !(0.0..=1.0).contains(&self.update_rate) {
            return Err(E::UpdateRate(self.update_rate));
        }
        Ok(CheckedForegroundParams(self))
    }

    /// Checks every setting; see [`ForegroundParams::check`].
    ///
    /// # Errors
    /// [`Error::ForegroundParams`] naming the first broken invariant.
    pub fn validate(&self) -> Result<(), Error> {
        self.check()?;
        Ok(())
    }

    /// The background threshold `t(z)` (metres) at depth `z` (metres).
    #[must_use]
    #[inline]
    pub fn bg_threshold(&self, z: f32) -> f32 {
        self.bg_threshold_min + self.bg_threshold_quadratic * z * z
    }

    /// The neighbour depth-continuity threshold (metres) at depth `z`.
    #[must_use]
    #[inline]
    pub fn continuity(&self, z: f32) -> f32 {
        self.continuity_min + self.continuity_quadratic * z * z
    }
}
