//! Writing a sequence folder: [`SequenceWriter`].

use std::fs;
use std::path::{Path, PathBuf};

use super::csv::{write_joints_csv, write_labels_csv};
use super::meta::{write_intrinsics, write_meta, SequenceMeta};
use super::png_io::write_depth_png;
use super::reader::{
    frame_file_name, parse_frame_name, BACKGROUND, DEPTH_DIR, INTRINSICS, JOINTS, LABELS, META,
};
use crate::{DepthImage, Error, Intrinsics, JointSet, Label};

/// Writes a sequence folder frame by frame.
///
/// [`SequenceWriter::create`] refuses a folder that already holds a sequence
/// (an `intrinsics.json` or a frame in `depth/`), so that a recording is never
/// mixed with stale frames of another; [`SequenceWriter::replace`] deletes the
/// format's files of an old sequence first (and nothing else).
/// Frames are numbered from `000000` in the order they are written. A folder
/// whose writer is dropped without [`SequenceWriter::finish`] is still a valid
/// sequence, without `joints.csv` and `labels.csv`.
#[derive(Debug)]
pub struct SequenceWriter {
    dir: PathBuf,
    intrinsics: Intrinsics,
    frames: usize,
}

fn check_size(path: &Path, k: &Intrinsics, img: &DepthImage) -> Result<(), Error> {
    if img.width() != k.width || img.height() != k.height {
        return Err(Error::FrameSize {
            path: path.to_path_buf(),
            width: img.width(),
            height: img.height(),
            expected_width: k.width,
            expected_height: k.height,
        });
    }
    Ok(())
}

/// Whether `dir` holds a sequence: an `intrinsics.json` or a frame in `depth/`.
fn holds_sequence(dir: &Path) -> Result<bool, Error> {
    if dir.join(INTRINSICS).exists() {
        return Ok(true);
    }
    Ok(!frame_files(&dir.join(DEPTH_DIR))?.is_empty())
}

/// The `NNNNNN.png` files of a depth folder (none when it does not exist).
fn frame_files(depth: &Path) -> Result<Vec<PathBuf>, Error> {
    if !depth.is_dir() {
        return Ok(Vec::new());
    }
    let mut out = Vec::new();
    for entry in fs::read_dir(depth).map_err(|e| Error::io(depth, e))? {
        let entry = entry.map_err(|e| Error::io(depth, e))?;
        if entry
            .file_name()
            .to_str()
            .and_then(parse_frame_name)
            .is_some()
        {
            out.push(entry.path());
        }
    }
    Ok(out)
}

fn remove(path: &Path) -> Result<(), Error> {
    match fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(Error::io(path, e)),
        _ => Ok(()),
    }
}

impl SequenceWriter {
    /// Creates `dir` and `dir/depth/` (with parents) and writes
    /// `intrinsics.json` and `sequence.json`. A folder that already holds a
    /// sequence is an [`Error::Format`]; invalid intrinsics or meta are
    /// rejected before anything is written.
    pub fn create(dir: &Path, intrinsics: &Intrinsics, meta: &SequenceMeta) -> Result<Self, Error> {
        intrinsics.validate()?;
        meta.validate()?;
        if holds_sequence(dir)? {
            return Err(Error::Format {
                path: dir.to_path_buf(),
                reason: "the folder already holds a sequence (use SequenceWriter::replace to \
                         overwrite it, or choose another folder)"
                    .into(),
            });
        }
        Self::start(dir, intrinsics, meta)
    }

    /// Like [`SequenceWriter::create`], but first deletes an old sequence in
    /// `dir`: its `depth/NNNNNN.png` frames, `intrinsics.json`,
    /// `background.png`, `joints.csv`, `labels.csv` and `sequence.json`.
    /// Other files are left alone.
    pub fn replace(
        dir: &Path,
        intrinsics: &Intrinsics,
        meta: &SequenceMeta,
    ) -> Result<Self, Error> {
        intrinsics.validate()?;
        meta.validate()?;
        for f in frame_files(&dir.join(DEPTH_DIR))? {
            remove(&f)?;
        }
        for name in [INTRINSICS, BACKGROUND, JOINTS, LABELS, META] {
            remove(&dir.join(name))?;
        }
        Self::start(dir, intrinsics, meta)
    }

    fn start(dir: &Path, intrinsics: &Intrinsics, meta: &SequenceMeta) -> Result<Self, Error> {
        let depth = dir.join(DEPTH_DIR);
        fs::create_dir_all(&depth).map_err(|e| Error::io(&depth, e))?;
        write_intrinsics(&dir.join(INTRINSICS), intrinsics)?;
        write_meta(&dir.join(META), meta)?;
        Ok(SequenceWriter {
            dir: dir.to_path_buf(),
            intrinsics: *intrinsics,
            frames: 0,
        })
    }

    /// The folder being written.
    #[must_use]
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The number of frames written so far.
    #[must_use]
    pub fn frame_count(&self) -> usize {
        self.frames
    }

    /// Writes the next frame and returns its number. An image whose size is
    /// not the intrinsics' is an [`Error::FrameSize`] (nothing is written).
    pub fn write_frame(&mut self, img: &DepthImage) -> Result<usize, Error> {
        let path = self.dir.join(DEPTH_DIR).join(frame_file_name(self.frames));
        check_size(&path, &self.intrinsics, img)?;
        write_depth_png(&path, img)?;
        self.frames += 1;
        Ok(self.frames - 1)
    }

    /// Writes `background.png` (the scene without the person; size checked).
    pub fn write_background(&mut self, img: &DepthImage) -> Result<(), Error> {
        let path = self.dir.join(BACKGROUND);
        check_size(&path, &self.intrinsics, img)?;
        write_depth_png(&path, img)
    }

    /// Writes `joints.csv` and `labels.csv` when given. A sequence without
    /// frames is an [`Error::FrameNumbering`]; a row for a frame that was not
    /// written is an [`Error::FrameIndex`]; a frame given twice is an
    /// [`Error::InvalidParameter`].
    pub fn finish(
        self,
        joints: Option<&[(usize, JointSet)]>,
        labels: Option<&[(usize, Label)]>,
    ) -> Result<(), Error> {
        if self.frames == 0 {
            return Err(Error::FrameNumbering {
                path: self.dir.join(DEPTH_DIR),
                reason: "no frame was written".into(),
            });
        }
        let frames = joints
            .into_iter()
            .flat_map(|r| r.iter().map(|x| x.0))
            .chain(labels.into_iter().flat_map(|r| r.iter().map(|x| x.0)));
        for f in frames {
            if f >= self.frames {
                return Err(Error::FrameIndex {
                    index: f,
                    frame_count: self.frames,
                });
            }
        }
        if let Some(rows) = joints {
            write_joints_csv(&self.dir.join(JOINTS), rows)?;
        }
        if let Some(rows) = labels {
            write_labels_csv(&self.dir.join(LABELS), rows)?;
        }
        Ok(())
    }
}
