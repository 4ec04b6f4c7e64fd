//! Foreground extraction on synthetic scenes and on real Kinect frames.

use std::fs;
use std::path::{Path, PathBuf};

use glam::Vec3;
use posture::{
    list_raw_frames, median_filter, median_filter_reference, read_depth_png, urfd_intrinsics,
    BackgroundModel, DepthImage, Error, Foreground, ForegroundExtractor, ForegroundParams,
    ForegroundParamsError, Intrinsics, Plane, RunningBackground, Sequence, SequenceMeta,
    SequenceWriter,
};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

const W: u32 = 160;
const H: u32 = 120;
/// Camera 1.2 m above the floor, looking horizontally.
const CAMERA_HEIGHT: f32 = 1.2;

fn camera() -> Intrinsics {
    Intrinsics::centered(W, H, 100.0)
}

/// The floor below the camera: height = 1.2 - y.
fn floor() -> Plane {
    Plane::from_coefficients([0.0, -1.0, 0.0, f64::from(CAMERA_HEIGHT)]).unwrap()
}

/// An axis-aligned box seen from the front: its front face at depth `z`.
#[derive(Clone, Copy)]
struct Block {
    x0: f32,
    x1: f32,
    /// Top (y down: the smaller y).
    y0: f32,
    /// Bottom.
    y1: f32,
    z: f32,
}

impl Block {
    /// A person-sized block standing on the floor at lateral position `x`.
    fn person(x: f32, z: f32) -> Self {
        Block {
            x0: x - 0.25,
            x1: x + 0.25,
            y0: CAMERA_HEIGHT - 1.7,
            y1: CAMERA_HEIGHT,
            z,
        }
    }
}

/// Ray-casts a floor (y = 1.2), an optional back wall and blocks; depth in
/// millimetres, with optional Kinect-like noise (axial sigma 1.5 mm z^2, 3 %
/// of the pixels missing).
fn render(wall: Option<f32>, blocks: &[Block], noise: Option<&mut Pcg64Mcg>) -> DepthImage {
    let k = camera();
    let mut data = vec![0u16; (W * H) as usize];
    let mut rng = noise;
    for v in 0..H {
        for u in 0..W {
            let rx = ((f64::from(u) - k.cx) / k.fx) as f32;
            let ry = ((f64::from(v) - k.cy) / k.fy) as f32;
            let mut z = f32::INFINITY;
            if ry > 1e-6 {
                z = z.min(CAMERA_HEIGHT / ry);
            }
            if let Some(wz) = wall {
                z = z.min(wz);
            }
            for b in blocks {
                let (x, y) = (rx * b.z, ry * b.z);
                if x >= b.x0 && x <= b.x1 && y >= b.y0 && y <= b.y1 {
                    z = z.min(b.z);
                }
            }
            if !z.is_finite() || z > 8.0 {
                continue;
            }
            if let Some(r) = rng.as_deref_mut() {
                if r.random::<f32>() < 0.03 {
                    continue;
                }
                let g: f32 = (0..4).map(|_| r.random::<f32>() - 0.5).sum::<f32>() * 1.7;
                z += g * 0.0015 * z * z;
            }
            data[(v * W + u) as usize] = (z * 1000.0).round() as u16;
        }
    }
    DepthImage::new(W, H, data).unwrap()
}

fn params() -> ForegroundParams {
    ForegroundParams {
        min_component_area: 0.1,
        ..ForegroundParams::default()
    }
}

/// The vertical extent of the foreground (camera y, metres).
fn height_extent(fg: &Foreground) -> f32 {
    let (lo, hi) = fg.points.iter().fold((f32::MAX, f32::MIN), |(lo, hi), p| {
        (lo.min(p.y), hi.max(p.y))
    });
    hi - lo
}

/// Pixels of `block` that are visible in the noiseless render `scene` and,
/// when a background is given, closer than it by more than the threshold.
fn separable_pixels(block: &Block, scene: &DepthImage, bg: Option<&DepthImage>) -> usize {
    let p = params();
    let mut n = 0;
    for v in 0..H {
        for u in 0..W {
            let d = f32::from(scene.get(u, v).unwrap()) / 1000.0;
            let b = bg.map_or(f32::INFINITY, |b| f32::from(b.get(u, v).unwrap()) / 1000.0);
            if is_on(block, u, v, scene) && b - d > p.bg_threshold(d) {
                n += 1;
            }
        }
    }
    n
}

fn is_on(block: &Block, u: u32, v: u32, scene: &DepthImage) -> bool {
    let k = camera();
    let rx = ((f64::from(u) - k.cx) / k.fx) as f32;
    let ry = ((f64::from(v) - k.cy) / k.fy) as f32;
    let (x, y) = (rx * block.z, ry * block.z);
    let inside = x >= block.x0 && x <= block.x1 && y >= block.y0 && y <= block.y1;
    inside && (f32::from(scene.get(u, v).unwrap()) / 1000.0 - block.z).abs() < 0.01
}

/// Pixels of `block` that are visible in the noiseless render.
fn expected_pixels(block: &Block, scene: &DepthImage) -> usize {
    let k = camera();
    let mut n = 0;
    for v in 0..H {
        for u in 0..W {
            let rx = ((f64::from(u) - k.cx) / k.fx) as f32;
            let ry = ((f64::from(v) - k.cy) / k.fy) as f32;
            let (x, y) = (rx * block.z, ry * block.z);
            let inside = x >= block.x0 && x <= block.x1 && y >= block.y0 && y <= block.y1;
            let d = scene.get(u, v).unwrap();
            if inside && (f32::from(d) / 1000.0 - block.z).abs() < 0.01 {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn box_in_front_of_a_wall_with_a_background_image() {
    let bg = render(Some(4.0), &[], None);
    let person = Block::person(0.1, 2.5);
    let frame = render(Some(4.0), &[person], None);
    let expected = separable_pixels(&person, &frame, Some(&bg));
    // the feet are not separable from the floor right behind them
    assert!(expected + 100 > expected_pixels(&person, &frame));
    let mut fx = ForegroundExtractor::new(params(), camera(), BackgroundModel::Image(bg)).unwrap();
    let fg = fx.extract(&frame, None).unwrap();
    // the 3x3 median trims at most the corners of the box
    assert!(
        fg.points.len() <= expected && fg.points.len() + 8 >= expected,
        "{} of {expected}",
        fg.points.len()
    );
    assert!(fg.points.iter().all(|p| (p.z - 2.5).abs() < 1e-3));
    assert!(fg
        .points
        .iter()
        .all(|p| p.x >= person.x0 - 0.02 && p.x <= person.x1 + 0.02));
    assert!(
        (height_extent(&fg) - 1.7).abs() < 0.1,
        "{}",
        height_extent(&fg)
    );
    assert!((fg.area - 0.5 * 1.7).abs() < 0.05, "area {}", fg.area);
    assert_eq!(fg.mask.iter().filter(|&&m| m).count(), fg.points.len());
    assert_eq!(fg.pixels.len(), fg.points.len());
    // the points are the back-projection of the pixels
    let k = camera();
    for (&(u, v), p) in fg.pixels.iter().zip(&fg.points).step_by(37) {
        let q = k.back_project(f64::from(u), f64::from(v), f64::from(p.z));
        assert!((q - *p).length() < 1e-5);
    }
}

#[test]
fn noisy_frames_keep_the_person_and_drop_the_noise() {
    let mut rng = Pcg64Mcg::seed_from_u64(7);
    let bg = render(Some(4.0), &[], Some(&mut rng));
    let person = Block::person(-0.3, 2.2);
    let clean = render(Some(4.0), &[person], None);
    let expected = expected_pixels(&person, &clean);
    let mut fx = ForegroundExtractor::new(params(), camera(), BackgroundModel::Image(bg)).unwrap();
    for _ in 0..5 {
        let mut frame = render(Some(4.0), &[person], Some(&mut rng));
        // salt noise: isolated near readings on the wall
        for _ in 0..60 {
            let i = rng.random_range(0..(W * H) as usize);
            frame.data_mut()[i] = 1000;
        }
        let fg = fx.extract(&frame, Some(&floor())).unwrap();
        let raw = fg.raw_mask.iter().filter(|&&m| m).count();
        assert!(raw > fg.points.len(), "the raw mask holds the noise");
        assert!(
            fg.points.iter().all(|p| (p.z - 2.2).abs() < 0.1),
            "only the person is kept"
        );
        let kept = fg.points.len() as f64 / expected as f64;
        assert!(kept > 0.9 && kept <= 1.01, "kept {kept}");
    }
}

#[test]
fn floor_removal_and_no_background() {
    let person = Block::person(0.0, 2.5);
    let frame = render(None, &[person], None);
    let p = ForegroundParams {
        max_depth: 3.5,
        ..params()
    };
    let mut fx = ForegroundExtractor::new(p, camera(), BackgroundModel::None).unwrap();
    // without the floor plane the floor touching the feet joins the person
    let fg = fx.extract(&frame, None).unwrap();
    let low = fg
        .points
        .iter()
        .filter(|q| floor().height(**q) < 0.02)
        .count();
    assert!(low > 50, "{low} floor points without the plane");
    // with it, only the person remains
    let fg = fx.extract(&frame, Some(&floor())).unwrap();
    assert!(fg
        .points
        .iter()
        .all(|q| floor().height(*q) >= p.floor_margin));
    assert!(fg.points.iter().all(|q| (q.z - 2.5).abs() < 1e-3));
    assert!(
        (height_extent(&fg) - (1.7 - p.floor_margin)).abs() < 0.05,
        "{}",
        height_extent(&fg)
    );
}

#[test]
fn depth_continuity_separates_touching_objects() {
    // a chair-like block that was not in the background, touching the person
    // in the image but 0.6 m behind them
    let bg = render(Some(4.0), &[], None);
    let person = Block::person(0.0, 2.0);
    let chair = Block {
        x0: 0.2,
        x1: 0.9,
        y0: 0.6,
        y1: CAMERA_HEIGHT,
        z: 2.6,
    };
    let frame = render(Some(4.0), &[person, chair], None);
    let mut fx =
        ForegroundExtractor::new(params(), camera(), BackgroundModel::Image(bg.clone())).unwrap();
    let fg = fx.extract(&frame, Some(&floor())).unwrap();
    assert!(!fg.is_empty());
    assert!(
        fg.points.iter().all(|p| (p.z - 2.0).abs() < 1e-3),
        "the chair is cut off"
    );
    // with a generous continuity threshold they merge: the condition matters
    let loose = ForegroundParams {
        continuity_min: 1.0,
        ..params()
    };
    let mut fx = ForegroundExtractor::new(loose, camera(), BackgroundModel::Image(bg)).unwrap();
    let fg = fx.extract(&frame, Some(&floor())).unwrap();
    assert!(fg.points.iter().any(|p| (p.z - 2.6).abs() < 1e-3));
}

#[test]
fn small_components_mean_nobody() {
    let bg = render(Some(4.0), &[], None);
    let tiny = Block {
        x0: 0.0,
        x1: 0.1,
        y0: 0.0,
        y1: 0.1,
        z: 2.0,
    };
    let frame = render(Some(4.0), &[tiny], None);
    let mut fx =
        ForegroundExtractor::new(params(), camera(), BackgroundModel::Image(bg.clone())).unwrap();
    let fg = fx.extract(&frame, None).unwrap();
    assert!(fg.is_empty() && fg.area == 0.0 && !fg.mask.iter().any(|&m| m));
    assert!(fg.raw_mask.iter().any(|&m| m));
    // an empty frame (no readings at all) is fine too
    let fg = fx.extract(&DepthImage::empty(W, H), None).unwrap();
    assert!(fg.is_empty());
}

#[test]
fn running_background_learned_from_a_moving_person() {
    let mut rng = Pcg64Mcg::seed_from_u64(11);
    let xs: Vec<f32> = (0..10).map(|i| -1.0 + 0.22 * i as f32).collect();
    let frames: Vec<DepthImage> = xs
        .iter()
        .map(|&x| render(Some(4.0), &[Block::person(x, 2.8)], Some(&mut rng)))
        .collect();
    let bg = RunningBackground::learn(&frames, &camera(), &params()).unwrap();
    // the learned background is the wall everywhere the person was
    let truth = render(Some(4.0), &[], None);
    let wrong = bg
        .depth()
        .iter()
        .zip(truth.data())
        .filter(|(&b, &t)| t > 0 && (b - f32::from(t) / 1000.0).abs() > 0.1)
        .count();
    assert!(wrong < 20, "{wrong} pixels with a wrong background");
    let mut fx =
        ForegroundExtractor::new(params(), camera(), BackgroundModel::Running(bg)).unwrap();
    for (f, &x) in frames.iter().zip(&xs) {
        let fg = fx.extract(f, Some(&floor())).unwrap();
        let person = Block::person(x, 2.8);
        let expected = expected_pixels(&person, &render(Some(4.0), &[person], None));
        let kept = fg.points.len() as f64 / expected as f64;
        assert!(kept > 0.85 && kept < 1.05, "x {x}: kept {kept}");
        let cx = fg.points.iter().map(|p| p.x).sum::<f32>() / fg.points.len() as f32;
        assert!((cx - x).abs() < 0.05, "x {x}: centre {cx}");
    }
}

#[test]
fn running_background_reveals_the_scene_behind_a_person_who_stood_still() {
    // learned while the person stood at x = 0 in every frame
    let still: Vec<DepthImage> = (0..4)
        .map(|_| render(Some(4.0), &[Block::person(0.0, 2.8)], None))
        .collect();
    let bg = RunningBackground::learn(&still, &camera(), &params()).unwrap();
    let mut fx =
        ForegroundExtractor::new(params(), camera(), BackgroundModel::Running(bg)).unwrap();
    // the person at x = 0 is invisible against the learned background
    assert!(fx.extract(&still[0], Some(&floor())).unwrap().is_empty());
    // they step away for one frame: a single farther reading is not enough
    let away = render(Some(4.0), &[Block::person(1.2, 2.8)], None);
    let mut once = fx.clone();
    let fg = once.extract(&away, Some(&floor())).unwrap();
    assert!(
        (fg.points.iter().map(|p| p.x).sum::<f32>() / fg.points.len() as f32 - 1.2).abs() < 0.05
    );
    assert!(once.extract(&still[0], Some(&floor())).unwrap().is_empty());
    // they walk away for `reveal_frames` frames: the wall behind them is
    // adopted, and they are found when they come back
    for _ in 0..params().reveal_frames {
        fx.extract(&away, Some(&floor())).unwrap();
    }
    let fg = fx.extract(&still[0], Some(&floor())).unwrap();
    let cx = fg.points.iter().map(|p| p.x).sum::<f32>() / fg.points.len().max(1) as f32;
    assert!(
        !fg.is_empty() && cx.abs() < 0.05,
        "{} points, centre {cx}",
        fg.points.len()
    );
    // with update_rate 0 the background stays fixed
    let fixed = ForegroundParams {
        update_rate: 0.0,
        ..params()
    };
    let bg = RunningBackground::learn(&still, &camera(), &fixed).unwrap();
    let mut fx = ForegroundExtractor::new(fixed, camera(), BackgroundModel::Running(bg)).unwrap();
    fx.extract(&away, Some(&floor())).unwrap();
    assert!(fx.extract(&still[0], Some(&floor())).unwrap().is_empty());
}

#[test]
fn frame_differencing_finds_the_moving_person() {
    let mut fx =
        ForegroundExtractor::new(params(), camera(), BackgroundModel::FrameDifference).unwrap();
    let a = render(Some(4.0), &[Block::person(-0.6, 2.5)], None);
    let b = render(Some(4.0), &[Block::person(0.6, 2.5)], None);
    assert!(
        fx.extract(&a, None).unwrap().is_empty(),
        "nothing to difference the first frame with"
    );
    let fg = fx.extract(&b, Some(&floor())).unwrap();
    assert!(!fg.is_empty());
    // a still person vanishes (the known weakness of the paper's method)
    assert!(fx.extract(&b, Some(&floor())).unwrap().is_empty());
}

#[test]
fn extract_into_reuses_the_output_and_matches_extract() {
    let bg = render(Some(4.0), &[], None);
    let mut fx = ForegroundExtractor::new(params(), camera(), BackgroundModel::Image(bg)).unwrap();
    let mut out = Foreground::default();
    for x in [-0.5, 0.0, 0.5] {
        let frame = render(Some(4.0), &[Block::person(x, 2.5)], None);
        fx.extract_into(&frame, Some(&floor()), &mut out).unwrap();
        assert_eq!(out, fx.extract(&frame, Some(&floor())).unwrap());
    }
}

#[test]
fn from_sequence_uses_background_png_or_learns_one() {
    let dir = std::env::temp_dir().join(format!("posture-fg-seq-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    let frames: Vec<DepthImage> = (0..6)
        .map(|i| {
            render(
                Some(4.0),
                &[Block::person(-0.8 + 0.3 * i as f32, 2.5)],
                None,
            )
        })
        .collect();
    let mut w = SequenceWriter::create(&dir, &camera(), &SequenceMeta::default()).unwrap();
    for f in &frames {
        w.write_frame(f).unwrap();
    }
    w.finish(None, None).unwrap();
    let check = |seq: &Sequence| {
        let mut fx = ForegroundExtractor::from_sequence(seq, params()).unwrap();
        for (i, f) in frames.iter().enumerate() {
            let fg = fx.extract(f, Some(&floor())).unwrap();
            let cx = fg.points.iter().map(|p| p.x).sum::<f32>() / fg.points.len().max(1) as f32;
            assert!(
                (cx - (-0.8 + 0.3 * i as f32)).abs() < 0.05,
                "frame {i}: centre {cx}"
            );
        }
    };
    check(&Sequence::open(&dir).unwrap());
    let mut w = SequenceWriter::replace(&dir, &camera(), &SequenceMeta::default()).unwrap();
    for f in &frames {
        w.write_frame(f).unwrap();
    }
    w.write_background(&render(Some(4.0), &[], None)).unwrap();
    w.finish(None, None).unwrap();
    let seq = Sequence::open(&dir).unwrap();
    assert!(seq.background().is_some());
    check(&seq);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn invalid_parameters_and_sizes_are_typed_errors() {
    let d = ForegroundParams::default();
    assert!(d.validate().is_ok());
    let cases: Vec<(&str, ForegroundParams)> = vec![
        (
            "bg_threshold_min",
            ForegroundParams {
                bg_threshold_min: -0.1,
                ..d
            },
        ),
        (
            "bg_threshold_quadratic",
            ForegroundParams {
                bg_threshold_quadratic: f32::NAN,
                ..d
            },
        ),
        (
            "median_size",
            ForegroundParams {
                median_size: 4,
                ..d
            },
        ),
        (
            "median_size",
            ForegroundParams {
                median_size: 0,
                ..d
            },
        ),
        (
            "max_depth",
            ForegroundParams {
                max_depth: 0.2,
                ..d
            },
        ),
        (
            "max_depth",
            ForegroundParams {
                max_depth: f32::INFINITY,
                ..d
            },
        ),
        (
            "min_depth",
            ForegroundParams {
                min_depth: -1.0,
                ..d
            },
        ),
        (
            "floor_margin",
            ForegroundParams {
                floor_margin: f32::NAN,
                ..d
            },
        ),
        (
            "continuity_min",
            ForegroundParams {
                continuity_min: -0.01,
                ..d
            },
        ),
        (
            "continuity_quadratic",
            ForegroundParams {
                continuity_quadratic: f32::INFINITY,
                ..d
            },
        ),
        (
            "min_component_area",
            ForegroundParams {
                min_component_area: -1.0,
                ..d
            },
        ),
        (
            "learn_frames",
            ForegroundParams {
                learn_frames: 0,
                ..d
            },
        ),
        (
            "learn_support",
            ForegroundParams {
                learn_support: 0,
                ..d
            },
        ),
        (
            "reveal_frames",
            ForegroundParams {
                reveal_frames: 0,
                ..d
            },
        ),
        (
            "update_rate",
            ForegroundParams {
                update_rate: 1.5,
                ..d
            },
        ),
        (
            "update_rate",
            ForegroundParams {
                update_rate: f32::NAN,
                ..d
            },
        ),
    ];
    // the setting each error variant names
    let setting = |e: ForegroundParamsError| match e {
        ForegroundParamsError::Negative { name, .. }
        | ForegroundParamsError::ZeroCount { name } => name,
        ForegroundParamsError::MaxDepth { .. } => "max_depth",
        ForegroundParamsError::MedianSize(_) => "median_size",
        ForegroundParamsError::RevealFrames(_) => "reveal_frames",
        ForegroundParamsError::UpdateRate(_) => "update_rate",
        _ => "a variant this test does not know",
    };
    for (name, p) in cases {
        match p.validate() {
            Err(Error::ForegroundParams(e)) => assert_eq!(setting(e), name),
            other => panic!("{name}: {other:?}"),
        }
        match p.check() {
            Err(e) => assert_eq!(setting(e), name),
            Ok(_) => panic!("{name}: passed the check"),
        }
        assert!(ForegroundExtractor::new(p, camera(), BackgroundModel::None).is_err());
    }
    let small = DepthImage::empty(W / 2, H);
    assert!(matches!(
        ForegroundExtractor::new(d, camera(), BackgroundModel::Image(small.clone())),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(ForegroundExtractor::new(
        d,
        camera(),
        BackgroundModel::Running(RunningBackground::empty(W, H + 1))
    )
    .is_err());
    let mut fx = ForegroundExtractor::new(d, camera(), BackgroundModel::None).unwrap();
    assert!(matches!(
        fx.extract(&small, None),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(RunningBackground::learn(&[], &camera(), &d).is_err());
    assert!(RunningBackground::learn(&[small], &camera(), &d).is_err());
    let mut bad_k = camera();
    bad_k.fy = 0.0;
    assert!(ForegroundExtractor::new(d, bad_k, BackgroundModel::None).is_err());
    assert!(RunningBackground::empty(2, 2).to_image(0.0).is_err());
}

#[test]
fn running_background_round_trips_through_an_image() {
    let frames = vec![render(Some(4.0), &[], None)];
    let bg = RunningBackground::learn(&frames, &camera(), &params()).unwrap();
    assert_eq!(bg.to_image(0.001).unwrap(), frames[0]);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn fast_median_filter_equals_the_reference(
        w in 1usize..24,
        h in 1usize..24,
        size in prop_oneof![Just(1usize), Just(3), Just(5)],
        density in 0.0f64..1.0,
        seed in any::<u64>(),
    ) {
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let mask: Vec<bool> = (0..w * h).map(|_| rng.random_bool(density)).collect();
        let mut out = vec![false; w * h];
        let mut scratch = Vec::new();
        median_filter(&mask, w, h, size, &mut out, &mut scratch);
        prop_assert_eq!(out, median_filter_reference(&mask, w, h, size));
    }
}

/// The shared data folder: `$POSTURE_DATA_DIR`, else `<workspace>/../shared/data`.
fn data_dir() -> PathBuf {
    std::env::var_os("POSTURE_DATA_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"))
}

/// Real Kinect v1 frames (UR Fall fall-01, 640x480): a background learned from
/// frames sampled over the recording, then a person-sized component in the
/// standing frames 20-80 (source numbering).
#[test]
fn real_kinect_frames_ur_fall() {
    let dir = data_dir().join("urfd").join("fall-01");
    if !dir.is_dir() {
        eprintln!(
            "NOTICE: {} not found; skipping the UR Fall foreground test",
            dir.display()
        );
        return;
    }
    let k = urfd_intrinsics();
    let raw = list_raw_frames(&dir).unwrap();
    let p = ForegroundParams::default();
    let sample: Vec<DepthImage> = raw
        .iter()
        .step_by(raw.len().div_ceil(p.learn_frames))
        .map(|f| read_depth_png(&f.path).unwrap())
        .collect();
    let bg = RunningBackground::learn(&sample, &k, &p).unwrap();
    let mut fx = ForegroundExtractor::new(p, k, BackgroundModel::Running(bg)).unwrap();
    for f in raw
        .iter()
        .filter(|f| (20..=80).contains(&f.number))
        .step_by(6)
    {
        let depth = read_depth_png(&f.path).unwrap();
        let fg = fx.extract(&depth, None).unwrap();
        // the vertical extent without the outermost 0.5 % of points at either
        // end (stray pixels at the hair and at the feet, where the floor may
        // join: no floor plane is given here)
        let mut ys: Vec<f32> = fg.points.iter().map(|q| q.y).collect();
        ys.sort_by(f32::total_cmp);
        let height = ys[ys.len() * 995 / 1000] - ys[ys.len() * 5 / 1000];
        let (mut lo, mut hi) = (Vec3::MAX, Vec3::MIN);
        for q in &fg.points {
            lo = lo.min(*q);
            hi = hi.max(*q);
        }
        let width = hi.x - lo.x;
        eprintln!(
            "frame {}: {} points, height {height:.2} m (full extent {:.2} m), width {width:.2} m, area {:.2} m2, \
             depth {:.2}-{:.2} m",
            f.number,
            fg.points.len(),
            height_extent(&fg),
            fg.area,
            lo.z,
            hi.z
        );
        assert!(
            (1.2..=2.0).contains(&height),
            "frame {}: height {height}",
            f.number
        );
        assert!(
            width > 0.2 && width < 1.2,
            "frame {}: width {width}",
            f.number
        );
        // the bulk of the points lies within a person's depth
        let mut zs: Vec<f32> = fg.points.iter().map(|q| q.z).collect();
        zs.sort_by(f32::total_cmp);
        let spread = zs[zs.len() * 95 / 100] - zs[zs.len() * 5 / 100];
        assert!(spread < 0.6, "frame {}: depth spread {spread}", f.number);
    }
}

#[test]
fn a_person_cut_by_the_image_border_is_reported() {
    let bg = render(Some(4.0), &[], None);
    let extract = |person: Block| {
        let frame = render(Some(4.0), &[person], None);
        let mut fx =
            ForegroundExtractor::new(params(), camera(), BackgroundModel::Image(bg.clone()))
                .unwrap();
        fx.extract(&frame, None).unwrap()
    };
    let whole = extract(Block::person(0.1, 2.5));
    assert!(!whole.is_empty());
    assert!(!whole.touches_border(W, 2), "wholly in view");
    // Half out of the right side of the picture (its edge at x = 1.975 m).
    let right = extract(Block::person(1.9, 2.5));
    assert!(!right.is_empty());
    assert!(right.touches_border(W, 2));
    // Half out of the left side.
    let left = extract(Block::person(-1.9, 2.5));
    assert!(!left.is_empty());
    assert!(left.touches_border(W, 2));
    // The top and bottom edges do not count: a head or feet cut off by a
    // close camera stay "in view".
    let near = extract(Block::person(0.0, 0.8));
    assert!(near.pixels.iter().any(|&(_, v)| v <= 2));
    assert!(!near.touches_border(W, 2));
    // (At 1.5 m the lowest rows of the picture see the legs, not the floor.)
    let feet_cut = extract(Block::person(0.1, 1.5));
    assert!(feet_cut.pixels.iter().any(|&(_, v)| v + 3 >= H));
    assert!(!feet_cut.touches_border(W, 2));
}
