//! Shared code of the benches and the `report` binary. Each module measures
//! one crate and returns the JSON line that `report` prints.

pub mod fitness;
pub mod fk;
pub mod gng;
pub mod pipeline;
pub mod pso;

/// Where the shared data lives: `$POSTURE_DATA_DIR`, else `../shared/data`
/// relative to the workspace root.
#[must_use]
pub fn data_dir() -> std::path::PathBuf {
    if let Some(dir) = std::env::var_os("POSTURE_DATA_DIR") {
        return dir.into();
    }
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data")
}
