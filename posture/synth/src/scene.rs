//! A posed body, a floor and a wall seen by a pinhole depth camera.

use glam::{DVec3, Vec3};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

use super::bvh::Bvh;
use super::config::{GroundTruth, RenderConfig, DETACHED_FIRST_FRAME_JUMP};
use super::joints_motion::JointMotion;
use super::mapping::{lm, Landmarks};
use super::placement::{recorded_sensor, CameraPose};
use super::render::Rays;
use super::surface::BodySurface;
use super::tpose;
use crate::Error;
use posture::{DepthImage, Intrinsics, JointSet, Plane};

/// One rendered frame: the depth image and the ground-truth joints.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderedFrame {
    /// The noisy depth image.
    pub depth: DepthImage,
    /// All 16 joints, camera frame, metres.
    pub joints: JointSet,
}

/// A BVH motion placed in front of a synthetic depth camera, ready to render
/// frame by frame.
///
/// Output frames are, in order: [`RenderConfig::tpose_hold`] frames of a
/// T-pose built from the first frame of motion (same bone lengths, standing
/// where that frame stands), [`RenderConfig::tpose_blend`] frames blending
/// from it into that frame, then every [`RenderConfig::frame_step`]-th BVH
/// frame from the first frame of motion; at most [`RenderConfig::max_frames`]
/// in all. The body is scaled by [`BodyShape::height_scale`](crate::BodyShape)
/// about its start position on the floor. The floor is the horizontal plane
/// that the body's surface reaches down to in all but a tenth of the
/// motion's frames (see [`BELOW_FLOOR_SHARE`]).
///
/// ```
/// use posture::Joint;
/// use posture_synth::{Bvh, NoiseModel, RenderConfig, SyntheticScene};
/// # fn main() -> Result<(), posture_synth::Error> {
/// let bvh = Bvh::parse(posture_synth::EXAMPLE_BVH)?;
/// let cfg = RenderConfig { width: 160, height: 120, focal: 142.9, noise: NoiseModel::none(),
///                          ..RenderConfig::default() };
/// let scene = SyntheticScene::new(&bvh, &cfg)?;
/// let frame = scene.render(0)?;           // the T-pose
/// let hip = frame.joints.get(Joint::CenterHip).unwrap();
/// assert!((hip.z - 3.0).abs() < 0.2);      // 3 m in front of the camera
/// let (u, v) = scene.intrinsics().project(hip).unwrap();
/// let depth = frame.depth.get(u as u32, v as u32).unwrap();
/// assert!(depth > 2_800 && depth < 3_000); // the belly, nearer than the hip joint
/// # Ok(()) }
/// ```
#[derive(Debug, Clone)]
pub struct SyntheticScene {
    cfg: RenderConfig,
    k: Intrinsics,
    rays: Rays,
    camera: CameraPose,
    frames: Vec<Landmarks>,
    source: Vec<Option<usize>>,
    tpose_frames: usize,
    radius_scale: f64,
    surface: BodySurface,
    mesh_scale: f64,
    floor: Plane,
    background: Vec<f32>,
    fps: f64,
}

/// What a scene is placed from: frames of body landmarks in a Y-up world.
trait MotionSource {
    /// Whether the landmarks are in a recording sensor's coordinates.
    fn recorded(&self) -> bool;
    fn frame_count(&self) -> usize;
    fn frame_time(&self) -> f64;
    fn path(&self) -> &std::path::Path;
    fn landmarks(&self, i: usize) -> Result<Landmarks, Error>;
}

struct BvhSource<'a>(&'a Bvh);

impl MotionSource for BvhSource<'_> {
    fn recorded(&self) -> bool {
        false
    }
    fn frame_count(&self) -> usize {
        self.0.frame_count()
    }
    fn frame_time(&self) -> f64 {
        self.0.frame_time()
    }
    fn path(&self) -> &std::path::Path {
        self.0.path()
    }
    fn landmarks(&self, i: usize) -> Result<Landmarks, Error> {
        self.0.landmarks(i)
    }
}

struct JointSource<'a>(&'a JointMotion);

impl MotionSource for JointSource<'_> {
    fn recorded(&self) -> bool {
        true
    }
    fn frame_count(&self) -> usize {
        self.0.frame_count()
    }
    fn frame_time(&self) -> f64 {
        self.0.frame_time()
    }
    fn path(&self) -> &std::path::Path {
        self.0.path()
    }
    fn landmarks(&self, i: usize) -> Result<Landmarks, Error> {
        self.0.landmarks(i).copied().ok_or(Error::InvalidParameter {
            name: "frame",
            reason: format!(
                "frame {i} is past the motion's {} frames",
                self.0.frame_count()
            ),
        })
    }
}

/// The noise seed of output frame `frame` (`u64::MAX`: the background).
fn frame_seed(seed: u64, frame: u64) -> u64 {
    // SplitMix64 finaliser (Steele et al., OOPSLA 2014) of the pair
    let mut z = seed ^ frame.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Share of a motion's frames whose lowest point may lie below the floor.
/// A recorded skeleton (a Kinect tracker's output) now and then throws a
/// foot far down for a few frames (UTKinect's s03_e01 by up to 0.6 m in 17
/// of 772); a floor through that point would leave the person floating
/// above it for the rest of the recording. A tenth also leaves a clean
/// motion's floor within millimetres of its lowest contact, while a person
/// who jumps is off the floor in fewer frames than the rest.
pub const BELOW_FLOOR_SHARE: f64 = 0.1;

/// The floor's height for a motion whose frames' lowest points are `lows`
/// (not empty): the level that all but [`BELOW_FLOOR_SHARE`] of them reach
/// down to.
fn floor_level(mut lows: Vec<f64>) -> f64 {
    lows.sort_by(f64::total_cmp);
    let k = ((lows.len() as f64) * BELOW_FLOOR_SHARE) as usize;
    lows[k.min(lows.len() - 1)]
}

impl SyntheticScene {
    /// Places the motion `bvh` in front of the camera of `cfg`.
    pub fn new(bvh: &Bvh, cfg: &RenderConfig) -> Result<Self, Error> {
        Self::place(&BvhSource(bvh), cfg, BodySurface::Capsules)
    }

    /// [`SyntheticScene::new`] drawing the body as `surface`.
    pub fn with_surface(
        bvh: &Bvh,
        cfg: &RenderConfig,
        surface: BodySurface,
    ) -> Result<Self, Error> {
        Self::place(&BvhSource(bvh), cfg, surface)
    }

    /// [`SyntheticScene::from_joints`] drawing the body as `surface`.
    pub fn from_joints_with_surface(
        motion: &JointMotion,
        cfg: &RenderConfig,
        surface: BodySurface,
    ) -> Result<Self, Error> {
        Self::place(&JointSource(motion), cfg, surface)
    }

    /// Places a recorded joint motion (a Kinect skeleton sequence) in front
    /// of the camera of `cfg`, exactly as [`SyntheticScene::new`] places a
    /// BVH: the body's proportions are the recording's.
    pub fn from_joints(motion: &JointMotion, cfg: &RenderConfig) -> Result<Self, Error> {
        Self::place(&JointSource(motion), cfg, BodySurface::Capsules)
    }

    fn place(
        bvh: &dyn MotionSource,
        cfg: &RenderConfig,
        surface: BodySurface,
    ) -> Result<Self, Error> {
        cfg.validate()?;
        if cfg.recorded_camera.is_some() && !bvh.recorded() {
            return Err(Error::InvalidParameter {
                name: "recorded_camera",
                reason: "a BVH motion has no recording sensor to put the camera at".into(),
            });
        }
        let count = bvh.frame_count();
        if cfg.start_frame >= count {
            return Err(Error::InvalidParameter {
                name: "start_frame",
                reason: format!(
                    "{} is past the last of the motion's {count} frames",
                    cfg.start_frame
                ),
            });
        }
        let mut first = cfg.start_frame;
        if first == 0 && count >= 2 {
            let a = bvh.landmarks(0)?.p[lm::PELVIS];
            let b = bvh.landmarks(1)?.p[lm::PELVIS];
            if (a - b).length() > DETACHED_FIRST_FRAME_JUMP {
                first = 1;
            }
        }
        let prefix = cfg.tpose_hold + cfg.tpose_blend;
        let limit = cfg.max_frames.unwrap_or(usize::MAX);
        let motion_count = (count - first)
            .div_ceil(cfg.frame_step)
            .min(limit.saturating_sub(prefix));
        let mut frames = Vec::with_capacity(motion_count + prefix);
        let mut source = Vec::with_capacity(motion_count + prefix);
        let girth = f64::from(cfg.body.girth_scale);
        let start = bvh.landmarks(first)?;
        for j in 0..motion_count {
            let i = first + j * cfg.frame_step;
            frames.push(if j == 0 { start } else { bvh.landmarks(i)? });
            source.push(Some(i));
        }
        let mesh_scale = if frames.is_empty() {
            surface.scale_for(std::slice::from_ref(&start))
        } else {
            surface.scale_for(&frames)
        };
        let lowest = |l: &Landmarks| surface.lowest(l, girth, mesh_scale);
        let mut lows = vec![lowest(&start)];
        lows.extend(frames.iter().skip(1).map(lowest));
        let floor_y = floor_level(lows);
        let (forward, _, _) = tpose::facing(&start).ok_or_else(|| Error::BvhBones {
            path: bvh.path().to_path_buf(),
            reason: format!("the hips of frame {first} are one above the other; cannot tell which way the body faces"),
        })?;
        if prefix > 0 {
            let degenerate = || Error::BvhBones {
                path: bvh.path().to_path_buf(),
                reason: format!("frame {first} has a degenerate trunk; cannot build a T-pose"),
            };
            let t = tpose::t_pose(&start, 0.0).ok_or_else(degenerate)?;
            let lift = DVec3::Y * (floor_y - lowest(&t));
            let t = t.map(|p| p + lift, |d| d);
            let mut pre = vec![t; cfg.tpose_hold];
            for j in 0..cfg.tpose_blend {
                let s = tpose::ease((j + 1) as f64 / (cfg.tpose_blend + 1) as f64);
                pre.push(tpose::blend(&t, &start, s));
            }
            frames.splice(0..0, pre);
            source.splice(0..0, std::iter::repeat_n(None, prefix));
            frames.truncate(limit);
            source.truncate(limit);
        }
        let tpose_frames = prefix.min(frames.len());
        let anchor = DVec3::new(start.p[lm::PELVIS].x, floor_y, start.p[lm::PELVIS].z);
        let h = f64::from(cfg.body.height_scale);
        for f in &mut frames {
            *f = f.map(|p| anchor + (p - anchor) * h, |d| d);
        }
        let camera = match cfg.recorded_camera {
            Some(back) => recorded_sensor(back),
            None => cfg.camera.pose(anchor, forward),
        };
        let k = Intrinsics::centered(cfg.width, cfg.height, cfg.focal);
        let rays = Rays::new(&k);
        let floor = camera.plane(anchor, DVec3::Y)?;
        let mut planes = Vec::new();
        if cfg.floor {
            planes.push(floor);
        }
        if let Some(w) = cfg.wall {
            // behind the subject as seen from the camera, facing the camera
            let out = DVec3::new(
                camera.position.x - anchor.x,
                0.0,
                camera.position.z - anchor.z,
            )
            .normalize();
            planes.push(camera.plane(anchor - out * f64::from(w), out)?);
        }
        let background = rays.planes(&planes);
        Ok(SyntheticScene {
            cfg: *cfg,
            k,
            rays,
            camera,
            frames,
            source,
            tpose_frames,
            radius_scale: h * girth,
            surface,
            mesh_scale: mesh_scale * h,
            floor,
            background,
            fps: 1.0 / (bvh.frame_time() * cfg.frame_step as f64),
        })
    }

    /// The body surface it draws.
    #[must_use]
    pub fn surface(&self) -> &BodySurface {
        &self.surface
    }

    /// The camera's intrinsics (millimetre depth units).
    #[must_use]
    pub fn intrinsics(&self) -> Intrinsics {
        self.k
    }

    /// The floor plane in the camera frame, normal up.
    #[must_use]
    pub fn floor_plane(&self) -> Plane {
        self.floor
    }

    /// The number of output frames.
    #[must_use]
    pub fn frame_count(&self) -> usize {
        self.frames.len()
    }

    /// The number of leading output frames that are the T-pose and its blend
    /// into the motion (no BVH frame of their own).
    #[must_use]
    pub fn tpose_frames(&self) -> usize {
        self.tpose_frames
    }

    /// The BVH frame shown in output frame `i` (`None` for the T-pose prefix
    /// or past the end).
    #[must_use]
    pub fn source_frame(&self, i: usize) -> Option<usize> {
        self.source.get(i).copied().flatten()
    }

    /// Output frames per second.
    #[must_use]
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// The ground-truth joints of output frame `i`, camera frame, metres.
    pub fn joints(&self, i: usize) -> Result<JointSet, Error> {
        Ok(self.camera_landmarks(i)?.joints())
    }

    fn camera_landmarks(&self, i: usize) -> Result<Landmarks, Error> {
        let l = self.frames.get(i).ok_or(Error::InvalidParameter {
            name: "frame",
            reason: format!("frame {i} is past the last of {} frames", self.frames.len()),
        })?;
        Ok(l.map(|p| self.camera.point(p), |d| self.camera.direction(d)))
    }

    /// The exact depth of output frame `i` (metres, `INFINITY` where the ray
    /// hits nothing), before noise.
    pub fn render_exact(&self, i: usize) -> Result<Vec<f32>, Error> {
        let l = self.camera_landmarks(i)?;
        let mut z = self.background.clone();
        self.surface.draw(
            &l,
            self.radius_scale,
            self.mesh_scale,
            &self.rays,
            &self.k,
            &mut z,
        );
        Ok(z)
    }

    /// Renders output frame `i`: depth with noise (seeded by the config's
    /// seed and `i`, so frames can be rendered in any order) and joints.
    pub fn render(&self, i: usize) -> Result<RenderedFrame, Error> {
        let z = self.render_exact(i)?;
        let depth = self.noisy(&z, frame_seed(self.cfg.seed, i as u64))?;
        Ok(RenderedFrame {
            depth,
            joints: self.joints(i)?,
        })
    }

    /// The scene without the person (floor and wall), with noise from its
    /// own seeded stream.
    #[must_use]
    pub fn background(&self) -> DepthImage {
        let data = self.cfg.noise.apply(
            &self.background,
            self.k.width as usize,
            self.k.depth_scale,
            &mut Pcg64Mcg::seed_from_u64(frame_seed(self.cfg.seed, u64::MAX)),
        );
        DepthImage::new(self.k.width, self.k.height, data)
            .unwrap_or_else(|_| DepthImage::empty(self.k.width, self.k.height))
    }

    fn noisy(&self, z: &[f32], seed: u64) -> Result<DepthImage, Error> {
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let data = self
            .cfg
            .noise
            .apply(z, self.k.width as usize, self.k.depth_scale, &mut rng);
        DepthImage::new(self.k.width, self.k.height, data).map_err(Error::from)
    }

    /// Whether all 16 joints of output frame `i` project inside the image in
    /// front of the camera.
    pub fn joints_in_view(&self, i: usize) -> Result<bool, Error> {
        let j = self.joints(i)?;
        Ok(j.joints.iter().flatten().all(|p| self.sees(*p)))
    }

    /// The ground truth of output frame `i` that the sequence's `joints.csv`
    /// holds: every joint, or those in view, as [`RenderConfig::truth`]
    /// says.
    pub fn truth(&self, i: usize) -> Result<JointSet, Error> {
        let mut j = self.joints(i)?;
        if self.cfg.truth == GroundTruth::InView {
            for p in &mut j.joints {
                *p = p.filter(|p| self.sees(*p));
            }
        }
        Ok(j)
    }

    /// Whether `p` (camera frame) projects inside the image, in front of
    /// the camera.
    fn sees(&self, p: Vec3) -> bool {
        let (w, h) = (f64::from(self.k.width), f64::from(self.k.height));
        self.k
            .project(p)
            .is_some_and(|(u, v)| u >= 0.0 && v >= 0.0 && u < w && v < h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_few_frames_thrown_below_do_not_lower_the_floor() {
        // 95 frames standing at 0.0 (a millimetre of sway), 5 thrown down.
        let mut lows: Vec<f64> = (0..95).map(|i| f64::from(i % 3) * 1e-3).collect();
        lows.extend([-0.6, -0.5, -0.4, -0.7, -0.3]);
        assert!(floor_level(lows).abs() < 1e-9);
        // Jumping in a third of the frames does not raise it.
        let lows: Vec<f64> = (0..90)
            .map(|i| if i % 3 == 0 { 0.4 } else { 0.0 })
            .collect();
        assert_eq!(floor_level(lows), 0.0);
        assert_eq!(floor_level(vec![0.25]), 0.25);
    }
}
