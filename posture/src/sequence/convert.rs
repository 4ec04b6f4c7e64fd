//! Converting a folder of raw depth frames (as saved by OpenNI, RealSense or
//! Kinect tools, or as shipped by datasets such as UR Fall) into a sequence
//! folder, and reading UR Fall's per-frame labels.
//! See [`convert_raw_frames_with`] for how to run such a folder.

use std::collections::HashMap;
use std::fs;
use std::path::{Path, PathBuf};

use super::csv::{csv_error, parse_frame, read_text, rows};
use super::meta::SequenceMeta;
use super::reader::{frame_file_name, read_sized};
use super::writer::SequenceWriter;
use crate::{Error, Intrinsics, Label};

/// One raw frame file and the number at the end of its name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RawFrame {
    /// The trailing number of the file name (`fall-01-cam0-d-002.png` -> 2).
    pub number: u64,
    /// The file.
    pub path: PathBuf,
}

/// Options of [`convert_raw_frames_with`].
#[derive(Debug, Clone, Default)]
pub struct ConvertOptions {
    /// Written as `sequence.json`; when `source` is `None` it is set to a
    /// note naming the source folder and the first file.
    pub meta: SequenceMeta,
    /// Labels keyed by SOURCE frame number (as [`read_urfd_labels`] returns
    /// them); labels of numbers without a file are dropped.
    pub labels: Vec<(u64, Label)>,
    /// Accept gaps in the source numbering (frames are then renumbered
    /// densely, so time steps are no longer uniform). Default: a gap is an
    /// [`Error::FrameNumbering`].
    pub allow_gaps: bool,
    /// Replace a sequence already in the output folder
    /// ([`SequenceWriter::replace`]) instead of failing.
    pub replace: bool,
}

/// What [`convert_raw_frames_with`] wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ConvertSummary {
    /// Number of frames written.
    pub frames: usize,
    /// The source number of frame `000000`: source number `n` became frame
    /// `n - first_number` (when there are no gaps).
    pub first_number: u64,
    /// Number of labels written to `labels.csv` (0: no file written).
    pub labels: usize,
}

/// The trailing number of a file stem: `fall-01-cam0-d-002` -> 2.
fn trailing_number(stem: &str) -> Option<u64> {
    let digits = stem.bytes().rev().take_while(u8::is_ascii_digit).count();
    stem[stem.len() - digits..].parse().ok()
}

/// Lists the PNG files of `src_dir` (extension `.png` in any case; hidden
/// files, folders and other files are ignored) sorted by the number that ends
/// their name. A PNG whose name does not end in a number, or two files with
/// the same number, are an [`Error::Format`] naming them; a folder without
/// PNGs is an [`Error::FrameNumbering`].
pub fn list_raw_frames(src_dir: &Path) -> Result<Vec<RawFrame>, Error> {
    let mut out = Vec::new();
    for entry in fs::read_dir(src_dir).map_err(|e| Error::io(src_dir, e))? {
        let entry = entry.map_err(|e| Error::io(src_dir, e))?;
        let path = entry.path();
        let Some(name) = entry.file_name().to_str().map(str::to_owned) else {
            continue;
        };
        let lower = name.to_ascii_lowercase();
        if name.starts_with('.') || !lower.ends_with(".png") || path.is_dir() {
            continue;
        }
        let stem = &name[..name.len() - 4];
        let number = trailing_number(stem).ok_or_else(|| Error::Format {
            path: path.clone(),
            reason: "a raw frame's name must end in its frame number (e.g. frame-002.png)".into(),
        })?;
        out.push(RawFrame { number, path });
    }
    if out.is_empty() {
        return Err(Error::FrameNumbering {
            path: src_dir.to_path_buf(),
            reason: "the folder holds no PNG frame".into(),
        });
    }
    out.sort_by(|a, b| a.number.cmp(&b.number).then_with(|| a.path.cmp(&b.path)));
    if let Some(w) = out.windows(2).find(|w| w[0].number == w[1].number) {
        return Err(Error::Format {
            path: w[1].path.clone(),
            reason: format!(
                "has the same frame number {} as {}",
                w[1].number,
                w[0].path.display()
            ),
        });
    }
    Ok(out)
}

/// Converts a folder of 16-bit PNG depth frames named with a trailing number
/// into a sequence folder `out_dir` with the given intrinsics (default
/// [`ConvertOptions`]: no labels, gaps are an error, an existing sequence in
/// `out_dir` is an error). Returns the number of frames.
pub fn convert_raw_frames(
    src_dir: &Path,
    intrinsics: &Intrinsics,
    out_dir: &Path,
) -> Result<usize, Error> {
    convert_raw_frames_with(src_dir, intrinsics, out_dir, &ConvertOptions::default())
        .map(|s| s.frames)
}

/// [`convert_raw_frames`] with options: metadata, labels keyed by source
/// frame number, gap and overwrite policy. Every frame is decoded (so a
/// non-16-bit file or one of the wrong size is an error naming it) and
/// re-encoded as `depth/NNNNNN.png`, numbered from `000000` in source order.
///
/// How to run such a folder with `posture track`: convert it once,
/// ```no_run
/// # use std::path::Path;
/// # fn main() -> Result<(), posture::Error> {
/// use posture::{convert_raw_frames_with, read_urfd_labels, urfd_intrinsics, ConvertOptions};
/// let labels = read_urfd_labels(Path::new("urfd/fall-01-labels.csv"), Some("fall-01"), None)?;
/// let meta = posture::SequenceMeta { fps: Some(30.0), ..Default::default() };
/// let opts = ConvertOptions { meta, labels, ..ConvertOptions::default() };
/// let summary = convert_raw_frames_with(
///     Path::new("urfd/fall-01"), &urfd_intrinsics(), Path::new("fall-01-seq"), &opts)?;
/// // frame 000000 of fall-01-seq is source frame `summary.first_number` (2 for UR Fall)
/// # Ok(()) }
/// ```
/// then `posture track fall-01-seq --out out/`. [`convert_urfd_sequence`]
/// does all of this in one call.
pub fn convert_raw_frames_with(
    src_dir: &Path,
    intrinsics: &Intrinsics,
    out_dir: &Path,
    opts: &ConvertOptions,
) -> Result<ConvertSummary, Error> {
    intrinsics.validate()?;
    let frames = list_raw_frames(src_dir)?;
    if !opts.allow_gaps {
        if let Some(w) = frames
            .windows(2)
            .find(|w| w[0].number.checked_add(1) != Some(w[1].number))
        {
            return Err(Error::FrameNumbering {
                path: src_dir.to_path_buf(),
                reason: format!(
                    "source frame {} is missing (after {}, before {})",
                    w[0].number.saturating_add(1),
                    w[0].path.display(),
                    w[1].path.display()
                ),
            });
        }
    }
    let first = &frames[0];
    let mut meta = opts.meta.clone();
    if meta.source.is_none() {
        let name = first
            .path
            .file_name()
            .map(|n| n.to_string_lossy())
            .unwrap_or_default();
        meta.source = Some(format!(
            "converted from {}: frame {} is {name} (source frame {})",
            src_dir.display(),
            frame_file_name(0),
            first.number
        ));
    }
    let mut writer = if opts.replace {
        SequenceWriter::replace(out_dir, intrinsics, &meta)?
    } else {
        SequenceWriter::create(out_dir, intrinsics, &meta)?
    };
    for f in &frames {
        let img = read_sized(&f.path, intrinsics)?;
        writer.write_frame(&img)?;
    }
    let mut labels: Vec<(usize, Label)> = opts
        .labels
        .iter()
        .filter_map(|&(n, l)| {
            frames
                .binary_search_by_key(&n, |f| f.number)
                .ok()
                .map(|i| (i, l))
        })
        .collect();
    labels.sort_by_key(|r| r.0);
    labels.dedup_by_key(|r| r.0);
    let n_labels = labels.len();
    writer.finish(None, (!labels.is_empty()).then_some(&labels[..]))?;
    Ok(ConvertSummary {
        frames: frames.len(),
        first_number: first.number,
        labels: n_labels,
    })
}

/// Nominal intrinsics of UR Fall's camera 0 (Kinect v1, 640x480): fx = fy =
/// 575.8, cx = 319.5, cy = 239.5 (the usual Kinect v1 values; the dataset
/// ships none) and depth_scale = 6 m / 65535 (the dataset's page: depth in
/// mm = 6000 * P / 65535 for the fall sequences of camera 0).
#[must_use]
pub fn urfd_intrinsics() -> Intrinsics {
    Intrinsics {
        width: 640,
        height: 480,
        fx: 575.8,
        fy: 575.8,
        cx: 319.5,
        cy: 239.5,
        depth_scale: 6.0 / 65535.0,
    }
}

/// Converts one UR Fall sequence folder (for example `urfd/fall-01`, frames
/// `fall-01-cam0-d-NNN.png`) into a sequence folder, replacing one already
/// there: [`urfd_intrinsics`], 30 fps, and when `labels_csv` is given its
/// `falling` and `lying` labels (rows of the sequence named like the folder;
/// "not lying" frames stay unlabelled). UR Fall: Kwolek & Kepski 2014,
/// "Human fall detection on embedded platform using depth maps and wireless
/// accelerometer", Computer Methods and Programs in Biomedicine 117(3).
pub fn convert_urfd_sequence(
    frames_dir: &Path,
    labels_csv: Option<&Path>,
    out_dir: &Path,
) -> Result<ConvertSummary, Error> {
    let name = frames_dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned());
    let labels = match labels_csv {
        Some(csv) => read_urfd_labels(csv, name.as_deref(), None)?,
        None => Vec::new(),
    };
    let meta = SequenceMeta {
        fps: Some(30.0),
        floor: None,
        source: Some(format!(
            "UR Fall Detection dataset (Kwolek & Kepski 2014), {}: frame 000000 is the \
             sequence's first file; nominal Kinect v1 intrinsics",
            frames_dir.display()
        )),
    };
    let opts = ConvertOptions {
        meta,
        labels,
        allow_gaps: false,
        replace: true,
    };
    convert_raw_frames_with(frames_dir, &urfd_intrinsics(), out_dir, &opts)
}

/// Reads UR Fall's per-frame label file (no header; columns `sequence,
/// frame, label, ...`; the dataset's feature columns after the label are
/// ignored): label `-1` (not lying) becomes `not_lying` (or no label when
/// `None`: it covers standing, walking, sitting...), `0` becomes
/// [`Label::Falling`] and `1` [`Label::Lying`]. Only rows of `sequence` are
/// kept when it is given. Returns `(source frame number, label)` sorted by
/// frame; a bad row, an unknown label code or a frame listed twice is an
/// [`Error::Csv`] naming the line.
pub fn read_urfd_labels(
    csv: &Path,
    sequence: Option<&str>,
    not_lying: Option<Label>,
) -> Result<Vec<(u64, Label)>, Error> {
    let text = read_text(csv)?;
    let mut out: Vec<(u64, Label)> = Vec::new();
    let mut seen: HashMap<u64, usize> = HashMap::new();
    for row in rows(csv, &text, None, 3..=usize::MAX)? {
        let (line, f) = (row.line, &row.fields);
        if sequence.is_some_and(|s| s != f[0]) {
            continue;
        }
        let frame = parse_frame(csv, line, f[1])? as u64;
        let label = match f[2] {
            "-1" => not_lying,
            "0" => Some(Label::Falling),
            "1" => Some(Label::Lying),
            other => {
                return Err(csv_error(
                    csv,
                    line,
                    format!("label {other:?} is not -1, 0 or 1"),
                ))
            }
        };
        if let Some(first) = seen.insert(frame, line) {
            return Err(csv_error(
                csv,
                line,
                format!("frame {frame} listed twice (first on line {first})"),
            ));
        }
        if let Some(l) = label {
            out.push((frame, l));
        }
    }
    out.sort_by_key(|r| r.0);
    Ok(out)
}
