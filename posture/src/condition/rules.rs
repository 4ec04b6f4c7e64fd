//! Posture labels from a skeleton and the floor, by documented rules (see
//! [`PostureRules`]).

use dh_skeleton::Joint;
use glam::Vec3;

use crate::anthropometry::{LEG_FRACTION, TORSO_FRACTION};
use crate::{Error, Label, Plane, Skeleton};

/// Thresholds of the posture rules; heights are fractions of the stature
/// `H`, angles are degrees.
///
/// Features (all from one frame): the torso's inclination from the floor's
/// normal (the `center_hip` → `center_shoulder` axis), the heights of
/// `center_hip` and `head` above the floor, the flexion of each knee (180
/// degrees minus the hip–knee–foot angle, 0 for a straight leg) and the
/// inclination of the thighs from straight down (0 standing, 90 seated). Heights
/// are compared as fractions of the person's stature `H`, estimated from the
/// skeleton's own segment lengths so the rules fit children and tall adults.
///
/// Anthropometry (Drillis & Contini 1966, as tabulated in Winter,
/// *Biomechanics and Motor Control of Human Movement*, 4th ed., fig. 4.1):
/// standing, the hip joint is at about 0.53 H, the knee at 0.285 H, the ankle
/// at 0.039 H; thigh 0.245 H, shank 0.246 H; hip to shoulder 0.288 H. Seated
/// on a chair (seat at the popliteal height, about 0.25 H), the hip joint is at
/// about 0.30 H. Lying on the floor, hip and head are below about 0.15 H.
///
/// The rules, checked in this order (first match wins):
///
/// | label | rule |
/// |---|---|
/// | lying | torso ≥ `lying_min_inclination_deg` from vertical, hip ≤ `lying_max_hip`·H, head ≤ `lying_max_head`·H |
/// | standing | torso < `bending_min_inclination_deg`, hip ≥ `standing_min_hip`·H, and the straighter knee flexed ≤ `standing_max_knee_flexion_deg` or the thighs (mean) ≤ `standing_max_thigh_inclination_deg` from straight down |
/// | bending | torso ≥ `bending_min_inclination_deg`, hip ≥ `bending_min_hip`·H |
/// | sitting | torso ≤ `sitting_max_inclination_deg`, hip ≤ `sitting_max_hip`·H, thighs (mean) ≥ `sitting_min_thigh_inclination_deg` from straight down (on a chair, on the floor with the legs out, on the heels) |
/// | other | anything else (kneeling upright, all fours, a deep squat leaning far forward...) |
///
/// The format has no squatting label: a squat with the torso within
/// `sitting_max_inclination_deg` of vertical is sitting.
///
/// `falling` is never given per frame: a fall is an event over time
/// ([`FallDetector`](super::FallDetector)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PostureRules {
    /// Torso inclination from vertical at and above which the torso counts as
    /// bent forward (default 30): upright standing and walking stay within
    /// about 15 degrees, a stoop to pick something up passes 45.
    pub bending_min_inclination_deg: f32,
    /// Lowest hip height of a standing person (default 0.42 H): halfway
    /// between standing (0.53 H) and sitting on a chair (0.30 H).
    pub standing_min_hip: f32,
    /// Most flexion of the straighter knee while standing (default 35):
    /// stance knees stay below about 20 degrees in gait; the swing knee (up
    /// to 60) is the other one.
    pub standing_max_knee_flexion_deg: f32,
    /// Most mean thigh inclination from straight down at which a person
    /// with both knees bent still stands (default 30): with the thighs
    /// under an upright torso and the hips high, bent knees are soft knees
    /// (or a depth skeleton's noisy shanks), not a seat. Walking swings each
    /// thigh up to about 25 degrees.
    pub standing_max_thigh_inclination_deg: f32,
    /// Lowest hip height while bending (default 0.30 H): a stoop keeps the
    /// hips near standing height, a stoop with soft knees lowers them to about
    /// 0.45 H, and picking something up from the floor with bent knees to
    /// about 0.35 H; below this the person is on all fours (0.27 H) or
    /// squatting.
    pub bending_min_hip: f32,
    /// Highest hip height while sitting (default 0.60 H): the rule needs the
    /// thighs raised and is checked after standing, so its bound only
    /// excludes hips above standing height (0.53 H to the hip joint, some
    /// 0.06 H more to a depth camera's hip); a bar stool or a chair's edge
    /// leaves the hips well above a chair's 0.30 H.
    pub sitting_max_hip: f32,
    /// Most torso inclination while sitting (default 45): people lean back or
    /// forward in a chair by up to about 30 degrees.
    pub sitting_max_inclination_deg: f32,
    /// Least mean thigh inclination from straight down for sitting (default
    /// 45): seated on a chair or on the floor the thighs are near horizontal
    /// (90); kneeling upright they are vertical (0), with the hips as low as
    /// on a chair (0.28 H).
    pub sitting_min_thigh_inclination_deg: f32,
    /// Least torso inclination for lying (default 60).
    pub lying_min_inclination_deg: f32,
    /// Highest hip height for lying (default 0.22 H, about 0.38 m for a
    /// 1.75 m adult: the floor or a low mattress, not all fours at 0.27 H).
    pub lying_max_hip: f32,
    /// Highest head height for lying (default 0.35 H; a raised head on a
    /// pillow still counts).
    pub lying_max_head: f32,
    /// Stature used when the skeleton's own estimate is outside
    /// `[min_body_height, max_body_height]` (default 1.70 m).
    pub default_body_height: f32,
    /// Smallest plausible stature estimate, metres (default 0.9).
    pub min_body_height: f32,
    /// Largest plausible stature estimate, metres (default 2.3).
    pub max_body_height: f32,
}

impl Default for PostureRules {
    fn default() -> Self {
        PostureRules {
            bending_min_inclination_deg: 30.0,
            standing_min_hip: 0.42,
            standing_max_knee_flexion_deg: 35.0,
            standing_max_thigh_inclination_deg: 30.0,
            bending_min_hip: 0.30,
            sitting_max_hip: 0.60,
            sitting_max_inclination_deg: 45.0,
            sitting_min_thigh_inclination_deg: 45.0,
            lying_min_inclination_deg: 60.0,
            lying_max_hip: 0.22,
            lying_max_head: 0.35,
            default_body_height: 1.70,
            min_body_height: 0.9,
            max_body_height: 2.3,
        }
    }
}

/// The features the rules look at, measured on one skeleton.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PostureFeatures {
    /// Angle between the torso axis (`center_hip` → `center_shoulder`) and
    /// the floor's up normal, degrees: 0 upright, 90 horizontal.
    pub torso_inclination_deg: f32,
    /// Height of `center_hip` above the floor, metres.
    pub hip_height: f32,
    /// Height of `head` above the floor, metres.
    pub head_height: f32,
    /// Stature `H` used to scale the heights, metres (from the segment
    /// lengths, or the default when that estimate is implausible).
    pub body_height: f32,
    /// Whether `body_height` came from the skeleton (false: the default).
    pub body_height_measured: bool,
    /// Left knee flexion, degrees (0 straight).
    pub left_knee_flexion_deg: f32,
    /// Right knee flexion, degrees.
    pub right_knee_flexion_deg: f32,
    /// Mean angle of the two thighs (hip → knee) from straight down (the
    /// floor's downward normal), degrees: 0 standing, about 90 seated.
    pub thigh_inclination_deg: f32,
}

impl PostureFeatures {
    /// `hip_height / body_height`.
    #[must_use]
    pub fn hip_fraction(&self) -> f32 {
        self.hip_height / self.body_height
    }

    /// `head_height / body_height`.
    #[must_use]
    pub fn head_fraction(&self) -> f32 {
        self.head_height / self.body_height
    }
}

/// A label with the features it was decided on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Classification {
    /// The posture label (never [`Label::Falling`]).
    pub label: Label,
    /// The measured features.
    pub features: PostureFeatures,
}

/// A [`PostureRules`] threshold that breaks one of its invariants.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PostureRulesError {
    /// A height threshold outside `(0, 1.5]` (a fraction of the stature).
    #[error("posture rule {name} must be a fraction of body height in (0, 1.5], got {value}")]
    Fraction {
        /// The threshold.
        name: &'static str,
        /// The value given.
        value: f32,
    },
    /// An angle threshold outside `(0, 180)` degrees.
    #[error("posture rule {name} must be an angle in (0, 180) degrees, got {value}")]
    Angle {
        /// The threshold.
        name: &'static str,
        /// The value given.
        value: f32,
    },
    /// The stature bounds out of order, not positive or not finite: they
    /// must satisfy `0 < min_body_height <= default_body_height <=
    /// max_body_height < inf` (and `min_body_height < max_body_height`).
    #[error(
        "posture rules need 0 < min_body_height <= default_body_height <= max_body_height, \
         got {min} <= {default} <= {max}"
    )]
    BodyHeights {
        /// [`PostureRules::min_body_height`].
        min: f32,
        /// [`PostureRules::default_body_height`].
        default: f32,
        /// [`PostureRules::max_body_height`].
        max: f32,
    },
}

/// Posture rules whose invariants hold (made by [`PostureRules::check`]);
/// they read as the [`PostureRules`] they were checked from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckedPostureRules(PostureRules);

impl std::ops::Deref for CheckedPostureRules {
    type Target = PostureRules;

    fn deref(&self) -> &PostureRules {
        &self.0
    }
}

impl PostureRules {
    /// Checks that fractions are in `(0, 1.5]`, angles in `(0, 180)`, and the
    /// stature bounds ordered and positive, into the checked form.
    ///
    /// # Errors
    /// The [`PostureRulesError`] of the first threshold that breaks its
    /// invariant.
    pub fn check(self) -> Result<CheckedPostureRules, PostureRulesError> {
        self.invariants()?;
        Ok(CheckedPostureRules(self))
    }

    /// Checks the thresholds; see [`PostureRules::check`].
    ///
    /// # Errors
    /// [`Error::PostureRules`] naming the first broken invariant.
    pub fn validate(&self) -> Result<(), Error> {
        Ok(self.invariants()?)
    }

    fn invariants(&self) -> Result<(), PostureRulesError> {
        let fractions = [
            ("standing_min_hip", self.standing_min_hip),
            ("bending_min_hip", self.bending_min_hip),
            ("sitting_max_hip", self.sitting_max_hip),
            ("lying_max_hip", self.lying_max_hip),
            ("lying_max_head", self.lying_max_head),
        ];
        for (name, value) in fractions {
            if !(value > 0.0 && value <= 1.5) {
                return Err(PostureRulesError::Fraction { name, value });
            }
        }
        let angles = [
            (
                "bending_min_inclination_deg",
                self.bending_min_inclination_deg,
            ),
            (
                "standing_max_knee_flexion_deg",
                self.standing_max_knee_flexion_deg,
            ),
            (
                "standing_max_thigh_inclination_deg",
                self.standing_max_thigh_inclination_deg,
            ),
            (
                "sitting_max_inclination_deg",
                self.sitting_max_inclination_deg,
            ),
            (
                "sitting_min_thigh_inclination_deg",
                self.sitting_min_thigh_inclination_deg,
            ),
            ("lying_min_inclination_deg", self.lying_min_inclination_deg),
        ];
        for (name, value) in angles {
            if !(value > 0.0 && value < 180.0) {
                return Err(PostureRulesError::Angle { name, value });
            }
        }
        let (lo, hi, def) = (
            self.min_body_height,
            self.max_body_height,
            self.default_body_height,
        );
        if !(lo > 0.0 && lo < hi && hi.is_finite() && def >= lo && def <= hi) {
            return Err(PostureRulesError::BodyHeights {
                min: lo,
                default: def,
                max: hi,
            });
        }
        Ok(())
    }

    /// Measures the features of `s` relative to `floor`. A skeleton with a
    /// non-finite joint gives non-finite features.
    #[must_use]
    pub fn features(&self, s: &Skeleton, floor: &Plane) -> PostureFeatures {
        let hip = s.get(Joint::CenterHip);
        let torso = s.get(Joint::CenterShoulder) - hip;
        let torso_inclination_deg = angle_deg(torso, floor.normal());
        let down = -floor.normal();
        let leg = |h: Joint, k: Joint, f: Joint| {
            let (h, k, f) = (s.get(h), s.get(k), s.get(f));
            let flexion = 180.0 - angle_deg(h - k, f - k);
            (
                flexion,
                angle_deg(k - h, down),
                h.distance(k) + k.distance(f),
            )
        };
        let (left_knee_flexion_deg, left_thigh, left_len) =
            leg(Joint::LeftHip, Joint::LeftKnee, Joint::LeftFoot);
        let (right_knee_flexion_deg, right_thigh, right_len) =
            leg(Joint::RightHip, Joint::RightKnee, Joint::RightFoot);
        let from_legs = 0.5 * (left_len + right_len) / LEG_FRACTION;
        let from_torso = torso.length() / TORSO_FRACTION;
        let estimate = 0.5 * (from_legs + from_torso);
        let measured = estimate >= self.min_body_height && estimate <= self.max_body_height;
        PostureFeatures {
            torso_inclination_deg,
            hip_height: floor.height(hip),
            head_height: floor.height(s.get(Joint::Head)),
            body_height: if measured {
                estimate
            } else {
                self.default_body_height
            },
            body_height_measured: measured,
            left_knee_flexion_deg,
            right_knee_flexion_deg,
            thigh_inclination_deg: 0.5 * (left_thigh + right_thigh),
        }
    }

    /// Labels a skeleton by the rules of [`PostureRules`].
    /// A skeleton with a non-finite joint is [`Label::Other`].
    ///
    /// ```
    /// use glam::Vec3;
    /// use posture::{Joint, Label, Plane, PostureRules, Skeleton};
    ///
    /// // the floor 1.2 m below a level camera (y down); a person 3 m ahead
    /// let floor = Plane::from_coefficients([0.0, -1.0, 0.0, 1.2])?;
    /// let at = |x: f32, height: f32| Vec3::new(x, 1.2 - height, 3.0);
    /// let mut s = Skeleton { joints: [Vec3::ZERO; 16] };
    /// for (joint, x, height) in [
    ///     (Joint::Head, 0.0, 1.66),
    ///     (Joint::CenterShoulder, 0.0, 1.43),
    ///     (Joint::LeftShoulder, 0.2, 1.43),
    ///     (Joint::RightShoulder, -0.2, 1.43),
    ///     (Joint::LeftElbow, 0.2, 1.1),
    ///     (Joint::RightElbow, -0.2, 1.1),
    ///     (Joint::LeftHand, 0.2, 0.85),
    ///     (Joint::RightHand, -0.2, 0.85),
    ///     (Joint::CenterTorso, 0.0, 1.18),
    ///     (Joint::CenterHip, 0.0, 0.93),
    ///     (Joint::LeftHip, 0.1, 0.93),
    ///     (Joint::RightHip, -0.1, 0.93),
    ///     (Joint::LeftKnee, 0.1, 0.5),
    ///     (Joint::RightKnee, -0.1, 0.5),
    ///     (Joint::LeftFoot, 0.1, 0.07),
    ///     (Joint::RightFoot, -0.1, 0.07),
    /// ] {
    ///     s.joints[joint.index()] = at(x, height);
    /// }
    /// let c = PostureRules::default().classify(&s, &floor);
    /// assert_eq!(c.label, Label::Standing);
    /// assert!(c.features.torso_inclination_deg < 1.0);
    /// assert!((c.features.body_height - 1.74).abs() < 0.02);
    /// # Ok::<(), posture::Error>(())
    /// ```
    #[must_use]
    pub fn classify(&self, s: &Skeleton, floor: &Plane) -> Classification {
        let features = self.features(s, floor);
        Classification {
            label: self.label(&features),
            features,
        }
    }

    /// The label of already measured features.
    #[must_use]
    pub fn label(&self, f: &PostureFeatures) -> Label {
        let incl = f.torso_inclination_deg;
        let (hip, head) = (f.hip_fraction(), f.head_fraction());
        let straighter = f.left_knee_flexion_deg.min(f.right_knee_flexion_deg);
        let thigh = f.thigh_inclination_deg;
        let finite = [incl, hip, head, straighter, thigh];
        if !finite.iter().all(|v| v.is_finite()) {
            return Label::Other;
        }
        if incl >= self.lying_min_inclination_deg
            && hip <= self.lying_max_hip
            && head <= self.lying_max_head
        {
            Label::Lying
        } else if incl < self.bending_min_inclination_deg
            && hip >= self.standing_min_hip
            && (straighter <= self.standing_max_knee_flexion_deg
                || thigh <= self.standing_max_thigh_inclination_deg)
        {
            Label::Standing
        } else if incl >= self.bending_min_inclination_deg && hip >= self.bending_min_hip {
            Label::Bending
        } else if incl <= self.sitting_max_inclination_deg
            && hip <= self.sitting_max_hip
            && thigh >= self.sitting_min_thigh_inclination_deg
        {
            Label::Sitting
        } else {
            Label::Other
        }
    }
}

/// The angle between two vectors, degrees (NaN if either is zero or NaN).
fn angle_deg(a: Vec3, b: Vec3) -> f32 {
    let denom = a.length() * b.length();
    if denom.is_nan() || denom <= 0.0 {
        return f32::NAN;
    }
    (a.dot(b) / denom).clamp(-1.0, 1.0).acos().to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_values_rejected() {
        assert!(PostureRules::default().validate().is_ok());
        let bad = PostureRules {
            lying_max_hip: 0.0,
            ..PostureRules::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(Error::PostureRules(PostureRulesError::Fraction {
                name: "lying_max_hip",
                ..
            }))
        ));
        let bad = PostureRules {
            sitting_max_inclination_deg: f32::NAN,
            ..PostureRules::default()
        };
        assert!(bad.validate().is_err());
        assert!(matches!(
            bad.check(),
            Err(PostureRulesError::Angle {
                name: "sitting_max_inclination_deg",
                ..
            })
        ));
        let bad = PostureRules {
            default_body_height: 3.0,
            ..PostureRules::default()
        };
        assert_eq!(
            bad.check(),
            Err(PostureRulesError::BodyHeights {
                min: 0.9,
                default: 3.0,
                max: 2.3
            })
        );
    }

    #[test]
    fn non_finite_skeleton_is_other() {
        let floor = Plane::from_coefficients([0.0, -1.0, 0.0, 1.2]).unwrap();
        let s = Skeleton {
            joints: [Vec3::splat(f32::NAN); 16],
        };
        assert_eq!(
            PostureRules::default().classify(&s, &floor).label,
            Label::Other
        );
        let s = Skeleton {
            joints: [Vec3::ZERO; 16],
        };
        assert_eq!(
            PostureRules::default().classify(&s, &floor).label,
            Label::Other
        );
    }
}
