//! Shared strategies and helpers of the integration tests.
#![allow(dead_code, missing_docs)]

use std::f64::consts::{FRAC_PI_2, PI};

use dh_skeleton::{DhRow, FrameKind, FrameSpec, Param, RootPose, IDENTITY_ROTATION};
use nalgebra::Matrix4;
use proptest::prelude::*;

/// The proptest configuration of these tests: `cases` cases, failures kept
/// in `proptest-regressions/<name>.txt` (committed).
pub fn config(cases: u32, name: &str) -> ProptestConfig {
    let path: &'static str = Box::leak(format!("proptest-regressions/{name}.txt").into_boxed_str());
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(prop::test_runner::FileFailurePersistence::Direct(
            path,
        ))),
        ..ProptestConfig::default()
    }
}

/// A random table with its sizes.
#[derive(Debug, Clone)]
pub struct Table {
    /// The frames.
    pub frames: Vec<FrameSpec>,
    /// Number of angles.
    pub n_angles: usize,
    /// Number of length slots.
    pub n_lengths: usize,
}

/// A distance: zero, a constant, or a scaled length slot.
pub fn param(n_lengths: usize) -> impl Strategy<Value = Param> {
    prop_oneof![
        Just(Param::ZERO),
        (-0.5f64..0.5).prop_map(Param::Const),
        (0..n_lengths, -1.0f64..1.0).prop_map(|(s, k)| Param::scaled(s, k)),
    ]
}

/// A twist: the special values the compiled paths shortcut, or any angle.
pub fn alpha() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(FRAC_PI_2),
        Just(-FRAC_PI_2),
        Just(PI),
        -PI..PI
    ]
}

/// A proper rotation: identity, a signed permutation, or from Euler angles.
pub fn rotation() -> impl Strategy<Value = [[f64; 3]; 3]> {
    prop_oneof![
        Just(IDENTITY_ROTATION),
        Just([[0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]]),
        Just([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]),
        (-PI..PI, -PI..PI, -PI..PI).prop_map(|(x, y, z)| {
            let r = RootPose {
                translation: [0.0; 3],
                rotation: [x, y, z],
            }
            .rotation_matrix();
            [0, 1, 2].map(|i| [0, 1, 2].map(|j| r[(i, j)]))
        }),
    ]
}

/// Frame `i` of a table.
pub fn frame(i: usize, n_angles: usize, n_lengths: usize) -> BoxedStrategy<FrameSpec> {
    let parent: BoxedStrategy<Option<usize>> = if i == 0 {
        Just(None).boxed()
    } else {
        prop::option::weighted(0.9, 0..i).boxed()
    };
    let dh = (
        prop::option::weighted(0.9, 0..n_angles),
        prop_oneof![4 => Just(1.0), 4 => Just(-1.0), 1 => Just(2.0), 1 => Just(-3.0)],
        -PI..PI,
        param(n_lengths),
        param(n_lengths),
        alpha(),
    )
        .prop_map(|(angle, sign, offset, d, a, alpha)| DhRow {
            angle,
            sign,
            offset,
            d,
            a,
            alpha,
        });
    let fixed = (
        rotation(),
        [param(n_lengths), param(n_lengths), param(n_lengths)],
    )
        .prop_map(|(rotation, translation)| FrameKind::Fixed {
            rotation,
            translation,
        });
    (
        parent,
        prop_oneof![3 => dh.prop_map(FrameKind::Dh), 1 => fixed],
    )
        .prop_map(|(parent, kind)| FrameSpec { parent, kind })
        .boxed()
}

/// A random valid table of 1 to 10 frames.
pub fn table() -> impl Strategy<Value = Table> {
    (1usize..=4, 1usize..=4, 1usize..=10).prop_flat_map(|(n_angles, n_lengths, n_frames)| {
        let frames: Vec<_> = (0..n_frames)
            .map(|i| frame(i, n_angles, n_lengths))
            .collect();
        (Just(n_angles), Just(n_lengths), frames).prop_map(|(n_angles, n_lengths, frames)| Table {
            frames,
            n_angles,
            n_lengths,
        })
    })
}

/// Angles representable in f32 (so both paths see the same values).
pub fn angles(n: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec((-7.0f32..7.0).prop_map(f64::from), n)
}

/// Lengths representable in f32.
pub fn lengths(n: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec((0.0f32..0.5).prop_map(f64::from), n)
}

/// A root pose with f32-representable parameters.
pub fn root() -> impl Strategy<Value = RootPose> {
    (
        prop::array::uniform3(-3.0f32..3.0),
        prop::array::uniform3(-3.2f32..3.2),
    )
        .prop_map(|(t, r)| RootPose {
            translation: t.map(f64::from),
            rotation: r.map(f64::from),
        })
}

// Elementary homogeneous matrices, written out by hand.

/// Rotation about z.
pub fn rz(t: f64) -> Matrix4<f64> {
    let (s, c) = t.sin_cos();
    #[rustfmt::skip]
    let m = Matrix4::new(
        c, -s, 0.0, 0.0,
        s, c, 0.0, 0.0,
        0.0, 0.0, 1.0, 0.0,
        0.0, 0.0, 0.0, 1.0,
    );
    m
}

/// Rotation about x.
pub fn rx(t: f64) -> Matrix4<f64> {
    let (s, c) = t.sin_cos();
    #[rustfmt::skip]
    let m = Matrix4::new(
        1.0, 0.0, 0.0, 0.0,
        0.0, c, -s, 0.0,
        0.0, s, c, 0.0,
        0.0, 0.0, 0.0, 1.0,
    );
    m
}

/// Translation.
pub fn translation(x: f64, y: f64, z: f64) -> Matrix4<f64> {
    #[rustfmt::skip]
    let m = Matrix4::new(
        1.0, 0.0, 0.0, x,
        0.0, 1.0, 0.0, y,
        0.0, 0.0, 1.0, z,
        0.0, 0.0, 0.0, 1.0,
    );
    m
}

/// Eq. 19 as the product `Rz(theta) Tz(d) Tx(a) Rx(alpha)`.
pub fn eq19_product(theta: f64, d: f64, a: f64, alpha: f64) -> Matrix4<f64> {
    rz(theta) * translation(0.0, 0.0, d) * translation(a, 0.0, 0.0) * rx(alpha)
}
