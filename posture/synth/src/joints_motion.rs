//! Motion given as joint positions instead of a BVH: the skeletons a Kinect
//! tracker recorded (MSR Action3D, UTKinect-Action3D) and the project's own
//! `joints.csv`. Each frame's joints are turned into the body landmarks the
//! capsule body is built on, so the renderer draws a body of the recorded
//! person's proportions.
//!
//! The Kinect v1 SDK writes skeletons in its camera space: metres, y up,
//! z away from the sensor, right handed (x towards the sensor's left). That
//! is a proper rotation of the renderer's world frame (Y up), so the joints
//! are used as they are, levelled when the sensor was tilted (see
//! `level.rs`); the camera is then placed by the render options relative to
//! where the person stands and faces, as for a BVH.

use std::path::{Path, PathBuf};

use glam::DVec3;

use super::level;
use super::mapping::{lm, Landmarks, PALM_ALONG_HAND};
use crate::Error;

/// Frames per second of MSR Action3D's skeletons (Li et al. 2010 recorded
/// depth and skeletons at 15 Hz).
pub const MSR_ACTION3D_FPS: f64 = 15.0;
/// The rate UTKinect-Action3D's frame ids count at (Xia et al. 2012: 30 Hz);
/// its skeletons are at every second to fourth id.
pub const UTKINECT_ID_RATE: f64 = 30.0;

/// Longest hand capsule drawn (wrist to middle-finger knuckles), metres: a
/// recorded hand joint far from its wrist (Kinect noise) is not drawn as a
/// club.
const MAX_HAND_REACH: f64 = 0.20;

/// A frame whose legs are shorter by this much (metres, the two thighs
/// together) with the knees, ankles and feet of the two sides exchanged has
/// them exchanged back (see [`uncross_legs`]).
const UNCROSS_MARGIN: f64 = 0.05;

/// The 20 Kinect v1 joints a frame, in the Kinect SDK's order
/// (`NUI_SKELETON_POSITION_INDEX`).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Kinect20 {
    p: [DVec3; 20],
}

/// Indices of the Kinect SDK order.
mod k {
    pub(super) const HIP_CENTER: usize = 0;
    pub(super) const SHOULDER_CENTER: usize = 2;
    pub(super) const HEAD: usize = 3;
    /// Left shoulder, elbow, wrist, hand; the right side follows at +4.
    pub(super) const SHOULDER: usize = 4;
    /// Left hip, knee, ankle, foot; the right side follows at +4.
    pub(super) const HIP: usize = 12;
}

/// MSR Action3D's joint order (1-based in its files) to the Kinect SDK's.
const MSR_TO_SDK: [usize; 20] = [
    4, 8, 2, 1, 12, 16, 0, 5, 9, 6, 10, 7, 11, 13, 17, 14, 18, 15, 19, 3,
];

/// Which recording format a joints file is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointsFormat {
    /// MSR Action3D `aAA_sSS_eEE_skeleton3D.txt`: rows `x y z c`, 20 rows a
    /// frame in MSR's joint order.
    MsrAction3d,
    /// UTKinect-Action3D `joints_sSS_eEE.txt`: a frame id then 20 x (x y z)
    /// a line, Kinect SDK order; repeated ids keep their first line.
    UtKinect,
}

impl JointsFormat {
    /// The format a file name says: `*skeleton3D.txt` is MSR Action3D,
    /// `joints_*.txt` UTKinect.
    #[must_use]
    pub fn from_path(path: &Path) -> Option<Self> {
        let name = path.file_name()?.to_str()?.to_ascii_lowercase();
        if name.ends_with("skeleton3d.txt") {
            Some(JointsFormat::MsrAction3d)
        } else if name.starts_with("joints_") && name.ends_with(".txt") {
            Some(JointsFormat::UtKinect)
        } else {
            None
        }
    }
}

/// A recorded joint motion, ready to drive the capsule body.
#[derive(Debug, Clone)]
pub struct JointMotion {
    frames: Vec<Landmarks>,
    frame_time: f64,
    path: PathBuf,
    /// Frames of the file left out because the tracker lost the person
    /// (every joint at the origin).
    skipped: usize,
}

/// The error for a bad skeleton file, at 1-based `line` when one line is at
/// fault (0: the file as a whole).
fn bad(path: &Path, line: usize, reason: String) -> Error {
    Error::Joints {
        path: path.to_path_buf(),
        line: (line > 0).then_some(line),
        reason,
    }
}

/// The numbers of one line, or an error naming the line.
fn numbers(path: &Path, line: usize, text: &str) -> Result<Vec<f64>, Error> {
    text.split_whitespace()
        .map(|t| {
            t.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(path, line, format!("not a finite number: {t:?}")))
        })
        .collect()
}

impl JointMotion {
    /// Reads a joints file in the format its name says
    /// ([`JointsFormat::from_path`]).
    pub fn load(path: &Path) -> Result<Self, Error> {
        let format = JointsFormat::from_path(path).ok_or_else(|| {
            bad(
                path,
                0,
                "not a known joints file (expected *_skeleton3D.txt or joints_*.txt)".into(),
            )
        })?;
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, format, path)
    }

    /// Parses joints text of `format`; `path` names it in errors.
    pub fn parse(text: &str, format: JointsFormat, path: &Path) -> Result<Self, Error> {
        let (mut raw, frame_time) = match format {
            JointsFormat::MsrAction3d => (parse_msr(text, path)?, 1.0 / MSR_ACTION3D_FPS),
            JointsFormat::UtKinect => parse_utkinect(text, path)?,
        };
        level_floor(&mut raw);
        let total = raw.len();
        let mut frames = Vec::with_capacity(total);
        for (i, f) in raw.iter().enumerate() {
            if f.p.iter().all(|p| *p == DVec3::ZERO) {
                continue;
            }
            let l = landmarks(f)
                .ok_or_else(|| bad(path, 0, format!("frame {i}: degenerate skeleton")))?;
            frames.push(l);
        }
        if frames.is_empty() {
            return Err(bad(path, 0, "no frame with a skeleton".into()));
        }
        Ok(JointMotion {
            skipped: total - frames.len(),
            frames,
            frame_time,
            path: path.to_path_buf(),
        })
    }

    /// Frames of motion.
    #[must_use]
    pub fn frame_count(&self) -> usize {
        self.frames.len()
    }

    /// Seconds per frame.
    #[must_use]
    pub fn frame_time(&self) -> f64 {
        self.frame_time
    }

    /// The file the motion came from.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Frames of the file without a skeleton (every joint zero), left out.
    #[must_use]
    pub fn skipped_frames(&self) -> usize {
        self.skipped
    }

    /// The landmarks of frame `i`.
    pub(crate) fn landmarks(&self, i: usize) -> Option<&Landmarks> {
        self.frames.get(i)
    }
}

fn parse_msr(text: &str, path: &Path) -> Result<Vec<Kinect20>, Error> {
    let mut rows = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim_start_matches('\u{feff}');
        if line.trim().is_empty() {
            continue;
        }
        let v = numbers(path, n + 1, line)?;
        if v.len() != 4 {
            return Err(bad(
                path,
                n + 1,
                format!("expected x y z c, got {} numbers", v.len()),
            ));
        }
        rows.push(DVec3::new(v[0], v[1], v[2]));
    }
    if rows.len() % 20 != 0 {
        return Err(bad(
            path,
            0,
            format!("{} joint rows, not a multiple of 20", rows.len()),
        ));
    }
    Ok(rows
        .chunks_exact(20)
        .map(|c| {
            let mut p = [DVec3::ZERO; 20];
            for (m, &sdk) in MSR_TO_SDK.iter().enumerate() {
                p[sdk] = c[m];
            }
            Kinect20 { p }
        })
        .collect())
}

fn parse_utkinect(text: &str, path: &Path) -> Result<(Vec<Kinect20>, f64), Error> {
    let mut frames = Vec::new();
    let mut ids: Vec<f64> = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim_start_matches('\u{feff}');
        if line.trim().is_empty() {
            continue;
        }
        let v = numbers(path, n + 1, line)?;
        if v.len() != 61 {
            return Err(bad(
                path,
                n + 1,
                format!(
                    "expected a frame id and 60 coordinates, got {} numbers",
                    v.len()
                ),
            ));
        }
        if ids.last().is_some_and(|&last| v[0] <= last) {
            continue; // a repeated (or out-of-order) id: its first line stands
        }
        ids.push(v[0]);
        let p = std::array::from_fn(|j| DVec3::new(v[1 + 3 * j], v[2 + 3 * j], v[3 + 3 * j]));
        frames.push(Kinect20 { p });
    }
    let mut steps: Vec<f64> = ids.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    let step = steps.get(steps.len() / 2).copied().unwrap_or(1.0).max(1.0);
    Ok((frames, step / UTKINECT_ID_RATE))
}

/// The body landmarks of one Kinect skeleton: the spine points between the
/// hip and shoulder centres, the skull base between the shoulder centre and
/// the head, the hand capsule through the recorded hand joint so that the
/// sequence format's hand (the palm, [`PALM_ALONG_HAND`] of the way along the
/// hand capsule) is the recorded one. `None` for coincident hips or trunk.
fn landmarks(f: &Kinect20) -> Option<Landmarks> {
    let p = &uncross_legs(f).p;
    let pelvis = p[k::HIP_CENTER];
    let neck = p[k::SHOULDER_CENTER];
    let head = p[k::HEAD];
    let trunk_up = (neck - pelvis).try_normalize()?;
    let left = p[k::HIP] - p[k::HIP + 4];
    let forward = left.cross(trunk_up).try_normalize()?;
    let head_up = (head - neck).try_normalize().unwrap_or(trunk_up);
    let mut out = [DVec3::ZERO; lm::COUNT];
    out[lm::PELVIS] = pelvis;
    out[lm::WAIST] = pelvis.lerp(neck, 1.0 / 3.0);
    out[lm::CHEST] = pelvis.lerp(neck, 2.0 / 3.0);
    out[lm::NECK] = neck;
    out[lm::HEAD_BASE] = neck.lerp(head, 0.4);
    out[lm::HEAD] = head;
    for s in 0..2 {
        let arm = k::SHOULDER + 4 * s;
        let leg = k::HIP + 4 * s;
        out[lm::SHOULDER + s] = p[arm];
        out[lm::ELBOW + s] = p[arm + 1];
        let wrist = p[arm + 2];
        out[lm::WRIST + s] = wrist;
        let hand = p[arm + 3] - wrist;
        let forearm = wrist - p[arm + 1];
        let dir = hand
            .try_normalize()
            .or_else(|| forearm.try_normalize())
            .unwrap_or(-trunk_up);
        let reach = (hand.length() / PALM_ALONG_HAND).min(MAX_HAND_REACH);
        out[lm::HAND_TIP + s] = wrist + dir * reach;
        out[lm::HIP + s] = p[leg];
        out[lm::KNEE + s] = p[leg + 1];
        out[lm::ANKLE + s] = p[leg + 2];
        let foot = p[leg + 3];
        out[lm::TOE + s] = if (foot - p[leg + 2]).length() > 0.02 {
            foot
        } else {
            p[leg + 2] + forward * 0.1
        };
    }
    Some(Landmarks {
        p: out,
        head_up,
        head_forward: (forward - head_up * forward.dot(head_up))
            .try_normalize()
            .unwrap_or(forward),
    })
}

/// The frames `raw` turned so that the floor under their ankles is level
/// (see `level.rs`); as they are when it is, or when they cannot show it.
fn level_floor(raw: &mut [Kinect20]) {
    let recorded = |f: &&Kinect20| f.p.iter().any(|p| *p != DVec3::ZERO);
    let feet: Vec<DVec3> = raw
        .iter()
        .filter(recorded)
        .map(|f| {
            let (l, r) = (f.p[k::HIP + 2], f.p[k::HIP + 6]);
            if l.y <= r.y {
                l
            } else {
                r
            }
        })
        .collect();
    let Some(pitch) = level::floor_pitch(&feet) else {
        return;
    };
    for f in raw.iter_mut() {
        if recorded(&&*f) {
            for p in &mut f.p {
                *p = level::unpitch(*p, pitch);
            }
        }
    }
}

/// `f` with the knee, ankle and foot of the two sides exchanged when each
/// knee is nearer the other side's hip by [`UNCROSS_MARGIN`] in all. A
/// Kinect tracker now and then labels the lower legs of the wrong side
/// (MSR Action3D's subject 2 in 59 % of its frames, UTKinect in 2-12 %):
/// drawn as recorded, the thighs would cross through each other, a body no
/// person has, and the truth would swap the knees.
fn uncross_legs(f: &Kinect20) -> Kinect20 {
    let p = &f.p;
    let (l, r) = (k::HIP, k::HIP + 4);
    let kept = (p[l] - p[l + 1]).length() + (p[r] - p[r + 1]).length();
    let swapped = (p[l] - p[r + 1]).length() + (p[r] - p[l + 1]).length();
    if kept <= swapped + UNCROSS_MARGIN {
        return *f;
    }
    let mut out = *f;
    for j in 1..4 {
        out.p.swap(l + j, r + j);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use posture::Joint;

    fn msr_frame() -> String {
        // a person 2.7 m away facing the sensor (MSR order, x y z c)
        let rows = [
            [-0.37, 0.37, 2.67],
            [-0.01, 0.36, 2.68],
            [-0.19, 0.41, 2.58],
            [-0.20, 0.21, 2.77],
            [-0.34, -0.01, 2.64],
            [-0.06, -0.02, 2.63],
            [-0.19, 0.00, 2.76],
            [-0.43, 0.11, 2.67],
            [0.04, 0.09, 2.68],
            [-0.41, -0.18, 2.62],
            [0.02, -0.19, 2.62],
            [-0.41, -0.24, 2.63],
            [0.02, -0.26, 2.61],
            [-0.31, -0.59, 2.70],
            [-0.07, -0.59, 2.70],
            [-0.35, -1.00, 2.79],
            [-0.05, -1.01, 2.74],
            [-0.36, -1.04, 2.63],
            [-0.06, -1.02, 2.57],
            [-0.18, 0.66, 2.55],
        ];
        rows.iter()
            .map(|r| format!("{} {} {} 1\n", r[0], r[1], r[2]))
            .collect()
    }

    #[test]
    fn crossed_lower_legs_are_exchanged_back_and_straight_ones_kept() {
        let mut f = Kinect20 {
            p: [DVec3::ZERO; 20],
        };
        let (l, r) = (k::HIP, k::HIP + 4);
        f.p[l] = DVec3::new(0.1, 0.0, 3.0);
        f.p[r] = DVec3::new(-0.1, 0.0, 3.0);
        for (j, y) in [(1, -0.45), (2, -0.85), (3, -0.9)] {
            f.p[l + j] = DVec3::new(0.1, y, 3.0);
            f.p[r + j] = DVec3::new(-0.1, y, 3.0);
        }
        assert_eq!(uncross_legs(&f), f);
        let mut crossed = f;
        for j in 1..4 {
            crossed.p.swap(l + j, r + j);
        }
        assert_eq!(uncross_legs(&crossed), f);
        // Knees together under the pelvis (within the margin): as recorded.
        let mut close = f;
        close.p[l + 1].x = -0.01;
        close.p[r + 1].x = 0.01;
        assert_eq!(uncross_legs(&close), close);
    }

    #[test]
    fn msr_joints_drive_landmarks_whose_palm_is_the_recorded_hand() {
        let text = msr_frame().repeat(3);
        let m = JointMotion::parse(&text, JointsFormat::MsrAction3d, Path::new("a.txt")).unwrap();
        assert_eq!(m.frame_count(), 3);
        let j = m.landmarks(0).unwrap().joints();
        let hand = j.get(Joint::LeftHand).unwrap();
        assert!((hand - glam::Vec3::new(-0.41, -0.24, 2.63)).length() < 1e-5);
        let hip = j.get(Joint::LeftHip).unwrap();
        assert!((hip - glam::Vec3::new(-0.34, -0.01, 2.64)).length() < 1e-6);
    }

    #[test]
    fn lost_frames_are_counted_and_bad_rows_are_errors() {
        let zeros = "0 0 0 0\n".repeat(20);
        let text = format!("{}{zeros}{}", msr_frame(), msr_frame());
        let m = JointMotion::parse(&text, JointsFormat::MsrAction3d, Path::new("a.txt")).unwrap();
        assert_eq!((m.frame_count(), m.skipped_frames()), (2, 1));
        let short = msr_frame().lines().take(19).collect::<Vec<_>>().join("\n");
        assert!(JointMotion::parse(&short, JointsFormat::MsrAction3d, Path::new("a")).is_err());
        let nan = msr_frame().replacen("-0.37", "nan", 1);
        assert!(JointMotion::parse(&nan, JointsFormat::MsrAction3d, Path::new("a")).is_err());
    }

    #[test]
    fn a_bad_row_is_a_skeleton_file_error_naming_its_line() {
        let nan = msr_frame().replacen("-0.01", "nan", 1);
        match JointMotion::parse(&nan, JointsFormat::MsrAction3d, Path::new("a.txt")) {
            Err(Error::Joints { line, .. }) => assert_eq!(line, Some(2)),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn utkinect_keeps_the_first_line_of_a_repeated_id_and_times_by_the_ids() {
        let line = |id: u32, dx: f64| {
            let mut s = id.to_string();
            for j in 0..20 {
                let (x, y) = (f64::from(j % 5) * 0.1 + dx, f64::from(j / 5) * 0.3);
                s.push_str(&format!(" {x} {y} 2.0"));
            }
            s.push('\n');
            s
        };
        let text = [line(10, 0.0), line(10, 0.5), line(14, 0.0), line(18, 0.0)].concat();
        let m = JointMotion::parse(&text, JointsFormat::UtKinect, Path::new("j")).unwrap();
        assert_eq!(m.frame_count(), 3);
        assert!((m.frame_time() - 4.0 / 30.0).abs() < 1e-12);
        assert_eq!(
            JointsFormat::from_path(Path::new("x/joints_s01_e01.txt")),
            Some(JointsFormat::UtKinect)
        );
    }
}
