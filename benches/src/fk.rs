//! The `fk` line of the report (not yet measured).

/// Measures and returns the report's JSON line; `quick` keeps it under a
/// few seconds.
#[must_use]
pub fn report(_quick: bool) -> Option<serde_json::Value> {
    None
}
