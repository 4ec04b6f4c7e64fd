//! The evaluation set: which motions, bodies and cameras.

use posture_synth::{BodyShape, CameraPlacement};

use crate::motion::{Profile, Tip};

/// What a case renders.
#[derive(Debug, Clone, Copy)]
pub enum Motion {
    /// A CMU clip as recorded.
    Clip(&'static str),
    /// A synthetic tip-over.
    Tip(Tip),
    /// UR Fall fall-01.
    UrFall,
}

/// One sequence of the set.
#[derive(Debug, Clone)]
pub struct Case {
    pub name: &'static str,
    pub activity: &'static str,
    pub motion: Motion,
    pub camera: CameraPlacement,
    pub body: BodyShape,
    pub seed: u64,
}

impl Case {
    pub fn fall_expected(&self) -> bool {
        match self.motion {
            Motion::Tip(t) => t.profile == Profile::Fall,
            Motion::UrFall => true,
            Motion::Clip(_) => false,
        }
    }
}

fn cam(distance: f32, height: f32, yaw_deg: f32, pitch_deg: f32) -> CameraPlacement {
    CameraPlacement {
        distance,
        height,
        yaw_deg,
        pitch_deg,
    }
}

fn body(height_scale: f32, girth_scale: f32) -> BodyShape {
    BodyShape {
        height_scale,
        girth_scale,
    }
}

fn tip(clip: &'static str, frame: usize, direction_deg: f64, duration_s: f64) -> Tip {
    Tip {
        clip,
        frame,
        direction_deg,
        duration_s,
        profile: Profile::Fall,
        stand_s: 1.5,
        lie_s: 2.0,
    }
}

fn slow(clip: &'static str, frame: usize, direction_deg: f64, duration_s: f64) -> Tip {
    Tip {
        profile: Profile::Controlled,
        ..tip(clip, frame, direction_deg, duration_s)
    }
}

/// The evaluation set.
pub fn cases() -> Vec<Case> {
    let c = |name, activity, motion, camera, body, seed| Case {
        name,
        activity,
        motion,
        camera,
        body,
        seed,
    };
    use Motion::{Clip, Tip as T};
    vec![
        // falls: standing (002_06 frame 10, 1110; 001_08 frame 1290) and
        // mid-stride (007_01 frame 60) poses tipped over
        c(
            "fall-forward-side-view",
            "fall forward",
            T(tip("002_06", 10, 0.0, 0.6)),
            cam(4.0, 1.0, 90.0, 5.0),
            body(1.0, 1.0),
            1,
        ),
        c(
            "fall-backward",
            "fall backward",
            T(tip("002_06", 10, 180.0, 0.8)),
            cam(4.0, 1.8, 45.0, 15.0),
            body(0.9, 1.1),
            2,
        ),
        c(
            "fall-left-front-view",
            "fall sideways",
            T(tip("002_06", 1110, 90.0, 0.8)),
            cam(3.5, 1.2, 0.0, 8.0),
            body(1.05, 0.9),
            3,
        ),
        c(
            "fall-right-high-camera",
            "fall sideways",
            T(tip("002_06", 1110, -90.0, 1.0)),
            cam(4.5, 2.2, 30.0, 20.0),
            body(0.85, 1.25),
            4,
        ),
        c(
            "fall-towards-camera",
            "fall forward",
            T(tip("002_06", 10, 0.0, 0.7)),
            cam(4.5, 2.0, 0.0, 18.0),
            body(0.95, 1.0),
            5,
        ),
        c(
            "fall-away-from-camera",
            "fall backward",
            T(tip("001_08", 1290, 180.0, 0.7)),
            cam(3.0, 1.5, 0.0, 10.0),
            body(1.0, 1.15),
            6,
        ),
        c(
            "fall-sideways-mid-stride",
            "fall sideways",
            T(tip("007_01", 60, 90.0, 0.7)),
            cam(4.0, 1.2, 60.0, 8.0),
            body(1.1, 0.9),
            7,
        ),
        c(
            "fall-diagonal-subject-1",
            "fall forward-left",
            T(tip("001_08", 1290, 45.0, 0.9)),
            cam(4.0, 1.4, 120.0, 10.0),
            body(0.9, 1.0),
            8,
        ),
        c(
            "ur-fall-01",
            "real fall (Kinect v1)",
            Motion::UrFall,
            cam(3.0, 1.0, 0.0, 0.0),
            body(1.0, 1.0),
            0,
        ),
        // no fall
        c(
            "lie-down-slowly-3s",
            "lying down, 3 s",
            T(slow("002_06", 10, 180.0, 3.0)),
            cam(4.0, 1.6, 60.0, 12.0),
            body(1.0, 1.0),
            11,
        ),
        c(
            "lie-down-slowly-4s",
            "lying down, 4 s",
            T(slow("001_08", 1290, 90.0, 4.0)),
            cam(3.5, 1.2, 0.0, 8.0),
            body(0.9, 1.2),
            12,
        ),
        c(
            "cmu-001_08",
            "climb, sit, lower to ground",
            Clip("001_08"),
            cam(5.0, 1.4, 90.0, 0.0),
            body(1.0, 1.0),
            13,
        ),
        c(
            "cmu-002_06",
            "bend and scoop",
            Clip("002_06"),
            cam(3.5, 1.0, 0.0, 3.0),
            body(1.0, 1.0),
            14,
        ),
        c(
            "cmu-002_06-high",
            "bend and scoop",
            Clip("002_06"),
            cam(3.5, 2.2, 60.0, 25.0),
            body(0.85, 1.2),
            15,
        ),
        c(
            "cmu-002_01",
            "walk",
            Clip("002_01"),
            cam(2.5, 1.0, 150.0, 3.0),
            body(1.0, 1.0),
            16,
        ),
        c(
            "cmu-002_02",
            "walk",
            Clip("002_02"),
            cam(2.5, 1.5, 150.0, 10.0),
            body(0.9, 1.1),
            17,
        ),
        c(
            "cmu-007_01",
            "walk",
            Clip("007_01"),
            cam(2.5, 0.9, 150.0, 0.0),
            body(1.05, 0.95),
            18,
        ),
        c(
            "cmu-007_12",
            "walk",
            Clip("007_12"),
            cam(3.0, 2.0, 150.0, 18.0),
            body(1.0, 1.0),
            19,
        ),
    ]
}
