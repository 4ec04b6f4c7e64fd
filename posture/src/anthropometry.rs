//! The body proportions `posture` assumes, in one place, each with where it
//! comes from.
//!
//! Every constant is a share of the body height `H` unless it says
//! otherwise. Most come from the segment proportions of Drillis & Contini
//! (1966) as tabulated in Winter, *Biomechanics and Motor Control of Human
//! Movement* (4th ed., 2009, fig. 4.1), or from adult anthropometric
//! tables (NASA-STD-3000); where a value was chosen for this project or
//! measured on its clips, the constant says so.
//!
//! Not here, because they are not `posture`'s: the DH model's link lengths
//! for an average adult, which `dh-skeleton` keeps with its model table
//! ([`dh_skeleton::HumanModel::average_adult_lengths`], Winter's
//! proportions), and the capsule body of the synthetic camera, which
//! `posture-synth` keeps with its renderer.

// --- The fitted body's thickness (`body::LinkKind::radius_ratio`) -------
//
// Half-thickness of each body part: the distance from the bone's axis to
// the skin a depth camera sees. From adult anthropometry (segment
// circumferences / 2 pi, trunk depth / 2; e.g. NASA-STD-3000 and Winter's
// tables), rounded.

/// Head: about 0.09 m at 1.7 m (adult anthropometry, rounded; see above).
pub const HEAD_RADIUS: f32 = 0.052;
/// Shoulder girdle, centre to one shoulder (adult anthropometry, rounded).
pub const SHOULDER_GIRDLE_RADIUS: f32 = 0.035;
/// Spine: the trunk's half-depth, about 0.10 m at 1.7 m (trunk depth / 2,
/// adult anthropometry, rounded).
pub const SPINE_RADIUS: f32 = 0.060;
/// A side of the trunk (adult anthropometry, rounded).
pub const FLANK_RADIUS: f32 = 0.045;
/// Pelvis, centre to one hip (adult anthropometry, rounded).
pub const PELVIS_RADIUS: f32 = 0.045;
/// Upper arm: about 0.045 m (circumference / 2 pi, adult anthropometry,
/// rounded).
pub const UPPER_ARM_RADIUS: f32 = 0.026;
/// Forearm: about 0.035 m (circumference / 2 pi, adult anthropometry,
/// rounded).
pub const FOREARM_RADIUS: f32 = 0.021;
/// Thigh: about 0.07 m (circumference / 2 pi, adult anthropometry,
/// rounded).
pub const THIGH_RADIUS: f32 = 0.040;
/// Shank: about 0.05 m (circumference / 2 pi, adult anthropometry,
/// rounded).
pub const SHANK_RADIUS: f32 = 0.029;
/// Hand: about 0.027 m (adult anthropometry, rounded).
pub const HAND_RADIUS: f32 = 0.016;
/// Foot: about 0.037 m (adult anthropometry, rounded).
pub const FOOT_RADIUS: f32 = 0.022;

// --- The fitted body's extremities and trunk (`body`) --------------------

/// The fitted hand's length, wrist to about the middle finger's second
/// knuckle, as a share of the forearm (not of `H`): about 13 cm on a
/// 1.75 m adult. A whole hand reaches 0.108 H (Winter), 0.74 of the
/// forearm, but the fingers beyond the second knuckle are thin or curled
/// and seldom reach a depth camera's cloud, and renderers draw the hand as
/// a short capsule about the palm (`posture render`: wrist to the second
/// knuckle). A hand drawn to the fingertips outreached the evidence: the
/// fit shortened the forearm to pull the tips in and lengthened the upper
/// arm to keep the reach, the elbow 3 cm too far out and the palm 4 cm
/// short on every suite source (`benches/BENCHMARKS.md`, session 19).
pub const HAND_PER_FOREARM: f32 = 0.5;

/// Where the sequence format's hand joint (the centre of the palm) lies on
/// the fitted hand ([`HAND_PER_FOREARM`]): this share of the way from the
/// wrist (the DH chain's end joint, which the fit places) to the hand's
/// end, a third of the forearm beyond the wrist: 8.5 cm on a 1.75 m adult,
/// where the sequence format puts it (`docs/sequence-format.md`; Kinect's
/// hand joint lies 7-9 cm beyond its wrist in MSR Action3D and UTKinect).
pub const PALM_ALONG_HAND: f32 = 2.0 / 3.0;

/// Ankle-to-toe reach, forward, as a share of the shank (not of `H`): about
/// 0.11 H over 0.246 H (Winter's foot length 0.152 H less the heel behind
/// the ankle).
pub const FOOT_PER_SHANK: f32 = 0.45;

/// How far the toes lie below the ankle, along the shank, as a share of the
/// shank. A project choice: its origin is not stated.
pub const TOE_DROP_PER_SHANK: f32 = 0.12;

/// Share of the DH table's lateral offset of the chest rib points (0.75 l2
/// from the spine) kept in the fitted body. With the flank radius
/// ([`FLANK_RADIUS`], 0.045 H) the table's points would put the flank
/// surface at about 0.12 H from the spine, where a real chest is about
/// 0.17 H broad (half-breadth 0.085 H; NASA-STD-3000 anthropometry): at half
/// the offset the flank surface lies at 0.084 H. A trunk drawn too broad
/// makes the silhouette terms prefer a trunk turned side-on, whose
/// projection is narrower.
pub const CHEST_RIB_INSET: f32 = 0.5;

/// Share of the waist rib points' offset (l6, the hip joint half-distance)
/// kept: the flank surface then lies at about 0.08 H, the waist's
/// half-breadth. The share is a project choice (no source is stated for the
/// waist breadth).
pub const WAIST_RIB_INSET: f32 = 0.65;

// --- The average adult the tracker starts from (`tracker`) ---------------

/// Shoulder joint half-distance. Winter's 0.259 H shoulder width (the
/// `dh-skeleton` default for `l2`) is a breadth across the deltoids; the
/// glenohumeral joint centres lie about 4 cm inside each side, about 0.21 H
/// apart.
pub const SHOULDER_HALF_WIDTH: f32 = 0.105;

/// Hip joint half-distance. Winter's 0.191 H hip width (the `dh-skeleton`
/// default for `l6`) is the breadth across the greater trochanters; the hip
/// joint centres sit about 6-7 cm inside them, about 0.11 H apart.
pub const HIP_HALF_WIDTH: f32 = 0.055;

/// Hip-joint-centre to shoulder-joint-centre distance (`l5`, the torso).
/// Winter's 0.288 H (the `dh-skeleton` default) runs from the greater
/// trochanter (0.530 H) to the acromion (0.818 H); the glenohumeral joint
/// centres lie about 4-5 cm below the acromion, so the joint centres are
/// about 0.26 H apart. The initial step cannot tell the torso from the legs
/// (they share one scale), so this split is what places the hips: measured
/// in `benches/BENCHMARKS.md`.
pub const TORSO_LENGTH: f32 = 0.26;

/// The upper arm (`l3`) from the shoulder joint's centre, as a share of
/// the acromion-to-elbow length (Drillis & Contini's 0.186 H, the
/// `dh-skeleton` default): the glenohumeral centre lies about 4-5 cm below
/// the acromion (as for [`TORSO_LENGTH`]), so shoulder and elbow centres are
/// about 0.16 H apart. Skeleton sources agree: the CMU rigs, MSR Action3D's
/// and UTKinect's Kinect skeletons put the elbow 25-27 cm from the
/// shoulder. It is the average adult's split of the arm: a start from
/// standing uses it as it is, a T-pose scales shoulder width, upper arm and
/// forearm together (a straight arm cannot show where its joints lie) and
/// keeps the split (`benches/BENCHMARKS.md`, sessions 15 and 19).
pub const UPPER_ARM_FROM_JOINT_CENTRE: f32 = 0.86;

/// The height (metres) the tracker assumes before a frame gives one. A
/// project choice (an adult of about average height).
pub const DEFAULT_HEIGHT: f32 = 1.7;

/// The body heights (metres) the tracker accepts; a height hint outside is
/// clamped. A project choice.
pub const HEIGHT_RANGE: (f32, f32) = (1.0, 2.2);

// --- The fitness's stance term (`fitness`) -------------------------------

/// Ankle (lateral malleolus) height above the floor, for a foot standing
/// flat: 0.039 H (Winter, *Biomechanics and Motor Control of Human
/// Movement*, 4th ed., 2009, fig. 4.1).
pub const ANKLE_HEIGHT: f32 = 0.039;

// --- Stature from a skeleton (`PostureRules`) ----------------------------

/// Leg length, hip joint to ankle: thigh 0.245 H plus shank 0.246 H
/// (Drillis & Contini, as tabulated in Winter, fig. 4.1).
pub const LEG_FRACTION: f32 = 0.245 + 0.246;

/// Torso length, hip joint to shoulder: 0.818 H (acromion) less 0.530 H
/// (greater trochanter) (Drillis & Contini, as tabulated in Winter,
/// fig. 4.1).
pub const TORSO_FRACTION: f32 = 0.818 - 0.530;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sums_are_the_tabulated_proportions() {
        assert!((LEG_FRACTION - 0.491).abs() < 1e-6);
        assert!((TORSO_FRACTION - 0.288).abs() < 1e-6);
        // The joint-centre torso is shorter than the landmark torso.
        const { assert!(TORSO_LENGTH < TORSO_FRACTION) };
    }
}
