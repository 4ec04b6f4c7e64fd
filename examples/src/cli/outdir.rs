//! The `--out` folder of `track` and `evaluate`: checked before any work,
//! written as frames finish under temporary names, and made whole at the
//! end by renaming (also when the run is interrupted).

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Component, Path, PathBuf};

use posture::{FallEvent, JointSet, Label, Skeleton};

use super::CliError;

/// The files a run writes into `--out`, in the order they are made whole.
pub const OUTPUT_FILES: [&str; 3] = ["joints.csv", "labels.csv", "events.csv"];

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

impl Staged {
    fn create(dir: &Path, name: &str, header: &str) -> Result<Self, CliError> {
        let tmp = dir.join(format!(".{name}.partial-{}", std::process::id()));
        let f = File::create(&tmp).map_err(|e| CliError::io(&tmp, e))?;
        let mut s = Staged {
            tmp,
            dest: dir.join(name),
            file: BufWriter::new(f),
        };
        s.write(&format!("{header}\n"))?;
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
}

/// `joints.csv`, `labels.csv` and `events.csv` of a run, written row by row
/// as frames finish (under temporary names in the same folder) and renamed
/// into place together by [`OutputFiles::commit`]. Dropped without a
/// commit, the temporary files are removed and the folder is as before.
#[derive(Debug)]
pub struct OutputFiles {
    files: Vec<Staged>,
    committed: bool,
    row: String,
}

impl OutputFiles {
    /// Starts the three files in `dir` (checked by [`check_out_dir`]).
    pub fn create(dir: &Path) -> Result<Self, CliError> {
        let headers = [
            posture::JOINTS_HEADER,
            posture::LABELS_HEADER,
            EVENTS_HEADER,
        ];
        let mut files = Vec::with_capacity(3);
        for (name, header) in OUTPUT_FILES.iter().zip(headers) {
            files.push(Staged::create(dir, name, header)?);
        }
        Ok(OutputFiles {
            files,
            committed: false,
            row: String::new(),
        })
    }

    /// Writes frame `index`: its skeleton's joints (when it has one) and
    /// its label (`None`: a skipped frame, which gets no row).
    pub fn frame(
        &mut self,
        index: usize,
        skeleton: Option<&Skeleton>,
        label: Option<Label>,
    ) -> Result<(), CliError> {
        if let Some(s) = skeleton {
            self.row.clear();
            posture::push_joint_rows(&mut self.row, index, &JointSet::from(s))?;
            self.files[0].write(&self.row)?;
        }
        if let Some(l) = label {
            self.row.clear();
            posture::push_label_row(&mut self.row, index, l);
            self.files[1].write(&self.row)?;
        }
        // rows reach the disk as frames finish, not only at the end
        self.files[0].flush()?;
        self.files[1].flush()
    }

    /// Writes a fall event.
    pub fn fall(&mut self, ev: &FallEvent) -> Result<(), CliError> {
        self.files[2].write(&format!("{},fall,{}\n", ev.confirm_frame, ev.onset_frame))?;
        self.files[2].flush()
    }

    /// Makes the files whole: each is flushed and synced, the files of an
    /// earlier run are moved aside, the new ones renamed into place, and
    /// the old ones deleted. If a rename fails, the old files are put back.
    pub fn commit(mut self) -> Result<(), CliError> {
        for f in &mut self.files {
            f.flush()?;
            f.file
                .get_ref()
                .sync_all()
                .map_err(|e| CliError::io(&f.tmp, e))?;
        }
        let mut aside: Vec<(PathBuf, PathBuf)> = Vec::new();
        for f in &self.files {
            if f.dest.exists() {
                let old = f.tmp.with_extension("old");
                fs::rename(&f.dest, &old).map_err(|e| CliError::io(&f.dest, e))?;
                aside.push((old, f.dest.clone()));
            }
        }
        let mut done = 0;
        let mut failure = None;
        for f in &self.files {
            if let Err(e) = fs::rename(&f.tmp, &f.dest) {
                failure = Some(CliError::io(&f.dest, e));
                break;
            }
            done += 1;
        }
        if let Some(e) = failure {
            for f in &self.files[..done] {
                let _ = fs::remove_file(&f.dest);
            }
            for (old, dest) in &aside {
                let _ = fs::rename(old, dest);
            }
            return Err(e);
        }
        for (old, _) in &aside {
            let _ = fs::remove_file(old);
        }
        self.committed = true;
        Ok(())
    }
}

impl Drop for OutputFiles {
    fn drop(&mut self) {
        if !self.committed {
            for f in &self.files {
                let _ = fs::remove_file(&f.tmp);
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
