//! The motion readers fed arbitrary and mutated text (proptest): the BVH
//! parser and the recorded-skeleton readers (MSR Action3D, UTKinect) each
//! return `Ok` or a typed error, and never panic. About 1,500 cases, a few
//! seconds; `PROPTEST_CASES=100000 cargo test -p posture-synth --test
//! fuzz_motion` for a long run.

use std::path::Path;

use posture_synth::{Bvh, JointMotion, JointsFormat, EXAMPLE_BVH};
use proptest::prelude::*;

/// A valid text with some characters changed, inserted or removed.
fn mutated(valid: &'static str) -> impl Strategy<Value = String> {
    let chars: Vec<char> = valid.chars().collect();
    let n = chars.len();
    prop::collection::vec((0..n.max(1), any::<char>(), 0u8..3), 1..10).prop_map(move |edits| {
        let mut c = chars.clone();
        for (at, ch, kind) in edits {
            let at = at.min(c.len());
            match kind {
                0 if at < c.len() => c[at] = ch,
                1 => c.insert(at, ch),
                _ if at < c.len() => {
                    c.remove(at);
                }
                _ => c.push(ch),
            }
        }
        c.into_iter().collect()
    })
}

/// Two MSR Action3D frames (20 rows of x y z c each).
const MSR: &str = "\
-0.37 0.37 2.67 1\n-0.01 0.36 2.68 1\n-0.19 0.41 2.58 1\n-0.20 0.21 2.77 1\n\
-0.34 -0.01 2.64 1\n-0.06 -0.02 2.63 1\n-0.19 0.00 2.76 1\n-0.43 0.11 2.67 1\n\
0.04 0.09 2.68 1\n-0.41 -0.18 2.62 1\n0.02 -0.19 2.62 1\n-0.41 -0.24 2.63 1\n\
0.02 -0.26 2.61 1\n-0.31 -0.59 2.70 1\n-0.07 -0.59 2.70 1\n-0.35 -1.00 2.79 1\n\
-0.05 -1.01 2.74 1\n-0.36 -1.04 2.63 1\n-0.06 -1.02 2.57 1\n-0.18 0.66 2.55 1\n\
-0.37 0.37 2.67 1\n-0.01 0.36 2.68 1\n-0.19 0.41 2.58 1\n-0.20 0.21 2.77 1\n\
-0.34 -0.01 2.64 1\n-0.06 -0.02 2.63 1\n-0.19 0.00 2.76 1\n-0.43 0.11 2.67 1\n\
0.04 0.09 2.68 1\n-0.41 -0.18 2.62 1\n0.02 -0.19 2.62 1\n-0.41 -0.24 2.63 1\n\
0.02 -0.26 2.61 1\n-0.31 -0.59 2.70 1\n-0.07 -0.59 2.70 1\n-0.35 -1.00 2.79 1\n\
-0.05 -1.01 2.74 1\n-0.36 -1.04 2.63 1\n-0.06 -1.02 2.57 1\n-0.18 0.66 2.55 1\n";

/// Two UTKinect lines (a frame id and 20 x y z, Kinect SDK order).
const UTK: &str = "\
10 0.80 -0.06 2.00 0.81 0.00 1.99 0.83 0.29 1.97 0.78 0.47 1.94 0.71 0.25 2.10 \
0.72 0.07 2.17 0.70 -0.11 2.21 0.66 -0.32 2.26 0.92 0.16 1.90 0.96 -0.03 1.88 \
0.95 -0.22 1.86 0.93 -0.32 1.87 0.76 -0.11 2.05 0.78 -0.42 2.11 0.84 -0.79 2.02 \
0.80 -0.82 2.09 0.85 -0.15 1.96 0.80 -0.46 2.13 1.12 -0.67 2.23 1.14 -0.75 2.26\n\
14 0.80 -0.06 2.00 0.81 0.00 1.99 0.83 0.29 1.97 0.78 0.47 1.94 0.71 0.25 2.10 \
0.72 0.07 2.17 0.70 -0.11 2.21 0.66 -0.32 2.26 0.92 0.16 1.90 0.96 -0.03 1.88 \
0.95 -0.22 1.86 0.93 -0.32 1.87 0.76 -0.11 2.05 0.78 -0.42 2.11 0.84 -0.79 2.02 \
0.80 -0.82 2.09 0.85 -0.15 1.96 0.80 -0.46 2.13 1.12 -0.67 2.23 1.14 -0.75 2.26\n";

#[test]
fn the_valid_inputs_parse() {
    assert!(Bvh::parse(EXAMPLE_BVH).is_ok());
    let p = Path::new("fuzz");
    assert_eq!(
        JointMotion::parse(MSR, JointsFormat::MsrAction3d, p)
            .unwrap()
            .frame_count(),
        2
    );
    assert_eq!(
        JointMotion::parse(UTK, JointsFormat::UtKinect, p)
            .unwrap()
            .frame_count(),
        2
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(250))]

    #[test]
    fn a_bvh_of_arbitrary_text_is_ok_or_an_error(text in ".{0,400}") {
        let _ = Bvh::parse(&text);
    }

    #[test]
    fn a_mutated_bvh_is_ok_or_an_error(text in mutated(EXAMPLE_BVH)) {
        if let Ok(bvh) = Bvh::parse(&text) {
            for i in 0..bvh.frame_count().min(3) {
                let _ = bvh.world_joints(i);
            }
        }
    }

    #[test]
    fn joint_text_of_arbitrary_bytes_is_ok_or_an_error(text in ".{0,400}") {
        let p = Path::new("fuzz");
        let _ = JointMotion::parse(&text, JointsFormat::MsrAction3d, p);
        let _ = JointMotion::parse(&text, JointsFormat::UtKinect, p);
    }

    #[test]
    fn mutated_msr_text_is_ok_or_an_error(text in mutated(MSR)) {
        let _ = JointMotion::parse(&text, JointsFormat::MsrAction3d, Path::new("fuzz"));
    }

    #[test]
    fn mutated_utkinect_text_is_ok_or_an_error(text in mutated(UTK)) {
        let _ = JointMotion::parse(&text, JointsFormat::UtKinect, Path::new("fuzz"));
    }
}
