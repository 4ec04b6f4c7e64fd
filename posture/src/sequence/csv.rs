//! `joints.csv` (`frame,joint,x,y,z`) and `labels.csv` (`frame,label`).
//!
//! The files are plain comma-separated text without quoting (no field of the
//! format can hold a comma). Reading is strict where a mistake would change
//! the meaning and lenient where it cannot: fields are trimmed, `\r\n` line
//! ends and a UTF-8 byte-order mark are accepted, blank lines are skipped;
//! a wrong header, a wrong column count, an unknown joint or label, a
//! non-numeric, non-finite or implausible (beyond [`MAX_COORDINATE`])
//! coordinate and a duplicate row are errors
//! naming the file and the 1-based line.

use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;
use std::fs;
use std::path::Path;

use dh_skeleton::Joint;
use glam::Vec3;

use crate::{Error, JointSet, Label};

/// The largest coordinate a `joints.csv` may hold, metres: farther than any
/// depth camera sees, and small enough that distances between joints stay
/// finite in `f32` (a coordinate of 1e30 would drop out of MPJPE unseen).
pub const MAX_COORDINATE: f32 = 100_000.0;

/// The header of `joints.csv`.
pub const JOINTS_HEADER: &str = "frame,joint,x,y,z";
/// The header of a `joints.csv` written by `posture track`, which adds each
/// joint's confidence in `[0, 1]`; read like [`JOINTS_HEADER`]'s files (the
/// confidence is checked and not kept).
const JOINTS_CONFIDENCE_HEADER: &str = "frame,joint,x,y,z,confidence";
/// The header of `labels.csv`.
pub const LABELS_HEADER: &str = "frame,label";

/// One data line of a CSV file, split into trimmed fields.
pub(crate) struct Row<'a> {
    /// 1-based line number.
    pub line: usize,
    pub fields: Vec<&'a str>,
}

pub(crate) fn csv_error(path: &Path, line: usize, reason: impl Into<String>) -> Error {
    Error::Csv {
        path: path.to_path_buf(),
        line,
        reason: reason.into(),
    }
}

/// Splits `text` into lines, checks the header and the column count of every
/// non-blank line after it.
pub(crate) fn rows<'a>(
    path: &Path,
    text: &'a str,
    header: Option<&str>,
    columns: std::ops::RangeInclusive<usize>,
) -> Result<Vec<Row<'a>>, Error> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut out = Vec::new();
    let mut header_seen = header.is_none();
    for (i, raw) in text.split('\n').enumerate() {
        let line = i + 1;
        let l = raw.strip_suffix('\r').unwrap_or(raw);
        if l.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = l.split(',').map(str::trim).collect();
        if !header_seen {
            let expected = header.unwrap_or_default();
            if fields.join(",") != expected {
                return Err(csv_error(
                    path,
                    line,
                    format!("bad header {l:?}, expected {expected:?}"),
                ));
            }
            header_seen = true;
            continue;
        }
        if !columns.contains(&fields.len()) {
            let expected = if columns.start() == columns.end() {
                columns.start().to_string()
            } else {
                format!("{} to {}", columns.start(), columns.end())
            };
            return Err(csv_error(
                path,
                line,
                format!("expected {expected} columns, got {}", fields.len()),
            ));
        }
        out.push(Row { line, fields });
    }
    if !header_seen {
        return Err(csv_error(path, 1, "empty file: the header line is missing"));
    }
    Ok(out)
}

pub(crate) fn read_text(path: &Path) -> Result<String, Error> {
    let bytes = fs::read(path).map_err(|e| Error::io(path, e))?;
    String::from_utf8(bytes).map_err(|e| {
        let line = 1 + e.as_bytes()[..e.utf8_error().valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        csv_error(path, line, "not UTF-8 text")
    })
}

pub(crate) fn parse_frame(path: &Path, line: usize, s: &str) -> Result<usize, Error> {
    s.parse::<usize>().map_err(|_| {
        csv_error(
            path,
            line,
            format!("frame {s:?} is not a non-negative integer"),
        )
    })
}

fn parse_coord(path: &Path, line: usize, name: &str, s: &str) -> Result<f32, Error> {
    let v: f32 = s
        .parse()
        .map_err(|_| csv_error(path, line, format!("{name} {s:?} is not a number")))?;
    if !v.is_finite() {
        return Err(csv_error(path, line, format!("{name} {s:?} is not finite")));
    }
    if v.abs() > MAX_COORDINATE {
        return Err(csv_error(
            path,
            line,
            format!("{name} {s:?} is not a position in metres (more than {MAX_COORDINATE} m from the camera)"),
        ));
    }
    Ok(v)
}

/// A parsed `joints.csv` row with its line number.
pub(crate) struct JointRow {
    pub line: usize,
    pub frame: usize,
    pub joint: Joint,
    pub position: Vec3,
}

/// Whether `text` starts (after blank lines) with the header of a tracked
/// `joints.csv`, [`JOINTS_CONFIDENCE_HEADER`].
fn has_confidence_column(text: &str) -> bool {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    text.lines()
        .find(|l| !l.trim().is_empty())
        .is_some_and(|l| {
            l.split(',')
                .map(str::trim)
                .eq(JOINTS_CONFIDENCE_HEADER.split(','))
        })
}

/// Parses `joints.csv` rows, rejecting duplicates of (frame, joint). The
/// tool's own files, with a sixth column `confidence` (a number in `[0, 1]`),
/// are read too.
pub(crate) fn joint_rows(path: &Path) -> Result<Vec<JointRow>, Error> {
    let text = read_text(path)?;
    let mut seen: HashMap<(usize, Joint), usize> = HashMap::new();
    let mut out = Vec::new();
    let (header, columns) = if has_confidence_column(&text) {
        (JOINTS_CONFIDENCE_HEADER, 6..=6)
    } else {
        (JOINTS_HEADER, 5..=5)
    };
    for row in rows(path, &text, Some(header), columns)? {
        let (line, f) = (row.line, &row.fields);
        let frame = parse_frame(path, line, f[0])?;
        let joint: Joint = f[1]
            .parse()
            .map_err(|e| csv_error(path, line, format!("{e}")))?;
        let x = parse_coord(path, line, "x", f[2])?;
        let y = parse_coord(path, line, "y", f[3])?;
        let z = parse_coord(path, line, "z", f[4])?;
        if let Some(c) = f.get(5) {
            if !c.parse::<f32>().is_ok_and(|c| (0.0..=1.0).contains(&c)) {
                return Err(csv_error(
                    path,
                    line,
                    format!("confidence {c:?} is not a number in [0, 1]"),
                ));
            }
        }
        if let Some(first) = seen.insert((frame, joint), line) {
            return Err(csv_error(
                path,
                line,
                format!("duplicate row for frame {frame}, joint {joint} (first on line {first})"),
            ));
        }
        out.push(JointRow {
            line,
            frame,
            joint,
            position: Vec3::new(x, y, z),
        });
    }
    Ok(out)
}

/// Reads a `joints.csv`: one [`JointSet`] per frame that has at least one
/// row, sorted by frame number. Rows of a frame need not be adjacent.
pub fn read_joints_csv(path: &Path) -> Result<Vec<(usize, JointSet)>, Error> {
    let mut frames: BTreeMap<usize, JointSet> = BTreeMap::new();
    for r in joint_rows(path)? {
        frames.entry(r.frame).or_default().set(r.joint, r.position);
    }
    Ok(frames.into_iter().collect())
}

/// Writes a `joints.csv`: the header `frame,joint,x,y,z`, then for each
/// `(frame, set)` in the given order one row per present joint, in
/// [`Joint::ALL`] order. Coordinates are written in the shortest form that
/// reads back to the same `f32`. A non-finite coordinate is an
/// [`Error::NonFinite`] and a frame given twice an [`Error::InvalidParameter`]
/// (nothing is written then).
pub fn write_joints_csv(path: &Path, rows: &[(usize, JointSet)]) -> Result<(), Error> {
    let mut text = String::with_capacity(64 + rows.len() * 16 * 40);
    text.push_str(JOINTS_HEADER);
    text.push('\n');
    let mut frames = std::collections::HashSet::new();
    for (frame, set) in rows {
        if !frames.insert(*frame) {
            return Err(Error::InvalidParameter {
                name: "joints",
                reason: format!("frame {frame} is given twice"),
            });
        }
        push_joint_rows(&mut text, *frame, set)?;
    }
    fs::write(path, text).map_err(|e| Error::io(path, e))
}

/// Appends the `joints.csv` rows of one frame to `text`: one row per present
/// joint, in [`Joint::ALL`] order, coordinates in the shortest form that
/// reads back to the same `f32` (the rows [`write_joints_csv`] writes). A
/// non-finite coordinate is an [`Error::NonFinite`] and leaves `text` as it was.
pub fn push_joint_rows(text: &mut String, frame: usize, set: &JointSet) -> Result<(), Error> {
    if let Some(j) = Joint::ALL
        .into_iter()
        .find(|&j| set.get(j).is_some_and(|p| !p.is_finite()))
    {
        return Err(Error::NonFinite {
            what: format!("joint {j} of frame {frame}"),
        });
    }
    for j in Joint::ALL {
        if let Some(p) = set.get(j) {
            // Writing to a String cannot fail.
            let _ = writeln!(text, "{frame},{j},{},{},{}", p.x, p.y, p.z);
        }
    }
    Ok(())
}

/// A parsed `labels.csv` row with its line number.
pub(crate) struct LabelRow {
    pub line: usize,
    pub frame: usize,
    pub label: Label,
}

/// Parses `labels.csv` rows, rejecting a frame labelled twice.
pub(crate) fn label_rows(path: &Path) -> Result<Vec<LabelRow>, Error> {
    let text = read_text(path)?;
    let mut seen: HashMap<usize, usize> = HashMap::new();
    let mut out = Vec::new();
    for row in rows(path, &text, Some(LABELS_HEADER), 2..=2)? {
        let (line, f) = (row.line, &row.fields);
        let frame = parse_frame(path, line, f[0])?;
        let label: Label = f[1]
            .parse()
            .map_err(|e| csv_error(path, line, format!("{e}")))?;
        if let Some(first) = seen.insert(frame, line) {
            return Err(csv_error(
                path,
                line,
                format!("duplicate row for frame {frame} (first on line {first})"),
            ));
        }
        out.push(LabelRow { line, frame, label });
    }
    Ok(out)
}

/// Reads a `labels.csv`: `(frame, label)` sorted by frame.
pub fn read_labels_csv(path: &Path) -> Result<Vec<(usize, Label)>, Error> {
    let mut out: Vec<(usize, Label)> = label_rows(path)?
        .into_iter()
        .map(|r| (r.frame, r.label))
        .collect();
    out.sort_by_key(|r| r.0);
    Ok(out)
}

/// Writes a `labels.csv`: the header `frame,label`, then the rows in the given
/// order. A frame given twice is an [`Error::InvalidParameter`].
pub fn write_labels_csv(path: &Path, rows: &[(usize, Label)]) -> Result<(), Error> {
    let mut text = String::with_capacity(16 + rows.len() * 16);
    text.push_str(LABELS_HEADER);
    text.push('\n');
    let mut frames = std::collections::HashSet::new();
    for (frame, label) in rows {
        if !frames.insert(*frame) {
            return Err(Error::InvalidParameter {
                name: "labels",
                reason: format!("frame {frame} is given twice"),
            });
        }
        push_label_row(&mut text, *frame, *label);
    }
    fs::write(path, text).map_err(|e| Error::io(path, e))
}

/// Appends the `labels.csv` row of one frame to `text` (the row
/// [`write_labels_csv`] writes).
pub fn push_label_row(text: &mut String, frame: usize, label: Label) {
    // Writing to a String cannot fail.
    let _ = writeln!(text, "{frame},{label}");
}
