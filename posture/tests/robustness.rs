//! The readers against the hostile inputs found at commit 54fe8f9 (issue
//! 20; the table is `docs/robustness.md`): each is refused or corrected
//! with a message naming the file and the field, before any large
//! allocation.

use std::fs;
use std::path::PathBuf;

use posture::{DepthImage, Error, Intrinsics, Sequence, SequenceMeta, SequenceWriter};

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("posture-robust-lib-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

/// A one-frame 8x6 sequence with the given meta.
fn small_sequence(name: &str, meta: &SequenceMeta) -> PathBuf {
    let dir = temp(name).join("seq");
    let k = Intrinsics::centered(8, 6, 7.0);
    let mut w = SequenceWriter::create(&dir, &k, meta).unwrap();
    w.write_frame(&DepthImage::new(8, 6, vec![1500; 48]).unwrap())
        .unwrap();
    w.finish(None, None).unwrap();
    dir
}

/// A PNG whose header claims `width` x `height` 16-bit grey pixels, with
/// next to no data after it.
fn huge_header_png(width: u32, height: u32) -> Vec<u8> {
    let mut buf = Vec::new();
    let mut enc = png::Encoder::new(&mut buf, width, height);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Sixteen);
    let w = enc.write_header().unwrap();
    drop(w);
    buf
}

#[test]
fn a_png_header_of_30000_squared_is_refused_before_decoding() {
    let dir = small_sequence("huge-png", &SequenceMeta::default());
    let frame = dir.join("depth/000000.png");
    fs::write(&frame, huge_header_png(30_000, 30_000)).unwrap();
    let seq = Sequence::open(&dir).unwrap();
    let t = std::time::Instant::now();
    match seq.read_frame(0) {
        Err(Error::FrameSize {
            width,
            height,
            expected_width,
            ..
        }) => assert_eq!((width, height, expected_width), (30_000, 30_000, 8)),
        other => panic!("expected a size error from the header, got {other:?}"),
    }
    // without intrinsics to compare with, the size itself is bounded
    let e = posture::read_depth_png(&frame).unwrap_err();
    assert!(e.to_string().contains("30000x30000"), "{e}");
    assert!(t.elapsed().as_secs_f64() < 1.0, "{:?}", t.elapsed());
}

#[test]
fn a_floor_written_pointing_down_is_turned_up_with_a_warning() {
    let up = [0.0, -1.0, 0.0, 1.0];
    let down = up.map(|c: f64| -c);
    let meta = |floor| SequenceMeta {
        floor: Some(floor),
        ..SequenceMeta::default()
    };
    let dir = small_sequence("floor-down", &meta(down));
    let seq = Sequence::open(&dir).unwrap();
    assert_eq!(seq.meta().floor, Some(up));
    assert_eq!(seq.warnings().len(), 1);
    assert!(
        seq.warnings()[0].contains("sequence.json"),
        "{:?}",
        seq.warnings()
    );
    // written the right way round: as it is, no warning
    let seq = Sequence::open(&small_sequence("floor-up", &meta(up))).unwrap();
    assert_eq!(seq.meta().floor, Some(up));
    assert!(seq.warnings().is_empty());
}

fn intrinsics_text(field: &str, value: &str) -> String {
    let mut v = serde_json::json!({
        "width": 320, "height": 240, "fx": 285.7, "fy": 285.7,
        "cx": 160.0, "cy": 120.0, "depth_scale": 0.001
    });
    v[field] = serde_json::from_str(value).unwrap();
    v.to_string()
}

#[test]
fn implausible_intrinsics_name_the_file_and_the_field() {
    let dir = temp("intrinsics");
    let path = dir.join("intrinsics.json");
    for (field, value) in [
        ("fx", "1e-300"),
        ("fy", "1e300"),
        ("cx", "1e12"),
        ("cy", "-1e9"),
        ("depth_scale", "1e10"),
        ("width", "4000000000"),
    ] {
        fs::write(&path, intrinsics_text(field, value)).unwrap();
        let e = posture::read_intrinsics(&path).unwrap_err().to_string();
        assert!(e.contains("intrinsics.json"), "{field}={value}: {e}");
        assert!(
            e.contains(field) || e.contains("pixels a side"),
            "{field}={value}: {e}"
        );
    }
}

#[test]
fn a_byte_order_mark_is_accepted_in_the_json_files_as_in_the_csvs() {
    let dir = temp("bom");
    let path = dir.join("intrinsics.json");
    fs::write(&path, format!("\u{feff}{}", intrinsics_text("fx", "285.7"))).unwrap();
    assert_eq!(posture::read_intrinsics(&path).unwrap().fx, 285.7);
    let meta = dir.join("sequence.json");
    fs::write(&meta, "\u{feff}{\"fps\": 30}").unwrap();
    assert_eq!(posture::read_meta(&meta).unwrap().fps, Some(30.0));
}

#[test]
fn an_fps_of_1e300_names_the_file_and_the_field() {
    let dir = temp("fps");
    let path = dir.join("sequence.json");
    for fps in ["1e300", "0.001", "-5"] {
        fs::write(&path, format!("{{\"fps\": {fps}}}")).unwrap();
        let e = posture::read_meta(&path).unwrap_err().to_string();
        assert!(
            e.contains("sequence.json") && e.contains("fps"),
            "{fps}: {e}"
        );
    }
}

#[test]
fn a_joints_coordinate_of_1e30_is_refused_with_its_line() {
    let dir = temp("joints-1e30");
    let path = dir.join("joints.csv");
    fs::write(&path, "frame,joint,x,y,z\n0,head,0,0,2\n0,neck,1e30,0,2\n").unwrap();
    match posture::read_joints_csv(&path) {
        Err(Error::Csv { line, reason, .. }) => {
            assert_eq!(line, 3);
            assert!(reason.contains("x"), "{reason}");
        }
        other => panic!("expected a CSV error, got {other:?}"),
    }
}
