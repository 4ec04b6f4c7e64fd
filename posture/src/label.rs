//! Posture labels of the sequence format (`labels.csv`).

use std::fmt;
use std::str::FromStr;

/// A posture label, as written in `labels.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Label {
    /// Upright on the feet.
    Standing,
    /// Seated (hips low, thighs roughly horizontal, torso upright).
    Sitting,
    /// Torso inclined forward while the hips stay high.
    Bending,
    /// Lying on the floor (or on something low).
    Lying,
    /// In the middle of a fall (ground truth only; the tracker reports falls as events).
    Falling,
    /// None of the above.
    Other,
}

impl Label {
    /// All labels, in the order of the format's documentation.
    pub const ALL: [Label; 6] = [
        Label::Standing,
        Label::Sitting,
        Label::Bending,
        Label::Lying,
        Label::Falling,
        Label::Other,
    ];

    /// The lower-case name used in `labels.csv`.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Label::Standing => "standing",
            Label::Sitting => "sitting",
            Label::Bending => "bending",
            Label::Lying => "lying",
            Label::Falling => "falling",
            Label::Other => "other",
        }
    }
}

impl fmt::Display for Label {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The error of parsing a [`Label`] from an unknown name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown label {name:?} (expected standing, sitting, bending, lying, falling or other)")]
pub struct ParseLabelError {
    /// The name that was given.
    pub name: String,
}

impl FromStr for Label {
    type Err = ParseLabelError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Label::ALL
            .iter()
            .copied()
            .find(|l| l.name() == s)
            .ok_or_else(|| ParseLabelError { name: s.to_owned() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_round_trip() {
        for l in Label::ALL {
            assert_eq!(l.to_string().parse::<Label>(), Ok(l));
        }
        assert!("Standing".parse::<Label>().is_err());
    }
}
