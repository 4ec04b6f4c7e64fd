//! The floor estimator on ray-cast synthetic rooms with a known floor.

use super::body::*;
use glam::Vec3;
use posture::{estimate_floor, estimate_floor_seeded, Error, FloorParams, Plane};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// A room: floor z = 0, walls at x = -1.5 and y = +-2.5, ceiling at 2.6, and
/// optionally a horizontal platform (table or bed) `(height, x0, x1, y0, y1)`.
struct Room {
    platform: Option<(f32, f32, f32, f32, f32)>,
    ceiling: bool,
}

/// Casts one ray per pixel of a 160x120 camera (Kinect field of view) into the
/// room; adds Kinect-like depth noise (sigma 1.425e-3 z^2, Khoshelham & Elberink
/// 2012) and 2 % outliers; appends the standing person's capsule cloud.
fn render(scene: &Scene, room: &Room, rng: &mut Pcg64Mcg) -> Vec<Vec3> {
    let (w, h, f) = (160usize, 120usize, 143.95f32);
    let t = scene.tilt_deg.to_radians();
    let fwd = Vec3::new(-t.cos(), 0.0, -t.sin());
    let down = Vec3::new(t.sin(), 0.0, -t.cos());
    let right = down.cross(fwd);
    let origin = Vec3::new(scene.distance, 0.0, scene.camera_height);
    let mut out = Vec::new();
    for v in 0..h {
        for u in 0..w {
            let dc = Vec3::new((u as f32 - 79.5) / f, (v as f32 - 59.5) / f, 1.0);
            let d = right * dc.x + down * dc.y + fwd * dc.z;
            let mut best = f32::INFINITY;
            let mut hit = |t: f32, ok: &dyn Fn(Vec3) -> bool| {
                if t > 0.3 && t < best && ok(origin + d * t) {
                    best = t;
                }
            };
            let inside = |p: Vec3| p.x >= -1.5 && p.y.abs() <= 2.5 && p.z <= 2.6;
            hit(-origin.z / d.z, &inside);
            if room.ceiling {
                hit((2.6 - origin.z) / d.z, &inside);
            }
            hit((-1.5 - origin.x) / d.x, &|p: Vec3| {
                p.y.abs() <= 2.5 && (0.0..=2.6).contains(&p.z)
            });
            for wall in [-2.5f32, 2.5] {
                hit((wall - origin.y) / d.y, &|p: Vec3| {
                    p.x >= -1.5 && (0.0..=2.6).contains(&p.z)
                });
            }
            if let Some((ph, x0, x1, y0, y1)) = room.platform {
                hit((ph - origin.z) / d.z, &|p: Vec3| {
                    (x0..=x1).contains(&p.x) && (y0..=y1).contains(&p.y)
                });
            }
            if best.is_finite() {
                // the hit's depth along the optical axis, with range noise
                let z = best * d.dot(fwd) / d.length() * d.length();
                let sigma = 1.425e-3 * z * z;
                let noisy = best * (1.0 + sigma * gauss(rng) / z);
                out.push(scene.in_camera(origin + d * noisy));
            }
        }
    }
    let n_out = out.len() / 50;
    for _ in 0..n_out {
        out.push(Vec3::new(
            rng.random_range(-3.0..3.0),
            rng.random_range(-2.0..2.0),
            rng.random_range(0.5..6.0),
        ));
    }
    out.extend(scene.cloud(&STANDING));
    out
}

fn gauss(rng: &mut Pcg64Mcg) -> f32 {
    let u1: f32 = rng.random_range(1e-7..1.0);
    let u2: f32 = rng.random_range(0.0..1.0);
    (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
}

fn assert_near(got: &Plane, want: &Plane, what: &str) {
    let angle = got
        .normal()
        .dot(want.normal())
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees();
    assert!(
        angle < 1.0,
        "{what}: normal off by {angle} deg: {got:?} vs {want:?}"
    );
    assert!(
        (got.offset() - want.offset()).abs() < 0.02,
        "{what}: {got:?} vs {want:?}"
    );
}

#[test]
fn finds_the_floor_of_level_and_tilted_cameras() {
    let room = Room {
        platform: Some((0.75, 0.2, 1.2, -1.6, -0.4)),
        ceiling: true,
    };
    for (i, (tilt, height)) in [(0.0, 1.2), (20.0, 1.6), (40.0, 2.3), (30.0, 1.0)]
        .iter()
        .enumerate()
    {
        let scene = Scene {
            tilt_deg: *tilt,
            camera_height: *height,
            ..Scene::default()
        };
        let mut rng = Pcg64Mcg::seed_from_u64(100 + i as u64);
        let pts = render(&scene, &room, &mut rng);
        let est = estimate_floor(&pts, &FloorParams::default(), &mut rng).unwrap();
        assert_near(&est.plane, &scene.floor(), &format!("tilt {tilt}"));
        assert!((est.tilt_deg - tilt).abs() < 1.0, "{est:?}");
        assert!(est.inlier_share > 0.05 && est.rms < 0.02, "{est:?}");
    }
}

#[test]
fn prefers_the_floor_to_a_larger_platform_above_it() {
    // a camera 2.4 m up looking down 35 degrees at a 4 m x 2.4 m platform at 0.6 m
    let room = Room {
        platform: Some((0.6, -1.4, 2.6, -1.2, 1.2)),
        ceiling: false,
    };
    let scene = Scene {
        tilt_deg: 35.0,
        camera_height: 2.4,
        distance: 3.5,
        ..Scene::default()
    };
    let mut rng = Pcg64Mcg::seed_from_u64(7);
    let pts = render(&scene, &room, &mut rng);
    let platform = Plane::from_point_normal(
        scene.in_camera(Vec3::new(0.0, 0.0, 0.6)),
        scene.floor().normal(),
    )
    .unwrap();
    let on_platform = pts
        .iter()
        .filter(|p| platform.height(**p).abs() < 0.03)
        .count();
    let on_floor = pts
        .iter()
        .filter(|p| scene.floor().height(**p).abs() < 0.03)
        .count();
    assert!(
        on_platform > 2 * on_floor && on_floor * 10 > pts.len(),
        "the platform dominates: {on_platform} vs {on_floor} of {}",
        pts.len()
    );
    let est = estimate_floor(&pts, &FloorParams::default(), &mut rng).unwrap();
    assert_near(&est.plane, &scene.floor(), "floor under a platform");
    assert!(est.planes_found >= 2);
}

#[test]
fn steep_cameras_need_their_up_direction() {
    // at 60 degrees down the wall faced is 30 degrees from the image's up:
    // with the default prior the floor is out of reach, with the right prior
    // it is found
    let room = Room {
        platform: None,
        ceiling: false,
    };
    let scene = Scene {
        tilt_deg: 60.0,
        camera_height: 2.5,
        ..Scene::default()
    };
    let mut rng = Pcg64Mcg::seed_from_u64(11);
    let pts = render(&scene, &room, &mut rng);
    let t = 60f32.to_radians();
    let params = FloorParams {
        expected_up: Vec3::new(0.0, -t.cos(), -t.sin()),
        ..FloorParams::default()
    };
    let est = estimate_floor(&pts, &params, &mut rng).unwrap();
    assert_near(&est.plane, &scene.floor(), "tilt 60 with its prior");
    assert!(est.tilt_deg < 1.0, "{est:?}");
}

#[test]
fn no_floor_in_view_is_an_error() {
    // 2.3 m from the back wall, looking level at it from 1.5 m up: the floor
    // starts 3.8 m out, behind the wall, so only the wall and the person are seen
    let room = Room {
        platform: None,
        ceiling: false,
    };
    let scene = Scene {
        distance: 0.8,
        camera_height: 1.5,
        ..Scene::default()
    };
    let mut rng = Pcg64Mcg::seed_from_u64(3);
    let pts = render(&scene, &room, &mut rng);
    let on_floor = pts
        .iter()
        .filter(|p| scene.floor().height(**p).abs() < 0.05)
        .count();
    assert!(
        pts.len() > 1000 && on_floor * 100 < pts.len(),
        "{on_floor} of {}",
        pts.len()
    );
    match estimate_floor(&pts, &FloorParams::default(), &mut rng) {
        Err(Error::NoFloor {
            best_share,
            required_share,
            ..
        }) => {
            assert!(best_share < required_share, "{best_share} {required_share}")
        }
        other => panic!("expected NoFloor, got {other:?}"),
    }
}

#[test]
fn same_seed_same_floor_and_nan_is_rejected() {
    let room = Room {
        platform: Some((0.75, 0.2, 1.2, -1.6, -0.4)),
        ceiling: true,
    };
    let scene = Scene {
        tilt_deg: 15.0,
        ..Scene::default()
    };
    let mut pts = render(&scene, &room, &mut Pcg64Mcg::seed_from_u64(5));
    let a = estimate_floor_seeded(&pts, &FloorParams::default()).unwrap();
    let b = estimate_floor_seeded(&pts, &FloorParams::default()).unwrap();
    assert_eq!(a, b);
    pts.push(Vec3::new(0.0, f32::NAN, 1.0));
    assert!(matches!(
        estimate_floor_seeded(&pts, &FloorParams::default()),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        estimate_floor_seeded(&[], &FloorParams::default()),
        Err(Error::TooFewPoints { .. })
    ));
}
