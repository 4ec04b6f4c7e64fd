//! Foreground extraction: the person's pixels and points in a depth frame.
//!
//! The paper (section 4) "applied the frame differential algorithm to extract
//! the foreground points" and then "the median filter to reduce [the noise]".
//! With a static camera the usual reference is a frame of the empty scene
//! (ERRATA item 18), so [`ForegroundExtractor`] supports a recorded
//! background (`background.png`), a background learned from the sequence
//! itself ([`RunningBackground`]), the paper's frame differencing and no
//! background at all; then it filters the mask, removes the floor and keeps
//! the largest depth-continuous connected component (the person).
//!
//! ```
//! use posture::{BackgroundModel, DepthImage, ForegroundExtractor, ForegroundParams, Intrinsics};
//! # fn main() -> Result<(), posture::Error> {
//! // a wall at 3 m and a 20x40 pixel box at 2 m in front of it
//! let k = Intrinsics::centered(64, 48, 60.0);
//! let wall = DepthImage::new(64, 48, vec![3000; 64 * 48])?;
//! let mut frame = wall.clone();
//! for v in 4..44 {
//!     for u in 20..40 {
//!         frame.data_mut()[v * 64 + u] = 2000;
//!     }
//! }
//! let params = ForegroundParams { min_component_area: 0.01, ..ForegroundParams::default() };
//! let mut fg = ForegroundExtractor::new(params, k, BackgroundModel::Image(wall))?;
//! let out = fg.extract(&frame, None)?;
//! // the 3x3 median filter trims the four corners of the box
//! assert_eq!(out.points.len(), 20 * 40 - 4);
//! assert!(out.points.iter().all(|p| (p.z - 2.0).abs() < 1e-6));
//! # Ok(()) }
//! ```

mod background;
mod components;
mod extractor;
mod filter;
mod params;

pub use background::{BackgroundModel, RunningBackground};
pub use extractor::{Foreground, ForegroundExtractor};
pub use filter::{median_filter, median_filter_reference};
pub use params::{CheckedForegroundParams, ForegroundParams, ForegroundParamsError};
