//! Helpers of the tool's integration tests: temporary folders, running the
//! binary, a small rendered sequence.
#![allow(dead_code)]

use std::ffi::OsStr;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

pub const BIN: &str = env!("CARGO_BIN_EXE_posture");

/// A fresh temporary folder.
pub fn temp(name: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    let d = std::env::temp_dir().join(format!("posture-out-{}-{name}-{n}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

/// Runs the tool.
pub fn posture<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

/// Runs the tool and asserts that it succeeded.
pub fn ok<S: AsRef<OsStr>>(args: &[S]) -> Output {
    let o = posture(args);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// The JSON lines on stdout.
pub fn json_lines(o: &Output) -> Vec<serde_json::Value> {
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l:?}")))
        .collect()
}

/// Renders `frames` frames of the bundled walk at 160x120 into `dir`,
/// starting at BVH frame `start`.
pub fn render(dir: &Path, frames: usize, start: usize) {
    let bvh = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/cmu_002_01.bvh");
    let f = frames.to_string();
    let s = start.to_string();
    let mut args: Vec<&OsStr> = vec![
        OsStr::new("render"),
        bvh.as_os_str(),
        OsStr::new("--out"),
        dir.as_os_str(),
    ];
    let opts = [
        "--frames", &f, "--start", &s, "--width", "160", "--height", "120", "--focal", "142.855",
        "--hold", "4", "--blend", "4",
    ];
    args.extend(opts.iter().map(OsStr::new));
    ok(&args);
}

/// Every file below `dir`, relative, sorted, with its bytes.
pub fn tree(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push((
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    fs::read(&p).unwrap(),
                ));
            }
        }
    }
    out.sort();
    out
}

/// Copies a folder tree.
pub fn copy_dir(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let dest = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &dest);
        } else {
            fs::copy(e.path(), dest).unwrap();
        }
    }
}
