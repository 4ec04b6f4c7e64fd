//! `intrinsics.json` and `sequence.json`.

use std::fs;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::{Error, Intrinsics, Plane};

/// The frame rates `sequence.json` may give: a frame every 10 s to 1000
/// frames a second.
pub const FPS_RANGE: std::ops::RangeInclusive<f64> = 0.1..=1000.0;

/// The optional `sequence.json` of a sequence folder: frame rate, floor plane
/// and provenance. Every field may be missing; unknown fields are ignored.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SequenceMeta {
    /// Frames per second.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fps: Option<f64>,
    /// The floor plane `[a, b, c, d]` of `a x + b y + c z + d = 0` in the
    /// camera frame, `(a, b, c)` a unit normal pointing up.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floor: Option<[f64; 4]>,
    /// Free text: where the recording comes from.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
}

impl SequenceMeta {
    /// Checks that `fps`, when given, is in [`FPS_RANGE`] and that the
    /// floor, when given, is finite with a non-zero normal.
    pub fn validate(&self) -> Result<(), Error> {
        if let Some(fps) = self.fps {
            if !FPS_RANGE.contains(&fps) {
                return Err(Error::InvalidParameter {
                    name: "fps",
                    reason: format!(
                        "must be {} to {} frames per second, got {fps}",
                        FPS_RANGE.start(),
                        FPS_RANGE.end()
                    ),
                });
            }
        }
        self.floor_plane().map(|_| ())
    }

    /// Turns a floor whose normal points away from the camera (`d < 0` in
    /// `a x + b y + c z + d = 0`: the camera would be under the floor) into
    /// the same plane with its normal pointing up, all four coefficients
    /// negated. Returns whether it did. The format asks for the normal
    /// pointing up; the other sign is the same plane written the other way
    /// round, and taken as it stands it makes every frame's posture "other".
    pub fn orient_floor_up(&mut self) -> bool {
        match self.floor.as_mut() {
            Some(f) if f[3] < 0.0 => {
                for c in f.iter_mut() {
                    *c = -*c;
                }
                true
            }
            _ => false,
        }
    }

    /// The floor as a [`Plane`], when given.
    pub fn floor_plane(&self) -> Result<Option<Plane>, Error> {
        self.floor.map(Plane::from_coefficients).transpose()
    }
}

fn json_error(path: &Path, e: &serde_json::Error) -> Error {
    Error::Json {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// Reads a JSON file as text, without the UTF-8 byte-order mark some
/// editors write (the CSV readers accept one too).
fn read_text(path: &Path) -> Result<String, Error> {
    let text = fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_owned(),
        None => text,
    })
}

/// Reads and validates an `intrinsics.json` (all seven fields required,
/// valid and plausible: see [`Intrinsics::check_plausible`]).
pub fn read_intrinsics(path: &Path) -> Result<Intrinsics, Error> {
    let text = read_text(path)?;
    let k: Intrinsics = serde_json::from_str(&text).map_err(|e| json_error(path, &e))?;
    k.check_plausible().map_err(|e| Error::Format {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    Ok(k)
}

/// Writes an `intrinsics.json` (validated first).
pub fn write_intrinsics(path: &Path, k: &Intrinsics) -> Result<(), Error> {
    k.validate()?;
    let text = serde_json::to_string_pretty(k).map_err(|e| json_error(path, &e))?;
    fs::write(path, text + "\n").map_err(|e| Error::io(path, e))
}

/// Reads and validates a `sequence.json`.
pub fn read_meta(path: &Path) -> Result<SequenceMeta, Error> {
    let text = read_text(path)?;
    let m: SequenceMeta = serde_json::from_str(&text).map_err(|e| json_error(path, &e))?;
    m.validate().map_err(|e| Error::Format {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    Ok(m)
}

/// Writes a `sequence.json` (validated first; missing fields are left out).
pub fn write_meta(path: &Path, m: &SequenceMeta) -> Result<(), Error> {
    m.validate()?;
    let text = serde_json::to_string_pretty(m).map_err(|e| json_error(path, &e))?;
    fs::write(path, text + "\n").map_err(|e| Error::io(path, e))
}
