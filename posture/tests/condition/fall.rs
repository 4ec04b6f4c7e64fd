//! The fall detector on synthetic motions: falls must be alerted within 1 s
//! of onset, controlled lowering never; by skeleton, by cloud, and with the
//! skeleton lost or broken mid-fall.

use super::body::*;
use posture::{FallConfirmation, FallDetector, FallEvent, FallParams, FallSource, Observation};

/// Which sources the detector is given.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Feed {
    Skeleton,
    Cloud,
    Both,
    /// Both, but the skeleton is missing from this frame on.
    SkeletonLostFrom(usize),
    /// Both, but the skeleton is garbage (three times too big) from this frame on.
    SkeletonBrokenFrom(usize),
}

fn observe(scene: &Scene, pose: &Pose, frame: usize, feed: Feed) -> Observation {
    let mut obs = scene.observe(pose);
    match feed {
        Feed::Skeleton => obs.cloud = None,
        Feed::Cloud => obs.skeleton = None,
        Feed::Both => {}
        Feed::SkeletonLostFrom(f) if frame >= f => obs.skeleton = None,
        Feed::SkeletonBrokenFrom(f) if frame >= f => {
            if let Some(s) = obs.skeleton.as_mut() {
                for j in &mut s.joints {
                    *j *= 3.0;
                }
            }
        }
        Feed::SkeletonLostFrom(_) | Feed::SkeletonBrokenFrom(_) => {}
    }
    obs
}

/// Runs the detector over the poses (frame i = pose i) and returns the
/// events raised by `update`, then the one from `finish` if any.
fn run(poses: &[Pose], feed: Feed, scene: &Scene) -> (Vec<FallEvent>, Option<FallEvent>) {
    let mut d = FallDetector::new(FallParams::default()).unwrap();
    let mut events = Vec::new();
    let mut trace = String::new();
    for (i, p) in poses.iter().enumerate() {
        let obs = observe(scene, p, i, feed);
        if let Some(e) = d.update(i, &obs) {
            events.push(e);
        }
        trace += if d.in_progress() { "D" } else { "." };
    }
    if std::env::var_os("COND_DEBUG").is_some() {
        eprintln!("{feed:?} {trace} {events:?}");
    }
    (events, d.finish())
}

const FEEDS: [Feed; 3] = [Feed::Skeleton, Feed::Cloud, Feed::Both];

fn falls() -> Vec<(&'static str, Vec<Pose>)> {
    vec![
        (
            "forward",
            motion(&STANDING, &PRONE, 1.0, 0.7, 2.0, Profile::Accelerating),
        ),
        (
            "backward",
            motion(&STANDING, &SUPINE, 1.0, 0.8, 2.0, Profile::Accelerating),
        ),
        (
            "to sitting",
            motion(
                &STANDING,
                &FLOOR_SITTING,
                1.0,
                0.6,
                2.0,
                Profile::Accelerating,
            ),
        ),
        (
            "from a chair",
            motion(&SEATED, &PRONE, 1.0, 0.6, 2.0, Profile::Accelerating),
        ),
    ]
}

fn assert_one_timely_fall(name: &str, feed: Feed, events: &[FallEvent], start: usize) {
    assert_eq!(events.len(), 1, "{name} {feed:?}: {events:?}");
    let e = events[0];
    assert!(
        (start - 1..=start + 5).contains(&e.onset_frame),
        "{name} {feed:?}: onset {} for a motion starting at {start}: {e:?}",
        e.onset_frame
    );
    assert!(
        e.confirm_frame - e.onset_frame <= FPS as usize,
        "{name} {feed:?}: alert {} frames after onset: {e:?}",
        e.confirm_frame - e.onset_frame
    );
    assert_eq!(e.confirmation, FallConfirmation::OnFloor);
    assert!(e.peak_speed > 1.3 && e.drop > 0.4, "{e:?}");
}

#[test]
fn falls_are_alerted_within_a_second_of_onset() {
    for scene in [
        Scene::default(),
        Scene {
            tilt_deg: 30.0,
            camera_height: 2.2,
            ..Scene::default()
        },
    ] {
        for (name, poses) in falls() {
            for feed in FEEDS {
                let (events, end) = run(&poses, feed, &scene);
                assert_one_timely_fall(name, feed, &events, 30);
                assert!(end.is_none(), "{name} {feed:?}: {end:?}");
            }
        }
    }
}

#[test]
fn controlled_lowering_raises_no_alarm() {
    let cases = [
        (
            "sitting down",
            motion(&STANDING, &SEATED, 1.0, 1.0, 2.0, Profile::Smooth),
        ),
        (
            "sitting down fast",
            motion(&STANDING, &SEATED, 1.0, 0.6, 2.0, Profile::Smooth),
        ),
        (
            "bending to pick up",
            chain(
                &STANDING,
                &[
                    (STOOP, 0.6, Profile::Smooth),
                    (STOOP, 1.0, Profile::Smooth),
                    (STANDING, 0.8, Profile::Smooth),
                ],
                1.0,
            ),
        ),
        (
            "squatting",
            motion(&STANDING, &SQUAT, 1.0, 0.7, 2.0, Profile::Smooth),
        ),
        (
            "lying down slowly",
            chain(
                &STANDING,
                &[
                    (KNEELING, 1.5, Profile::Smooth),
                    (ALL_FOURS, 1.5, Profile::Smooth),
                    (PRONE, 1.5, Profile::Smooth),
                ],
                2.0,
            ),
        ),
        (
            "sitting on the floor",
            chain(
                &STANDING,
                &[
                    (SQUAT, 1.2, Profile::Smooth),
                    (FLOOR_SITTING, 1.2, Profile::Smooth),
                ],
                2.0,
            ),
        ),
        ("walking", walk(5.0)),
        // not a slow movement, but onto a bed, not the floor
        (
            "flopping onto a bed",
            motion(&STANDING, &ON_BED, 1.0, 0.8, 2.0, Profile::Smooth),
        ),
    ];
    for scene in [
        Scene::default(),
        Scene {
            tilt_deg: 30.0,
            camera_height: 2.2,
            ..Scene::default()
        },
    ] {
        for (name, poses) in &cases {
            for feed in FEEDS {
                let (events, end) = run(poses, feed, &scene);
                assert!(
                    events.is_empty() && end.is_none(),
                    "{name} {feed:?}: {events:?} {end:?}"
                );
            }
        }
    }
}

/// A gait cycle a second: thighs swing +-20 degrees, knees flex up to 65.
fn walk(seconds: f32) -> Vec<Pose> {
    (0..(seconds * FPS) as usize)
        .map(|i| {
            let s = (i as f32 / FPS * std::f32::consts::TAU).sin();
            Pose {
                hip: 0.52 * H + 0.02 * s.abs(),
                torso: 4.0,
                thigh: [20.0 * s, -20.0 * s],
                knee: [5.0 + 30.0 * (1.0 + s), 5.0 + 30.0 * (1.0 - s)],
            }
        })
        .collect()
}

#[test]
fn the_cloud_carries_the_alert_when_the_skeleton_fails_mid_fall() {
    let scene = Scene::default();
    for (name, poses) in falls() {
        for feed in [Feed::SkeletonLostFrom(36), Feed::SkeletonBrokenFrom(36)] {
            let (events, _) = run(&poses, feed, &scene);
            assert_one_timely_fall(name, feed, &events, 30);
            assert_eq!(events[0].source, FallSource::Cloud, "{name} {feed:?}");
        }
    }
}

#[test]
fn one_or_two_glitched_frames_raise_nothing() {
    let scene = Scene::default();
    let mut d = FallDetector::new(FallParams::default()).unwrap();
    for i in 0..120 {
        let mut obs = scene.observe(&STANDING);
        if i == 40 || i == 80 || i == 81 {
            // the tracker's head and the cloud's top jump to the floor
            let floor = scene.floor();
            if let Some(s) = obs.skeleton.as_mut() {
                s.joints[posture::Joint::Head.index()] += floor.normal() * -1.5;
            }
            if let Some(c) = obs.cloud.as_mut() {
                c.top_height = 0.2;
                c.centroid_height = 0.1;
            }
        }
        assert!(d.update(i, &obs).is_none(), "frame {i}");
    }
    assert!(d.finish().is_none());
}

#[test]
fn a_second_fall_after_getting_up_is_a_second_event() {
    let mut poses = motion(&STANDING, &PRONE, 1.0, 0.7, 2.0, Profile::Accelerating);
    poses.extend(motion(&PRONE, &STANDING, 0.0, 2.5, 2.0, Profile::Smooth));
    let second = poses.len();
    poses.extend(motion(
        &STANDING,
        &SUPINE,
        0.0,
        0.8,
        2.0,
        Profile::Accelerating,
    ));
    for feed in FEEDS {
        let (events, _) = run(&poses, feed, &Scene::default());
        assert_eq!(events.len(), 2, "{feed:?}: {events:?}");
        assert!((29..=35).contains(&events[0].onset_frame), "{events:?}");
        assert!(
            (second - 1..=second + 5).contains(&events[1].onset_frame),
            "{events:?}"
        );
    }
}

#[test]
fn a_recording_that_ends_mid_fall_reports_it_at_the_end() {
    // as in UR Fall fall-01, whose frames stop before the person lands
    let poses = motion(&STANDING, &PRONE, 1.0, 0.7, 0.0, Profile::Accelerating);
    let cut = &poses[..30 + 15];
    for feed in FEEDS {
        let (events, end) = run(cut, feed, &Scene::default());
        assert!(events.is_empty(), "{feed:?}: {events:?}");
        let end = end.unwrap_or_else(|| panic!("{feed:?}: no pending fall"));
        assert_eq!(end.confirmation, FallConfirmation::EndOfStream);
        assert_eq!(end.confirm_frame, cut.len() - 1);
        assert!((29..=35).contains(&end.onset_frame), "{end:?}");
    }
}

#[test]
fn dropped_frames_do_not_hide_a_fall() {
    let poses = motion(&STANDING, &PRONE, 1.0, 0.7, 2.0, Profile::Accelerating);
    let scene = Scene::default();
    let mut d = FallDetector::new(FallParams::default()).unwrap();
    let events: Vec<FallEvent> = poses
        .iter()
        .enumerate()
        .filter(|(i, _)| i % 3 != 1)
        .filter_map(|(i, p)| d.update(i, &observe(&scene, p, i, Feed::Both)))
        .collect();
    assert_one_timely_fall("with gaps", Feed::Both, &events, 30);
}

#[test]
fn a_tracker_jump_during_a_slow_lowering_raises_nothing() {
    // Lying down over 3 s; the tracked skeleton sticks for 10 frames
    // halfway down, then snaps to where the body is: its head drops faster
    // than the fall speed for a moment, while the cloud's top comes down at
    // under 1 m/s. The same jump with no cloud is a fall to the skeleton's
    // machine, which shows that the jump alone would raise one.
    let scene = Scene::default();
    let poses = motion(&STANDING, &SUPINE, 1.0, 3.0, 2.0, Profile::Smooth);
    let stuck = 60..70;
    let observe_jumpy = |i: usize| {
        let mut obs = scene.observe(&poses[i]);
        if stuck.contains(&i) {
            obs.skeleton = scene.observe(&poses[stuck.start]).skeleton;
        }
        obs
    };
    for with_cloud in [true, false] {
        let mut d = FallDetector::new(FallParams::default()).unwrap();
        let mut events = Vec::new();
        for i in 0..poses.len() {
            let mut obs = observe_jumpy(i);
            if !with_cloud {
                obs.cloud = None;
            }
            events.extend(d.update(i, &obs));
        }
        events.extend(d.finish());
        if with_cloud {
            assert!(events.is_empty(), "{events:?}");
        } else {
            assert_eq!(events.len(), 1, "{events:?}");
            assert_eq!(events[0].source, FallSource::Skeleton);
        }
    }
}

#[test]
fn a_recording_that_ends_as_a_fast_bend_slows_reports_nothing() {
    // A stoop fast enough to start a descent (the top comes down at over
    // the fall speed), and the recording stops while the body is still
    // settling above the floor: unlike a fall cut short, nothing is
    // reported at the end.
    let poses = motion(&STANDING, &STOOP, 1.0, 0.45, 0.0, Profile::Smooth);
    let settle = poses.len() + 3;
    let mut poses = poses;
    poses.extend(std::iter::repeat_n(STOOP, 3));
    let scene = Scene::default();
    let mut d = FallDetector::new(FallParams::default()).unwrap();
    let mut started = false;
    for (i, p) in poses.iter().enumerate().take(settle) {
        assert!(d.update(i, &scene.observe(p)).is_none(), "frame {i}");
        started |= d.in_progress();
    }
    assert!(
        started,
        "the stoop should start a descent, or this tests nothing"
    );
    assert_eq!(d.finish(), None);
}

#[test]
fn a_skeleton_on_the_floor_above_a_crouching_cloud_raises_nothing() {
    // A deep squat, fast, as the cloud shows it; the skeleton fitted to it
    // squats 12 cm lower, its hips on the floor (a wrong fit of a scoop
    // from a high camera). Alone, that skeleton is a fall; beside a cloud
    // that stays off the floor it is not.
    let squat = |hip: f32| Pose {
        hip,
        torso: 20.0,
        thigh: [100.0, 100.0],
        knee: [140.0, 140.0],
    };
    let crouch = squat(0.32);
    let scene = Scene::default();
    let cloud_poses = motion(&STANDING, &crouch, 1.0, 0.6, 2.0, Profile::Accelerating);
    let fit_poses = motion(
        &STANDING,
        &squat(0.15),
        1.0,
        0.6,
        2.0,
        Profile::Accelerating,
    );
    let mut alone = FallDetector::new(FallParams::default()).unwrap();
    let mut beside = FallDetector::new(FallParams::default()).unwrap();
    let (mut raised_alone, mut raised_beside) = (0, 0);
    for (i, (c, f)) in cloud_poses.iter().zip(&fit_poses).enumerate() {
        let fit = scene.observe(f);
        let seen = scene.observe(c);
        let mut obs = fit;
        obs.cloud = seen.cloud;
        if alone
            .update(i, &Observation { cloud: None, ..fit })
            .is_some()
        {
            raised_alone += 1;
        }
        if beside.update(i, &obs).is_some() {
            raised_beside += 1;
        }
    }
    raised_alone += usize::from(alone.finish().is_some());
    raised_beside += usize::from(beside.finish().is_some());
    assert_eq!(raised_alone, 1, "the skeleton alone is a fall");
    assert_eq!(raised_beside, 0, "beside the crouching cloud it is not");
}

/// Three detectors fed the first `cut` frames of a skeleton's fall
/// (`fit_poses`) and a cloud's motion (`cloud_poses`, held at its last
/// pose): the skeleton alone, both together, the cloud alone; none raises
/// an event on the way. Also whether the cloud's own descent started at
/// any frame.
fn fed_until_the_cut(
    fit_poses: &[Pose],
    cloud_poses: &[Pose],
    cut: usize,
) -> ([FallDetector; 3], bool) {
    let scene = Scene::default();
    let new = || FallDetector::new(FallParams::default()).unwrap();
    let (mut alone, mut beside, mut cloud_only) = (new(), new(), new());
    let mut cloud_started = false;
    for i in 0..cut {
        let fit = scene.observe(&fit_poses[i]);
        let seen = scene.observe(&cloud_poses[i.min(cloud_poses.len() - 1)]);
        assert!(alone
            .update(i, &Observation { cloud: None, ..fit })
            .is_none());
        let both = Observation {
            cloud: seen.cloud,
            ..fit
        };
        assert!(beside.update(i, &both).is_none(), "frame {i}");
        let cloud = Observation {
            skeleton: None,
            ..seen
        };
        assert!(cloud_only.update(i, &cloud).is_none());
        cloud_started |= cloud_only.in_progress();
    }
    ([alone, beside, cloud_only], cloud_started)
}

/// The skeleton alone reports a fall cut short at the end; beside the
/// cloud (`why` it does not count) the same skeleton reports nothing.
fn cut_short_alone_not_beside(mut alone: FallDetector, mut beside: FallDetector, why: &str) {
    let end = alone
        .finish()
        .expect("the skeleton alone is a fall cut short");
    assert_eq!(end.confirmation, FallConfirmation::EndOfStream);
    assert_eq!(beside.finish(), None, "beside {why} it is not");
}

#[test]
fn a_skeleton_fall_cut_short_beside_a_bending_cloud_is_not_reported_at_the_end() {
    // The recording ends 0.5 s into what the skeleton shows as a fall (a fit
    // that collapses as the person bends, MSR Action3D's pick-up), while
    // the cloud shows a bend: coming down fast enough to back the
    // skeleton's descent, not fast enough for a fall of its own, and well
    // off the floor. Alone, that skeleton is a fall cut short; beside that
    // cloud it is not.
    let cloud_poses = motion(&STANDING, &STOOP, 1.0, 0.75, 0.0, Profile::Smooth);
    let fit_poses = motion(&STANDING, &PRONE, 1.0, 0.7, 0.0, Profile::Accelerating);
    let ([alone, beside, _], cloud_started) = fed_until_the_cut(&fit_poses, &cloud_poses, 30 + 15);
    assert!(
        !cloud_started,
        "the bend must not be a fall of the cloud's own"
    );
    cut_short_alone_not_beside(alone, beside, "the bending cloud");
}

#[test]
fn a_skeleton_fall_cut_short_beside_a_cloud_that_slows_is_not_reported_at_the_end() {
    // As above, but the cloud's squat is fast enough to start a descent of
    // its own, and has slowed down above the floor when the recording ends
    // (a deep fast bend cut off, fitted by a skeleton that collapses, as in
    // `robustness.sh`'s back view): neither is a fall cut short.
    let cloud_poses = motion(&STANDING, &SQUAT, 1.0, 0.5, 0.0, Profile::Smooth);
    let fit_poses = motion(&STANDING, &PRONE, 1.0, 0.7, 0.0, Profile::Accelerating);
    // Cut in the squat's last frames: the cloud's descent is still under
    // way but below half the fall speed.
    let cut = 30 + 17;
    let ([alone, beside, mut cloud_only], _) = fed_until_the_cut(&fit_poses, &cloud_poses, cut);
    assert!(
        cloud_only.in_progress(),
        "the bend must start a descent of the cloud's own"
    );
    assert_eq!(cloud_only.finish(), None, "the cloud has slowed down");
    cut_short_alone_not_beside(alone, beside, "the slowing cloud");
}

#[test]
fn a_skeleton_fall_waits_for_the_cloud_to_reach_the_floor() {
    // A fall as the skeleton shows it; the cloud comes down with it to a
    // kneel (its top 0.75 m) and only sinks to the floor 1 s later, slowly
    // (0.5 m/s, no fall of its own). The skeleton's fall is held until the
    // cloud is low too, then raised, rather than dropped.
    let scene = Scene::default();
    let poses = motion(&STANDING, &PRONE, 1.0, 0.7, 3.0, Profile::Accelerating);
    let kneel_until = 30 + 21 + 30;
    // the kneeling cloud's top is further above the lying skeleton's head
    // than the default tolerance between them
    let params = FallParams {
        skeleton_cloud_tolerance: 0.9,
        ..FallParams::default()
    };
    let mut d = FallDetector::new(params).unwrap();
    let mut events = Vec::new();
    let mut cloud_low_from = None;
    for (i, p) in poses.iter().enumerate() {
        let mut obs = scene.observe(p);
        let floor_top = if i < kneel_until {
            0.75
        } else {
            0.75 - 0.5 * (i - kneel_until) as f32 / 30.0
        };
        if let Some(c) = obs.cloud.as_mut() {
            let top = c.top_height.max(floor_top);
            if top <= 0.6 && cloud_low_from.is_none() {
                cloud_low_from = Some(i);
            }
            c.top_height = top;
            c.centroid_height = c.centroid_height.max(0.6 * top);
            c.vertical_extent = top - c.bottom_height;
            c.aspect = 0.5;
        }
        events.extend(d.update(i, &obs));
    }
    events.extend(d.finish());
    let low = cloud_low_from.expect("the cloud reaches the floor");
    assert_eq!(events.len(), 1, "{events:?}");
    let e = events[0];
    assert_eq!(e.source, FallSource::Skeleton, "{e:?}");
    assert_eq!(e.confirmation, FallConfirmation::OnFloor, "{e:?}");
    assert!(
        (low..=low + 3).contains(&e.confirm_frame),
        "{e:?}, cloud low at {low}"
    );
    assert!((29..=35).contains(&e.onset_frame), "{e:?}");
}
