//! Opening a sequence folder: [`Sequence`].

use std::fs;
use std::path::{Path, PathBuf};

use super::csv::{csv_error, joint_rows, label_rows};
use super::meta::{read_intrinsics, read_meta, SequenceMeta};
use super::png_io::read_depth_png_sized;
use crate::{DepthImage, Error, Intrinsics, JointSet, Label};

/// File names of the format.
pub(crate) const INTRINSICS: &str = "intrinsics.json";
pub(crate) const DEPTH_DIR: &str = "depth";
pub(crate) const BACKGROUND: &str = "background.png";
pub(crate) const JOINTS: &str = "joints.csv";
pub(crate) const LABELS: &str = "labels.csv";
pub(crate) const META: &str = "sequence.json";

/// The file name of frame `i`: six digits and `.png`.
#[must_use]
pub fn frame_file_name(i: usize) -> String {
    format!("{i:06}.png")
}

/// The frame number of a file name `NNNNNN.png` (exactly six ASCII digits).
pub(crate) fn parse_frame_name(name: &str) -> Option<usize> {
    let stem = name.strip_suffix(".png")?;
    (stem.len() == 6 && stem.bytes().all(|b| b.is_ascii_digit())).then(|| stem.parse().ok())?
}

/// Lists `depth/`: returns the number of frames after checking that they run
/// from `000000` without gaps.
///
/// Entries whose name ends in `.png` (any case) must be named `NNNNNN.png`;
/// any other such file (`12.png`, `0000001.png`, `frame.PNG`) is an
/// [`Error::Format`] naming it, because it is most likely a misnamed frame.
/// Hidden files (names starting with `.`), sub-folders and files that are not
/// PNGs are ignored, so that a `depth/.DS_Store` or a `depth/README` does not
/// make a recording unreadable.
pub(crate) fn count_frames(depth_dir: &Path) -> Result<usize, Error> {
    let entries = fs::read_dir(depth_dir).map_err(|e| Error::io(depth_dir, e))?;
    let mut numbers = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| Error::io(depth_dir, e))?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else {
            continue;
        };
        if name.starts_with('.') || !name.to_ascii_lowercase().ends_with(".png") {
            continue;
        }
        if entry.file_type().map(|t| t.is_dir()).unwrap_or(false) {
            continue;
        }
        match parse_frame_name(name) {
            Some(n) => numbers.push(n),
            None => {
                return Err(Error::Format {
                    path: entry.path(),
                    reason: "a PNG in depth/ must be named NNNNNN.png (six digits)".into(),
                })
            }
        }
    }
    if numbers.is_empty() {
        return Err(Error::FrameNumbering {
            path: depth_dir.to_path_buf(),
            reason: "the folder holds no frame (000000.png is required)".into(),
        });
    }
    numbers.sort_unstable();
    if let Some((expected, got)) = numbers
        .iter()
        .enumerate()
        .find(|&(i, &n)| i != n)
        .map(|(i, &n)| (i, n))
    {
        return Err(Error::FrameNumbering {
            path: depth_dir.to_path_buf(),
            reason: format!(
                "{} is missing (next present: {})",
                frame_file_name(expected),
                frame_file_name(got)
            ),
        });
    }
    Ok(numbers.len())
}

/// An opened sequence folder (see `docs/sequence-format.md`).
///
/// [`Sequence::open`] reads and checks everything but the frames:
/// `intrinsics.json` (required, validated), the list of `depth/NNNNNN.png`
/// (at least one, from `000000`, no gaps), and when present `background.png`
/// (16-bit, the intrinsics' size), `joints.csv`, `labels.csv` (every frame
/// number below the frame count, no duplicates) and `sequence.json`.
/// Frames are read on demand with [`Sequence::read_frame`].
///
/// Decisions where the format leaves room:
/// - in `depth/`, a PNG not named `NNNNNN.png` is an [`Error::Format`] naming
///   it (a misnamed frame would otherwise be skipped silently); hidden files,
///   sub-folders and non-PNG files are ignored;
/// - a CSV row for a frame number at or past the frame count is an
///   [`Error::Csv`] naming the line, as is a duplicate (frame, joint) row of
///   `joints.csv` or a duplicate frame of `labels.csv`;
/// - `sequence.json` fields may be missing or `null`; unknown fields are
///   ignored; `fps` must be in [`FPS_RANGE`](crate::FPS_RANGE) and
///   `floor` have a non-zero normal; a floor whose normal points down is
///   turned up, with a [`Sequence::warnings`] line;
/// - `intrinsics.json` must be plausible
///   ([`Intrinsics::check_plausible`]); a UTF-8 byte-order mark is
///   accepted in it as in the CSV files.
#[derive(Debug, Clone)]
pub struct Sequence {
    dir: PathBuf,
    intrinsics: Intrinsics,
    frame_count: usize,
    meta: SequenceMeta,
    background: Option<DepthImage>,
    ground_truth: Option<Vec<JointSet>>,
    labels: Option<Vec<Option<Label>>>,
    warnings: Vec<String>,
}

/// Reads a PNG and checks its size against the intrinsics (from the header,
/// before decoding).
pub(crate) fn read_sized(path: &Path, k: &Intrinsics) -> Result<DepthImage, Error> {
    read_depth_png_sized(path, Some((k.width, k.height)))
}

fn beyond(path: &Path, line: usize, frame: usize, count: usize) -> Error {
    csv_error(
        path,
        line,
        format!(
            "frame {frame} is beyond the sequence's {count} frames (0..={})",
            count - 1
        ),
    )
}

impl Sequence {
    /// Opens and checks a sequence folder (frames are read later).
    pub fn open(dir: &Path) -> Result<Sequence, Error> {
        if !dir.is_dir() {
            return Err(Error::io(
                dir,
                std::io::Error::new(std::io::ErrorKind::NotFound, "not a folder"),
            ));
        }
        let intrinsics = read_intrinsics(&dir.join(INTRINSICS))?;
        let frame_count = count_frames(&dir.join(DEPTH_DIR))?;
        let meta_path = dir.join(META);
        let mut meta = if meta_path.exists() {
            read_meta(&meta_path)?
        } else {
            SequenceMeta::default()
        };
        let mut warnings = Vec::new();
        if meta.orient_floor_up() {
            warnings.push(format!(
                "{}: the floor's normal points down (away from the camera); \
                 taken as the same plane with its normal pointing up",
                meta_path.display()
            ));
        }
        let bg_path = dir.join(BACKGROUND);
        let background = if bg_path.exists() {
            Some(read_sized(&bg_path, &intrinsics)?)
        } else {
            None
        };

        let joints_path = dir.join(JOINTS);
        let ground_truth = if joints_path.exists() {
            let mut gt = vec![JointSet::default(); frame_count];
            for r in joint_rows(&joints_path)? {
                let slot = gt
                    .get_mut(r.frame)
                    .ok_or_else(|| beyond(&joints_path, r.line, r.frame, frame_count))?;
                slot.set(r.joint, r.position);
            }
            Some(gt)
        } else {
            None
        };

        let labels_path = dir.join(LABELS);
        let labels = if labels_path.exists() {
            let mut out = vec![None; frame_count];
            for r in label_rows(&labels_path)? {
                let slot = out
                    .get_mut(r.frame)
                    .ok_or_else(|| beyond(&labels_path, r.line, r.frame, frame_count))?;
                *slot = Some(r.label);
            }
            Some(out)
        } else {
            None
        };

        Ok(Sequence {
            dir: dir.to_path_buf(),
            intrinsics,
            frame_count,
            meta,
            background,
            ground_truth,
            labels,
            warnings,
        })
    }

    /// What [`Sequence::open`] corrected and a user should hear about, one
    /// sentence each naming the file (for now: a floor written with its
    /// normal pointing down, which is turned up).
    #[must_use]
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The folder.
    #[must_use]
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The camera intrinsics (validated).
    #[must_use]
    pub fn intrinsics(&self) -> &Intrinsics {
        &self.intrinsics
    }

    /// The number of frames (at least 1).
    #[must_use]
    pub fn frame_count(&self) -> usize {
        self.frame_count
    }

    /// The contents of `sequence.json` (all `None` when it is absent).
    #[must_use]
    pub fn meta(&self) -> &SequenceMeta {
        &self.meta
    }

    /// `background.png`, when present.
    #[must_use]
    pub fn background(&self) -> Option<&DepthImage> {
        self.background.as_ref()
    }

    /// The path of frame `i` (whether or not `i` is in range).
    #[must_use]
    pub fn frame_path(&self, i: usize) -> PathBuf {
        self.dir.join(DEPTH_DIR).join(frame_file_name(i))
    }

    /// Reads frame `i`, checking that it is a 16-bit greyscale PNG of the
    /// intrinsics' size.
    pub fn read_frame(&self, i: usize) -> Result<DepthImage, Error> {
        if i >= self.frame_count {
            return Err(Error::FrameIndex {
                index: i,
                frame_count: self.frame_count,
            });
        }
        read_sized(&self.frame_path(i), &self.intrinsics)
    }

    /// Ground truth from `joints.csv`, indexed by frame (`frame_count`
    /// entries; a frame without rows has no joints).
    #[must_use]
    pub fn ground_truth(&self) -> Option<&[JointSet]> {
        self.ground_truth.as_deref()
    }

    /// Labels from `labels.csv`, indexed by frame (`frame_count` entries;
    /// `None` for an unlabelled frame).
    #[must_use]
    pub fn labels(&self) -> Option<&[Option<Label>]> {
        self.labels.as_deref()
    }
}
