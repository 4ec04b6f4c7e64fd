//! Hand-built bodies for the condition tests: sagittal-plane poses with
//! anthropometric segment lengths (Drillis & Contini 1966 via Winter), a
//! camera that sees them, motions between poses, and a capsule surface cloud.

use glam::Vec3;
use posture::{CloudSummary, Joint, Observation, Plane, Skeleton};

/// Stature of the test person, metres.
pub const H: f32 = 1.75;
/// Frame rate of the generated motions.
pub const FPS: f32 = 30.0;

/// A pose in the body's sagittal plane. Angles in degrees: `torso` is the
/// forward pitch of the torso from vertical (negative: backward), `thigh` the
/// forward angle of each thigh from straight down, `knee` each knee's flexion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Height of `center_hip` above the floor, metres.
    pub hip: f32,
    pub torso: f32,
    pub thigh: [f32; 2],
    pub knee: [f32; 2],
}

impl Pose {
    pub fn lerp(&self, other: &Pose, s: f32) -> Pose {
        let l = |a: f32, b: f32| a + (b - a) * s;
        Pose {
            hip: l(self.hip, other.hip),
            torso: l(self.torso, other.torso),
            thigh: [
                l(self.thigh[0], other.thigh[0]),
                l(self.thigh[1], other.thigh[1]),
            ],
            knee: [
                l(self.knee[0], other.knee[0]),
                l(self.knee[1], other.knee[1]),
            ],
        }
    }
}

pub const STANDING: Pose = Pose {
    hip: 0.53 * H,
    torso: 3.0,
    thigh: [0.0, 0.0],
    knee: [5.0, 5.0],
};
pub const SEATED: Pose = Pose {
    hip: 0.30 * H,
    torso: 10.0,
    thigh: [90.0, 90.0],
    knee: [90.0, 90.0],
};
pub const STOOP: Pose = Pose {
    hip: 0.51 * H,
    torso: 80.0,
    thigh: [-8.0, -8.0],
    knee: [10.0, 10.0],
};
pub const SQUAT: Pose = Pose {
    hip: 0.20 * H,
    torso: 35.0,
    thigh: [75.0, 75.0],
    knee: [140.0, 140.0],
};
pub const PRONE: Pose = Pose {
    hip: 0.10,
    torso: 90.0,
    thigh: [-90.0, -90.0],
    knee: [0.0, 0.0],
};
pub const SUPINE: Pose = Pose {
    hip: 0.10,
    torso: -90.0,
    thigh: [90.0, 90.0],
    knee: [0.0, 0.0],
};
/// Lying on the back on a bed whose mattress is 0.5 m high.
pub const ON_BED: Pose = Pose {
    hip: 0.6,
    torso: -90.0,
    thigh: [90.0, 90.0],
    knee: [0.0, 0.0],
};
pub const KNEELING: Pose = Pose {
    hip: 0.285 * H,
    torso: 5.0,
    thigh: [0.0, 0.0],
    knee: [90.0, 90.0],
};
pub const ALL_FOURS: Pose = Pose {
    hip: 0.28 * H,
    torso: 85.0,
    thigh: [0.0, 0.0],
    knee: [90.0, 90.0],
};
pub const FLOOR_SITTING: Pose = Pose {
    hip: 0.06 * H,
    torso: 15.0,
    thigh: [90.0, 90.0],
    knee: [5.0, 5.0],
};

/// Where the body stands (world: x forward of the person, y its left, z up,
/// origin on the floor) and the camera that sees it.
#[derive(Debug, Clone, Copy)]
pub struct Scene {
    /// Camera distance in front of the person, metres.
    pub distance: f32,
    /// Camera height above the floor, metres.
    pub camera_height: f32,
    /// Camera tilt down from level, degrees.
    pub tilt_deg: f32,
    /// The person's turn about the vertical, degrees (0: facing the camera).
    pub yaw_deg: f32,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            distance: 3.0,
            camera_height: 1.2,
            tilt_deg: 0.0,
            yaw_deg: 0.0,
        }
    }
}

impl Scene {
    /// Camera axes in world coordinates: right, down, forward.
    fn axes(&self) -> (Vec3, Vec3, Vec3) {
        let t = self.tilt_deg.to_radians();
        let forward = Vec3::new(-t.cos(), 0.0, -t.sin());
        let down = Vec3::new(t.sin(), 0.0, -t.cos());
        (down.cross(forward), down, forward)
    }

    /// A world point in the camera frame (x right, y down, z forward).
    pub fn in_camera(&self, w: Vec3) -> Vec3 {
        let (r, d, f) = self.axes();
        let q = w - Vec3::new(self.distance, 0.0, self.camera_height);
        Vec3::new(q.dot(r), q.dot(d), q.dot(f))
    }

    /// The floor plane in the camera frame.
    pub fn floor(&self) -> Plane {
        let (r, d, f) = self.axes();
        let up = Vec3::Z;
        let n = Vec3::new(up.dot(r), up.dot(d), up.dot(f));
        Plane::from_point_normal(self.in_camera(Vec3::ZERO), n).unwrap()
    }

    /// The body's world joints turned by the yaw.
    fn place(&self, w: Vec3) -> Vec3 {
        let (s, c) = self.yaw_deg.to_radians().sin_cos();
        Vec3::new(c * w.x - s * w.y, s * w.x + c * w.y, w.z)
    }

    /// The skeleton of a pose, camera frame.
    pub fn skeleton(&self, pose: &Pose) -> Skeleton {
        let world = world_joints(pose);
        let mut joints = [Vec3::ZERO; 16];
        for (i, w) in world.iter().enumerate() {
            joints[i] = self.in_camera(self.place(*w));
        }
        Skeleton { joints }
    }

    /// A capsule surface cloud of a pose, camera frame.
    pub fn cloud(&self, pose: &Pose) -> Vec<Vec3> {
        capsule_cloud(&world_joints(pose))
            .into_iter()
            .map(|w| self.in_camera(self.place(w)))
            .collect()
    }

    /// A full observation of a pose: skeleton, cloud summary and floor.
    pub fn observe(&self, pose: &Pose) -> Observation {
        let floor = self.floor();
        Observation {
            skeleton: Some(self.skeleton(pose)),
            cloud: CloudSummary::from_points(&self.cloud(pose), &floor),
            floor: Some(floor),
        }
    }
}

/// The 16 joints of a pose in world coordinates, indexed by `Joint::index`.
pub fn world_joints(p: &Pose) -> [Vec3; 16] {
    let (ts, tc) = p.torso.to_radians().sin_cos();
    let torso = Vec3::new(ts, 0.0, tc);
    let hip = Vec3::new(0.0, 0.0, p.hip);
    let shoulder = hip + torso * 0.288 * H;
    let mut j = [Vec3::ZERO; 16];
    let mut set = |joint: Joint, v: Vec3| j[joint.index()] = v;
    set(Joint::CenterHip, hip);
    set(Joint::CenterShoulder, shoulder);
    set(Joint::CenterTorso, 0.5 * (hip + shoulder));
    set(Joint::Head, shoulder + torso * 0.13 * H);
    for (side, sh, el, ha) in [
        (1.0, Joint::LeftShoulder, Joint::LeftElbow, Joint::LeftHand),
        (
            -1.0,
            Joint::RightShoulder,
            Joint::RightElbow,
            Joint::RightHand,
        ),
    ] {
        let s = shoulder + Vec3::Y * side * 0.1295 * H;
        let e = s - torso * 0.186 * H;
        set(sh, s);
        set(el, e);
        set(ha, e - torso * 0.146 * H);
    }
    for (k, (side, hj, kn, ft)) in [
        (1.0, Joint::LeftHip, Joint::LeftKnee, Joint::LeftFoot),
        (-1.0, Joint::RightHip, Joint::RightKnee, Joint::RightFoot),
    ]
    .into_iter()
    .enumerate()
    {
        let a = p.thigh[k].to_radians();
        let b = (p.thigh[k] - p.knee[k]).to_radians();
        let h = hip + Vec3::Y * side * 0.09 * H;
        let knee = h + Vec3::new(a.sin(), 0.0, -a.cos()) * 0.245 * H;
        set(hj, h);
        set(kn, knee);
        set(ft, knee + Vec3::new(b.sin(), 0.0, -b.cos()) * 0.246 * H);
    }
    j
}

/// Points on capsules around the segments (radii of an adult's limbs) and a
/// sphere around the head.
pub fn capsule_cloud(j: &[Vec3; 16]) -> Vec<Vec3> {
    let g = |joint: Joint| j[joint.index()];
    let segments = [
        (Joint::CenterHip, Joint::CenterShoulder, 0.13),
        (Joint::LeftHip, Joint::RightHip, 0.08),
        (Joint::LeftShoulder, Joint::RightShoulder, 0.06),
        (Joint::LeftShoulder, Joint::LeftElbow, 0.045),
        (Joint::LeftElbow, Joint::LeftHand, 0.04),
        (Joint::RightShoulder, Joint::RightElbow, 0.045),
        (Joint::RightElbow, Joint::RightHand, 0.04),
        (Joint::LeftHip, Joint::LeftKnee, 0.07),
        (Joint::LeftKnee, Joint::LeftFoot, 0.05),
        (Joint::RightHip, Joint::RightKnee, 0.07),
        (Joint::RightKnee, Joint::RightFoot, 0.05),
    ];
    let mut out = Vec::new();
    for (a, b, r) in segments {
        let (a, b) = (g(a), g(b));
        let axis = (b - a).normalize_or(Vec3::Z);
        let (u, v) = axis.any_orthonormal_pair();
        let steps = ((b - a).length() / 0.03).ceil().max(1.0) as usize;
        for i in 0..=steps {
            let c = a + (b - a) * (i as f32 / steps as f32);
            for k in 0..10 {
                let phi = k as f32 * std::f32::consts::TAU / 10.0;
                out.push(c + (u * phi.cos() + v * phi.sin()) * r);
            }
        }
    }
    let head = g(Joint::Head);
    for i in 0..=8 {
        let theta = i as f32 * std::f32::consts::PI / 8.0;
        for k in 0..12 {
            let phi = k as f32 * std::f32::consts::TAU / 12.0;
            let d = Vec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            out.push(head + d * 0.1);
        }
    }
    out
}

/// Time profile of a motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Profile {
    /// `(1 - cos(pi t / T)) / 2`: a controlled movement, zero speed at both ends.
    Smooth,
    /// `(t / T)^2`: a fall, accelerating until impact.
    Accelerating,
}

/// A motion: hold `from` for `hold_before` s, move to `to` over `duration` s,
/// hold `to` for `hold_after` s; one pose a frame at [`FPS`].
pub fn motion(
    from: &Pose,
    to: &Pose,
    hold_before: f32,
    duration: f32,
    hold_after: f32,
    profile: Profile,
) -> Vec<Pose> {
    let n_before = (hold_before * FPS).round() as usize;
    let n_move = (duration * FPS).round() as usize;
    let n_after = (hold_after * FPS).round() as usize;
    let mut out = vec![*from; n_before];
    for i in 1..=n_move {
        let t = i as f32 / n_move as f32;
        let s = match profile {
            Profile::Smooth => 0.5 * (1.0 - (std::f32::consts::PI * t).cos()),
            Profile::Accelerating => t * t,
        };
        out.push(from.lerp(to, s));
    }
    out.extend(std::iter::repeat_n(*to, n_after));
    out
}

/// Chains motions through the given poses, each leg `(pose, duration,
/// profile)` starting from the previous pose, with `hold` s at each end.
pub fn chain(start: &Pose, legs: &[(Pose, f32, Profile)], hold: f32) -> Vec<Pose> {
    let mut out = vec![*start; (hold * FPS).round() as usize];
    let mut from = *start;
    for (to, duration, profile) in legs {
        out.extend(motion(&from, to, 0.0, *duration, 0.0, *profile));
        from = *to;
    }
    out.extend(std::iter::repeat_n(from, (hold * FPS).round() as usize));
    out
}
