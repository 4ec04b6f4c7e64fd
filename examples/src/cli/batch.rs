//! Several sequences in one command: `posture track A B C --out DIR` (and
//! `evaluate`) runs them in parallel on rayon's pool, each into
//! `DIR/<folder name>/` and each exactly as a run of that sequence alone
//! would (the tracker's state and random numbers are per run, seeded from
//! the options; nothing is shared but the stop flag). Every input and
//! every output folder is checked before any frame is tracked. A line per
//! sequence is printed as each finishes (it names the sequence), then one
//! line with the totals.

use std::collections::HashMap;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use posture::run::RunParams;
use posture::Sequence;
use rayon::prelude::*;

use super::outdir::check_out_dir;
use super::sink::{run_tool, Job, Record};
use super::track::{
    evaluate_line, extend, open_with_truth, round3, track_line, EvaluateArgs, TrackArgs,
};
use super::{CliError, Outcome};

/// One sequence of a batch: its input, name, opened folder and outputs.
struct Item {
    name: String,
    seq: Sequence,
    out: Option<PathBuf>,
}

/// The name of a sequence folder in the batch (its last component, after
/// resolving `.` and `..`).
fn folder_name(input: &Path) -> Result<OsString, CliError> {
    let name = input.file_name().map(OsString::from).or_else(|| {
        std::path::absolute(input)
            .ok()
            .and_then(|a| a.canonicalize().ok())
            .and_then(|a| a.file_name().map(OsString::from))
    });
    name.ok_or_else(|| {
        CliError::Usage(format!(
            "{}: a sequence folder needs a name to be tracked in a batch",
            input.display()
        ))
    })
}

/// Opens every input and checks every output folder, before any work.
/// Two inputs with the same folder name are refused (their outputs would
/// share a folder).
fn prepare(
    inputs: &[PathBuf],
    out: Option<&Path>,
    force: bool,
    open: impl Fn(&Path) -> Result<Sequence, CliError>,
) -> Result<Vec<Item>, CliError> {
    let mut seen: HashMap<OsString, &Path> = HashMap::new();
    let mut names = Vec::with_capacity(inputs.len());
    for input in inputs {
        let name = folder_name(input)?;
        if let Some(first) = seen.insert(name.clone(), input) {
            return Err(CliError::Usage(format!(
                "{} and {} have the same folder name, so their outputs would share {}; \
                 rename one or run them apart",
                first.display(),
                input.display(),
                name.to_string_lossy()
            )));
        }
        names.push(name);
    }
    let mut items = Vec::with_capacity(inputs.len());
    for (input, name) in inputs.iter().zip(names) {
        let seq = open(input)?;
        let out = out.map(|o| o.join(&name));
        if let Some(o) = &out {
            check_out_dir(o, input, force)?;
        }
        items.push(Item {
            name: name.to_string_lossy().into_owned(),
            seq,
            out,
        });
    }
    Ok(items)
}

/// What one sequence of a batch gave: its JSON line and its scores.
struct Done {
    line: serde_json::Value,
    frames: usize,
    tracked: usize,
    interrupted: bool,
    mpjpe: Option<f64>,
    pck: Option<f64>,
}

/// Runs the items in parallel, printing each line as it finishes, then
/// the totals.
fn run_all(
    items: &[Item],
    job: &Job<'_>,
    line_of: impl Fn(&Item, &Record, &posture::run::RunEnd) -> serde_json::Value + Sync,
) -> Result<Outcome, CliError> {
    let stdout = Mutex::new(());
    let results: Vec<Result<Done, String>> = items
        .par_iter()
        .map(|item| {
            let prefix = format!("{}: ", item.name);
            let one = Job {
                out: item.out.as_deref(),
                // one bar per sequence would overwrite the others'
                quiet: true,
                prefix: &prefix,
                ..*job
            };
            let result = run_tool(&item.seq, &one).map(|(rec, end)| {
                let mut line = serde_json::json!({ "sequence": item.name });
                extend(&mut line, line_of(item, &rec, &end));
                let acc = rec.accuracy.as_ref();
                Done {
                    line,
                    frames: rec.labels.len(),
                    tracked: rec.tracked,
                    interrupted: end.interrupted,
                    mpjpe: acc.and_then(posture::Accuracy::mpjpe),
                    pck: acc.and_then(posture::Accuracy::pck),
                }
            });
            let shown = match &result {
                Ok(d) => d.line.clone(),
                Err(e) => serde_json::json!({ "sequence": item.name, "error": e.to_string() }),
            };
            let _guard = stdout.lock();
            println!("{shown}");
            result.map_err(|e| e.to_string())
        })
        .collect();
    println!("{}", totals(&results));
    if let Some(e) = results.iter().find_map(|r| r.as_ref().err()) {
        let failed = results.iter().filter(|r| r.is_err()).count();
        return Err(CliError::Batch(format!(
            "{failed} of {} sequences failed (first: {e})",
            results.len()
        )));
    }
    let interrupted = results.iter().flatten().any(|d| d.interrupted);
    Ok(if interrupted {
        Outcome::Interrupted
    } else {
        Outcome::Complete
    })
}

/// The totals line: sequences, frames, and for `evaluate` the mean of the
/// sequences' scores.
fn totals(results: &[Result<Done, String>]) -> serde_json::Value {
    let done: Vec<&Done> = results.iter().flatten().collect();
    let mean = |f: fn(&Done) -> Option<f64>| {
        let v: Vec<f64> = done.iter().filter_map(|d| f(d)).collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    serde_json::json!({
        "total": {
            "sequences": results.len(),
            "failed": results.len() - done.len(),
            "frames": done.iter().map(|d| d.frames).sum::<usize>(),
            "tracked_frames": done.iter().map(|d| d.tracked).sum::<usize>(),
            "mpjpe_cm_mean": mean(|d| d.mpjpe).map(|v| round3(v * 100.0)),
            "pck10_mean": mean(|d| d.pck).map(round3),
        }
    })
}

/// `posture track` with several sequences.
pub(crate) fn track_batch(
    args: &TrackArgs,
    params: &RunParams,
    quiet: bool,
) -> Result<Outcome, CliError> {
    let items = prepare(&args.sequences, Some(&args.out), args.force, |p| {
        Ok(Sequence::open(p)?)
    })?;
    let job = Job {
        params,
        out: None,
        outputs: &args.outputs,
        quiet,
        skip: 0,
        prefix: "",
    };
    run_all(&items, &job, |_, rec, end| track_line(rec, end))
}

/// `posture evaluate` with several sequences.
pub(crate) fn evaluate_batch(
    args: &EvaluateArgs,
    params: &RunParams,
    quiet: bool,
) -> Result<Outcome, CliError> {
    let items = prepare(&args.sequences, args.out.as_deref(), args.force, |p| {
        open_with_truth(p)
    })?;
    let job = Job {
        params,
        out: None,
        outputs: &args.outputs,
        quiet,
        skip: args.skip,
        prefix: "",
    };
    run_all(&items, &job, |item, rec, end| {
        evaluate_line(&item.seq, rec, end)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folder_names_come_from_the_last_component() {
        assert_eq!(folder_name(Path::new("a/b/seq")).unwrap(), "seq");
        assert_eq!(folder_name(Path::new("a/seq/")).unwrap(), "seq");
        // `.` is named by the folder it stands for
        let here = std::env::current_dir().unwrap();
        assert_eq!(
            folder_name(Path::new(".")).unwrap(),
            here.canonicalize().unwrap().file_name().unwrap()
        );
    }

    #[test]
    fn two_inputs_with_one_name_are_refused_before_opening() {
        let inputs = [PathBuf::from("x/seq"), PathBuf::from("y/seq")];
        let r = prepare(&inputs, None, false, |p| panic!("{} opened", p.display()));
        match r {
            Err(CliError::Usage(m)) => assert!(m.contains("same folder name"), "{m}"),
            _ => panic!("expected a usage error"),
        }
    }
}
