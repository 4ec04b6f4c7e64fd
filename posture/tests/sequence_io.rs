//! The sequence folder format: round trips and every error path.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use glam::Vec3;
use posture::{
    convert_raw_frames, convert_raw_frames_with, list_raw_frames, read_depth_png, read_joints_csv,
    read_labels_csv, read_urfd_labels, write_depth_png, write_joints_csv, write_labels_csv,
    ConvertOptions, DepthImage, Error, Intrinsics, Joint, JointSet, Label, Sequence, SequenceMeta,
    SequenceWriter,
};
use proptest::prelude::*;

/// A fresh, empty folder under the system temp dir, unique per call.
fn temp_dir(name: &str) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let dir =
        std::env::temp_dir().join(format!("posture-seqio-{}-{}-{n}", std::process::id(), name));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn k(w: u32, h: u32) -> Intrinsics {
    Intrinsics::centered(w, h, 5.0)
}

fn image(w: u32, h: u32, seed: u16) -> DepthImage {
    let data = (0..w * h)
        .map(|i| (i as u16).wrapping_mul(977).wrapping_add(seed) % 9000)
        .collect();
    DepthImage::new(w, h, data).unwrap()
}

fn joints(frame: usize) -> JointSet {
    let mut s = JointSet::default();
    for (i, j) in Joint::ALL.iter().enumerate() {
        if !(i + frame).is_multiple_of(5) {
            s.set(
                *j,
                Vec3::new(0.1 * i as f32, -0.33 * frame as f32, 2.0 + 1e-3 * i as f32),
            );
        }
    }
    s
}

/// Writes a valid 3-frame 4x3 sequence with every optional file.
fn valid_sequence(name: &str) -> PathBuf {
    let dir = temp_dir(name);
    let meta = SequenceMeta {
        fps: Some(30.0),
        floor: Some([0.0, -1.0, 0.0, 1.2]),
        source: Some("test".into()),
    };
    let mut w = SequenceWriter::create(&dir, &k(4, 3), &meta).unwrap();
    for i in 0..3 {
        assert_eq!(w.write_frame(&image(4, 3, i)).unwrap(), usize::from(i));
    }
    w.write_background(&image(4, 3, 99)).unwrap();
    let j: Vec<_> = (0..3).map(|f| (f, joints(f))).collect();
    w.finish(Some(&j), Some(&[(0, Label::Standing), (2, Label::Lying)]))
        .unwrap();
    dir
}

/// Writes an arbitrary PNG (for the wrong-kind cases).
fn write_png(path: &Path, w: u32, h: u32, color: png::ColorType, depth: png::BitDepth) {
    let file = fs::File::create(path).unwrap();
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(color);
    enc.set_depth(depth);
    let channels = match color {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        png::ColorType::GrayscaleAlpha => 2,
        _ => 1,
    };
    if color == png::ColorType::Indexed {
        enc.set_palette(vec![0u8; 3 * 256]);
    }
    let bytes_per_sample = if depth == png::BitDepth::Sixteen {
        2
    } else {
        1
    };
    let mut wr = enc.write_header().unwrap();
    wr.write_image_data(&vec![7u8; (w * h) as usize * channels * bytes_per_sample])
        .unwrap();
    wr.finish().unwrap();
}

#[test]
fn round_trip_of_every_file() {
    let dir = valid_sequence("roundtrip");
    let seq = Sequence::open(&dir).unwrap();
    assert_eq!(seq.dir(), dir.as_path());
    assert_eq!(seq.frame_count(), 3);
    assert_eq!(*seq.intrinsics(), k(4, 3));
    assert_eq!(seq.meta().fps, Some(30.0));
    assert_eq!(seq.meta().floor, Some([0.0, -1.0, 0.0, 1.2]));
    assert_eq!(seq.meta().source.as_deref(), Some("test"));
    for i in 0..3 {
        assert_eq!(seq.read_frame(i).unwrap(), image(4, 3, i as u16));
    }
    assert_eq!(seq.background(), Some(&image(4, 3, 99)));
    let gt = seq.ground_truth().unwrap();
    assert_eq!(gt.len(), 3);
    for (f, set) in gt.iter().enumerate() {
        assert_eq!(*set, joints(f));
    }
    assert_eq!(
        seq.labels().unwrap(),
        &[Some(Label::Standing), None, Some(Label::Lying)]
    );
    // rows come out in Joint::ALL order within a frame
    let text = fs::read_to_string(dir.join("joints.csv")).unwrap();
    let names: Vec<&str> = text
        .lines()
        .skip(1)
        .filter(|l| l.starts_with("1,"))
        .map(|l| l.split(',').nth(1).unwrap())
        .collect();
    let expected: Vec<&str> = Joint::ALL
        .iter()
        .enumerate()
        .filter(|(i, _)| (i + 1) % 5 != 0)
        .map(|(_, j)| j.name())
        .collect();
    assert_eq!(names, expected);
    assert!(text.starts_with("frame,joint,x,y,z\n"));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn optional_files_may_be_missing() {
    let dir = temp_dir("minimal");
    let mut w = SequenceWriter::create(&dir, &k(2, 2), &SequenceMeta::default()).unwrap();
    w.write_frame(&image(2, 2, 0)).unwrap();
    drop(w);
    fs::remove_file(dir.join("sequence.json")).unwrap();
    // hidden and non-PNG files in depth/ are ignored
    fs::write(dir.join("depth/.DS_Store"), b"x").unwrap();
    fs::write(dir.join("depth/notes.txt"), b"x").unwrap();
    let seq = Sequence::open(&dir).unwrap();
    assert_eq!(seq.frame_count(), 1);
    assert!(seq.background().is_none() && seq.ground_truth().is_none() && seq.labels().is_none());
    assert_eq!(*seq.meta(), SequenceMeta::default());
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn standalone_csv_round_trip_and_order() {
    let dir = temp_dir("csv");
    let p = dir.join("j.csv");
    let rows = vec![(7, joints(7)), (2, joints(2))];
    write_joints_csv(&p, &rows).unwrap();
    let back = read_joints_csv(&p).unwrap();
    assert_eq!(back, vec![(2, joints(2)), (7, joints(7))]);
    let l = dir.join("l.csv");
    write_labels_csv(&l, &[(5, Label::Sitting), (1, Label::Other)]).unwrap();
    assert_eq!(
        read_labels_csv(&l).unwrap(),
        vec![(1, Label::Other), (5, Label::Sitting)]
    );
    // CRLF, BOM, spaces and blank lines are accepted
    fs::write(&l, "\u{feff}frame, label\r\n\r\n3 , bending\r\n").unwrap();
    assert_eq!(read_labels_csv(&l).unwrap(), vec![(3, Label::Bending)]);
    // writer rejects duplicates and non-finite values
    let dup = [(1, Label::Other), (1, Label::Lying)];
    assert!(matches!(
        write_labels_csv(&l, &dup),
        Err(Error::InvalidParameter { .. })
    ));
    let mut bad = JointSet::default();
    bad.set(Joint::Head, Vec3::new(f32::NAN, 0.0, 1.0));
    assert!(matches!(
        write_joints_csv(&p, &[(0, bad)]),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        write_joints_csv(&p, &[(0, joints(0)), (0, joints(1))]),
        Err(Error::InvalidParameter { .. })
    ));
    fs::remove_dir_all(&dir).unwrap();
}

// ---- PNG errors ----

#[test]
fn png_of_the_wrong_kind_is_a_typed_error_naming_the_file() {
    let dir = temp_dir("pngkind");
    let cases = [
        ("grey8.png", png::ColorType::Grayscale, png::BitDepth::Eight),
        ("rgb16.png", png::ColorType::Rgb, png::BitDepth::Sixteen),
        ("rgb8.png", png::ColorType::Rgb, png::BitDepth::Eight),
        ("palette.png", png::ColorType::Indexed, png::BitDepth::Eight),
        (
            "greyalpha16.png",
            png::ColorType::GrayscaleAlpha,
            png::BitDepth::Sixteen,
        ),
    ];
    for (name, color, depth) in cases {
        let p = dir.join(name);
        write_png(&p, 3, 2, color, depth);
        match read_depth_png(&p) {
            Err(e @ Error::Png { .. }) => {
                let Error::Png { path, reason } = &e else {
                    unreachable!()
                };
                assert_eq!(path, &p);
                assert!(reason.contains("16-bit greyscale"), "{reason}");
                assert!(e.to_string().contains(name), "{e}");
            }
            other => panic!("{name}: {other:?}"),
        }
    }
    // not a PNG at all, and a truncated one
    let p = dir.join("garbage.png");
    fs::write(&p, b"this is not a png").unwrap();
    assert!(matches!(read_depth_png(&p), Err(Error::Png { path, .. }) if path == p));
    let good = dir.join("good.png");
    write_depth_png(&good, &image(50, 40, 3)).unwrap();
    let bytes = fs::read(&good).unwrap();
    let cut = dir.join("cut.png");
    fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    assert!(matches!(read_depth_png(&cut), Err(Error::Png { path, .. }) if path == cut));
    let missing = dir.join("missing.png");
    assert!(matches!(read_depth_png(&missing), Err(Error::Io { path, .. }) if path == missing));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn frame_and_background_sizes_are_checked() {
    let dir = valid_sequence("sizes");
    write_depth_png(&dir.join("depth/000001.png"), &image(3, 4, 0)).unwrap();
    let seq = Sequence::open(&dir).unwrap();
    assert!(seq.read_frame(0).is_ok());
    match seq.read_frame(1) {
        Err(Error::FrameSize {
            path,
            width: 3,
            height: 4,
            expected_width: 4,
            expected_height: 3,
        }) => {
            assert!(path.ends_with("depth/000001.png"))
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        seq.read_frame(3),
        Err(Error::FrameIndex {
            index: 3,
            frame_count: 3
        })
    ));
    // a frame of the wrong kind
    write_png(
        &dir.join("depth/000002.png"),
        4,
        3,
        png::ColorType::Grayscale,
        png::BitDepth::Eight,
    );
    assert!(
        matches!(seq.read_frame(2), Err(Error::Png { path, .. }) if path.ends_with("000002.png"))
    );
    // background of the wrong size, then of the wrong kind
    write_depth_png(&dir.join("background.png"), &image(4, 4, 0)).unwrap();
    assert!(
        matches!(Sequence::open(&dir), Err(Error::FrameSize { path, .. }) if path.ends_with("background.png"))
    );
    write_png(
        &dir.join("background.png"),
        4,
        3,
        png::ColorType::Rgb,
        png::BitDepth::Eight,
    );
    assert!(
        matches!(Sequence::open(&dir), Err(Error::Png { path, .. }) if path.ends_with("background.png"))
    );
    fs::remove_dir_all(&dir).unwrap();
}

// ---- folder structure errors ----

#[test]
fn missing_folder_and_intrinsics() {
    let dir = temp_dir("nofolder");
    let gone = dir.join("does-not-exist");
    assert!(matches!(Sequence::open(&gone), Err(Error::Io { path, .. }) if path == gone));
    assert!(
        matches!(Sequence::open(&dir), Err(Error::Io { path, .. }) if path.ends_with("intrinsics.json"))
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_intrinsics_json() {
    let dir = valid_sequence("badk");
    let p = dir.join("intrinsics.json");
    for text in [
        "{ not json",
        r#"{"width": 4, "height": 3, "fx": 5, "fy": 5, "cx": 2}"#,
        r#"{"width": -4, "height": 3, "fx": 5, "fy": 5, "cx": 2, "cy": 1, "depth_scale": 0.001}"#,
        r#"{"width": "4", "height": 3, "fx": 5, "fy": 5, "cx": 2, "cy": 1, "depth_scale": 0.001}"#,
    ] {
        fs::write(&p, text).unwrap();
        match Sequence::open(&dir) {
            Err(Error::Json { path, reason }) => {
                assert_eq!(path, p);
                assert!(reason.contains("line"), "{reason}");
            }
            other => panic!("{text}: {other:?}"),
        }
    }
    for text in [
        r#"{"width": 4, "height": 3, "fx": 0, "fy": 5, "cx": 2, "cy": 1, "depth_scale": 0.001}"#,
        r#"{"width": 0, "height": 3, "fx": 5, "fy": 5, "cx": 2, "cy": 1, "depth_scale": 0.001}"#,
        r#"{"width": 4, "height": 3, "fx": 5, "fy": 5, "cx": 2, "cy": 1, "depth_scale": -1}"#,
    ] {
        fs::write(&p, text).unwrap();
        assert!(
            matches!(Sequence::open(&dir), Err(Error::Format { path, .. }) if path == p),
            "{text}"
        );
    }
    // extra fields are ignored
    fs::write(&p, r#"{"width": 4, "height": 3, "fx": 5, "fy": 5, "cx": 2, "cy": 1.5, "depth_scale": 0.001, "model": "x"}"#).unwrap();
    assert_eq!(Sequence::open(&dir).unwrap().intrinsics().cy, 1.5);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn frame_numbering_errors() {
    let dir = valid_sequence("numbering");
    let depth = dir.join("depth");
    // a gap
    fs::remove_file(depth.join("000001.png")).unwrap();
    match Sequence::open(&dir) {
        Err(Error::FrameNumbering { path, reason }) => {
            assert_eq!(path, depth);
            assert!(reason.contains("000001.png is missing"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    // not starting at 000000
    fs::remove_file(depth.join("000000.png")).unwrap();
    assert!(
        matches!(Sequence::open(&dir), Err(Error::FrameNumbering { reason, .. }) if reason.contains("000000.png"))
    );
    // empty
    fs::remove_file(depth.join("000002.png")).unwrap();
    assert!(matches!(
        Sequence::open(&dir),
        Err(Error::FrameNumbering { .. })
    ));
    // misnamed PNG frames are named in the error
    write_depth_png(&depth.join("000000.png"), &image(4, 3, 0)).unwrap();
    for bad in ["12.png", "0000001.png", "frame.PNG"] {
        let p = depth.join(bad);
        fs::write(&p, b"x").unwrap();
        assert!(
            matches!(Sequence::open(&dir), Err(Error::Format { path, .. }) if path == p),
            "{bad}"
        );
        fs::remove_file(&p).unwrap();
    }
    // no depth folder at all
    fs::remove_dir_all(&depth).unwrap();
    assert!(matches!(Sequence::open(&dir), Err(Error::Io { path, .. }) if path == depth));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_sequence_json() {
    let dir = valid_sequence("badmeta");
    let p = dir.join("sequence.json");
    fs::write(&p, r#"{"fps": 30.0,}"#).unwrap();
    assert!(matches!(Sequence::open(&dir), Err(Error::Json { path, .. }) if path == p));
    fs::write(&p, r#"{"fps": "fast"}"#).unwrap();
    assert!(matches!(Sequence::open(&dir), Err(Error::Json { path, .. }) if path == p));
    fs::write(&p, r#"{"floor": [0, 1, 0]}"#).unwrap();
    assert!(matches!(Sequence::open(&dir), Err(Error::Json { path, .. }) if path == p));
    fs::write(&p, r#"{"fps": -3}"#).unwrap();
    assert!(matches!(Sequence::open(&dir), Err(Error::Format { path, .. }) if path == p));
    fs::write(&p, r#"{"floor": [0, 0, 0, 1]}"#).unwrap();
    assert!(matches!(Sequence::open(&dir), Err(Error::Format { path, .. }) if path == p));
    // unknown fields ignored, nulls are missing values
    fs::write(
        &p,
        r#"{"fps": null, "camera": {"model": "kinect"}, "source": "s"}"#,
    )
    .unwrap();
    let seq = Sequence::open(&dir).unwrap();
    assert_eq!(seq.meta().fps, None);
    assert_eq!(seq.meta().source.as_deref(), Some("s"));
    fs::remove_dir_all(&dir).unwrap();
}

/// Writes `text` as the folder's `name` and expects a CSV error on `line`.
fn expect_csv_error(dir: &Path, name: &str, text: &str, line: usize, needle: &str) {
    let p = dir.join(name);
    fs::write(&p, text).unwrap();
    match Sequence::open(dir) {
        Err(e @ Error::Csv { .. }) => {
            let Error::Csv {
                path,
                line: got,
                reason,
            } = &e
            else {
                unreachable!()
            };
            assert_eq!(path, &p, "{text}");
            assert_eq!(*got, line, "{text}: {reason}");
            assert!(reason.contains(needle), "{text}: {reason}");
            assert!(e.to_string().contains(&format!("{name}:{line}:")), "{e}");
        }
        other => panic!("{text}: {other:?}"),
    }
}

#[test]
fn bad_joints_csv() {
    let dir = valid_sequence("badjoints");
    let h = "frame,joint,x,y,z\n";
    let j = "joints.csv";
    expect_csv_error(&dir, j, "frame,joint,x,y\n", 1, "bad header");
    expect_csv_error(&dir, j, "", 1, "header");
    expect_csv_error(
        &dir,
        j,
        &format!("{h}0,head,1,2,3\n0,left_hand,1,2\n"),
        3,
        "5 columns",
    );
    expect_csv_error(&dir, j, &format!("{h}0,head,1,2,3,4\n"), 2, "5 columns");
    expect_csv_error(&dir, j, &format!("{h}0,neck,1,2,3\n"), 2, "neck");
    expect_csv_error(&dir, j, &format!("{h}0,head,1,two,3\n"), 2, "not a number");
    expect_csv_error(&dir, j, &format!("{h}0,head,1,NaN,3\n"), 2, "not finite");
    expect_csv_error(&dir, j, &format!("{h}0,head,inf,2,3\n"), 2, "not finite");
    expect_csv_error(&dir, j, &format!("{h}0,head,1e39,2,3\n"), 2, "not finite");
    expect_csv_error(
        &dir,
        j,
        &format!("{h}-1,head,1,2,3\n"),
        2,
        "non-negative integer",
    );
    expect_csv_error(
        &dir,
        j,
        &format!("{h}0.5,head,1,2,3\n"),
        2,
        "non-negative integer",
    );
    expect_csv_error(
        &dir,
        j,
        &format!("{h}0,head,1,2,3\n\n3,head,1,2,3\n"),
        4,
        "beyond",
    );
    expect_csv_error(
        &dir,
        j,
        &format!("{h}0,head,1,2,3\n1,head,1,2,3\n0,head,4,5,6\n"),
        4,
        "line 2",
    );
    // not UTF-8 on line 3
    let p = dir.join(j);
    let mut bytes = format!("{h}0,head,1,2,3\n").into_bytes();
    bytes.extend_from_slice(b"1,head,\xff,2,3\n");
    fs::write(&p, bytes).unwrap();
    assert!(matches!(
        Sequence::open(&dir),
        Err(Error::Csv { line: 3, .. })
    ));
    // the standalone reader reports the same errors
    fs::write(&p, format!("{h}0,knee,1,2,3\n")).unwrap();
    assert!(matches!(
        read_joints_csv(&p),
        Err(Error::Csv { line: 2, .. })
    ));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_labels_csv() {
    let dir = valid_sequence("badlabels");
    let h = "frame,label\n";
    let l = "labels.csv";
    expect_csv_error(&dir, l, "frame,posture\n0,standing\n", 1, "bad header");
    expect_csv_error(&dir, l, &format!("{h}0,standing,x\n"), 2, "2 columns");
    expect_csv_error(&dir, l, &format!("{h}0,Standing\n"), 2, "unknown label");
    expect_csv_error(
        &dir,
        l,
        &format!("{h}0,standing\n1,sitting\n0,lying\n"),
        4,
        "duplicate",
    );
    expect_csv_error(
        &dir,
        l,
        &format!("{h}x,standing\n"),
        2,
        "non-negative integer",
    );
    expect_csv_error(&dir, l, &format!("{h}2,standing\n3,lying\n"), 3, "beyond");
    fs::remove_dir_all(&dir).unwrap();
}

// ---- writer ----

#[test]
fn writer_checks_its_input() {
    let dir = temp_dir("writer");
    let mut w = SequenceWriter::create(&dir, &k(4, 3), &SequenceMeta::default()).unwrap();
    assert!(matches!(
        w.write_frame(&image(3, 4, 0)),
        Err(Error::FrameSize { .. })
    ));
    assert!(matches!(
        w.write_background(&image(4, 4, 0)),
        Err(Error::FrameSize { .. })
    ));
    assert_eq!(w.frame_count(), 0);
    assert!(!dir.join("depth/000000.png").exists());
    w.write_frame(&image(4, 3, 0)).unwrap();
    let err = w.finish(Some(&[(1, joints(1))]), None);
    assert!(matches!(
        err,
        Err(Error::FrameIndex {
            index: 1,
            frame_count: 1
        })
    ));
    // a folder that holds a sequence is refused, replace() overwrites it
    assert!(matches!(
        SequenceWriter::create(&dir, &k(4, 3), &SequenceMeta::default()),
        Err(Error::Format { .. })
    ));
    fs::write(dir.join("keep.txt"), b"mine").unwrap();
    let mut w = SequenceWriter::replace(&dir, &k(2, 2), &SequenceMeta::default()).unwrap();
    w.write_frame(&image(2, 2, 1)).unwrap();
    w.finish(None, None).unwrap();
    let seq = Sequence::open(&dir).unwrap();
    assert_eq!((seq.frame_count(), seq.intrinsics().width), (1, 2));
    assert!(dir.join("keep.txt").exists());
    // no frame written
    let empty = temp_dir("writer-empty");
    let w = SequenceWriter::create(&empty, &k(2, 2), &SequenceMeta::default()).unwrap();
    assert!(matches!(
        w.finish(None, None),
        Err(Error::FrameNumbering { .. })
    ));
    // invalid intrinsics / meta are refused before anything is written
    let bad = temp_dir("writer-bad").join("sub");
    let mut kb = k(2, 2);
    kb.fx = f64::NAN;
    assert!(SequenceWriter::create(&bad, &kb, &SequenceMeta::default()).is_err());
    let m = SequenceMeta {
        fps: Some(0.0),
        ..Default::default()
    };
    assert!(SequenceWriter::create(&bad, &k(2, 2), &m).is_err());
    assert!(!bad.exists());
    for d in [dir, empty, bad.parent().unwrap().to_path_buf()] {
        fs::remove_dir_all(d).unwrap();
    }
}

// ---- raw frame conversion ----

#[test]
fn convert_raw_frames_renumbers_by_trailing_number() {
    let src = temp_dir("raw");
    for n in [10u16, 9, 11] {
        write_depth_png(&src.join(format!("cam0-d-{n:03}.png")), &image(4, 3, n)).unwrap();
    }
    fs::write(src.join("readme.txt"), b"ignored").unwrap();
    let listed = list_raw_frames(&src).unwrap();
    assert_eq!(
        listed.iter().map(|f| f.number).collect::<Vec<_>>(),
        vec![9, 10, 11]
    );
    let out = temp_dir("raw-out").join("seq");
    assert_eq!(convert_raw_frames(&src, &k(4, 3), &out).unwrap(), 3);
    let seq = Sequence::open(&out).unwrap();
    for i in 0..3 {
        assert_eq!(seq.read_frame(i).unwrap(), image(4, 3, 9 + i as u16));
    }
    assert!(seq
        .meta()
        .source
        .as_deref()
        .unwrap()
        .contains("cam0-d-009.png"));
    // with labels keyed by source number, replacing the first conversion
    let opts = ConvertOptions {
        labels: vec![
            (8, Label::Standing),
            (10, Label::Falling),
            (11, Label::Lying),
        ],
        replace: true,
        ..ConvertOptions::default()
    };
    let s = convert_raw_frames_with(&src, &k(4, 3), &out, &opts).unwrap();
    assert_eq!((s.frames, s.first_number, s.labels), (3, 9, 2));
    let seq = Sequence::open(&out).unwrap();
    assert_eq!(
        seq.labels().unwrap(),
        &[None, Some(Label::Falling), Some(Label::Lying)]
    );
    // wrong intrinsics size: the offending source file is named
    let out2 = temp_dir("raw-out2");
    assert!(matches!(
        convert_raw_frames(&src, &k(5, 3), &out2),
        Err(Error::FrameSize { path, .. }) if path.ends_with("cam0-d-009.png")
    ));
    fs::remove_dir_all(&out2).unwrap();
    fs::remove_dir_all(out.parent().unwrap()).unwrap();
    fs::remove_dir_all(&src).unwrap();
}

#[test]
fn convert_raw_frames_errors() {
    let src = temp_dir("rawbad");
    let out = temp_dir("rawbad-out");
    assert!(matches!(
        list_raw_frames(&src),
        Err(Error::FrameNumbering { .. })
    ));
    assert!(matches!(
        list_raw_frames(&src.join("none")),
        Err(Error::Io { .. })
    ));
    write_depth_png(&src.join("a-1.png"), &image(4, 3, 0)).unwrap();
    write_depth_png(&src.join("a-3.png"), &image(4, 3, 0)).unwrap();
    match convert_raw_frames(&src, &k(4, 3), &out) {
        Err(Error::FrameNumbering { reason, .. }) => assert!(reason.contains("source frame 2")),
        other => panic!("{other:?}"),
    }
    let opts = ConvertOptions {
        allow_gaps: true,
        ..ConvertOptions::default()
    };
    assert_eq!(
        convert_raw_frames_with(&src, &k(4, 3), &out, &opts)
            .unwrap()
            .frames,
        2
    );
    write_depth_png(&src.join("b-001.png"), &image(4, 3, 0)).unwrap();
    assert!(
        matches!(list_raw_frames(&src), Err(Error::Format { reason, .. }) if reason.contains("same frame number"))
    );
    fs::remove_file(src.join("b-001.png")).unwrap();
    let p = src.join("background.png");
    write_depth_png(&p, &image(4, 3, 0)).unwrap();
    assert!(matches!(list_raw_frames(&src), Err(Error::Format { path, .. }) if path == p));
    fs::remove_dir_all(&src).unwrap();
    fs::remove_dir_all(&out).unwrap();
}

#[test]
fn urfd_label_file() {
    let dir = temp_dir("urfd");
    let p = dir.join("labels.csv");
    fs::write(
        &p,
        "fall-01,2,-1,1,1,1,1,1,1,1,1\nfall-01,3,0,1,1,1,1,1,1,1,1\nfall-02,3,1,1,1,1,1,1,1,1,1\nfall-01,4,1,1,1,1,1,1,1,1,1\n",
    )
    .unwrap();
    assert_eq!(
        read_urfd_labels(&p, Some("fall-01"), None).unwrap(),
        vec![(3, Label::Falling), (4, Label::Lying)]
    );
    assert_eq!(
        read_urfd_labels(&p, Some("fall-01"), Some(Label::Standing)).unwrap()[0],
        (2, Label::Standing)
    );
    // all sequences at once: frame 3 twice
    assert!(matches!(
        read_urfd_labels(&p, None, None),
        Err(Error::Csv { line: 3, .. })
    ));
    fs::write(&p, "fall-01,2,5,1,1\n").unwrap();
    assert!(matches!(
        read_urfd_labels(&p, None, None),
        Err(Error::Csv { line: 1, .. })
    ));
    fs::write(&p, "fall-01,2\n").unwrap();
    assert!(matches!(
        read_urfd_labels(&p, None, None),
        Err(Error::Csv { line: 1, .. })
    ));
    fs::remove_dir_all(&dir).unwrap();
}

/// The shared data folder: `$POSTURE_DATA_DIR`, else `<workspace>/../shared/data`.
fn data_dir() -> PathBuf {
    std::env::var_os("POSTURE_DATA_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"))
}

#[test]
fn real_ur_fall_frames_and_labels() {
    let urfd = data_dir().join("urfd");
    let frames_dir = urfd.join("fall-01");
    if !frames_dir.is_dir() {
        eprintln!(
            "NOTICE: {} not found; skipping the UR Fall test",
            frames_dir.display()
        );
        return;
    }
    let listed = list_raw_frames(&frames_dir).unwrap();
    assert_eq!(listed.len(), 98);
    assert_eq!((listed[0].number, listed[97].number), (2, 99));
    let img = read_depth_png(&listed[40].path).unwrap();
    assert_eq!((img.width(), img.height()), (640, 480));
    let valid = img.data().iter().filter(|&&v| v > 0).count();
    assert!(valid > 640 * 480 / 2, "{valid} readings");
    let labels = read_urfd_labels(&urfd.join("fall-01-labels.csv"), Some("fall-01"), None).unwrap();
    let first_fall = labels.iter().find(|r| r.1 == Label::Falling).unwrap().0;
    assert_eq!(first_fall, 83);
    // convert a few frames (the whole folder is converted by the tool)
    let src = temp_dir("urfd-src");
    for f in &listed[79..84] {
        fs::copy(&f.path, src.join(f.path.file_name().unwrap())).unwrap();
    }
    let out = temp_dir("urfd-out");
    let opts = ConvertOptions {
        labels,
        replace: true,
        ..ConvertOptions::default()
    };
    let s = convert_raw_frames_with(&src, &posture::urfd_intrinsics(), &out, &opts).unwrap();
    assert_eq!((s.frames, s.first_number), (5, 81));
    let seq = Sequence::open(&out).unwrap();
    assert_eq!(
        seq.labels().unwrap(),
        &[
            None,
            None,
            Some(Label::Falling),
            Some(Label::Falling),
            Some(Label::Falling)
        ]
    );
    assert_eq!(
        seq.read_frame(0).unwrap(),
        read_depth_png(&listed[79].path).unwrap()
    );
    fs::remove_dir_all(&src).unwrap();
    fs::remove_dir_all(&out).unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn png_round_trip(w in 1u32..40, h in 1u32..30, seed in any::<u64>()) {
        let mut x = seed | 1;
        let data: Vec<u16> = (0..w * h).map(|_| {
            x ^= x << 13; x ^= x >> 7; x ^= x << 17;
            x as u16
        }).collect();
        let img = DepthImage::new(w, h, data).unwrap();
        let dir = temp_dir("prop-png");
        let p = dir.join("f.png");
        write_depth_png(&p, &img).unwrap();
        prop_assert_eq!(read_depth_png(&p).unwrap(), img);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn joints_csv_round_trip_is_exact(coords in proptest::collection::vec(-1e4f32..1e4, 48)) {
        let mut set = JointSet::default();
        for (i, j) in Joint::ALL.iter().enumerate() {
            set.set(*j, Vec3::new(coords[3 * i], coords[3 * i + 1], coords[3 * i + 2]));
        }
        let dir = temp_dir("prop-csv");
        let p = dir.join("j.csv");
        write_joints_csv(&p, &[(3, set)]).unwrap();
        prop_assert_eq!(read_joints_csv(&p).unwrap(), vec![(3, set)]);
        fs::remove_dir_all(&dir).unwrap();
    }
}

#[test]
fn real_ur_fall_sequence_converts_in_one_call() {
    let urfd = data_dir().join("urfd");
    if !urfd.join("fall-01").is_dir() {
        eprintln!(
            "NOTICE: {} not found; skipping the UR Fall conversion",
            urfd.display()
        );
        return;
    }
    let out = temp_dir("urfd-full");
    let labels = urfd.join("fall-01-labels.csv");
    let s = posture::convert_urfd_sequence(&urfd.join("fall-01"), Some(&labels), &out).unwrap();
    assert_eq!((s.frames, s.first_number), (98, 2));
    let seq = Sequence::open(&out).unwrap();
    assert_eq!(seq.frame_count(), 98);
    assert_eq!(seq.meta().fps, Some(30.0));
    // serde_json parses floats to within one ulp (no `float_roundtrip`)
    let (got, want) = (seq.intrinsics(), posture::urfd_intrinsics());
    assert_eq!(
        (got.width, got.height, got.fx, got.cx),
        (want.width, want.height, want.fx, want.cx)
    );
    assert!((got.depth_scale / want.depth_scale - 1.0).abs() < 1e-12);
    // the fall starts at source frame 83, i.e. frame 81 here
    let l = seq.labels().unwrap();
    assert_eq!(
        (l[80], l[81], l[97]),
        (None, Some(Label::Falling), Some(Label::Falling))
    );
    fs::remove_dir_all(&out).unwrap();
}
