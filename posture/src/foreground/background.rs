//! Background models: a recorded empty scene, a per-pixel statistic learned
//! from the sequence itself, or the previous frame (frame differencing).

use super::ForegroundParams;
use crate::{DepthImage, Error, Intrinsics, Sequence};

/// What the current frame is compared with.
///
/// The paper (section 4) extracts the foreground by frame differencing; with a
/// static camera the usual reference is a frame of the empty scene (ERRATA
/// item 18), and where there is none, a background learned from the frames.
#[derive(Debug, Clone)]
pub enum BackgroundModel {
    /// A depth image of the scene without the person (`background.png`),
    /// in the sequence's depth units. Fixed.
    Image(DepthImage),
    /// A per-pixel background learned from frames of the sequence (see
    /// [`RunningBackground`]) and updated online while extracting.
    Running(RunningBackground),
    /// The paper's frame differencing: a pixel is foreground when its depth
    /// changed by more than the threshold since the previous frame (or it has
    /// a reading now and had none then). Only moving parts are found; the
    /// first frame gives an empty foreground.
    FrameDifference,
    /// No background: every reading is a candidate, so the person is
    /// separated from the rest by the floor removal, the depth range and the
    /// depth-continuity condition of the connected components alone (for
    /// point clouds and synthetic frames without a scene).
    None,
}

/// A per-pixel background depth (metres; 0 = never seen) learned from frames.
///
/// **Learning** ([`RunningBackground::learn`]): for each pixel the valid
/// readings of the given frames are sorted from far to near and the background
/// is the mean of the farthest cluster of at least `learn_support` readings
/// that lie within the background threshold `t(z)` of its farthest member
/// (failing such a cluster, the farthest reading). A person who moves through
/// the scene occupies a pixel in only some frames and is always in front of
/// the background, so the farthest repeated depth is the scene behind them; a
/// single spurious far reading is not repeated and is skipped.
/// [`RunningBackground::from_sequence`] samples `learn_frames` frames evenly
/// over the whole sequence, so that a person standing still at the start is
/// seen elsewhere later.
///
/// **Online update** (during extraction): a reading farther than the
/// background by more than `t(z)` in `reveal_frames` consecutive frames
/// replaces it (scene revealed behind someone who stood there while
/// learning), and a reading within `t(z)` pulls it by `update_rate` (an
/// exponential running mean that follows slow drift).
#[derive(Debug, Clone, PartialEq)]
pub struct RunningBackground {
    width: u32,
    height: u32,
    depth: Vec<f32>,
}

impl RunningBackground {
    /// A background with no reading anywhere (all readings count as
    /// foreground until the online update learns the scene).
    #[must_use]
    pub fn empty(width: u32, height: u32) -> Self {
        let n = width as usize * height as usize;
        RunningBackground {
            width,
            height,
            depth: vec![0.0; n],
        }
    }

    /// Learns a background from frames of one camera (see the type's docs).
    /// Every frame must have the intrinsics' size; at least one frame is
    /// needed.
    pub fn learn(
        frames: &[DepthImage],
        intrinsics: &Intrinsics,
        params: &ForegroundParams,
    ) -> Result<Self, Error> {
        intrinsics.validate()?;
        params.validate()?;
        if frames.is_empty() {
            return Err(Error::InvalidParameter {
                name: "frames",
                reason: "at least one frame is needed to learn a background".into(),
            });
        }
        for f in frames {
            check_size(f, intrinsics)?;
        }
        let n = intrinsics.pixel_count();
        let scale = intrinsics.depth_scale as f32;
        let mut out = Self::empty(intrinsics.width, intrinsics.height);
        let mut samples: Vec<f32> = Vec::with_capacity(frames.len());
        for i in 0..n {
            samples.clear();
            samples.extend(frames.iter().filter_map(|f| {
                let z = f32::from(f.data()[i]) * scale;
                (f.data()[i] != 0 && z >= params.min_depth && z <= params.max_depth).then_some(z)
            }));
            out.depth[i] = farthest_cluster(&mut samples, params);
        }
        Ok(out)
    }

    /// Learns a background from `params.learn_frames` frames sampled evenly
    /// over the whole sequence (all frames when it has fewer).
    pub fn from_sequence(seq: &Sequence, params: &ForegroundParams) -> Result<Self, Error> {
        params.validate()?;
        let count = seq.frame_count();
        let k = params.learn_frames.min(count);
        let mut frames = Vec::with_capacity(k);
        for j in 0..k {
            // evenly spaced, first and last included
            let i = if k == 1 { 0 } else { j * (count - 1) / (k - 1) };
            frames.push(seq.read_frame(i)?);
        }
        Self::learn(&frames, seq.intrinsics(), params)
    }

    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The background depth per pixel, metres, row-major; 0 = no reading.
    #[must_use]
    pub fn depth(&self) -> &[f32] {
        &self.depth
    }

    /// The background as a depth image in units of `depth_scale` metres (for
    /// saving it as a `background.png`). Depths beyond the 16-bit range are
    /// clamped to it.
    pub fn to_image(&self, depth_scale: f64) -> Result<DepthImage, Error> {
        if !depth_scale.is_finite() || depth_scale <= 0.0 {
            return Err(Error::InvalidParameter {
                name: "depth_scale",
                reason: format!("must be finite and positive, got {depth_scale}"),
            });
        }
        let data = self
            .depth
            .iter()
            .map(|&z| (f64::from(z) / depth_scale).round().min(65535.0) as u16);
        DepthImage::new(self.width, self.height, data.collect())
    }

    pub(crate) fn into_depth(self) -> Vec<f32> {
        self.depth
    }
}

/// The mean of the farthest cluster of at least `learn_support` samples within
/// `t(z)` of its farthest member; the farthest sample when there is no such
/// cluster; 0 for no samples. Sorts `samples`.
fn farthest_cluster(samples: &mut [f32], params: &ForegroundParams) -> f32 {
    if samples.is_empty() {
        return 0.0;
    }
    samples.sort_unstable_by(|a, b| b.total_cmp(a));
    for i in 0..samples.len() {
        let far = samples[i];
        let t = params.bg_threshold(far);
        let members = samples[i..].iter().take_while(|&&z| far - z <= t);
        let (count, sum) = members.fold((0usize, 0.0f32), |(c, s), &z| (c + 1, s + z));
        if count >= params.learn_support {
            return sum / count as f32;
        }
    }
    samples[0]
}

pub(crate) fn check_size(img: &DepthImage, k: &Intrinsics) -> Result<(), Error> {
    if img.width() != k.width || img.height() != k.height {
        return Err(Error::InvalidParameter {
            name: "depth image",
            reason: format!(
                "image is {}x{}, the intrinsics say {}x{}",
                img.width(),
                img.height(),
                k.width,
                k.height
            ),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn farthest_repeated_depth_wins_over_a_lone_far_outlier() {
        let p = ForegroundParams::default();
        // person at 2 m in most frames, wall at 4 m twice, one outlier at 7 m
        let mut s = vec![2.0, 2.01, 4.0, 1.99, 7.0, 4.02, 2.0];
        let bg = farthest_cluster(&mut s, &p);
        assert!((bg - 4.01).abs() < 1e-4, "{bg}");
        // no repeated depth: the farthest one
        let mut s = vec![2.0, 3.0];
        assert_eq!(farthest_cluster(&mut s, &p), 3.0);
        assert_eq!(farthest_cluster(&mut [], &p), 0.0);
    }
}
