//! Measuring the link lengths while tracking. The initial step fits one
//! scale to torso, thigh and shank together, because a standing T-pose
//! cannot show where along the straight trunk-and-leg line the hip joint
//! lies, and one to shoulder width, upper arm and forearm, along the
//! straight arm; without a T-pose the lengths are an average adult's.
//! Sources put these joints in different places (a Kinect tracker's hips
//! sit 10 cm higher on the trunk than a motion-capture rig's), and bodies
//! differ. Frames where a hip, knee or elbow bends show the joint: every
//! [`super::TrackerParams::length_every`] tracked frames, the fit's seven
//! body lengths and root position are searched with its angles held, and
//! the lengths move [`LENGTH_STEP`] of the way to what that search found
//! when the frame then costs less. Averaged that way over many frames, one
//! noisy frame moves them little; a frame that cannot tell (standing
//! straight) finds no cheaper lengths and leaves them. After a start
//! without a T-pose (an average adult's lengths) they are measured every
//! frame for [`EAGER_FRAMES`] tracked frames, and the head's length with
//! them ([`HEAD`]).
//!
//! Every tracked frame is measured, also one that fits worse than the
//! recent frames did: those are often the frames where the body bends and
//! its lengths show. Measuring only the frames that cost no more than the
//! running mean moved the lengths less: on UTKinect s04_e01 the shoulder
//! width now goes from 38.0 to 35.7 cm over the recording (36.5 with the
//! old rule; the Kinect skeleton's 33.3), the shanks from 45.1 to 38.9
//! (40.2; 38.2), and the suite's error drops from 7.54 to 7.43 cm
//! (`benches/BENCHMARKS.md`, session 24). A wrong pose is guarded
//! against by the rest: the angles are held, the lengths move a quarter
//! step at most 15 % away, within [`SCALE_RANGE`], and only when the frame
//! then costs less.
//!
//! The split between trunk and thigh the swarm hardly moves: the hips of
//! the Kinect recordings stayed about 5 cm below the skeleton's. So each
//! measurement also tries the hips a few centimetres higher and lower
//! along the trunk, the shoulders kept ([`Searcher::measure_hips`]), and
//! steps a quarter of the way to the cheapest. On UTKinect that takes the
//! hips from 5.2 to 3.5 cm below the Kinect's, and the suite from 7.43 to
//! 7.34 cm; on the CMU clips, whose hips are a motion-capture rig's, it
//! raises them 1.5 cm, to 1.8 cm above the rig's (4.34 to 4.42 cm). The
//! eager measurements after a start without a T-pose do not move the
//! hips: there the whole average-adult body is still being fitted, and
//! moving the hips as well took the CMU clips from 5.09 to 5.64 cm
//! without a T-pose (5.24 with the eager ones left out; all 63 runs 8.04
//! to 8.06, the UTKinect labels 0.897 to 0.907).

use super::hips::{THIGH, TORSO};
use super::layout::{scales_of, singles, Full, ROOT, SCALES};
use super::memory::Candidate;
use super::policy::improves;
use super::search::{Searcher, Stage};
use super::size::BodySize;
use super::TrackStatus;
use crate::body::N_LENGTHS;
use crate::Error;

/// The share of the way the lengths move towards a frame's measurement.
pub(super) const LENGTH_STEP: f32 = 0.25;

/// How far (as a share of the length) one frame's search may move a length.
const SEARCH_REACH: f64 = 0.15;

/// The length scales the measurement keeps within, against the average
/// adult of the person's height (the scales are always against it).
pub(super) const SCALE_RANGE: (f64, f64) = (0.7, 1.45);

/// The length slots measured while tracking: all but the head's (l1), which
/// only the head's few nodes show. The eager measurements take the head's
/// too ([`HEAD`]).
const MEASURED: [usize; 7] = [1, 2, 3, 4, 5, 6, 7];

/// The head's length slot (l1), measured in the eager measurements after
/// a start with an average adult's lengths. A T-pose measures it in the
/// initial step; without one it stayed the average adult's, short of where
/// a Kinect puts its head joint (UTKinect s03_e02: 20.8 cm from the
/// shoulders' centre against the skeleton's 29.4), and the fit raised the
/// shoulders to bring the head up to its nodes: the trunk 45.3 cm against
/// 37.5. Measured in those 30 frames the head comes to 23.4 and the trunk
/// to 43.0, and the suite without a T-pose goes from 8.06 to 7.95 cm
/// (`benches/BENCHMARKS.md`, session 25).
const HEAD: usize = 0;

/// Measurements, after a start with an average adult's lengths, made every
/// frame rather than every `length_every` (no T-pose measured them; a short
/// recording would otherwise end before they move).
pub(super) const EAGER_FRAMES: usize = 30;

/// Spread (metres) of the swarm's start around the root position.
const ROOT_SPREAD: f64 = 0.02;

/// Spread of the swarm's start around each length scale.
const SCALE_SPREAD: f64 = 0.04;

/// The moves of the hips along the trunk that [`Searcher::measure_hips`]
/// tries, metres (up positive).
const HIP_MOVES: [f32; 6] = [-0.06, -0.04, -0.02, 0.02, 0.04, 0.06];

impl Searcher<'_> {
    /// The tracked fit `fit`, with its lengths moved towards a measurement
    /// of this frame's when one is due (see the module docs); the memory
    /// then keeps the new lengths.
    pub fn measure_lengths(&mut self, mut fit: Candidate) -> Result<Candidate, Error> {
        let every = self.engine.params.length_every;
        let m = &fit.memory;
        if every == 0 || fit.status != TrackStatus::Tracked || m.scales.is_none() {
            return Ok(fit);
        }
        let eager = m.eager_lengths > 0;
        if m.since_lengths < every && !eager {
            return Ok(fit);
        }
        fit.memory.since_lengths = 0;
        fit.memory.eager_lengths = fit.memory.eager_lengths.saturating_sub(1);
        let size = fit.memory.size;
        let start = fit.full;
        let mut free = singles(ROOT..ROOT + 3);
        free.extend(singles(MEASURED.iter().map(|&l| SCALES + l)));
        if eager {
            free.push(vec![SCALES + HEAD]);
        }
        let lo_hi = |i: usize| -> (f64, f64) {
            let c = f64::from(start[i]);
            if i >= SCALES {
                let lo = (c * (1.0 - SEARCH_REACH)).max(SCALE_RANGE.0);
                let hi = (c * (1.0 + SEARCH_REACH)).min(SCALE_RANGE.1);
                (lo.min(c), hi.max(c))
            } else {
                (c - 0.1, c + 0.1)
            }
        };
        let spread: Vec<f64> = free
            .iter()
            .map(|g| {
                if g[0] >= SCALES {
                    SCALE_SPREAD
                } else {
                    ROOT_SPREAD
                }
            })
            .collect();
        // A body stage: its weak motion prior (the spreads above) also pulls
        // the lengths towards their values, on top of the quarter step.
        let found = self.run(&size, &start, &free, lo_hi, Some(&spread), Stage::Body)?;
        let mut evaluations = fit.evaluations + found.evaluations;
        let stepped = step_towards(&start, &found.best);
        let c = self.fitness_of(&size, &stepped);
        evaluations += 1;
        let swarm = improves(c, fit.cost).then_some((stepped, c));
        let (from, from_cost) = swarm.unwrap_or((fit.full, fit.cost));
        // Not in the eager measurements after a start without the T-pose
        // (see the module docs).
        let split = if eager {
            None
        } else {
            self.measure_hips(&size, &from, from_cost, &mut evaluations)
        };
        let Some((stepped, c)) = split.or(swarm) else {
            fit.evaluations = evaluations;
            return Ok(fit);
        };
        let mut memory = fit.memory.clone();
        let scales = scales_of(&stepped);
        memory.scales = Some(scales);
        let mut kept = self.adopt(&memory, stepped, c, TrackStatus::Tracked, evaluations);
        kept.memory.prev2 = fit.memory.prev2.map(|mut p2| {
            p2[SCALES..].copy_from_slice(&scales);
            p2
        });
        Ok(kept)
    }

    /// The hips' height along the trunk measured as one coordinate: `full`
    /// (costing `cost`) with its hips raised or lowered by each of
    /// [`HIP_MOVES`] (the torso shortened and the thighs lengthened by as
    /// much, the shoulders kept; see [`Searcher::hips_raised`]), and moved
    /// [`LENGTH_STEP`] of the way to the cheapest when that step costs
    /// less than `full`. The swarm of [`Searcher::measure_lengths`] has
    /// the torso and thigh scales and the root free, but seldom finds that
    /// coupled move among its ten entries; on Kinect recordings the hips
    /// were fitted about 5 cm below the skeleton's for whole recordings.
    /// `None` when no move costs less. Each fitness evaluation is counted
    /// in `evaluations`.
    pub(super) fn measure_hips(
        &self,
        size: &BodySize,
        full: &Full,
        cost: f32,
        evaluations: &mut usize,
    ) -> Option<(Full, f32)> {
        let in_range = |f: &Full| {
            [TORSO, THIGH].iter().all(|&l| {
                let s = f64::from(f[SCALES + l]);
                (SCALE_RANGE.0..=SCALE_RANGE.1).contains(&s)
            })
        };
        let mut best: Option<(Full, f32)> = None;
        for raise in HIP_MOVES {
            let moved = self.hips_raised(size, full, raise);
            if !in_range(&moved) {
                continue;
            }
            let c = self.fitness_of(size, &moved);
            *evaluations += 1;
            if improves(c, best.map_or(cost, |b| b.1)) {
                best = Some((moved, c));
            }
        }
        let stepped = step_towards(full, &best?.0);
        let c = self.fitness_of(size, &stepped);
        *evaluations += 1;
        improves(c, cost).then_some((stepped, c))
    }
}

/// `from` moved [`LENGTH_STEP`] of the way to `to` in the root position
/// and the lengths (the angles and the root's rotation are `from`'s).
fn step_towards(from: &Full, to: &Full) -> Full {
    let mut out = *from;
    for i in (ROOT..ROOT + 3).chain(SCALES..SCALES + N_LENGTHS) {
        out[i] = from[i] + LENGTH_STEP * (to[i] - from[i]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::layout::FULL;
    use super::*;

    #[test]
    fn a_step_moves_root_position_and_lengths_a_quarter_of_the_way() {
        let from = [1.0f32; FULL];
        let to = [2.0f32; FULL];
        let s = step_towards(&from, &to);
        for (i, v) in s.iter().enumerate() {
            let moved = (ROOT..ROOT + 3).contains(&i) || i >= SCALES;
            let want = if moved { 1.0 + LENGTH_STEP } else { 1.0 };
            assert_eq!(*v, want, "entry {i}");
        }
    }
}
