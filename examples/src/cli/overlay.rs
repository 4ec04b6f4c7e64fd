//! `--overlay`: each frame drawn as `overlay/NNNNNN.png`, the depth in grey
//! and the fitted skeleton over it in colours that colour-blind readers
//! tell apart (Okabe and Ito, "Color Universal Design", 2008): the person's
//! left in blue, the right in orange, the trunk and head in reddish purple.
//! Each joint is a disc whose radius grows with its confidence (from 1 to
//! 4 pixels at 320x240, scaled with the image); a frame marked lost has
//! hollow joints and a purple border; a frame with nobody is the depth
//! alone.

use glam::Vec3;
use posture::{DepthImage, Intrinsics, Joint};

use super::outputs::FrameStatus;
use crate::draw::{okabe_ito, Canvas, Rgb, BONES};

/// Okabe–Ito blue: the person's left side.
pub const LEFT: Rgb = okabe_ito::BLUE;
/// Okabe–Ito orange: the person's right side.
pub const RIGHT: Rgb = okabe_ito::ORANGE;
/// Okabe–Ito reddish purple: the trunk and head, and the border of a lost frame.
pub const CENTRE: Rgb = okabe_ito::REDDISH_PURPLE;

/// The colour of a joint by the side of the body it is on.
fn side_colour(j: Joint) -> Rgb {
    let name = j.to_string();
    if name.starts_with("left") {
        LEFT
    } else if name.starts_with("right") {
        RIGHT
    } else {
        CENTRE
    }
}

/// The colour of a bone: its side, the trunk's when it joins the centre.
fn bone_colour(a: Joint, b: Joint) -> Rgb {
    match (side_colour(a), side_colour(b)) {
        (x, y) if x == y => x,
        (CENTRE, y) | (y, CENTRE) => y,
        (x, _) => x,
    }
}

/// Joint disc radius (pixels at 320 wide) for a confidence in `[0, 1]`.
fn radius(confidence: f32) -> f64 {
    1.0 + 3.0 * f64::from(confidence.clamp(0.0, 1.0))
}

/// Draws one frame: `depth` in grey, `joints` (camera frame) with their
/// `confidence` over it, as `status` says.
#[must_use]
pub fn overlay(
    depth: &DepthImage,
    k: &Intrinsics,
    joints: Option<&[Vec3; 16]>,
    confidence: &[f32; 16],
    status: FrameStatus,
) -> Canvas {
    let mut c = Canvas::from_depth(depth, k);
    let scale = (f64::from(depth.width()) / 320.0).max(0.5);
    if let Some(j) = joints {
        for (a, b) in BONES {
            c.line3(
                k,
                j[a.index()],
                j[b.index()],
                1.5 * scale,
                bone_colour(a, b),
            );
        }
        for joint in Joint::ALL {
            let Some((u, v)) = k.project(j[joint.index()]) else {
                continue;
            };
            let r = radius(confidence[joint.index()]) * scale;
            let colour = side_colour(joint);
            if status == FrameStatus::Lost {
                c.ring(u, v, r + scale, scale, colour);
            } else {
                c.disc(u, v, r + 0.8 * scale, [0, 0, 0]);
                c.disc(u, v, r, colour);
            }
        }
    }
    if status == FrameStatus::Lost {
        c.border((3.0 * scale).round() as u32, CENTRE);
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> (DepthImage, Intrinsics) {
        let k = Intrinsics::centered(320, 240, 280.0);
        (DepthImage::new(320, 240, vec![2000; 320 * 240]).unwrap(), k)
    }

    fn pixel(c: &Canvas, x: u32, y: u32) -> Rgb {
        let i = (y as usize * c.width() as usize + x as usize) * 3;
        [c.rgb()[i], c.rgb()[i + 1], c.rgb()[i + 2]]
    }

    #[test]
    fn sides_have_their_colours_and_confidence_sets_the_size() {
        let (d, k) = frame();
        // every joint at the image centre but the left hand, to the right
        let mut j = [Vec3::new(0.0, 0.0, 2.0); 16];
        j[Joint::LeftHand.index()] = Vec3::new(0.5, 0.0, 2.0);
        let (u, v) = k.project(j[Joint::LeftHand.index()]).unwrap();
        let count = |conf: f32| {
            let mut cf = [1.0; 16];
            cf[Joint::LeftHand.index()] = conf;
            let c = overlay(&d, &k, Some(&j), &cf, FrameStatus::Tracked);
            assert_eq!(pixel(&c, u as u32, v as u32), LEFT);
            let mut n = 0;
            for y in 0..240 {
                for x in (u as u32 - 6)..(u as u32 + 7).min(320) {
                    n += usize::from(pixel(&c, x, y) == LEFT);
                }
            }
            n
        };
        assert!(count(1.0) > count(0.0) + 10);
    }

    #[test]
    fn a_lost_frame_is_framed_and_nobody_is_the_depth_alone() {
        let (d, k) = frame();
        let j = [Vec3::new(0.0, 0.0, 2.0); 16];
        let c = overlay(&d, &k, Some(&j), &[0.5; 16], FrameStatus::Lost);
        assert_eq!(pixel(&c, 0, 0), CENTRE);
        let empty = overlay(&d, &k, None, &[0.0; 16], FrameStatus::NoPerson);
        assert_eq!(empty.rgb(), Canvas::from_depth(&d, &k).rgb());
    }
}
