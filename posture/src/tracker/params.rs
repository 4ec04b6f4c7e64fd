//! The tracker's settings, and their check into a [`CheckedTrackerParams`]
//! (one [`TrackerParamsError`] variant per invariant, as `gng` and `pso`
//! check theirs).

use glam::Vec3;

use crate::fitness::FitnessParams;
use crate::Error;

/// Settings of the tracker.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackerParams {
    /// The fitness.
    pub fitness: FitnessParams,
    /// Particles of the initial step.
    pub init_particles: usize,
    /// Iterations of the initial step.
    pub init_iterations: usize,
    /// Particles of a fresh search's swarm (a second opinion on a poor fit,
    /// a person found again, the turn-about of a person walking backwards):
    /// its root search and the trunk's first stage. Smaller than the
    /// initial step's: a fresh search starts from a person already
    /// measured, and it runs in the middle of a recording, where its time
    /// is a frame's (see `benches/BENCHMARKS.md`, suite of session 14).
    pub fresh_particles: usize,
    /// Iterations of a fresh search's swarm.
    pub fresh_iterations: usize,
    /// Particles per frame of the prediction step.
    pub particles: usize,
    /// Iterations per frame of the prediction step.
    pub iterations: usize,
    /// Particles of each limb's search in the prediction step.
    pub limb_particles: usize,
    /// Iterations of each limb's search in the prediction step.
    pub limb_iterations: usize,
    /// The prediction step's swarms (trunk and limbs) stop after this many
    /// iterations in a row without a lower best cost, before their
    /// iteration budget; 0 (the default) runs every iteration.
    pub stall_iterations: usize,
    /// Half-width of the initial spread of each angle around the prediction
    /// (degrees).
    pub angle_spread_deg: f32,
    /// Half-width of the initial spread of the root position (metres).
    pub translation_spread: f32,
    /// Half-width of the initial spread of the root rotations (degrees).
    pub rotation_spread_deg: f32,
    /// How far each anatomical limit is relaxed for the optimiser (degrees;
    /// human-model.md suggests 5–10).
    pub limit_margin_deg: f32,
    /// Share of the last frame-to-frame change added to the prediction
    /// (0: previous pose, 1: constant velocity).
    pub velocity_damping: f32,
    /// A fit with a cost above this is declared lost.
    pub lost_cost: f32,
    /// A tracked fit with a cost above this also gets a fresh search from a
    /// standing pose; the better of the two is kept. A T-pose fit of the
    /// initial step above it is compared with a standing fit (see
    /// [`TrackerParams::tpose_init`]).
    pub recover_cost: f32,
    /// A tracked fit whose cost exceeds this multiple of the running mean
    /// cost of recent frames also gets the fresh search (a relative test
    /// that works whatever the scene's usual cost level).
    pub recover_ratio: f32,
    /// At most one such fresh search in this many frames (it costs about
    /// ten frames' worth of evaluations).
    pub recover_every: usize,
    /// Half-width (degrees) of the heading range a fresh search covers
    /// around the last trusted heading (the search for a lost person, and
    /// a poor fit's without [`TrackerParams::recover_ignores_heading`]).
    /// The fitness sees the body's front and back surfaces alike, so a
    /// search over every heading often returns the person turned about;
    /// people do not turn that fast.
    pub heading_window_deg: f32,
    /// For this many frames after the last trusted fit the heading window
    /// applies; afterwards (a person who left and came back) every heading
    /// is searched.
    pub heading_memory: usize,
    /// The fresh search that a poor fit gets (see
    /// [`TrackerParams::recover_cost`]) covers every heading, facing the
    /// camera or turned up to 110 degrees from it, as for a person found
    /// anew, rather than the heading window around the poor fit's own
    /// heading. A fit gone poor has often gone poor by turning the wrong
    /// way (at side-on, turning towards the camera and away from it look
    /// alike), and a window around its heading keeps the fresh search on
    /// the wrong side. On the suite (eight seeds) it took the T-pose runs
    /// from 8.04 to 7.74 cm (UTKinect 9.63 to 9.19) and those without a
    /// T-pose from 8.53 to 8.44 (`benches/BENCHMARKS.md`, session 22).
    /// `false` searches the window.
    pub recover_ignores_heading: bool,
    /// Weight of the motion prior: each stage's cost in the prediction step
    /// gains this times the mean over its parameters of `(change from the
    /// stage's starting point / search spread)^2`, a Gaussian prior on the
    /// frame-to-frame change (the MAP reading of tracking). The initial step
    /// and the first root-and-trunk stage of a fresh search from a standing
    /// pose have none; the fresh search's later stages search wider, so
    /// theirs is weaker. Where the fitness cannot tell poses apart (a
    /// limb against the trunk, the trunk's heading) it keeps the pose from
    /// wandering. 0 disables it.
    pub motion_prior: f32,
    /// Starting points of the prediction step's search: 1 searches from the
    /// constant-velocity prediction only (`velocity_damping`); 2 (the
    /// default) also searches, from the same state, from the previous pose
    /// (constant position, moved with the nodes' centroid: see
    /// [`TrackerParams::centroid_start`]) and keeps the fit that costs
    /// less: two motion models, as in multiple-model trackers (Blom &
    /// Bar-Shalom 1988), for
    /// a body that keeps moving and one that stops or turns back, where a
    /// single local search stays in the basin its prediction fell into: the
    /// fitness has deeper optima near the truth than one search finds (see
    /// `benches/BENCHMARKS.md`, sessions 6-7). Each start costs a frame's
    /// search; the default swarms are sized for two.
    pub prediction_starts: usize,
    /// The constant-position start of the prediction step (see
    /// [`TrackerParams::prediction_starts`]) moves the last pose as the
    /// nodes' centroid moved since the last frame, rather than holding it
    /// where it was. The centroid of the new frame says where the body went
    /// before any search: at low frame rates a walking person moves 15-20
    /// cm between frames (7.5 fps), more than the damped velocity predicts
    /// and more than one search recovers. `false` holds the last pose.
    pub centroid_start: bool,
    /// Each predicted frame (the prediction step), also refit both legs
    /// starting from the kept fit with the left and right legs' angles
    /// exchanged, and keep that when it costs less. Where the legs pass
    /// each other in a stride (a walk seen from the side), a local search
    /// can follow the wrong leg; the swapped fit, once the legs part, then
    /// sits in another basin that the search does not leave for ten frames
    /// or more, with both feet 40-85 cm off.
    /// 145 evaluations a frame with the default swarms, all but one of a
    /// limb's share of the cost (`benches/BENCHMARKS.md`, session 9).
    pub leg_swap: bool,
    /// Each predicted frame that stays tracked, refit each arm that the
    /// evidence proposes a new place for: graph nodes that no link of the
    /// fit explains (more than 0.05 of the body height outside every link),
    /// at least two within the arm's reach of its shoulder, the farthest of
    /// them more than 10 cm from the hand. Inverse kinematics puts the hand
    /// there, one limb stage refits the arm from that, and the refit is kept
    /// when the fitness is lower. A local search does not bring back an arm
    /// that it lost (swung across the trunk or out to the side faster than
    /// the search reached); bottom-up proposals do (Ganapathi et al. 2012;
    /// Baak et al. 2011). Off, the independent suite's hands are 2-4 cm
    /// worse (`benches/BENCHMARKS.md`, session 13).
    pub arm_proposals: bool,
    /// Each tracked frame, also refit each leg that the evidence proposes
    /// a new place for, as [`TrackerParams::arm_proposals`] does for the
    /// arms: unexplained nodes below the hips (along the trunk) within the
    /// leg's reach of its hip, the farthest of them more than 10 cm from
    /// the foot. A thigh that swung forward to sit down, or a leg that
    /// stepped out faster than the search reached, leaves such nodes. On
    /// the suite (eight seeds) it takes UTKinect's sit-downs from 11.9 to
    /// 10.5 cm and its feet from 11.0 to 10.3, all 63 runs from 7.63 to
    /// 7.54 cm (`benches/BENCHMARKS.md`, session 23).
    pub leg_proposals: bool,
    /// Every this many tracked frames, and whenever an arm is nearest to
    /// almost no node, each arm is refitted from six typical arm poses
    /// (hanging, hand on the hip, forward, to the side, raised, across the
    /// chest) and the best refit kept when it lowers the fitness by a
    /// clear margin (see the tracker's `arms.rs`): an arm lost along the
    /// trunk or on the other arm leaves no node unexplained for a proposal
    /// to find. 0 disables it. The default, 3, measured better than 10 and
    /// 5 at three tracker seeds on the suite (`benches/BENCHMARKS.md`,
    /// session 18), at no measurable frame time.
    pub arm_rescue_every: usize,
    /// Rounds of the compass search that polishes the fit of each predicted
    /// frame and of each fresh search from a standing pose: in each round
    /// every angle and root coordinate in turn moves one step up, else
    /// down, when that lowers the cost, and the steps halve from round to
    /// round (see `benches/BENCHMARKS.md`, session 9). Default 4: the
    /// fourth round gained 0.16 cm once the coverage term was smooth
    /// (session 10). 0 disables it; at most 20.
    pub polish_rounds: usize,
    /// First step of that search (degrees for the angles; the root
    /// position moves 0.3 m per radian, 1.6 cm for 3 degrees).
    pub polish_step_deg: f32,
    /// Passes of the staged search per frame (trunk, then each limb); a
    /// second pass, with half the spreads, refits the trunk with the limbs
    /// where they now are.
    pub refine_passes: usize,
    /// Fewer GNG nodes than this: no person.
    pub min_nodes: usize,
    /// A person tracked as walking backwards this far (metres, over the last
    /// `walk_window` tracked frames) is searched afresh turned about, and
    /// kept so when that fits about as well. The fitness does not tell a
    /// person's front from their back, and the initial step assumes the
    /// person does not have their back to the camera; people walk forwards.
    /// 0 disables it.
    pub walk_flip_distance: f32,
    /// Tracked frames over which the walking direction is measured.
    pub walk_window: usize,
    /// While a tracked fit has its back to the camera, every this many
    /// frames it is also refitted as its mirror image facing the camera,
    /// kept unless clearly dearer (see the tracker's `front.rs`): the
    /// fitness sees front and back alike, and a local search that turned
    /// the wrong way through side-on tracks a mirrored body from then on.
    /// A person walking forwards with their back to the camera keeps it
    /// while the walk lasts. 0 disables it.
    pub front_every: usize,
    /// Every this many frames, a tracked fit's body lengths are
    /// measured afresh with its angles held, and moved a quarter of the way
    /// to that measurement when the frame then costs less (see the
    /// tracker's `lengths.rs`): the hip and shoulder joints, and the split
    /// between trunk and thigh, show in frames where the body bends. 0
    /// disables it.
    pub length_every: usize,
    /// Try a T-pose in the first frame with a person (the paper's initial
    /// step, which also measures the link lengths); a T-pose fit costing
    /// more than [`TrackerParams::recover_cost`] is compared with a
    /// standing fit, kept if that costs less than 0.8 of it (the frame
    /// shows no T-pose). When false, the lengths of an average adult of the
    /// observed height are used (the upper arm measured from the shoulder
    /// joint's centre, [`crate::anthropometry::UPPER_ARM_FROM_JOINT_CENTRE`])
    /// and the search starts from standing.
    pub tpose_init: bool,
    /// In the initial step (its T-pose, and the standing fit of a start
    /// without one), raise hip joints that sit below where the legs part in
    /// the silhouette (plus the model's pelvis), trading torso for thigh. A
    /// straight standing body alone cannot place the hips along the
    /// trunk-and-leg line; feet apart can. In the standing start this once
    /// read a body fitted sunk as low hips (session 17's tracker: CMU 006_15
    /// without a T-pose, 4.6 to 15.6 cm); on session 19's it no longer
    /// does (4.1-8.6 cm over four seeds, as without it) and moves MSR
    /// Action3D's Kinect hips up: 7.55 to 7.11 cm without a T-pose
    /// (`benches/BENCHMARKS.md`, session 19).
    pub hips_from_parting: bool,
    /// Seed of the tracker's random numbers.
    pub seed: u64,
}

impl Default for TrackerParams {
    fn default() -> Self {
        TrackerParams {
            fitness: FitnessParams::default(),
            init_particles: 48,
            init_iterations: 80,
            fresh_particles: 24,
            fresh_iterations: 40,
            particles: 12,
            iterations: 12,
            limb_particles: 8,
            limb_iterations: 8,
            stall_iterations: 0,
            angle_spread_deg: 12.0,
            translation_spread: 0.06,
            rotation_spread_deg: 8.0,
            limit_margin_deg: 7.5,
            velocity_damping: 0.5,
            lost_cost: 0.55,
            recover_cost: 0.3,
            recover_ratio: 1.5,
            recover_every: 6,
            heading_window_deg: 60.0,
            heading_memory: 30,
            recover_ignores_heading: true,
            refine_passes: 2,
            prediction_starts: 2,
            centroid_start: true,
            leg_swap: true,
            arm_proposals: true,
            leg_proposals: true,
            arm_rescue_every: 3,
            polish_rounds: 4,
            polish_step_deg: 3.0,
            motion_prior: 0.01,
            min_nodes: 20,
            walk_flip_distance: 0.6,
            walk_window: 30,
            front_every: 10,
            length_every: 10,
            tpose_init: true,
            hips_from_parting: true,
            seed: 0x5eed,
        }
    }
}

/// A tracker setting that breaks one of its invariants.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrackerParamsError {
    /// A count (particles, iterations, passes, window) that is zero.
    #[error("tracker setting {name} must be at least 1")]
    ZeroCount {
        /// The setting.
        name: &'static str,
    },
    /// [`TrackerParams::prediction_starts`] other than 1 or 2.
    #[error("tracker setting prediction_starts must be 1 or 2, got {got}")]
    PredictionStarts {
        /// The value given.
        got: usize,
    },
    /// [`TrackerParams::polish_rounds`] above [`MAX_POLISH_ROUNDS`].
    #[error("tracker setting polish_rounds must be at most {MAX_POLISH_ROUNDS}, got {got}")]
    PolishRounds {
        /// The value given.
        got: usize,
    },
    /// A step, spread, cost or window that is not finite and positive.
    #[error("tracker setting {name} must be finite and > 0, got {value}")]
    NotPositive {
        /// The setting.
        name: &'static str,
        /// The value given.
        value: f32,
    },
    /// A margin, share or weight that is negative or not finite.
    #[error("tracker setting {name} must be finite and >= 0, got {value}")]
    Negative {
        /// The setting.
        name: &'static str,
        /// The value given.
        value: f32,
    },
    /// An up direction that is zero or not finite.
    #[error("the scene's up direction is not a direction: {up:?}")]
    Up {
        /// The direction given (camera frame).
        up: [f32; 3],
    },
}

/// The most rounds [`TrackerParams::polish_rounds`] may ask for (the step
/// halves each round; after 20 it is below a millionth of the first).
pub const MAX_POLISH_ROUNDS: usize = 20;

/// Tracker settings whose invariants hold (made by [`TrackerParams::check`]);
/// they read as the [`TrackerParams`] they were checked from.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedTrackerParams(TrackerParams);

impl std::ops::Deref for CheckedTrackerParams {
    type Target = TrackerParams;

    fn deref(&self) -> &TrackerParams {
        &self.0
    }
}

impl TrackerParams {
    /// Checks the settings (the fitness's too) into their checked form.
    ///
    /// # Errors
    /// The fitness's error, else [`Error::TrackerParams`] naming the first
    /// setting that breaks its invariant.
    pub fn check(self) -> Result<CheckedTrackerParams, Error> {
        self.fitness.validate()?;
        self.check_own()?;
        Ok(CheckedTrackerParams(self))
    }

    /// Checks the settings; see [`TrackerParams::check`].
    ///
    /// # Errors
    /// As [`TrackerParams::check`].
    pub fn validate(&self) -> Result<(), Error> {
        self.clone().check().map(|_| ())
    }

    /// The tracker's own invariants (not the fitness's).
    fn check_own(&self) -> Result<(), TrackerParamsError> {
        for (name, v) in [
            ("init_particles", self.init_particles),
            ("init_iterations", self.init_iterations),
            ("fresh_particles", self.fresh_particles),
            ("fresh_iterations", self.fresh_iterations),
            ("particles", self.particles),
            ("iterations", self.iterations),
            ("limb_particles", self.limb_particles),
            ("limb_iterations", self.limb_iterations),
            ("refine_passes", self.refine_passes),
        ] {
            if v == 0 {
                return Err(TrackerParamsError::ZeroCount { name });
            }
        }
        if !(1..=2).contains(&self.prediction_starts) {
            return Err(TrackerParamsError::PredictionStarts {
                got: self.prediction_starts,
            });
        }
        if self.walk_window == 0 {
            return Err(TrackerParamsError::ZeroCount {
                name: "walk_window",
            });
        }
        if self.polish_rounds > MAX_POLISH_ROUNDS {
            return Err(TrackerParamsError::PolishRounds {
                got: self.polish_rounds,
            });
        }
        for (name, value) in [
            ("polish_step_deg", self.polish_step_deg),
            ("angle_spread_deg", self.angle_spread_deg),
            ("translation_spread", self.translation_spread),
            ("rotation_spread_deg", self.rotation_spread_deg),
            ("lost_cost", self.lost_cost),
            ("recover_cost", self.recover_cost),
            ("recover_ratio", self.recover_ratio),
            ("heading_window_deg", self.heading_window_deg),
        ] {
            if !value.is_finite() || value <= 0.0 {
                return Err(TrackerParamsError::NotPositive { name, value });
            }
        }
        for (name, value) in [
            ("limit_margin_deg", self.limit_margin_deg),
            ("velocity_damping", self.velocity_damping),
            ("motion_prior", self.motion_prior),
            ("walk_flip_distance", self.walk_flip_distance),
        ] {
            if !value.is_finite() || value < 0.0 {
                return Err(TrackerParamsError::Negative { name, value });
            }
        }
        Ok(())
    }
}

/// The scene's up direction (camera frame), checked.
pub(super) fn check_up(up: Vec3) -> Result<Vec3, TrackerParamsError> {
    if !up.is_finite() || up.length_squared() < 1e-12 {
        return Err(TrackerParamsError::Up { up: up.to_array() });
    }
    Ok(up)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_pass_and_each_broken_invariant_names_its_setting() {
        assert!(TrackerParams::default().check().is_ok());
        let d = TrackerParams::default;
        let cases: Vec<(TrackerParams, TrackerParamsError)> = vec![
            (
                TrackerParams {
                    limb_iterations: 0,
                    ..d()
                },
                TrackerParamsError::ZeroCount {
                    name: "limb_iterations",
                },
            ),
            (
                TrackerParams {
                    walk_window: 0,
                    ..d()
                },
                TrackerParamsError::ZeroCount {
                    name: "walk_window",
                },
            ),
            (
                TrackerParams {
                    prediction_starts: 0,
                    ..d()
                },
                TrackerParamsError::PredictionStarts { got: 0 },
            ),
            (
                TrackerParams {
                    polish_rounds: 21,
                    ..d()
                },
                TrackerParamsError::PolishRounds { got: 21 },
            ),
            (
                TrackerParams {
                    lost_cost: 0.0,
                    ..d()
                },
                TrackerParamsError::NotPositive {
                    name: "lost_cost",
                    value: 0.0,
                },
            ),
            (
                TrackerParams {
                    motion_prior: -1.0,
                    ..d()
                },
                TrackerParamsError::Negative {
                    name: "motion_prior",
                    value: -1.0,
                },
            ),
        ];
        for (p, want) in cases {
            match p.check() {
                Err(Error::TrackerParams(got)) => assert_eq!(got, want),
                other => panic!("{want:?}: got {other:?}"),
            }
        }
        // Zero is fine where it switches something off.
        let off = TrackerParams {
            polish_rounds: 0,
            walk_flip_distance: 0.0,
            front_every: 0,
            arm_rescue_every: 0,
            length_every: 0,
            motion_prior: 0.0,
            ..d()
        };
        assert!(off.check().is_ok());
        let nan = TrackerParams {
            polish_step_deg: f32::NAN,
            ..d()
        };
        assert!(matches!(
            nan.check(),
            Err(Error::TrackerParams(TrackerParamsError::NotPositive {
                name: "polish_step_deg",
                ..
            }))
        ));
    }

    #[test]
    fn an_up_direction_must_be_finite_and_not_zero() {
        assert!(check_up(Vec3::NEG_Y).is_ok());
        assert!(check_up(Vec3::ZERO).is_err());
        assert!(check_up(Vec3::new(f32::NAN, 1.0, 0.0)).is_err());
    }
}
