//! The `--out` folder of `track` and `evaluate`: checked before any work,
//! written as frames finish under temporary names, and made whole at the
//! end by renaming (also when the run is interrupted).

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Component, Path, PathBuf};

use glam::Vec3;
use posture::{FallEvent, Label};

use super::outputs::{
    push_frame_row, push_tracked_joint_rows, FrameStatus, FRAMES_HEADER, TRACKED_JOINTS_HEADER,
};
use super::CliError;
use crate::draw::Canvas;

/// The files a run writes into `--out`: the four written row by row, then
/// those written whole at the end (`run.json` always, `motion.bvh` with
/// `--bvh`).
pub const OUTPUT_FILES: [&str; 6] = [
    "joints.csv",
    "labels.csv",
    "events.csv",
    "frames.csv",
    "run.json",
    "motion.bvh",
];

/// The folder of `--overlay`'s pictures.
pub const OVERLAY_DIR: &str = "overlay";

/// The header of `events.csv`.
const EVENTS_HEADER: &str = "frame,event,onset_frame";

/// `p` made absolute with its existing part resolved (symbolic links,
/// `..`), the part that does not exist yet appended as written.
fn resolve(p: &Path) -> Result<PathBuf, CliError> {
    let abs = std::path::absolute(p).map_err(|e| CliError::io(p, e))?;
    let comps: Vec<Component> = abs.components().collect();
    let mut k = comps.len();
    while k > 0 && !comps[..k].iter().collect::<PathBuf>().exists() {
        k -= 1;
    }
    let prefix: PathBuf = comps[..k].iter().collect();
    let mut out = prefix.canonicalize().unwrap_or(prefix);
    for c in &comps[k..] {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    Ok(out)
}

/// Checks `--out` before any work, and creates it: it must not be a file,
/// must be writable, must be neither the input sequence `input` nor inside
/// it, and must not hold a sequence (`intrinsics.json` or `depth/`: its
/// `joints.csv` is ground truth). Outputs of an earlier run in it are
/// refused unless `force`. A refusal is a [`CliError::Usage`]; a folder
/// that cannot be made or written is a [`CliError::Io`].
pub fn check_out_dir(out: &Path, input: &Path, force: bool) -> Result<(), CliError> {
    let shown = out.display();
    if out.exists() && !out.is_dir() {
        return Err(CliError::Usage(format!(
            "--out {shown}: is a file, not a folder"
        )));
    }
    let (o, i) = (resolve(out)?, resolve(input)?);
    if o == i {
        return Err(CliError::Usage(format!(
            "--out {shown}: is the input sequence {}; its joints.csv is ground truth (choose another folder)",
            input.display()
        )));
    }
    if o.starts_with(&i) {
        return Err(CliError::Usage(format!(
            "--out {shown}: is inside the input sequence {} (choose a folder outside it)",
            input.display()
        )));
    }
    if out.join("intrinsics.json").exists() || out.join("depth").is_dir() {
        return Err(CliError::Usage(format!(
            "--out {shown}: holds a sequence (intrinsics.json or depth/), whose joints.csv is \
             ground truth (choose another folder)"
        )));
    }
    let earlier: Vec<&str> = OUTPUT_FILES
        .iter()
        .copied()
        .chain([OVERLAY_DIR])
        .filter(|f| out.join(f).exists())
        .collect();
    if !earlier.is_empty() && !force {
        return Err(CliError::Usage(format!(
            "--out {shown}: holds the outputs of an earlier run ({}); give --force to replace \
             them (all together, once the new ones are complete) or choose another folder",
            earlier.join(", ")
        )));
    }
    fs::create_dir_all(out).map_err(|e| CliError::io(out, e))?;
    let probe = out.join(format!(".posture-write-test-{}", std::process::id()));
    File::create(&probe).map_err(|e| CliError::io(&probe, e))?;
    fs::remove_file(&probe).map_err(|e| CliError::io(&probe, e))?;
    Ok(())
}

/// One output file being written under a temporary name.
#[derive(Debug)]
struct Staged {
    tmp: PathBuf,
    dest: PathBuf,
    file: BufWriter<File>,
}

/// The temporary name of output `name` in `dir`.
fn staged_name(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!(".{name}.partial-{}", std::process::id()))
}

impl Staged {
    fn create(dir: &Path, name: &str, header: &str) -> Result<Self, CliError> {
        let tmp = staged_name(dir, name);
        let f = File::create(&tmp).map_err(|e| CliError::io(&tmp, e))?;
        let mut s = Staged {
            tmp,
            dest: dir.join(name),
            file: BufWriter::new(f),
        };
        s.write(header)?;
        Ok(s)
    }

    fn write(&mut self, text: &str) -> Result<(), CliError> {
        self.file
            .write_all(text.as_bytes())
            .map_err(|e| CliError::io(&self.tmp, e))
    }

    fn flush(&mut self) -> Result<(), CliError> {
        self.file.flush().map_err(|e| CliError::io(&self.tmp, e))
    }

    fn sync(&mut self) -> Result<(), CliError> {
        self.flush()?;
        self.file
            .get_ref()
            .sync_all()
            .map_err(|e| CliError::io(&self.tmp, e))
    }
}

/// What the files hold of one frame.
#[derive(Debug, Clone, Copy)]
pub struct FrameRecord<'a> {
    /// The frame number.
    pub index: usize,
    /// Its time, seconds from the first frame.
    pub time: f64,
    /// What the tracker made of it.
    pub status: FrameStatus,
    /// The fit's cost (`None` or infinite: no fit).
    pub cost: Option<f32>,
    /// The joints written (smoothed when asked), camera frame.
    pub joints: Option<&'a [Vec3; 16]>,
    /// Each joint's confidence.
    pub confidence: &'a [f32; 16],
    /// The posture label (`None`: a skipped frame).
    pub label: Option<Label>,
}

/// The outputs of a run: `joints.csv`, `labels.csv`, `events.csv` and
/// `frames.csv` written row by row as frames finish, the overlay pictures
/// one by one (all under temporary names in the same folder), and the
/// files written whole at the end; [`OutputFiles::commit`] renames them
/// into place together. Dropped without a commit, the temporary files are
/// removed and the folder is as before.
#[derive(Debug)]
pub struct OutputFiles {
    dir: PathBuf,
    /// joints, labels, events, frames.
    files: Vec<Staged>,
    /// The temporary overlay folder, with `--overlay`.
    overlay: Option<PathBuf>,
    committed: bool,
    row: String,
}

impl OutputFiles {
    /// Starts the files in `dir` (checked by [`check_out_dir`]), and the
    /// overlay folder when `overlay`.
    pub fn create(dir: &Path, overlay: bool) -> Result<Self, CliError> {
        let joints = format!("{TRACKED_JOINTS_HEADER}\n");
        let labels = format!("{}\n", posture::LABELS_HEADER);
        let events = format!("{EVENTS_HEADER}\n");
        let frames = format!("{FRAMES_HEADER}\n");
        let mut out = OutputFiles {
            dir: dir.to_path_buf(),
            files: Vec::with_capacity(4),
            overlay: None,
            committed: false,
            row: String::new(),
        };
        for (name, header) in OUTPUT_FILES.iter().zip([joints, labels, events, frames]) {
            out.files.push(Staged::create(dir, name, &header)?);
        }
        if overlay {
            let tmp = staged_name(dir, OVERLAY_DIR);
            let _ = fs::remove_dir_all(&tmp);
            fs::create_dir(&tmp).map_err(|e| CliError::io(&tmp, e))?;
            out.overlay = Some(tmp);
        }
        Ok(out)
    }

    /// Writes one frame's rows: its joints with their confidence (when it
    /// has joints), its label (when it was read) and its `frames.csv` row.
    pub fn frame(&mut self, f: &FrameRecord<'_>) -> Result<(), CliError> {
        if let Some(j) = f.joints {
            self.row.clear();
            push_tracked_joint_rows(&mut self.row, f.index, j, f.confidence)?;
            self.files[0].write(&self.row)?;
        }
        if let Some(l) = f.label {
            self.row.clear();
            posture::push_label_row(&mut self.row, f.index, l);
            self.files[1].write(&self.row)?;
        }
        self.row.clear();
        let mean = f.joints.map(|_| f.confidence.iter().sum::<f32>() / 16.0);
        push_frame_row(&mut self.row, f.index, f.time, f.status, f.cost, mean);
        self.files[3].write(&self.row)?;
        // rows reach the disk as frames finish, not only at the end
        for k in [0, 1, 3] {
            self.files[k].flush()?;
        }
        Ok(())
    }

    /// Writes a fall event.
    pub fn fall(&mut self, ev: &FallEvent) -> Result<(), CliError> {
        self.files[2].write(&format!("{},fall,{}\n", ev.confirm_frame, ev.onset_frame))?;
        self.files[2].flush()
    }

    /// Whether overlay pictures are kept.
    #[must_use]
    pub fn has_overlay(&self) -> bool {
        self.overlay.is_some()
    }

    /// Saves frame `index`'s overlay picture (ignored without `--overlay`).
    pub fn overlay_frame(&mut self, index: usize, picture: &Canvas) -> Result<(), CliError> {
        let Some(dir) = &self.overlay else {
            return Ok(());
        };
        let path = dir.join(format!("{index:06}.png"));
        picture.save(&path).map_err(|e| CliError::io(&path, e))
    }

    /// Makes the outputs whole: the row files and `whole` (name and text,
    /// e.g. `run.json`) are synced under temporary names; every output of
    /// an earlier run (any of [`OUTPUT_FILES`] and the overlay folder) is
    /// moved aside, the new ones renamed into place and the old ones
    /// deleted, so the folder never holds outputs of two runs. If a rename
    /// fails, the old outputs are put back.
    pub fn commit(mut self, whole: &[(&str, String)]) -> Result<(), CliError> {
        let mut pending: Vec<(PathBuf, PathBuf)> = Vec::new();
        for f in &mut self.files {
            f.sync()?;
            pending.push((f.tmp.clone(), f.dest.clone()));
        }
        for (name, text) in whole {
            let mut s = Staged::create(&self.dir, name, text)?;
            s.sync()?;
            pending.push((s.tmp.clone(), s.dest.clone()));
        }
        if let Some(tmp) = &self.overlay {
            pending.push((tmp.clone(), self.dir.join(OVERLAY_DIR)));
        }
        let result = replace_all(&self.dir, &pending);
        if result.is_err() {
            for (tmp, _) in &pending {
                let _ = fs::remove_file(tmp);
            }
        }
        self.committed = result.is_ok();
        result
    }
}

/// Moves every earlier output of `dir` aside, renames `pending` (temporary,
/// final) into place, and deletes what was moved aside; on a failed
/// rename, the new ones are removed and the old ones put back.
fn replace_all(dir: &Path, pending: &[(PathBuf, PathBuf)]) -> Result<(), CliError> {
    let mut aside: Vec<(PathBuf, PathBuf)> = Vec::new();
    for name in OUTPUT_FILES.iter().chain([&OVERLAY_DIR]) {
        let dest = dir.join(name);
        if dest.exists() {
            let old = dir.join(format!(".{name}.old-{}", std::process::id()));
            fs::rename(&dest, &old).map_err(|e| CliError::io(&dest, e))?;
            aside.push((old, dest));
        }
    }
    let mut done = 0;
    let mut failure = None;
    for (tmp, dest) in pending {
        if let Err(e) = fs::rename(tmp, dest) {
            failure = Some(CliError::io(dest, e));
            break;
        }
        done += 1;
    }
    if let Some(e) = failure {
        for (_, dest) in &pending[..done] {
            remove_any(dest);
        }
        for (old, dest) in &aside {
            let _ = fs::rename(old, dest);
        }
        return Err(e);
    }
    for (old, _) in &aside {
        remove_any(old);
    }
    Ok(())
}

/// Removes a file or a folder, ignoring errors.
fn remove_any(p: &Path) {
    if p.is_dir() {
        let _ = fs::remove_dir_all(p);
    } else {
        let _ = fs::remove_file(p);
    }
}

impl Drop for OutputFiles {
    fn drop(&mut self) {
        if !self.committed {
            for f in &self.files {
                let _ = fs::remove_file(&f.tmp);
            }
            if let Some(d) = &self.overlay {
                let _ = fs::remove_dir_all(d);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolve_keeps_the_missing_part_and_folds_parent_steps() {
        let base = std::env::temp_dir().canonicalize().unwrap();
        let p = resolve(&base.join("posture-no-such/a/../b")).unwrap();
        assert_eq!(p, base.join("posture-no-such/b"));
        // an existing part with `..` in it is resolved by the file system
        let p = resolve(&base.join("./posture-no-such/../c")).unwrap();
        assert_eq!(p, base.join("c"));
    }
}
