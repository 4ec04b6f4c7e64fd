//! The real UR Fall recording fall-01 (Kwolek & Kepski 2014) through the
//! whole pipeline: converted with [`posture::convert_urfd_sequence`], tracked
//! by [`posture::run::track_sequence`] with the default settings (learned
//! background, RANSAC floor, GNG-U2, PSO tracker, posture rules, fall
//! detector). Read from the shared data folder at test time, never committed.
//!
//! Frame numbers: the dataset's frames are `fall-01-cam0-d-002.png` to
//! `-099.png`; the converted sequence numbers them from `000000`, so dataset
//! frame `n` is sequence frame `n - 2` ([`posture::ConvertSummary::first_number`]
//! gives the 2). Every frame named in the assertions below is in the
//! dataset's numbering: the person stands and walks in frames 20-80, starts
//! to fall at 83 (the dataset's labels) and lands at about 113, after the
//! last frame shipped (099), so the event comes from the end of the stream
//! or from the body vanishing mid-fall.

use std::path::{Path, PathBuf};

use posture::run::{track_sequence, RunParams};
use posture::{convert_urfd_sequence, Sequence};

/// The shared data folder: `$POSTURE_DATA_DIR`, else `<workspace>/../shared/data`.
fn data_dir() -> PathBuf {
    std::env::var_os("POSTURE_DATA_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"))
}

#[test]
fn ur_fall_01_through_the_whole_pipeline() {
    let data = data_dir().join("urfd");
    let frames_dir = data.join("fall-01");
    if !frames_dir.is_dir() {
        eprintln!(
            "NOTICE: {} not found (set POSTURE_DATA_DIR); skipping the UR Fall pipeline test",
            frames_dir.display()
        );
        return;
    }
    let labels = data.join("fall-01-labels.csv");
    let out = std::env::temp_dir().join(format!("posture-urfd-pipeline-{}", std::process::id()));
    let summary =
        convert_urfd_sequence(&frames_dir, labels.is_file().then_some(&*labels), &out).unwrap();
    assert_eq!(summary.frames, 98, "fall-01 has frames 002..099");
    // dataset frame `n` is sequence frame `n - first`
    let first = summary.first_number as usize;
    assert_eq!(first, 2);
    let seq = Sequence::open(&out).unwrap();
    let t = std::time::Instant::now();
    let tracked = track_sequence(&seq, &RunParams::default(), |_, _| {}).unwrap();
    let secs = t.elapsed().as_secs_f64();
    std::fs::remove_dir_all(&out).ok();

    let floor = tracked.floor.expect("a floor estimated from the frames");
    eprintln!(
        "floor {:?}; {} frames in {secs:.1} s, {} tracked",
        floor.coefficients(),
        tracked.frames.len(),
        tracked.tracked_frames()
    );
    for (i, (f, l)) in tracked.frames.iter().zip(&tracked.labels).enumerate() {
        let head = f
            .skeleton
            .as_ref()
            .map(|s| floor.height(s.get(posture::Joint::Head)));
        eprintln!(
            "dataset frame {:3}: {:?} {l:?} fg {} head {head:?} cost {:.3}",
            i + first,
            f.status,
            f.foreground_points,
            f.fitness
        );
    }
    // dataset numbering from here on
    let falls: Vec<(usize, usize)> = tracked
        .falls
        .iter()
        .map(|e| (e.onset_frame + first, e.confirm_frame + first))
        .collect();
    eprintln!(
        "falls (onset, confirm), dataset numbering: {falls:?}; {:?}",
        tracked.falls
    );
    assert!(
        falls
            .iter()
            .all(|&(onset, confirm)| onset >= 80 && confirm >= 80),
        "no alarm before frame 80: {falls:?}"
    );
    assert!(
        falls.iter().any(|&(onset, _)| (80..=100).contains(&onset)),
        "a fall with onset in 80..=100: {falls:?}"
    );
    let standing = 20..=80;
    let tracked_standing = standing
        .clone()
        .filter(|&n| tracked.frames[n - first].status.is_tracked())
        .count();
    let share = tracked_standing as f64 / standing.clone().count() as f64;
    eprintln!(
        "tracked in dataset frames 20-80: {tracked_standing} ({:.0} %)",
        100.0 * share
    );
    assert!(
        share >= 0.8,
        "tracked in {:.0} % of frames 20-80",
        100.0 * share
    );
}
