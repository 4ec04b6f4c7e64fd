//! Hand-made motions for postures the CMU clips at hand do not have.

use std::fmt::Write as _;

use posture_synth::Bvh;
use posture_synth::EXAMPLE_BVH;

/// Frames of standing before the fall.
const STAND: usize = 15;
/// Frames of the fall itself (0.8 s at 30 fps).
const FALL: usize = 24;
/// Frames of lying still after it.
const LIE: usize = 36;
/// Angle of the body from the vertical when lying (degrees; not quite 90 so
/// that the body rests on its side rather than below the floor).
const LYING_DEG: f64 = 88.0;
/// Ankle height above the floor in the example skeleton (cm).
const ANKLE: f64 = 8.0;
/// Hip (root) height above the ankles in the example skeleton (cm).
const LEG: f64 = 92.0;
/// How far the body's axis lies above the floor when on its side (cm): the
/// half-width of the hips and shoulders.
const SIDE: f64 = 15.0;

/// A sideways fall on the skeleton of [`posture_synth::EXAMPLE_BVH`] (21 joints,
/// CMU names, centimetres, 30 fps): 15 frames standing with the arms down,
/// a 0.8 s fall to the person's right, pivoting about the ankles with
/// the angle growing as `t^2` (a toppling body accelerates), the right arm
/// reaching out, then 36 frames lying on the side. Returns the parsed clip
/// and the number of frames before the fall starts.
///
/// Rendering it needs `frame_step: 1` (the clip is already 30 fps).
pub fn sideways_fall_bvh() -> Result<(Bvh, usize), posture_synth::Error> {
    let hierarchy = EXAMPLE_BVH
        .split("MOTION")
        .next()
        .unwrap_or(EXAMPLE_BVH)
        .trim_end();
    let total = STAND + FALL + LIE;
    let mut text = format!("{hierarchy}\nMOTION\nFrames: {total}\nFrame Time: 0.033333\n");
    for f in 0..total {
        // share of the fall done, 0 before and 1 after it
        let s = if f < STAND {
            0.0
        } else {
            (((f - STAND + 1) as f64) / FALL as f64).min(1.0)
        };
        let theta = LYING_DEG * s * s;
        let t = theta.to_radians();
        let mut ch = [0.0f64; 66];
        // root: Xposition Yposition Zposition Zrotation Xrotation Yrotation;
        // a rotation about the forward axis (Z) tips the top towards -X (the
        // person's right), so the hips move that way around the ankles
        ch[0] = -LEG * t.sin();
        ch[1] = ANKLE + LEG * t.cos() + SIDE * t.sin();
        ch[3] = theta;
        // arms down (LeftArm / RightArm Zrotation: channels 45 and 57); the
        // right arm reaches out towards the floor while falling
        ch[45] = -75.0 + 25.0 * s;
        ch[57] = 75.0 - 55.0 * s;
        // a little knee bend at the end (LeftLeg / RightLeg Xrotation)
        ch[10] = 10.0 * s;
        ch[22] = 15.0 * s;
        let line: Vec<String> = ch.iter().map(|v| format!("{v:.3}")).collect();
        let _ = writeln!(text, "{}", line.join(" "));
    }
    Ok((Bvh::parse(&text)?, STAND))
}
