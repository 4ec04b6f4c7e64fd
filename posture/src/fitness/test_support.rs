//! Shared helpers of the fitness's unit tests.

use glam::Vec3;

use super::{Evidence, NodeWeighting, Silhouette};
use crate::body::BodyModel;
use crate::{Intrinsics, Joint, Plane};

pub(crate) fn one_link_evidence(nodes: &[Vec3]) -> Evidence {
    Evidence::new(nodes, &vec![2; nodes.len()], NodeWeighting::Uniform, None).unwrap()
}

/// A linear congruential stream of numbers in 0..1 from `seed`.
pub(crate) fn unit_stream(seed: u32) -> impl FnMut() -> f32 {
    let mut state = seed;
    move || {
        state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (state >> 8) as f32 / (1u32 << 24) as f32
    }
}

pub(crate) fn standing_points() -> Vec<Vec3> {
    let mut p = vec![Vec3::ZERO; 24];
    let mut set = |j: Joint, x: f32, y: f32| p[j.index()] = Vec3::new(x, y, 3.0);
    set(Joint::CenterShoulder, 0.0, 1.4);
    set(Joint::CenterTorso, 0.0, 1.15);
    set(Joint::CenterHip, 0.0, 0.9);
    set(Joint::Head, 0.0, 1.62);
    for (side, sh, el, ha, hi, kn, ft) in [
        (
            1.0,
            Joint::LeftShoulder,
            Joint::LeftElbow,
            Joint::LeftHand,
            Joint::LeftHip,
            Joint::LeftKnee,
            Joint::LeftFoot,
        ),
        (
            -1.0,
            Joint::RightShoulder,
            Joint::RightElbow,
            Joint::RightHand,
            Joint::RightHip,
            Joint::RightKnee,
            Joint::RightFoot,
        ),
    ] {
        set(sh, 0.18 * side, 1.4);
        set(el, 0.2 * side, 1.1);
        set(ha, 0.2 * side, 0.85);
        set(hi, 0.095 * side, 0.9);
        set(kn, 0.1 * side, 0.48);
        set(ft, 0.1 * side, 0.07);
    }
    p
}

/// A 40 x 30 image with focal length 40 whose person fills the pixels
/// `cols` x `rows` at 2 m, and its silhouette at full resolution.
pub(crate) fn block_silhouette(
    cols: std::ops::Range<u32>,
    rows: std::ops::Range<u32>,
) -> (Intrinsics, Silhouette) {
    let k = Intrinsics::centered(40, 30, 40.0);
    let (pixels, points): (Vec<_>, Vec<_>) = rows
        .flat_map(|v| cols.clone().map(move |u| (u, v)))
        .map(|(u, v)| ((u, v), k.back_project(f64::from(u), f64::from(v), 2.0)))
        .unzip();
    let sil = Silhouette::new(&k, &pixels, &points, 1).unwrap();
    (k, sil)
}

/// The standing points padded to the body model's point count (the
/// extra points at the hands and feet) and moved by up to `jitter`
/// metres each.
pub(crate) fn jittered_body(rng: &mut impl rand::Rng, count: usize, jitter: f32) -> Vec<Vec3> {
    let mut p = standing_points();
    let ends = [
        Joint::LeftHand,
        Joint::RightHand,
        Joint::LeftFoot,
        Joint::RightFoot,
    ];
    while p.len() < count {
        let k = ends[p.len() % 4].index();
        p.push(p[k] + Vec3::new(0.0, -0.08, 0.0));
    }
    p.truncate(count);
    if jitter == 0.0 {
        return p;
    }
    for q in &mut p {
        *q += Vec3::new(
            rng.random_range(-jitter..jitter),
            rng.random_range(-jitter..jitter),
            rng.random_range(-jitter..jitter),
        );
    }
    p
}

/// Evidence around the standing body of `body` ([`jittered_body`] without
/// jitter): six nodes along each link, 5 cm in front of it, of `degree(i)`
/// edges; the silhouette of the nodes in an 80 x 60 image; and the floor
/// below the feet.
pub(crate) fn standing_scene(
    body: &BodyModel,
    degree: impl Fn(usize) -> usize,
) -> (Vec<Vec3>, Vec<usize>, Silhouette, Plane) {
    let truth = jittered_body(&mut rand_pcg::Pcg64Mcg::new(1), body.point_count(), 0.0);
    let mut nodes = Vec::new();
    for l in body.links() {
        for k in 0..6 {
            let t = k as f32 / 5.0;
            nodes.push(truth[l.from].lerp(truth[l.to], t) + Vec3::new(0.0, 0.0, -0.05));
        }
    }
    let k = Intrinsics::centered(80, 60, 50.0);
    let (pixels, points): (Vec<_>, Vec<_>) = nodes
        .iter()
        .filter_map(|&p| {
            let (u, v) = k.project(p)?;
            Some(((u as u32, v as u32), p))
        })
        .unzip();
    let sil = Silhouette::new(&k, &pixels, &points, 1).unwrap();
    let floor = Plane::from_point_normal(Vec3::ZERO, Vec3::Y).unwrap();
    let degrees = (0..nodes.len()).map(degree).collect();
    (nodes, degrees, sil, floor)
}
