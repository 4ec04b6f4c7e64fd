//! End-to-end tests of the pipeline on rendered clips.

use posture::fitness::{
    cost, cost_partial, Evidence, FitnessParams, NodeWeighting, PartialBase, Scratch,
};
use posture::{BackgroundModel, Joint, Pipeline, PipelineParams, TrackStatus, TrackerParams};
use posture_synth::{Bvh, RenderConfig, SyntheticScene};

/// The bundled CMU walk (always in the repository).
fn bundled_clip() -> Bvh {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/data/cmu_002_01.bvh");
    Bvh::load(&path).expect("bundled clip")
}

fn scene(frames: usize, seed: u64) -> SyntheticScene {
    let cfg = RenderConfig {
        max_frames: Some(frames),
        seed,
        ..RenderConfig::default()
    };
    SyntheticScene::new(&bundled_clip(), &cfg).unwrap()
}

fn pipeline(scene: &SyntheticScene, seed: u64) -> Pipeline {
    let mut params = PipelineParams::default();
    params.tracker.seed = seed;
    pipeline_with(scene, params)
}

fn pipeline_with(scene: &SyntheticScene, params: PipelineParams) -> Pipeline {
    Pipeline::new(
        params,
        scene.intrinsics(),
        BackgroundModel::Image(scene.background()),
        Some(scene.floor_plane()),
    )
    .unwrap()
}

/// Mean joint error of one frame over the joints with ground truth.
fn frame_error(out: &posture::FrameOutput, truth: &posture::JointSet) -> f32 {
    let s = out.skeleton.as_ref().expect("a skeleton");
    let errs: Vec<f32> = Joint::SCORED
        .iter()
        .filter_map(|&j| truth.get(j).map(|t| (s.get(j) - t).length()))
        .collect();
    errs.iter().sum::<f32>() / errs.len() as f32
}

#[test]
fn tracks_the_t_pose_and_the_start_of_a_walk() {
    // T-pose hold (10 frames) and the first part of the blend into walking.
    let scene = scene(20, 3);
    let mut p = pipeline(&scene, 11);
    let mut errors = Vec::new();
    for i in 0..scene.frame_count() {
        let f = scene.render(i).unwrap();
        let out = p.process(&f.depth).unwrap();
        assert!(out.status.is_tracked(), "frame {i}: {:?}", out.status);
        assert!(out.nodes > 50, "frame {i}: {} nodes", out.nodes);
        errors.push(frame_error(&out, &f.joints));
    }
    let mean = errors.iter().sum::<f32>() / errors.len() as f32;
    // measured 3.5-4.5 cm on this clip; a broken fit is 10 cm and more
    assert!(
        mean < 0.07,
        "mean joint error {mean} m, per frame {errors:?}"
    );
    assert!(errors[0] < 0.07, "initial step error {} m", errors[0]);
    // the lengths found by the initial step are those of a tall adult
    let l = p.tracker().lengths();
    let arm = l[2] + l[3];
    assert!((0.4..0.65).contains(&arm), "arm length {arm}");
}

#[test]
fn same_seed_same_joints() {
    let scene = scene(6, 5);
    let run = |seed| {
        let mut p = pipeline(&scene, seed);
        (0..scene.frame_count())
            .map(|i| {
                p.process(&scene.render(i).unwrap().depth)
                    .unwrap()
                    .skeleton
                    .unwrap()
                    .joints
            })
            .collect::<Vec<_>>()
    };
    let a = run(1);
    assert_eq!(a, run(1));
    assert_ne!(a, run(2));
}

#[test]
fn an_empty_scene_has_no_person() {
    let scene = scene(2, 1);
    let mut p = pipeline(&scene, 1);
    let out = p.process(&scene.background()).unwrap();
    assert_eq!(out.status, TrackStatus::NoPerson);
    assert!(out.skeleton.is_none());
    assert_eq!(out.nodes, 0);
    // a frame of the wrong size is an error, not a panic
    let small = posture::DepthImage::empty(10, 10);
    assert!(p.process(&small).is_err());
}

#[test]
fn partial_cost_equals_full_cost() {
    let scene = scene(1, 1);
    let f = scene.render(0).unwrap();
    let body = posture::body::BodyModel::new(scene.floor_plane().normal());
    let nodes: Vec<glam::Vec3> = (0..50)
        .filter_map(|i| {
            f.joints
                .get(Joint::ALL[i % 16])
                .map(|p| p + glam::Vec3::splat(0.01 * (i as f32 / 7.0).sin()))
        })
        .collect();
    let ev = Evidence::new(&nodes, &vec![2; nodes.len()], NodeWeighting::Uniform, None).unwrap();
    let params = FitnessParams::default();
    let l = dh_skeleton::HumanModel::average_adult_lengths(1.8).map(|v| v as f32);
    let q = posture::tpose_angles();
    let hip = f.joints.get(Joint::CenterHip).unwrap();
    let root = [hip.x, hip.y, hip.z, 0.1, 0.0, 0.0];
    let mut fk = Vec::new();
    let mut pts = vec![glam::Vec3::ZERO; body.point_count()];
    body.points(&q, &l, &root, &mut fk, &mut pts);
    let mut scratch = Scratch::default();
    for limb in 0..4 {
        let base = PartialBase::new(&params, &body, 1.8, &pts, &ev, &body.limb_links(limb));
        // move the limb and compare
        let mut moved = q;
        moved[[0, 4, 12, 16][limb]] += 0.4;
        let mut pts2 = pts.clone();
        body.points(&moved, &l, &root, &mut fk, &mut pts2);
        let full = cost(&params, &body, 1.8, &pts2, &ev, &mut scratch);
        let part = cost_partial(&params, 1.8, &pts2, &ev, &mut scratch, &base);
        assert!((full - part).abs() < 1e-5, "limb {limb}: {full} vs {part}");
    }
}

#[test]
fn invalid_tracker_settings_are_rejected() {
    use posture::{Error, Tracker, TrackerParams};
    let up = glam::Vec3::NEG_Y;
    assert!(Tracker::new(TrackerParams::default(), up).is_ok());
    let bad = [
        TrackerParams {
            refine_passes: 0,
            ..TrackerParams::default()
        },
        TrackerParams {
            recover_ratio: f32::NAN,
            ..TrackerParams::default()
        },
        TrackerParams {
            heading_window_deg: -5.0,
            ..TrackerParams::default()
        },
        TrackerParams {
            particles: 0,
            ..TrackerParams::default()
        },
        TrackerParams {
            motion_prior: f32::INFINITY,
            ..TrackerParams::default()
        },
        TrackerParams {
            prediction_starts: 0,
            ..TrackerParams::default()
        },
        TrackerParams {
            prediction_starts: 3,
            ..TrackerParams::default()
        },
        TrackerParams {
            polish_rounds: 21,
            ..TrackerParams::default()
        },
        TrackerParams {
            polish_step_deg: f32::NAN,
            ..TrackerParams::default()
        },
    ];
    for p in bad {
        assert!(
            matches!(Tracker::new(p.clone(), up), Err(Error::TrackerParams(_))),
            "{p:?}"
        );
    }
    assert!(Tracker::new(TrackerParams::default(), glam::Vec3::ZERO).is_err());
}

#[test]
fn invalid_pipeline_settings_are_rejected_by_the_stage_they_belong_to() {
    use posture::{
        Error, ForegroundParams, ForegroundParamsError, Intrinsics, PipelineParamsError,
        TrackerParams,
    };
    let k = Intrinsics::centered(64, 48, 60.0);
    let new = |p: PipelineParams| Pipeline::new(p, k, BackgroundModel::None, None);
    assert!(PipelineParams::default().check().is_ok());
    assert!(new(PipelineParams::default()).is_ok());
    let no_signals = PipelineParams {
        signals_per_frame: 0,
        ..PipelineParams::default()
    };
    assert!(matches!(
        new(no_signals.clone()),
        Err(Error::PipelineParams(
            PipelineParamsError::ZeroSignalsPerFrame
        ))
    ));
    assert!(no_signals.validate().is_err());
    let bad_foreground = PipelineParams {
        foreground: ForegroundParams {
            median_size: 2,
            ..ForegroundParams::default()
        },
        ..PipelineParams::default()
    };
    assert!(matches!(
        new(bad_foreground),
        Err(Error::ForegroundParams(ForegroundParamsError::MedianSize(
            2
        )))
    ));
    let mut bad_gng = PipelineParams::default();
    bad_gng.gng.lambda = 0;
    assert!(matches!(bad_gng.check(), Err(Error::Gng(_))));
    let bad_tracker = PipelineParams {
        tracker: TrackerParams {
            particles: 0,
            ..TrackerParams::default()
        },
        ..PipelineParams::default()
    };
    assert!(matches!(bad_tracker.check(), Err(Error::TrackerParams(_))));
}

#[test]
fn follows_the_walk_after_the_t_pose() {
    // 70 frames of the bundled walk: the T-pose, its blend, then 40 frames
    // of walking, scored after the blend, for two tracker seeds.
    let scene = scene(70, 2);
    let mut means = Vec::new();
    for seed in [21, 22] {
        let mut p = pipeline(&scene, seed);
        let mut errors = Vec::new();
        for i in 0..scene.frame_count() {
            let f = scene.render(i).unwrap();
            let out = p.process(&f.depth).unwrap();
            if i >= 30 {
                errors.push(frame_error(&out, &f.joints));
            }
        }
        means.push(errors.iter().sum::<f32>() / errors.len() as f32);
    }
    eprintln!("mean joint error per seed (m): {means:?}");
    let mean = means.iter().sum::<f32>() / means.len() as f32;
    // measured 7-10 cm over seeds (benches/BENCHMARKS.md, fig9 and
    // accuracy); session 1's tracker, which lost limbs, made 12-19 cm
    assert!(
        mean < 0.12,
        "mean joint error {mean} m over seeds {means:?}"
    );
}

#[test]
fn two_starts_search_twice_and_follow_the_walk() {
    // The walk scored after its blend, tracked with two starting points a
    // frame for three seeds: the second start runs (twice the evaluations
    // of a steady frame with one start) and the fit stays on the walker.
    let scene = scene(50, 2);
    let run = |starts: usize, seed: u64| {
        let mut params = PipelineParams::default();
        params.tracker.seed = seed;
        params.tracker.prediction_starts = starts;
        // the leg-swap check, the polish and the limb refits add
        // evaluations of their own
        params.tracker.leg_swap = false;
        params.tracker.polish_rounds = 0;
        params.tracker.arm_proposals = false;
        params.tracker.leg_proposals = false;
        params.tracker.arm_rescue_every = 0;
        let mut p = pipeline_with(&scene, params);
        let (mut errors, mut evals) = (Vec::new(), Vec::new());
        for i in 0..scene.frame_count() {
            let f = scene.render(i).unwrap();
            let out = p.process(&f.depth).unwrap();
            if i >= 30 {
                errors.push(frame_error(&out, &f.joints));
                if out.status == TrackStatus::Tracked {
                    evals.push(out.evaluations);
                }
            }
        }
        evals.sort_unstable();
        let mean = errors.iter().sum::<f32>() / errors.len() as f32;
        (mean, evals[evals.len() / 2])
    };
    let (_, one_evals) = run(1, 21);
    let runs: Vec<(f32, usize)> = (21..24).map(|seed| run(2, seed)).collect();
    eprintln!("one start: {one_evals} evaluations a frame; two starts: {runs:?}");
    for &(_, evals) in &runs {
        assert_eq!(evals, 2 * one_evals, "median evaluations per frame");
    }
    let mean = runs.iter().map(|r| r.0).sum::<f32>() / runs.len() as f32;
    // measured 4.3-4.5 cm for these seeds with the default swarms (with
    // session 6's larger ones, 5.4 cm over seeds 21-30 against 6.6 cm with
    // one start); a fit that lost the walker is 12 cm and more
    assert!(mean < 0.09, "mean joint error with two starts {mean} m");
}

#[test]
fn finds_a_t_pose_seen_from_either_side() {
    // The initial step searches the sides too: a person seen from their
    // left or their right is found as such (a search around "facing the
    // camera" gave 48 cm here), and their own left stays their left.
    for yaw in [90.0, -90.0] {
        let cfg = RenderConfig {
            max_frames: Some(4),
            seed: 2,
            camera: posture_synth::CameraPlacement {
                yaw_deg: yaw,
                ..posture_synth::CameraPlacement::default()
            },
            ..RenderConfig::default()
        };
        let scene = SyntheticScene::new(&bundled_clip(), &cfg).unwrap();
        let mut p = pipeline(&scene, 5);
        let mut worst = 0.0f32;
        for i in 0..scene.frame_count() {
            let f = scene.render(i).unwrap();
            let out = p.process(&f.depth).unwrap();
            assert!(
                out.status.is_tracked(),
                "yaw {yaw}, frame {i}: {:?}",
                out.status
            );
            worst = worst.max(frame_error(&out, &f.joints));
        }
        // measured 3-6 cm; facing the wrong way is 20 cm and more
        assert!(worst < 0.10, "yaw {yaw}: worst frame error {worst} m");
    }
}

#[test]
fn a_person_walking_away_is_turned_about() {
    // Seen from behind, the T-pose is fitted facing the camera (left and
    // right swapped), then the person walks away, "backwards" for that fit:
    // the tracker turns the fit about. Scored over the last 15 of 80 frames.
    // Whether the turned search wins depends on the search's random numbers:
    // over tracker seeds 1-8 it did in five to six runs of eight (sessions
    // 10-11), and without the turn-about in none. So: six seeds, at least
    // half of them turned, and turning better than not on average.
    let cfg = RenderConfig {
        max_frames: Some(80),
        seed: 4,
        wall: None,
        camera: posture_synth::CameraPlacement {
            yaw_deg: 180.0,
            distance: 2.5,
            ..posture_synth::CameraPlacement::default()
        },
        ..RenderConfig::default()
    };
    let scene = SyntheticScene::new(&bundled_clip(), &cfg).unwrap();
    let late_error = |walk_flip_distance: f32, seed: u64| {
        let mut params = PipelineParams::default();
        params.tracker.seed = seed;
        params.tracker.walk_flip_distance = walk_flip_distance;
        let mut p = pipeline_with(&scene, params);
        let mut errors = Vec::new();
        for i in 0..scene.frame_count() {
            let f = scene.render(i).unwrap();
            let out = p.process(&f.depth).unwrap();
            if i + 15 >= scene.frame_count() {
                errors.push(frame_error(&out, &f.joints));
            }
        }
        errors.iter().sum::<f32>() / errors.len() as f32
    };
    let turned: Vec<f32> = (1..=6).map(|seed| late_error(0.6, seed)).collect();
    let kept = late_error(0.0, 1);
    eprintln!("late mean error: turned {turned:?} m, not turned {kept} m");
    let right = turned.iter().filter(|&&e| e < 0.12).count();
    assert!(
        right >= 3,
        "turned about in {right} of 6 runs: {turned:?} m (not turned: {kept} m)"
    );
    let mean = turned.iter().sum::<f32>() / turned.len() as f32;
    assert!(
        mean < kept,
        "turned {mean} m on average, not turned {kept} m"
    );
    assert!(
        kept > 0.2,
        "the fit facing the camera should be wrong: {kept} m"
    );
}

/// Mean over frames 30.. of the bundled walk of how far the fitted lower
/// ankle is from the true lower ankle's height above the floor (metres),
/// tracked with tracker seed `seed`, the lengths measured while tracking
/// every `length_every` frames (0: held at the initial step's).
fn supporting_foot_lift(stance_weight: f32, seed: u64, length_every: usize) -> f32 {
    let scene = scene(70, 2);
    let floor = scene.floor_plane();
    let mut params = PipelineParams::default();
    params.tracker.seed = seed;
    params.tracker.fitness.stance_weight = stance_weight;
    params.tracker.length_every = length_every;
    let mut p = pipeline_with(&scene, params);
    let lower = |l: glam::Vec3, r: glam::Vec3| floor.height(l).min(floor.height(r));
    let mut lifts = Vec::new();
    for i in 0..scene.frame_count() {
        let f = scene.render(i).unwrap();
        let out = p.process(&f.depth).unwrap();
        if i < 30 {
            continue;
        }
        let s = out.skeleton.as_ref().expect("a skeleton");
        let (Some(tl), Some(tr)) = (
            f.joints.get(Joint::LeftFoot),
            f.joints.get(Joint::RightFoot),
        ) else {
            continue;
        };
        let fitted = lower(s.get(Joint::LeftFoot), s.get(Joint::RightFoot));
        lifts.push((fitted - lower(tl, tr)).abs());
    }
    lifts.iter().sum::<f32>() / lifts.len() as f32
}

#[test]
fn the_stance_term_puts_the_supporting_foot_on_the_floor() {
    // Three tracker seeds: one run's feet vary by a centimetre or two, as
    // much as the term changes them once the coverage term is smooth.
    let mean = |w: f32, every: usize| {
        (21..24)
            .map(|s| supporting_foot_lift(w, s, every))
            .sum::<f32>()
            / 3.0
    };
    let weight = FitnessParams::default().stance_weight;
    let every = TrackerParams::default().length_every;
    // With the defaults the term holds the lower ankle within 3 cm of the
    // true one's height (its tolerance is 2 cm).
    let tracked = mean(weight, every);
    eprintln!("supporting foot's height error (m), defaults: {tracked}");
    assert!(tracked < 0.03, "with the stance term: {tracked} m");
    // The term's own effect, with the lengths held: measured in every
    // tracked frame (session 24), the shanks also move, and that brings a
    // foot down too, by as much as the seeds spread.
    let with = mean(weight, 0);
    let without = mean(0.0, 0);
    eprintln!("lengths held: with {with}, without {without}");
    assert!(with < without, "with {with} m, without {without} m");
}

#[test]
fn a_first_frame_without_a_t_pose_is_fitted_standing() {
    // The bundled walk from its first frame of motion, no T-pose before it:
    // the person stands with the arms down. A T-pose fitted to that turns
    // side-on (the arms then point along the view, hidden in depth); the
    // initial step must see that the T-pose fits poorly and fit a standing
    // pose instead.
    let cfg = RenderConfig {
        max_frames: Some(2),
        tpose_hold: 0,
        tpose_blend: 0,
        ..RenderConfig::default()
    };
    let scene = SyntheticScene::new(&bundled_clip(), &cfg).unwrap();
    let f = scene.render(0).unwrap();
    let mut worst: f32 = 0.0;
    for seed in 1..=4 {
        let mut p = pipeline(&scene, seed);
        let out = p.process(&f.depth).unwrap();
        assert_eq!(out.status, TrackStatus::Initialised, "seed {seed}");
        let e = frame_error(&out, &f.joints);
        let s = out.skeleton.as_ref().unwrap();
        // facing the camera: the left shoulder on the image's right (+x)
        let across = s.get(Joint::LeftShoulder) - s.get(Joint::RightShoulder);
        assert!(
            across.x > 0.7 * across.length(),
            "seed {seed}: shoulders {across:?}, error {e} m"
        );
        worst = worst.max(e);
    }
    // and seen from the side it is fitted side-on
    let side = SyntheticScene::new(
        &bundled_clip(),
        &RenderConfig {
            camera: posture_synth::CameraPlacement {
                yaw_deg: 90.0,
                ..posture_synth::CameraPlacement::default()
            },
            ..cfg
        },
    )
    .unwrap();
    let g = side.render(0).unwrap();
    let out = pipeline(&side, 1).process(&g.depth).unwrap();
    let s = out.skeleton.as_ref().unwrap();
    let across = s.get(Joint::LeftShoulder) - s.get(Joint::RightShoulder);
    assert!(
        across.z.abs() > 0.7 * across.length(),
        "side view: shoulders {across:?}, error {} m",
        frame_error(&out, &g.joints)
    );
    // measured 10-14 cm with the renderer's Box-Muller noise and 10.5-18.4
    // cm (seed 2 the worst) with rand_distr's (an average adult's
    // proportions, not the CMU subject's, in one frame); what this guards is
    // the gap to the side-on T-pose fit of the T-pose-only initial step, 34
    // cm at seed 1
    assert!(worst < 0.22, "worst first-frame error {worst} m");
}

#[test]
fn a_t_pose_kept_after_the_standing_check_is_the_same_fit() {
    // Forcing the standing check on a real T-pose (recover_cost near 0):
    // the standing fit loses and the T-pose fit is kept as it was, with
    // its measured lengths; only the evaluations spent differ.
    let scene = scene(1, 3);
    let f = scene.render(0).unwrap();
    let run = |recover_cost: f32| {
        let mut params = PipelineParams::default();
        params.tracker.seed = 11;
        params.tracker.recover_cost = recover_cost;
        let mut p = pipeline_with(&scene, params);
        let out = p.process(&f.depth).unwrap();
        (out, p.tracker().lengths())
    };
    let (plain, plain_lengths) = run(f32::MAX);
    let (checked, checked_lengths) = run(1e-6);
    assert_eq!(checked.status, TrackStatus::Initialised);
    assert_eq!(
        checked.skeleton.unwrap().joints,
        plain.skeleton.unwrap().joints
    );
    assert_eq!(checked_lengths, plain_lengths);
    assert!(checked.evaluations > plain.evaluations);
}

#[test]
fn a_search_from_a_given_pose_scores_it_and_leaves_the_tracking_alone() {
    let scene = scene(4, 2);
    let mut p = pipeline(&scene, 3);
    let mut last = None;
    for i in 0..scene.frame_count() {
        last = Some(p.process(&scene.render(i).unwrap().depth).unwrap());
    }
    let last = last.unwrap();
    assert_eq!(last.status, TrackStatus::Tracked);
    let ev = p
        .last_evidence()
        .expect("evidence of the last frame")
        .clone();
    let (q, root) = p.tracker().last_pose().expect("a fitted pose");
    let mut t = p.tracker().clone();
    let fitted = t.score(&ev, &q, &root).unwrap();
    // the last frame's pose scores as the tracker reported it
    assert_eq!(fitted, last.fitness);
    // a pose moved 15 cm sideways scores worse, and the search from it
    // comes back to a cost no worse than where it started
    let mut moved = root;
    moved[0] += 0.15;
    let off = t.score(&ev, &q, &moved).unwrap();
    assert!(off > fitted, "moved {off} against fitted {fitted}");
    let before = t.last_pose();
    let found = t.search_from(&ev, &q, &moved).unwrap();
    assert!(
        found.cost < off,
        "search {} against start {off}",
        found.cost
    );
    assert_eq!(t.last_pose(), before, "the tracker's memory changed");
    // a NaN pose is an error, not a panic
    let mut bad = q;
    bad[3] = f32::NAN;
    assert!(t.score(&ev, &bad, &root).is_err());
    assert!(t.search_from(&ev, &bad, &root).is_err());
    assert!(t.set_pose(&bad, &root).is_err());
}

/// Mean distance (metres) between the fitted and the true feet and knees.
fn leg_error(tracker: &posture::Tracker, fit: &posture::Fit, truth: &posture::JointSet) -> f32 {
    let joints = tracker.body().joints(&fit.angles, &fit.lengths, &fit.root);
    let legs = [
        Joint::LeftKnee,
        Joint::LeftFoot,
        Joint::RightKnee,
        Joint::RightFoot,
    ];
    legs.iter()
        .map(|&j| joints[j.index()].distance(truth.get(j).expect("true leg joints")))
        .sum::<f32>()
        / legs.len() as f32
}

#[test]
fn legs_fitted_the_wrong_way_round_are_swapped_back() {
    // The walk at the frame of its longest stride after the blend: the
    // tracker is told the last fit had the legs the wrong way round (left
    // leg's angles on the right), and fits that frame again.
    let scene = scene(60, 2);
    let gap = |i: usize| {
        let j = scene.render(i).unwrap().joints;
        let (l, r) = (j.get(Joint::LeftFoot), j.get(Joint::RightFoot));
        (l.unwrap() - r.unwrap()).length()
    };
    let frame = (35..60).max_by(|&a, &b| gap(a).total_cmp(&gap(b))).unwrap();
    let run = |leg_swap: bool| {
        let mut params = PipelineParams::default();
        params.tracker.seed = 5;
        params.tracker.leg_swap = leg_swap;
        let mut p = pipeline_with(&scene, params);
        let mut last = None;
        for i in 0..=frame {
            last = Some(scene.render(i).unwrap());
            p.process(&last.as_ref().unwrap().depth).unwrap();
        }
        let truth = last.unwrap().joints;
        let ev = p.last_evidence().expect("evidence").clone();
        let mut t = p.tracker().clone();
        let (mut q, root) = t.last_pose().expect("a fitted pose");
        q[12..20].rotate_left(4);
        t.set_pose(&q, &root).unwrap();
        let fit = t.step(&ev, None).unwrap();
        leg_error(&t, &fit, &truth)
    };
    let (with, without) = (run(true), run(false));
    eprintln!(
        "frame {frame}, feet {:.2} m apart: knee and foot error {with} m with the swap check, {without} m without",
        gap(frame)
    );
    // without the check the legs stay swapped: the search alone does not
    // bring a leg past the other
    assert!(without > 0.2, "without the check: {without} m");
    assert!(with < 0.1, "with the check: {with} m");
}
