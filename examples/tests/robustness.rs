//! The `posture` tool against the failures found at commit 54fe8f9 (issue
//! 20; the table is `docs/robustness.md`): each test runs the binary as a
//! user would and checks the exit code, the message and what is on disk.

mod common;

use std::ffi::OsStr;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

const BIN: &str = env!("CARGO_BIN_EXE_posture");

fn temp(name: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    let d = std::env::temp_dir().join(format!("posture-robust-{}-{name}-{n}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

fn posture<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn code(o: &Output) -> i32 {
    o.status.code().unwrap_or(-1)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    let text = String::from_utf8_lossy(&o.stdout);
    serde_json::from_str(text.trim()).unwrap_or_else(|e| panic!("{e}: {text:?}"))
}

/// A 24-frame sequence rendered once from the bundled clip at 160x120.
fn rendered() -> &'static Path {
    static SEQ: OnceLock<PathBuf> = OnceLock::new();
    SEQ.get_or_init(|| {
        let dir = temp("rendered").join("seq");
        let bvh = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/cmu_002_01.bvh");
        let opts = "--frames 24 --width 160 --height 120 --focal 142.855 --hold 4 --blend 4";
        let mut args = vec![bvh.as_os_str(), dir.as_os_str()];
        args.extend(opts.split(' ').map(OsStr::new));
        let o = posture_render(&args);
        assert_eq!(code(&o), 0, "render: {}", stderr(&o));
        dir
    })
}

/// A fresh copy of the rendered sequence.
fn sequence(name: &str) -> PathBuf {
    let dir = temp(name).join("seq");
    common::copy_dir(rendered(), &dir);
    dir
}

/// `posture <command> <input> --out <out> <fixed...> <extra...>`.
fn run_on(command: &str, input: &Path, out: &Path, fixed: &[&str], extra: &[&str]) -> Output {
    let mut args: Vec<&OsStr> = vec![
        OsStr::new(command),
        input.as_os_str(),
        OsStr::new("--out"),
        out.as_os_str(),
    ];
    args.extend(fixed.iter().chain(extra).map(OsStr::new));
    posture(&args)
}

fn track(seq: &Path, out: &Path, extra: &[&str]) -> Output {
    run_on("track", seq, out, &["-q"], extra)
}

fn no_partial_files(dir: &Path) {
    for e in fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.contains(".partial"), "left behind: {name}");
    }
}

// render's call site is `posture render <bvh> --out <dir>`
fn posture_render(args: &[&OsStr]) -> Output {
    let mut all = vec![OsStr::new("render")];
    all.extend_from_slice(&args[..1]);
    all.push(OsStr::new("--out"));
    all.extend_from_slice(&args[1..]);
    posture(&all)
}

#[test]
fn out_equal_to_the_sequence_keeps_its_ground_truth() {
    let seq = sequence("out-is-seq");
    let truth = fs::read(seq.join("joints.csv")).unwrap();
    let o = track(&seq, &seq, &[]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("ground truth"), "{}", stderr(&o));
    assert_eq!(fs::read(seq.join("joints.csv")).unwrap(), truth);
    // inside the sequence, or a folder holding another sequence: refused too
    for inside in ["depth/out", "depth/..", "new/../depth/x"] {
        let o = track(&seq, &seq.join(inside), &[]);
        assert_eq!(code(&o), 2, "{inside}: {}", stderr(&o));
    }
    let other = sequence("out-is-other-seq");
    let o = track(&seq, &other, &[]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("holds a sequence"), "{}", stderr(&o));
}

#[test]
fn an_out_that_cannot_be_written_is_found_before_any_frame() {
    let seq = sequence("out-file");
    let file = seq.parent().unwrap().join("a-file");
    fs::write(&file, "x").unwrap();
    let o = track(&seq, &file, &[]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("is a file"), "{}", stderr(&o));
    // a folder under a file cannot be made: an I/O failure, no JSON line
    let o = track(&seq, &file.join("sub"), &[]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(o.stdout.is_empty());
    assert_eq!(fs::read(&file).unwrap(), b"x");
}

#[test]
fn an_earlier_run_is_replaced_only_with_force_and_whole() {
    let seq = sequence("rerun");
    let out = seq.parent().unwrap().join("out");
    let first = track(&seq, &out, &[]);
    assert_eq!(code(&first), 0, "{}", stderr(&first));
    let joints = fs::read(out.join("joints.csv")).unwrap();
    fs::write(out.join("labels.csv"), "frame,label\n").unwrap();
    let o = track(&seq, &out, &["--seed", "7"]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    assert_eq!(fs::read(out.join("labels.csv")).unwrap(), b"frame,label\n");
    let o = track(&seq, &out, &["--force"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    // the same seed again: the same joints, and every file of the new run
    assert_eq!(fs::read(out.join("joints.csv")).unwrap(), joints);
    let labels = fs::read_to_string(out.join("labels.csv")).unwrap();
    assert_eq!(labels.lines().count(), 1 + 24);
    no_partial_files(&out);
}

#[test]
fn an_unreadable_frame_is_skipped_and_listed() {
    let seq = sequence("bad-frame");
    let bad = seq.join("depth/000012.png");
    let bytes = fs::read(&bad).unwrap();
    fs::write(&bad, &bytes[..bytes.len() / 3]).unwrap();
    let out = seq.parent().unwrap().join("out");
    let o = track(&seq, &out, &[]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(stderr(&o).contains("frame 12 skipped"), "{}", stderr(&o));
    assert!(stderr(&o).contains("000012.png"), "{}", stderr(&o));
    let line = json(&o);
    assert_eq!(line["skipped_frames"], serde_json::json!([12]));
    assert_eq!(line["interrupted"], serde_json::json!(false));
    let labels = fs::read_to_string(out.join("labels.csv")).unwrap();
    assert!(!labels.lines().any(|l| l.starts_with("12,")));
    assert!(labels.lines().any(|l| l.starts_with("13,")));
    assert_eq!(labels.lines().count(), 1 + 23);
    let joints = fs::read_to_string(out.join("joints.csv")).unwrap();
    assert!(!joints.lines().any(|l| l.starts_with("12,")));
    // frames.csv keeps a row for it, flagged, with no cost or confidence
    let frames = fs::read_to_string(out.join("frames.csv")).unwrap();
    let row12: Vec<&str> = frames.lines().filter(|l| l.starts_with("12,")).collect();
    assert_eq!(row12.len(), 1, "{frames}");
    assert!(row12[0].ends_with(",skipped,,"), "{}", row12[0]);
    let run: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["frames"]["skipped"], serde_json::json!(1), "{run}");
}

#[test]
fn a_sequence_without_a_readable_frame_is_an_error() {
    let seq = sequence("no-frame");
    for e in fs::read_dir(seq.join("depth")).unwrap() {
        fs::write(e.unwrap().path(), b"not a png").unwrap();
    }
    let out = seq.parent().unwrap().join("out");
    let o = track(&seq, &out, &[]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("none of the sequence's 24 frames"),
        "{}",
        stderr(&o)
    );
    assert!(!out.join("joints.csv").exists());
    no_partial_files(&out);
}

#[test]
fn sigint_writes_the_frames_done_and_says_so() {
    let seq = sequence("sigint");
    let out = seq.parent().unwrap().join("out");
    let child = Command::new(BIN)
        .args([OsStr::new("track"), seq.as_os_str(), OsStr::new("--out")])
        .arg(&out)
        .arg("-q")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // the handler is installed before the temporary files are made
    let t0 = std::time::Instant::now();
    let started = || {
        fs::read_dir(&out).is_ok_and(|mut d| {
            d.any(|e| e.is_ok_and(|e| e.file_name().to_string_lossy().contains(".partial")))
        })
    };
    while !started() && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let pid = child.id().to_string();
    let _ = Command::new("kill").args(["-INT", &pid]).status();
    let o = child.wait_with_output().unwrap();
    let line = json(&o);
    if code(&o) == 0 {
        // the run ended before the signal arrived: nothing to check
        eprintln!("the run ended before the signal arrived");
        assert_eq!(line["interrupted"], serde_json::json!(false));
        return;
    }
    assert_eq!(code(&o), 130, "{}", stderr(&o));
    assert_eq!(line["interrupted"], serde_json::json!(true));
    let done = line["frames_done"].as_u64().unwrap() as usize;
    assert!(done < 24, "{line}");
    let labels = fs::read_to_string(out.join("labels.csv")).unwrap();
    assert_eq!(labels.lines().count(), 1 + done);
    assert!(out.join("events.csv").exists() && out.join("joints.csv").exists());
    no_partial_files(&out);
}

#[cfg(unix)]
#[test]
fn a_path_that_is_not_utf8_is_a_path_like_any_other() {
    use std::os::unix::ffi::OsStrExt;
    let base = temp("non-utf8");
    let seq = base.join(OsStr::from_bytes(b"seq-\xff"));
    common::copy_dir(rendered(), &seq);
    let out = base.join(OsStr::from_bytes(b"out-\xfe"));
    let o = track(&seq, &out, &[]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(out.join("joints.csv").exists());
    // a missing one is an error naming it, not a panic
    let o = track(&base.join(OsStr::from_bytes(b"none-\xff")), &out, &[]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(stderr(&o).contains("none-"), "{}", stderr(&o));
}

#[test]
fn render_counts_are_bounded_before_anything_is_allocated() {
    let out = temp("render-counts").join("seq");
    let bvh = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/cmu_002_01.bvh");
    for (opt, v) in [
        ("--hold", "100000000"),
        ("--hold", "18446744073709551615"),
        ("--blend", "100000000"),
        ("--frames", "0"),
        ("--step", "0"),
    ] {
        let o = posture_render(&[
            bvh.as_os_str(),
            out.as_os_str(),
            OsStr::new(opt),
            OsStr::new(v),
        ]);
        assert_eq!(code(&o), 2, "{opt} {v}: {}", stderr(&o));
        assert!(stderr(&o).contains(opt), "{opt} {v}: {}", stderr(&o));
        assert!(!out.exists());
    }
}

#[test]
fn help_names_every_option_with_its_default_and_version_prints() {
    let o = posture(&["track", "--help"]);
    assert_eq!(code(&o), 0);
    let help = String::from_utf8_lossy(&o.stdout);
    for want in [
        "--out",
        "--seed",
        "--particles",
        "--iterations",
        "--starts",
        "--force",
        "[default: 12]",
        "Exit codes",
    ] {
        assert!(help.contains(want), "{want} missing from:\n{help}");
    }
    let o = posture(&["--version"]);
    assert_eq!(code(&o), 0);
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("posture "));
    // a usage error: exit 2 with clap's message on stderr
    let o = posture(&["track", "seq"]);
    assert_eq!(code(&o), 2);
    assert!(stderr(&o).contains("--out"));
}

fn raw_frames(name: &str, n: usize) -> PathBuf {
    let src = temp(name).join("raw");
    fs::create_dir_all(&src).unwrap();
    for i in 0..n {
        fs::copy(
            rendered().join(format!("depth/{i:06}.png")),
            src.join(format!("cam-d-{:03}.png", i + 2)),
        )
        .unwrap();
    }
    src
}

fn convert(src: &Path, out: &Path, extra: &[&str]) -> Output {
    run_on("convert", src, out, &["--fx", "142.855"], extra)
}

#[test]
fn convert_is_all_or_nothing_and_every_listed_option_works() {
    let src = raw_frames("convert", 6);
    let out = src.parent().unwrap().join("seq");
    // a bad frame in the middle: no sequence at all is left behind
    let bad = src.join("cam-d-005.png");
    let good = fs::read(&bad).unwrap();
    fs::write(&bad, &good[..40]).unwrap();
    let o = convert(&src, &out, &[]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(!out.exists(), "a partial sequence was left");
    no_partial_files(src.parent().unwrap());
    fs::write(&bad, &good).unwrap();
    // --out equal to its source, or inside it: refused, the source untouched
    let o = convert(&src, &src, &[]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    let o = convert(&src, &src.join("seq"), &[]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert_eq!(fs::read_dir(&src).unwrap().count(), 6);
    // --fps and --width/--height
    let o = convert(&src, &out, &["--width", "100"]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("--width 100"), "{}", stderr(&o));
    let o = convert(
        &src,
        &out,
        &["--fps", "25", "--width", "160", "--height", "120"],
    );
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let meta = posture::read_meta(&out.join("sequence.json")).unwrap();
    assert_eq!(meta.fps, Some(25.0));
    // an existing --out: the message speaks to a command-line user
    let o = convert(&src, &out, &[]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("--force") && !stderr(&o).contains("SequenceWriter"));
    let o = convert(&src, &out, &["--force", "--fps", "30"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(
        posture::read_meta(&out.join("sequence.json")).unwrap().fps,
        Some(30.0)
    );
    no_partial_files(src.parent().unwrap());
}
