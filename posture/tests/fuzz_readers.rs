//! Every file reader of the sequence format fed arbitrary and mutated bytes
//! (proptest): each returns `Ok` or a typed error naming the file, and
//! never panics. About 3,000 cases in all, a few seconds; the long run is
//! `benches/scripts/soak.sh` and `PROPTEST_CASES=100000 cargo test --test
//! fuzz_readers`.

use std::fs;
use std::path::{Path, PathBuf};

use posture::{DepthImage, Error};
use proptest::prelude::*;

fn temp_file(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("posture-fuzz-{}", std::process::id()));
    fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// An error that names the file it is about (all the file readers' errors
/// do: the path, or for CSVs the path and the line).
fn names_file(e: &Error, path: &Path) -> bool {
    let shown = path.display().to_string();
    e.to_string().contains(&shown)
}

/// A valid file's bytes with some bytes changed, inserted or removed.
fn mutated(valid: Vec<u8>) -> impl Strategy<Value = Vec<u8>> {
    let n = valid.len();
    prop::collection::vec((0..n.max(1), any::<u8>(), 0u8..3), 1..8).prop_map(move |edits| {
        let mut b = valid.clone();
        for (at, byte, kind) in edits {
            let at = at.min(b.len());
            match kind {
                0 if at < b.len() => b[at] = byte,
                1 => b.insert(at, byte),
                _ if at < b.len() => {
                    b.remove(at);
                }
                _ => b.push(byte),
            }
        }
        b
    })
}

/// Text made of the pieces the CSV and JSON readers look for.
fn tokens() -> impl Strategy<Value = Vec<u8>> {
    let piece = prop::sample::select(vec![
        "frame",
        "joint",
        "x",
        "y",
        "z",
        "label",
        ",",
        "\n",
        "\r\n",
        " ",
        "0",
        "1",
        "-1",
        "99999999999999999999",
        "1e30",
        "NaN",
        "inf",
        "-0.5",
        "head",
        "neck",
        "standing",
        "lying",
        "\u{feff}",
        "{",
        "}",
        "\"fps\"",
        ":",
        "null",
        "[",
        "]",
        "\u{0}",
        "é",
    ]);
    prop::collection::vec(piece, 0..60).prop_map(|v| v.concat().into_bytes())
}

fn bytes_or_mutation(valid: &'static str) -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        prop::collection::vec(any::<u8>(), 0..400),
        tokens(),
        mutated(valid.as_bytes().to_vec()),
    ]
}

const JOINTS: &str =
    "frame,joint,x,y,z\n0,head,0.1,-0.5,2.5\n0,neck,0,-0.3,2.5\n1,head,0.1,-0.5,2.4\n";
const LABELS: &str = "frame,label\n0,standing\n1,lying\n";
const INTRINSICS: &str = r#"{"width": 320, "height": 240, "fx": 285.7, "fy": 285.7, "cx": 160, "cy": 120, "depth_scale": 0.001}"#;
const META: &str = r#"{"fps": 30, "floor": [0, -1, 0, 1], "source": "test"}"#;
const URFD: &str = "fall-01,1,-1,0.1\nfall-01,2,0,0.2\nfall-01,3,1,0.3\n";

/// Writes `bytes` as the file `name` and reads it back with `read`: `Ok`
/// or an error naming the file.
fn fuzz<T>(
    name: &str,
    bytes: &[u8],
    read: impl Fn(&Path) -> Result<T, Error>,
) -> Result<(), TestCaseError> {
    let path = temp_file(name);
    fs::write(&path, bytes).unwrap();
    if let Err(e) = read(&path) {
        prop_assert!(names_file(&e, &path), "{e}");
    }
    Ok(())
}

fn valid_png() -> Vec<u8> {
    let path = temp_file("valid.png");
    let img = DepthImage::new(16, 12, (0..192).map(|i| (i * 37) as u16).collect()).unwrap();
    posture::write_depth_png(&path, &img).unwrap();
    fs::read(path).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 500, ..ProptestConfig::default() })]

    #[test]
    fn joints_csv_never_panics(bytes in bytes_or_mutation(JOINTS)) {
        fuzz("joints.csv", &bytes, posture::read_joints_csv)?;
    }

    #[test]
    fn labels_csv_never_panics(bytes in bytes_or_mutation(LABELS)) {
        fuzz("labels.csv", &bytes, posture::read_labels_csv)?;
    }

    #[test]
    fn intrinsics_json_never_panics(bytes in bytes_or_mutation(INTRINSICS)) {
        fuzz("intrinsics.json", &bytes, posture::read_intrinsics)?;
    }

    #[test]
    fn sequence_json_never_panics(bytes in bytes_or_mutation(META)) {
        fuzz("sequence.json", &bytes, posture::read_meta)?;
    }

    #[test]
    fn urfd_labels_never_panic(bytes in bytes_or_mutation(URFD)) {
        fuzz("urfd.csv", &bytes, |p| posture::read_urfd_labels(p, Some("fall-01"), None))?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 250, ..ProptestConfig::default() })]

    #[test]
    fn png_frames_never_panic(bytes in prop_oneof![
        prop::collection::vec(any::<u8>(), 0..300),
        mutated(valid_png()),
    ]) {
        fuzz("frame.png", &bytes, posture::read_depth_png)?;
        fuzz("frame.png", &bytes, |p| {
            let img = posture::read_depth_png_sized(p, Some((16, 12)))?;
            assert_eq!((img.width(), img.height()), (16, 12));
            Ok(img)
        })?;
    }
}
