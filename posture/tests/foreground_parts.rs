//! A person cut in two by a line of missing pixels stays whole; a far blob
//! stays out.

use posture::{BackgroundModel, DepthImage, ForegroundExtractor, ForegroundParams, Intrinsics};

fn scene(with_gap: bool) -> (Intrinsics, DepthImage, DepthImage) {
    let k = Intrinsics::centered(160, 120, 142.9);
    let wall = DepthImage::new(160, 120, vec![3000; 160 * 120]).unwrap();
    let mut img = wall.clone();
    let d = img.data_mut();
    for v in 20..100 {
        for u in 60..90 {
            d[v * 160 + u] = 2000; // the "person", 2 m away
        }
        if with_gap {
            d[v * 160 + 75] = 0; // a line of missing pixels down the middle
        }
    }
    // a small blob far to the side (about 1.2 m away from the person)
    for v in 50..56 {
        for u in 150..156 {
            d[v * 160 + u] = 2000;
        }
    }
    (k, wall, img)
}

#[test]
fn parts_split_by_missing_pixels_are_joined_and_far_blobs_are_not() {
    let (k, wall, img) = scene(true);
    let mut fg = ForegroundExtractor::new(
        ForegroundParams::default(),
        k,
        BackgroundModel::Image(wall.clone()),
    )
    .unwrap();
    let out = fg.extract(&img, None).unwrap();
    let left = out.pixels.iter().filter(|p| p.0 < 75).count();
    let right = out
        .pixels
        .iter()
        .filter(|p| (76..90).contains(&p.0))
        .count();
    let blob = out.pixels.iter().filter(|p| p.0 >= 150).count();
    assert!(left > 900 && right > 900, "left {left} right {right}");
    assert_eq!(blob, 0);
    // with joining off only one half survives
    let params = ForegroundParams {
        attach_distance: 0.0,
        ..ForegroundParams::default()
    };
    let mut fg = ForegroundExtractor::new(params, k, BackgroundModel::Image(wall)).unwrap();
    let out = fg.extract(&img, None).unwrap();
    let left = out.pixels.iter().filter(|p| p.0 < 75).count();
    let right = out
        .pixels
        .iter()
        .filter(|p| (76..90).contains(&p.0))
        .count();
    assert!(left == 0 || right == 0, "left {left} right {right}");
    // a negative distance is rejected
    let bad = ForegroundParams {
        attach_distance: -1.0,
        ..ForegroundParams::default()
    };
    assert!(bad.validate().is_err());
}
