//! Several sequences in one `posture track` (issue 21, item 5): run in
//! parallel, each bit-identical to a run of it alone, into
//! DIR/<folder name>/, with a line each and a total.

mod common;

use std::fs;

use common::{json_lines, ok, posture, render, temp, tree};

#[test]
fn a_batch_run_is_bit_identical_to_single_runs() {
    let base = temp("batch");
    let (a, b, c) = (
        base.join("walk_a"),
        base.join("walk_b"),
        base.join("walk_c"),
    );
    render(&a, 14, 0);
    render(&b, 14, 30);
    render(&c, 14, 60);
    let single = base.join("single");
    for s in [&a, &b, &c] {
        let out = single.join(s.file_name().unwrap());
        let o = ok(&[
            "track",
            s.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--overlay",
            "-q",
        ]);
        assert_eq!(json_lines(&o).len(), 1);
    }
    let batch = base.join("batch");
    let o = ok(&[
        "track",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        c.to_str().unwrap(),
        "--out",
        batch.to_str().unwrap(),
        "--overlay",
        "-q",
    ]);
    let lines = json_lines(&o);
    assert_eq!(lines.len(), 4, "a line per sequence and a total");
    let mut named: Vec<&str> = lines[..3]
        .iter()
        .map(|l| l["sequence"].as_str().unwrap())
        .collect();
    named.sort_unstable();
    assert_eq!(named, ["walk_a", "walk_b", "walk_c"]);
    assert_eq!(lines[3]["total"]["sequences"], 3);
    assert_eq!(lines[3]["total"]["frames"], 42);
    // every file, every byte, the overlay pictures included
    let (s, t) = (tree(&single), tree(&batch));
    assert_eq!(s.len(), t.len());
    assert!(s.len() >= 3 * (5 + 14));
    for ((ps, bs), (pt, bt)) in s.iter().zip(&t) {
        assert_eq!(ps, pt);
        assert!(bs == bt, "{} differs", ps.display());
    }
    fs::remove_dir_all(&base).unwrap();
}

#[test]
fn a_batch_is_checked_whole_before_any_work() {
    let base = temp("batch-check");
    let a = base.join("x").join("seq");
    render(&a, 6, 0);
    let b = base.join("y").join("seq");
    fs::create_dir_all(b.parent().unwrap()).unwrap();
    common::copy_dir(&a, &b);
    let out = base.join("out");
    // two folders named seq would share out/seq
    let o = posture(&[
        "track",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("same folder name"));
    assert!(!out.join("seq").exists());
    // a missing second sequence: nothing of the first is written
    let o = posture(&[
        "track",
        a.to_str().unwrap(),
        base.join("missing").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert_ne!(o.status.code(), Some(0));
    assert!(!out.join("seq").join("joints.csv").exists());
    // evaluate: a line each with scores, and the mean in the total
    let c = base.join("z");
    common::copy_dir(&a, &c);
    let o = ok(&["evaluate", a.to_str().unwrap(), c.to_str().unwrap(), "-q"]);
    let lines = json_lines(&o);
    assert_eq!(lines.len(), 3);
    assert!(lines[0]["mpjpe_cm"].is_number());
    assert_eq!(
        lines[0]["mpjpe_cm"], lines[1]["mpjpe_cm"],
        "the same frames, the same scores"
    );
    assert_eq!(lines[2]["total"]["mpjpe_cm_mean"], lines[0]["mpjpe_cm"]);
    // frame times as `track` gives them: the median and the 95th percentile
    for l in &lines[..2] {
        let median = l["ms_per_frame_median"].as_f64().expect("median");
        let p95 = l["ms_per_frame_p95"].as_f64().expect("p95");
        assert!(median > 0.0 && p95 >= median, "{l}");
    }
    fs::remove_dir_all(&base).unwrap();
}
