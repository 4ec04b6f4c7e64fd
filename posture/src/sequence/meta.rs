//! `intrinsics.json` and `sequence.json`.

use std::fs;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::{Error, Intrinsics, Plane};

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
    /// Checks that `fps`, when given, is finite and positive and that the
    /// floor, when given, is finite with a non-zero normal.
    pub fn validate(&self) -> Result<(), Error> {
        if let Some(fps) = self.fps {
            if !fps.is_finite() || fps <= 0.0 {
                return Err(Error::InvalidParameter {
                    name: "fps",
                    reason: format!("must be finite and positive, got {fps}"),
                });
            }
        }
        self.floor_plane().map(|_| ())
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

fn read_text(path: &Path) -> Result<String, Error> {
    fs::read_to_string(path).map_err(|e| Error::io(path, e))
}

/// Reads and validates an `intrinsics.json` (all seven fields required).
pub fn read_intrinsics(path: &Path) -> Result<Intrinsics, Error> {
    let text = read_text(path)?;
    let k: Intrinsics = serde_json::from_str(&text).map_err(|e| json_error(path, &e))?;
    k.validate().map_err(|e| Error::Format {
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
