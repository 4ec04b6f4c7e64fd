//! Tests of the tracker's parts working together: a trial search leaves
//! the memory alone, a frame commits the kept fit's, and the PSO problem's
//! three ways to a cost agree.

use pso::{Bounds, Problem};

use super::hips::{THIGH, TORSO};
use super::layout::{singles, Full, LIMBS, ROOT, SCALES};
use super::problem::{MotionPrior, PoseProblem};
use super::*;
use crate::Joint;

/// Small swarms: the tests look at what the searches leave, not at how
/// well they fit.
fn quick() -> TrackerParams {
    TrackerParams {
        init_particles: 12,
        init_iterations: 6,
        particles: 6,
        iterations: 4,
        limb_particles: 4,
        limb_iterations: 3,
        ..TrackerParams::default()
    }
}

/// A camera looking along +z with y down: up is -y.
fn tracker() -> Tracker {
    Tracker::new(quick(), Vec3::NEG_Y).expect("valid settings")
}

/// A pose 3 m in front of the camera, the left arm forward and the right
/// knee bent.
fn pose() -> ([f32; N_ANGLES], [f32; N_ROOT]) {
    let mut q = [0.0; N_ANGLES];
    q[LIMBS[0][0]] = 0.6;
    q[LIMBS[3][3]] = 0.4;
    (q, [0.0, 0.1, 3.0, 0.2, 0.0, 0.0])
}

fn full_of(t: &Tracker, q: &[f32; N_ANGLES], root: &[f32; N_ROOT]) -> Full {
    t.memory.pose_vector(q, root).expect("finite pose")
}

/// Nodes spread along the links of a pose (every link, four apiece).
fn evidence_of(t: &Tracker, q: &[f32; N_ANGLES], root: &[f32; N_ROOT]) -> Evidence {
    evidence_of_full(t, &full_of(t, q, root))
}

/// Nodes spread along the links of a full parameter vector (every link,
/// four apiece).
fn evidence_of_full(t: &Tracker, full: &Full) -> Evidence {
    let nodes = link_nodes(t, full);
    let degrees = vec![2; nodes.len()];
    t.evidence(&nodes, &degrees, None, None)
        .expect("finite nodes")
}

/// Four nodes along each link of a full parameter vector.
fn link_nodes(t: &Tracker, full: &Full) -> Vec<Vec3> {
    let points = t.engine.points_of(&t.memory.size, full);
    let mut nodes = Vec::new();
    for l in t.body().links() {
        for k in 0..4 {
            nodes.push(points[l.from].lerp(points[l.to], k as f32 / 4.0));
        }
    }
    nodes
}

/// A tracked candidate of `full` against `ev` in `t`'s memory, its cost
/// well within the typical.
fn tracked_candidate(t: &mut Tracker, ev: &Evidence, full: Full) -> memory::Candidate {
    let search = Searcher {
        engine: &t.engine,
        ev,
        rng: &mut t.rng,
    };
    let cost = search.fitness_of(&t.memory.size, &full);
    let mut memory = t.memory.clone();
    memory.typical_cost = Some(cost * 2.0);
    memory.candidate(full, cost, TrackStatus::Tracked, 0)
}

/// A tracker that last saw [`pose`], and evidence of that pose.
fn posed() -> (Tracker, Evidence) {
    let mut t = tracker();
    let (q, root) = pose();
    t.set_pose(&q, &root).expect("finite pose");
    let ev = evidence_of(&t, &q, &root);
    (t, ev)
}

#[test]
fn a_trial_search_leaves_the_memory_alone() {
    let (mut t, ev) = posed();
    let (q, root) = pose();
    let before = t.memory.clone();
    let mut start = q;
    start[LIMBS[0][0]] = 0.2;
    let fit = t.search_from(&ev, &start, &root).expect("a search");
    assert_eq!(t.memory, before);
    assert!(fit.cost.is_finite(), "{fit:?}");
    assert_ne!(fit.angles, start, "the search moved nothing");
    // A fresh search's candidate carries its own memory: its fit as the
    // last pose, no velocity; the memory it started from stays as it was.
    let centroid = ev.centroid().expect("nodes");
    let mut search = Searcher {
        engine: &t.engine,
        ev: &ev,
        rng: &mut t.rng,
    };
    let again = search.reacquire(&before, centroid).expect("a search");
    assert_eq!(again.memory.prev, Some(again.full));
    assert_eq!(again.memory.prev2, None);
    assert_eq!(t.memory, before);
}

#[test]
fn a_frame_commits_the_kept_fit_and_its_confidence() {
    let (mut t, ev) = posed();
    let fit = t.step(&ev, None).expect("a frame");
    assert_eq!(t.last_pose(), Some((fit.angles, fit.root)));
    assert_eq!(
        t.memory.since_trusted,
        usize::from(!fit.status.is_tracked())
    );
    assert_eq!(t.memory.lost, fit.status == TrackStatus::Lost);
    assert!(fit.confidence.iter().all(|c| (0.0..=1.0).contains(c)));
    assert!(fit.confidence.iter().any(|&c| c > 0.0), "{fit:?}");
}

#[test]
fn a_frame_without_a_person_keeps_the_pose_and_loses_the_person() {
    let (mut t, _) = posed();
    let (q, root) = pose();
    let empty = t.evidence(&[], &[], None, None).expect("no nodes");
    let fit = t.step(&empty, None).expect("a frame");
    assert_eq!(fit.status, TrackStatus::NoPerson);
    assert_eq!(fit.confidence, [0.0; 16]);
    assert!(t.memory.lost);
    assert_eq!(t.last_pose(), Some((q, root)));
    assert_eq!(t.memory.since_trusted, 1);
}

#[test]
fn the_problems_single_batched_and_polishing_costs_agree() {
    let t = tracker();
    let (q, root) = pose();
    let ev = evidence_of(&t, &q, &root);
    let full = full_of(&t, &q, &root);
    let size = t.memory.size;
    for limb in [None, Some(1)] {
        let free = match limb {
            Some(li) => singles(LIMBS[li]),
            None => singles(LIMBS[0].into_iter().chain([layout::ROOT])),
        };
        let centre: Vec<f64> = free.iter().map(|g| f64::from(full[g[0]])).collect();
        let prior = MotionPrior {
            centre: centre.clone(),
            inv_spread: vec![4.0; free.len()],
            weight: 0.01,
        };
        let cost = t
            .engine
            .pose_cost(&ev, &size, &full, &free, limb, Some(prior));
        let mut problem = PoseProblem::new(
            cost,
            Bounds::new(vec![-3.0; free.len()], vec![3.0; free.len()]).expect("a box"),
        );
        let positions: Vec<f64> = (0..3)
            .flat_map(|p| {
                centre
                    .iter()
                    .enumerate()
                    .map(move |(i, c)| c + 0.1 * (p + i) as f64)
            })
            .collect();
        let d = free.len();
        let single: Vec<f64> = positions.chunks_exact(d).map(|x| problem.cost(x)).collect();
        let mut batched = vec![0.0; 3];
        problem.cost_batch_below(&positions, &[f64::INFINITY; 3], &mut batched);
        let polishing: Vec<f64> = positions
            .chunks_exact(d)
            .map(|x| f64::from(problem.eval(x)))
            .collect();
        assert_eq!(single, batched, "{limb:?}");
        assert_eq!(single, polishing, "{limb:?}");
        // Different poses, different costs: the free entries are used.
        assert_ne!(single[0], single[2], "{limb:?}");
    }
}

/// A tracker whose fitness measures to the links' axes, set to a seated
/// pose (both hips and knees bent, 3 m from the camera): the pose's angles
/// and root with it.
fn seated_tracker() -> (Tracker, [f32; N_ANGLES], [f32; N_ROOT]) {
    let mut params = TrackerParams::default();
    params.fitness.form = crate::fitness::FitnessForm::Axis;
    let mut t = Tracker::new(params, Vec3::NEG_Y).expect("valid settings");
    let mut q = [0.0; N_ANGLES];
    for leg in [LIMBS[2], LIMBS[3]] {
        q[leg[0]] = 1.1;
        q[leg[3]] = 1.0;
    }
    let root = [0.0, 0.1, 3.0, 0.0, 0.0, 0.0];
    t.set_pose(&q, &root).expect("finite pose");
    (t, q, root)
}

#[test]
fn measured_lengths_move_towards_a_bent_body_and_leave_a_fitted_one() {
    // Both hips and knees bent, thighs 12 % longer than the tracker thinks.
    // The bent body costs twice the running mean of the frames before (a
    // person sitting down after standing): it is measured all the same.
    // The default swarm: the measurement searches ten entries at once. The
    // nodes lie on the links' axes, so the fitness measures to the axes.
    let (mut t, q, root) = seated_tracker();
    let mut truth = full_of(&t, &q, &root);
    truth[SCALES + 6] *= 1.12;
    let points = t.engine.points_of(&t.memory.size, &truth);
    let mut nodes = Vec::new();
    for l in t.body().links() {
        for k in 0..4 {
            nodes.push(points[l.from].lerp(points[l.to], k as f32 / 4.0));
        }
    }
    let ev = t
        .evidence(&nodes, &vec![2; nodes.len()], None, None)
        .expect("finite nodes");
    let start = full_of(&t, &q, &root);
    let mut memory = t.memory.clone();
    let mut fit = {
        let search = Searcher {
            engine: &t.engine,
            ev: &ev,
            rng: &mut t.rng,
        };
        let cost = search.fitness_of(&memory.size, &start);
        memory.typical_cost = Some(cost * 0.5);
        memory
            .clone()
            .candidate(start, cost, TrackStatus::Tracked, 0)
    };
    let first_cost = fit.cost;
    for _ in 0..6 {
        fit.memory.since_lengths = usize::MAX;
        let mut search = Searcher {
            engine: &t.engine,
            ev: &ev,
            rng: &mut t.rng,
        };
        fit = search.measure_lengths(fit).expect("a search");
    }
    // Not due (and not eager): left as it is; eager: measured, one less.
    fit.memory.since_lengths = 0;
    fit.memory.eager_lengths = 0;
    let mut search = Searcher {
        engine: &t.engine,
        ev: &ev,
        rng: &mut t.rng,
    };
    let same = search.measure_lengths(fit.clone()).expect("a search");
    assert_eq!((same.full, same.evaluations), (fit.full, fit.evaluations));
    fit.memory.eager_lengths = 2;
    let measured = search.measure_lengths(fit.clone()).expect("a search");
    assert!(measured.evaluations > fit.evaluations);
    assert_eq!(measured.memory.eager_lengths, 1);
    let thigh = fit.memory.scales.expect("scales")[6];
    assert!(thigh > 1.04, "thigh scale {thigh}");
    assert!(fit.cost < first_cost, "{} against {first_cost}", fit.cost);
    assert_eq!(fit.full[SCALES + 6], thigh);
    // A fit that is already right is not moved by a measurement.
    let cost = fit.cost;
    fit.memory.typical_cost = Some(cost * 2.0);
    let mut exact = fit.clone();
    exact.full = truth;
    exact.cost = {
        let search = Searcher {
            engine: &t.engine,
            ev: &ev,
            rng: &mut t.rng,
        };
        search.fitness_of(&memory.size, &truth)
    };
    exact.memory.since_lengths = usize::MAX;
    let mut search = Searcher {
        engine: &t.engine,
        ev: &ev,
        rng: &mut t.rng,
    };
    let kept = search.measure_lengths(exact.clone()).expect("a search");
    for i in SCALES..SCALES + N_LENGTHS {
        assert!(
            (kept.full[i] - truth[i]).abs() < 0.02,
            "scale {i}: {} against {}",
            kept.full[i],
            truth[i]
        );
    }
}

#[test]
fn the_hips_of_a_seated_body_are_measured_along_the_trunk() {
    // Hips and knees bent, the true hips 4 cm higher on the trunk than the
    // tracker's (the torso 4 cm shorter, the thighs 4 cm longer): standing
    // straight that would not show, bent it does. Nodes on the links' axes.
    let (mut t, q, root) = seated_tracker();
    let start = full_of(&t, &q, &root);
    let size = t.memory.size;
    let truth = {
        let ev = evidence_of_full(&t, &start);
        let search = Searcher {
            engine: &t.engine,
            ev: &ev,
            rng: &mut t.rng,
        };
        search.hips_raised(&size, &start, 0.04)
    };
    let nodes = link_nodes(&t, &truth);
    let ev = t
        .evidence(&nodes, &vec![2; nodes.len()], None, None)
        .expect("finite nodes");
    let search = Searcher {
        engine: &t.engine,
        ev: &ev,
        rng: &mut t.rng,
    };
    let cost = search.fitness_of(&size, &start);
    let mut evaluations = 0;
    let (moved, c) = search
        .measure_hips(&size, &start, cost, &mut evaluations)
        .expect("a cheaper height of the hips");
    assert!(c < cost, "{c} against {cost}");
    assert_eq!(evaluations, 7, "six moves and the step");
    // A quarter of the way: the hips 1 cm higher, the shoulders kept.
    let base = size.base_lengths;
    let shorter = (start[SCALES + TORSO] - moved[SCALES + TORSO]) * base[TORSO];
    let longer = (moved[SCALES + THIGH] - start[SCALES + THIGH]) * base[THIGH];
    assert!((shorter - 0.01).abs() < 1e-4, "torso {shorter} m shorter");
    assert!((longer - 0.01).abs() < 1e-4, "thighs {longer} m longer");
    let shoulders = |f: &Full| t.engine.points_of(&size, f)[Joint::CenterShoulder.index()];
    assert!(shoulders(&moved).distance(shoulders(&start)) < 1e-4);
    // Hips where the nodes say: no move costs less.
    let at_truth = search.fitness_of(&size, &truth);
    let mut evaluations = 0;
    assert!(search
        .measure_hips(&size, &truth, at_truth, &mut evaluations)
        .is_none());
    // Through a due measurement the hips move too; through an eager one
    // after a start without a T-pose they do not. The same swarm in both
    // (the same random state), so the eager one differs only by the move.
    let due = t
        .memory
        .clone()
        .candidate(start, cost, TrackStatus::Tracked, 0);
    let mut eager = due.clone();
    eager.memory.since_lengths = 0;
    eager.memory.eager_lengths = 1;
    let mut due = due;
    due.memory.since_lengths = usize::MAX;
    let measured = |fit: memory::Candidate| {
        let mut rng = t.rng.clone();
        let mut search = Searcher {
            engine: &t.engine,
            ev: &ev,
            rng: &mut rng,
        };
        search.measure_lengths(fit).expect("a search")
    };
    let (due, eager) = (measured(due), measured(eager));
    assert_eq!(due.evaluations, eager.evaluations + 7, "the hips' moves");
    let torso = |f: &memory::Candidate| f.full[SCALES + TORSO];
    assert!(torso(&due) < torso(&eager), "the hips raised only when due");
}

#[test]
fn the_eager_measurements_also_measure_the_head() {
    // A head 30 % longer than the tracker's, nodes on the links' axes: the
    // eager measurements after a start without a T-pose lengthen the head,
    // the due ones later leave it as it is.
    let mut params = TrackerParams::default();
    params.fitness.form = crate::fitness::FitnessForm::Axis;
    let mut t = Tracker::new(params, Vec3::NEG_Y).expect("valid settings");
    let (q, root) = pose();
    let root = [root[0], root[1], root[2], 0.0, 0.0, 0.0];
    t.set_pose(&q, &root).expect("finite pose");
    let start = full_of(&t, &q, &root);
    let mut truth = start;
    truth[SCALES] *= 1.3;
    // The links' nodes stop short of their ends; the head's part beyond
    // the tracker's head gets nodes of its own.
    let mut nodes = link_nodes(&t, &truth);
    let top = |f: &Full| t.engine.points_of(&t.memory.size, f)[Joint::Head.index()];
    let (short, long) = (top(&start), top(&truth));
    nodes.extend((0..4).map(|k| short.lerp(long, (k + 1) as f32 / 4.0)));
    let ev = t
        .evidence(&nodes, &vec![2; nodes.len()], None, None)
        .expect("finite nodes");
    let first = tracked_candidate(&mut t, &ev, start);
    let measured = |t: &mut Tracker, mut fit: memory::Candidate, eager: usize| {
        for _ in 0..6 {
            fit.memory.since_lengths = usize::MAX;
            fit.memory.eager_lengths = eager;
            let mut search = Searcher {
                engine: &t.engine,
                ev: &ev,
                rng: &mut t.rng,
            };
            fit = search.measure_lengths(fit).expect("a search");
        }
        fit
    };
    let head = |f: &memory::Candidate| f.full[SCALES];
    let due = measured(&mut t, first.clone(), 0);
    assert_eq!(head(&due), head(&first), "a due measurement keeps the head");
    let eager = measured(&mut t, first.clone(), 1);
    assert!(
        head(&eager) > head(&first) + 0.03,
        "head scale {}",
        head(&eager)
    );
    assert_eq!(eager.memory.scales.expect("scales")[0], head(&eager));
}

/// A tracker of `params` with the axis form of the fitness that last saw
/// [`pose`] facing the camera (heading 0, no tilt), the evidence of that
/// pose, and its full parameter vector.
fn facing_the_camera(mut params: TrackerParams) -> (Tracker, Evidence, Full) {
    params.fitness.form = crate::fitness::FitnessForm::Axis;
    let mut t = Tracker::new(params, Vec3::NEG_Y).expect("valid settings");
    let (q, root) = pose();
    let root = [root[0], root[1], root[2], 0.0, 0.0, 0.0];
    t.set_pose(&q, &root).expect("finite pose");
    let ev = evidence_of(&t, &q, &root);
    let full = full_of(&t, &q, &root);
    (t, ev, full)
}

#[test]
fn a_tracked_fit_with_its_back_to_the_camera_is_refitted_facing_it_when_due() {
    // Evidence of a person facing the camera (heading 0), and a tracked
    // fit of the same person turned about (heading pi, left for right).
    let (mut t, ev, mut turned) = facing_the_camera(TrackerParams::default());
    super::layout::swap_arms(&mut turned);
    super::layout::swap_legs(&mut turned);
    turned[super::layout::HEADING] = std::f32::consts::PI;
    let memory = t.memory.clone();
    let mut search = Searcher {
        engine: &t.engine,
        ev: &ev,
        rng: &mut t.rng,
    };
    let cost = search.fitness_of(&memory.size, &turned);
    let fit = memory.candidate(turned, cost, TrackStatus::Tracked, 0);
    // Not due yet: left as it is.
    let mut early = fit.clone();
    early.memory.since_front = 0;
    let kept = search.face_camera(early.clone()).expect("a search");
    assert_eq!(
        (kept.full, kept.evaluations),
        (early.full, early.evaluations)
    );
    // Due: refitted facing the camera, and the schedule starts again.
    let mut due = fit;
    due.memory.since_front = usize::MAX;
    let kept = search.face_camera(due).expect("a search");
    let heading = kept.full[super::layout::HEADING];
    assert!(heading.cos() > 0.0, "still turned away: heading {heading}");
    assert_eq!(kept.memory.since_front, 0);
    assert!(
        kept.cost <= cost * policy::FRONT_COST_RATIO,
        "{} against {cost}",
        kept.cost
    );
}

#[test]
fn a_poor_fits_fresh_search_is_not_held_to_its_wrong_heading() {
    // Evidence of a person facing the camera (heading 0), and a poor
    // tracked fit turned side-on away from it (heading 120 degrees), whose
    // own heading is the last trusted one.
    let headings = |ignores: bool| {
        let (mut t, ev, mut wrong) = facing_the_camera(TrackerParams {
            recover_ignores_heading: ignores,
            ..TrackerParams::default()
        });
        wrong[super::layout::HEADING] = 120f32.to_radians();
        let mut memory = t.memory.adopted(&wrong, TrackStatus::Tracked);
        let mut search = Searcher {
            engine: &t.engine,
            ev: &ev,
            rng: &mut t.rng,
        };
        let cost = search.fitness_of(&memory.size, &wrong);
        memory.typical_cost = Some(cost / 4.0);
        let fit = memory.candidate(wrong, cost, TrackStatus::Tracked, 0);
        let centroid = ev.centroid().expect("nodes");
        let kept = search.second_opinion(fit, centroid).expect("a search");
        (kept.full[super::layout::HEADING], kept.cost, cost)
    };
    let (heading, kept, poor) = headings(true);
    assert!(heading.cos() > 0.9, "heading {heading}");
    assert!(kept < poor / 2.0, "{kept} against {poor}");
    // Held to the window around its own heading, the fresh search stays
    // turned away.
    let (heading, _, _) = headings(false);
    assert!(heading.cos() < 0.5, "heading {heading}");
}

#[test]
fn a_lost_arm_is_refitted_from_typical_poses_when_due() {
    // Evidence of a person with both arms hanging; the fit has its left arm
    // held out to the side, where no node is. Not due, arms that explain
    // nodes are left alone; when due, the arm is refitted from the typical
    // poses and comes down, the frame much cheaper, its velocity
    // forgotten.
    let mut params = TrackerParams::default();
    params.fitness.form = crate::fitness::FitnessForm::Axis;
    let mut t = Tracker::new(params, Vec3::NEG_Y).expect("valid settings");
    let hanging = [0.0; N_ANGLES];
    let root = [0.0, 0.1, 3.0, 0.0, 0.0, 0.0];
    t.set_pose(&hanging, &root).expect("finite pose");
    let truth = full_of(&t, &hanging, &root);
    let ev = evidence_of_full(&t, &truth);
    // Both arms where the nodes are, not due: nothing is tried.
    let right = tracked_candidate(&mut t, &ev, truth);
    let mut search = Searcher {
        engine: &t.engine,
        ev: &ev,
        rng: &mut t.rng,
    };
    let same = search
        .arm_rescue(right.clone(), TrackStatus::Tracked)
        .expect("a search");
    assert_eq!(
        (same.full, same.evaluations),
        (right.full, right.evaluations)
    );
    // The left arm held out to the side.
    let mut raised = truth;
    raised[LIMBS[0][1]] = 1.6;
    let mut fit = tracked_candidate(&mut t, &ev, raised);
    fit.memory.prev2 = Some(raised);
    fit.memory.since_rescue = t.engine.params.arm_rescue_every;
    let before = fit.cost;
    let mut search = Searcher {
        engine: &t.engine,
        ev: &ev,
        rng: &mut t.rng,
    };
    let rescued = search
        .arm_rescue(fit, TrackStatus::Tracked)
        .expect("a search");
    assert!(
        rescued.cost < 0.9 * before,
        "{} against {before}",
        rescued.cost
    );
    assert!(
        rescued.full[LIMBS[0][1]].abs() < 0.8,
        "abduction {}",
        rescued.full[LIMBS[0][1]]
    );
    assert_eq!(rescued.memory.prev2, None);
}

/// The silhouette of `full`'s links, each drawn as a cylinder of the
/// model's radius (no rounded ends, as the fitness sees them), by a 320x240
/// camera at the origin (cells of one pixel).
fn silhouette_of(t: &Tracker, full: &Full) -> Silhouette {
    let f = 285.71f32;
    let k = crate::Intrinsics {
        width: 320,
        height: 240,
        fx: f64::from(f),
        fy: f64::from(f),
        cx: 160.0,
        cy: 120.0,
        depth_scale: 0.001,
    };
    let points = t.engine.points_of(&t.memory.size, full);
    let project = |p: Vec3| glam::Vec2::new(f * p.x / p.z + 160.0, f * p.y / p.z + 120.0);
    let (mut pixels, mut depths) = (Vec::new(), Vec::new());
    for l in t.body().links() {
        let (a, b) = (points[l.from], points[l.to]);
        let (pa, pb) = (project(a), project(b));
        let r = l.kind.radius_ratio() * t.memory.size.height * f / a.z.min(b.z);
        let (lo, hi) = (pa.min(pb) - r, pa.max(pb) + r);
        let ab = pb - pa;
        for pu in lo.x.max(0.0) as u32..=(hi.x.min(319.0) as u32) {
            for pv in lo.y.max(0.0) as u32..=(hi.y.min(239.0) as u32) {
                let d = glam::Vec2::new(pu as f32, pv as f32) - pa;
                let s = d.dot(ab) / ab.length_squared().max(1e-9);
                if (0.0..=1.0).contains(&s) && (d - ab * s).length() <= r {
                    pixels.push((pu, pv));
                    depths.push(a.lerp(b, s));
                }
            }
        }
    }
    Silhouette::new(&k, &pixels, &depths, 1).expect("a silhouette")
}

#[test]
fn the_initial_step_raises_hips_that_sit_below_where_the_legs_part() {
    let t = tracker();
    let size = &t.memory.size;
    let root = [0.0, 0.1, 3.0, 0.0, 0.0, 0.0];
    let joints = |f: &Full| t.body().skeleton_joints(&t.engine.points_of(size, f));
    let height = |f: &Full, j: Joint| -joints(f)[j.index()].y;
    let mut apart = tpose_angles();
    apart[LIMBS[2][1]] = 0.15;
    apart[LIMBS[3][1]] = 0.15;
    // narrow hips (the hip joints closer than a thigh's width): the thighs
    // touch from the pelvis down, and the legs never part
    for (q, hip_width, parts) in [(apart, 1.0, true), (tpose_angles(), 0.4, false)] {
        let mut truth = full_of(&t, &q, &root);
        truth[SCALES + 5] = hip_width;
        let feet = joints(&truth)[Joint::LeftFoot.index()]
            .distance(joints(&truth)[Joint::RightFoot.index()]);
        let hips = joints(&truth)[Joint::LeftHip.index()]
            .distance(joints(&truth)[Joint::RightHip.index()]);
        assert_eq!(
            feet > hips + 0.05,
            parts,
            "feet {feet} m apart, hips {hips} m"
        );
        assert_eq!(hips > 0.1, parts, "hips {hips} m apart");
        let sil = silhouette_of(&t, &truth);
        let mut ev = evidence_of_full(&t, &truth);
        ev.silhouette = sil;
        let mut rng = t.rng.clone();
        let search = Searcher {
            engine: &t.engine,
            ev: &ev,
            rng: &mut rng,
        };
        // the truth is left alone: its hips are where its legs part
        let same = search.hips_to_parting(size, &truth);
        let moved = height(&same, Joint::CenterHip) - height(&truth, Joint::CenterHip);
        assert!(moved.abs() < 0.015, "the true hips moved {moved} m");
        // hips fitted 8 cm low are raised back when the legs part, and
        // kept when they do not
        let low = search.hips_raised(size, &truth, -0.08);
        let raised = search.hips_to_parting(size, &low);
        let off = height(&raised, Joint::CenterHip) - height(&truth, Joint::CenterHip);
        if parts {
            assert!(off.abs() < 0.02, "hips {off} m from the truth's");
        } else {
            assert_eq!(raised, low);
        }
        let kept = joints(&raised)[Joint::CenterShoulder.index()]
            .distance(joints(&low)[Joint::CenterShoulder.index()]);
        assert!(kept < 1e-4, "the shoulders moved {kept} m");
    }
}

#[test]
fn a_pose_turned_about_keeps_its_joints_where_they_were_with_the_sides_exchanged() {
    // A stride, one arm reaching forward and the other back, the trunk
    // leaning forward and tilted: elbows and knees straight, the one thing
    // the turn cannot keep.
    let t = tracker();
    let mut q = [0.0f32; N_ANGLES];
    q[LIMBS[0][0]] = 0.7;
    q[LIMBS[0][1]] = 0.3;
    q[LIMBS[0][2]] = 0.2;
    q[LIMBS[1][0]] = -0.4;
    q[LIMBS[2][0]] = 0.35;
    q[LIMBS[2][2]] = -0.1;
    q[LIMBS[3][0]] = -0.25;
    q[LIMBS[3][1]] = 0.1;
    q[dh_skeleton::HumanModel::TORSO_ANGLES.start] = 0.3;
    q[dh_skeleton::HumanModel::TORSO_ANGLES.start + 1] = 0.15;
    q[dh_skeleton::HumanModel::NECK_ANGLES.start] = 0.2;
    let root = [0.1, 0.1, 3.0, 0.4, 0.15, 0.1];
    let full = full_of(&t, &q, &root);
    let turned = front::turned_about(&full);
    let at = |f: &Full| {
        t.body()
            .skeleton_joints(&t.engine.points_of(&t.memory.size, f))
    };
    let (before, after) = (at(&full), at(&turned));
    for j in Joint::ALL {
        let k = j.mirrored();
        let d = before[j.index()].distance(after[k.index()]);
        assert!(d < 1e-3, "{j:?} moved {d} m turned about (as {k:?})");
    }
    // the fronts are opposite
    let (f0, _) = search::facing(t.body(), &full);
    let (f1, _) = search::facing(t.body(), &turned);
    assert!(f0.dot(f1) < -0.999, "{f0} {f1}");
}

#[test]
fn a_bent_limb_turned_about_keeps_its_end_and_bends_its_middle_joint_the_other_way() {
    // A knee and an elbow bent in their flexion planes: after the turn the
    // ankle and the wrist stay (to the difference of the two links'
    // lengths), the knee and the elbow move across the line to them, and
    // the bends are the same.
    let t = tracker();
    let mut q = [0.0f32; N_ANGLES];
    let (leg, arm) = (LIMBS[2], LIMBS[0]);
    q[leg[0]] = 0.5;
    q[leg[3]] = 0.8;
    q[arm[0]] = 0.3;
    q[arm[3]] = 1.0;
    let root = [0.0, 0.1, 3.0, 0.2, 0.0, 0.0];
    let full = full_of(&t, &q, &root);
    let turned = front::turned_about(&full);
    let at = |f: &Full| t.engine.points_of(&t.memory.size, f);
    let (before, after) = (at(&full), at(&turned));
    let moved = |j: Joint| before[j.index()].distance(after[j.mirrored().index()]);
    for (end, middle, within) in [
        (Joint::LeftFoot, Joint::LeftKnee, 0.01),
        (Joint::LeftHand, Joint::LeftElbow, 0.03),
    ] {
        let (e, m) = (moved(end), moved(middle));
        assert!(e < within, "{end:?} moved {e} m");
        assert!(m > 0.1, "{middle:?} moved only {m} m");
    }
    let mirrored = |limb: usize| LIMBS[[1, 0, 3, 2][limb]];
    assert_eq!(turned[mirrored(2)[3]], full[leg[3]]);
    assert_eq!(turned[mirrored(0)[3]], full[arm[3]]);
}

#[test]
fn a_body_too_small_for_its_graph_is_measured_afresh() {
    // A person of average size standing, tracked with a body measured 0.6
    // as long: the trunk and legs stay short until the graph has stood
    // taller than the body can for enough frames, then they are measured
    // again from that frame.
    let full_size = tracker();
    let standing = full_size.memory.standing(Vec3::new(0.0, 0.1, 3.0));
    let ev = evidence_of_full(&full_size, &standing);
    let mut t = tracker();
    let (q, root) = pose();
    t.set_pose(&q, &root).expect("finite pose");
    t.memory.scales = Some([0.6; crate::body::N_LENGTHS]);
    let trunk_and_legs = |t: &Tracker| {
        let l = t.lengths();
        l[4] + l[6] + l[7]
    };
    let small = trunk_and_legs(&t);
    let height = Some(full_size.height());
    for frame in 1..outgrown::OUTGROWN_FRAMES {
        t.step(&ev, height).expect("a frame");
        let now = trunk_and_legs(&t);
        assert!(now < 1.2 * small, "frame {frame}: {now} m against {small}");
    }
    t.step(&ev, height).expect("a frame");
    let measured = trunk_and_legs(&t);
    let average = trunk_and_legs(&full_size);
    assert!(
        measured > 0.85 * average,
        "measured afresh: {measured} m, an average adult's {average}"
    );
}

#[test]
fn a_poses_terms_add_up_to_its_score_and_say_what_a_moved_arm_costs() {
    let (t, _) = posed();
    let (q, root) = pose();
    let full = full_of(&t, &q, &root);
    let nodes = link_nodes(&t, &full);
    let degrees: Vec<usize> = (0..nodes.len()).map(|i| 1 + i % 3).collect();
    let floor =
        crate::Plane::from_point_normal(Vec3::new(0.0, 1.0, 3.0), Vec3::NEG_Y).expect("a floor");
    let sil = silhouette_of(&t, &full);
    let ev = t
        .evidence(&nodes, &degrees, Some(sil), Some(floor))
        .expect("finite nodes");
    let mut moved = q;
    moved[LIMBS[1][0]] = 1.4;
    let mut terms = Vec::new();
    for angles in [q, moved] {
        let parts = t.terms(&ev, &angles, &root).expect("finite pose");
        let score = t.score(&ev, &angles, &root).expect("finite pose");
        let tolerance = crate::fitness::DATA_TOLERANCE
            + parts.coverage_weight * crate::fitness::COVERAGE_TOLERANCE
            + 1e-5;
        assert!(
            (parts.total() - score).abs() <= tolerance,
            "terms {parts:?} total {} against the score {score}",
            parts.total()
        );
        terms.push(parts);
    }
    // The arm swung forward leaves its nodes and the silhouette.
    assert!(terms[1].data > terms[0].data, "{terms:?}");
    assert!(terms[1].coverage > terms[0].coverage, "{terms:?}");
    assert_eq!(terms[1].collision, terms[0].collision);
}

#[test]
fn the_previous_pose_start_follows_the_nodes_centroid() {
    let (mut t, ev) = posed();
    t.step(&ev, None).expect("a frame");
    let before = ev.centroid().expect("nodes");
    assert_eq!(t.memory.centroid, Some(before));
    let prev = t.memory.prev.expect("a last pose");
    // The body 20 cm to the side and 10 cm further away: its nodes'
    // centroid moves with it.
    let mut moved_full = prev;
    let shift = Vec3::new(0.2, 0.0, 0.1);
    for (k, d) in shift.to_array().into_iter().enumerate() {
        moved_full[ROOT + k] += d;
    }
    let moved_ev = evidence_of_full(&t, &moved_full);
    let now = moved_ev.centroid().expect("nodes");
    let at_prev = evidence_of_full(&t, &prev).centroid().expect("nodes");
    assert!((now - at_prev - shift).length() < 1e-4, "{now} {at_prev}");
    let starts = |t: &mut Tracker| {
        let search = Searcher {
            engine: &t.engine,
            ev: &moved_ev,
            rng: &mut t.rng,
        };
        search.prediction(&t.memory, now)
    };
    let (_, start) = starts(&mut t);
    assert_eq!(
        start[..ROOT],
        prev[..ROOT],
        "the angles are the last pose's"
    );
    let followed = (now - before).to_array();
    for k in 0..3 {
        assert!(
            (start[ROOT + k] - prev[ROOT + k] - followed[k]).abs() < 1e-5,
            "{k}"
        );
    }
    assert_eq!(start[ROOT + 3..], prev[ROOT + 3..], "the rotations too");
    // Held where it was with the setting off.
    let mut held = Tracker::new(
        TrackerParams {
            centroid_start: false,
            ..quick()
        },
        Vec3::NEG_Y,
    )
    .expect("valid settings");
    held.memory = t.memory.clone();
    assert_eq!(starts(&mut held).1, prev);
    // A frame without a person leaves no centroid to follow.
    let empty = t.evidence(&[], &[], None, None).expect("no nodes");
    t.step(&empty, None).expect("a frame");
    assert_eq!(t.memory.centroid, None);
    assert_eq!(starts(&mut t).1, t.memory.prev.expect("the pose kept"));
}
