//! Shared pieces of the examples that reproduce the paper's figures
//! (`examples/examples/fig*.rs`): where the data and the pictures live, the
//! motion clips, and a [`Sheet`] that lays out raster panels and draws text
//! and plots on them.
//!
//! Text is drawn with a bundled font (`examples/fonts/`, DejaVu Sans cut
//! down to ASCII; its licence is beside it), because plotters' bitmap back
//! end finds no system fonts here. Labels are drawn with `ab_glyph` directly
//! (plotters 0.3.7's `ab_glyph` text drops each glyph's left side bearing,
//! which spaces letters unevenly); chart tick labels go through plotters with
//! the same font registered.

mod data;
mod motion;
mod panels;
mod sheet;

use crate::draw::{okabe_ito, Rgb};

pub use data::{
    bundled_clip, cmu_clip, data_dir, frame_mpjpe, out_dir, urfd_fall01, walk_config, Clip,
    FigureCli, OutArg, SequenceProbe, UrFall,
};
pub use motion::sideways_fall_bvh;
pub use panels::{
    bounding_box, crop, cropped_intrinsics, depth_canvas, draw_graph, draw_points, draw_snapshot,
    mask_canvas, points_canvas, projected_box, shrink, union, Rect, View,
};
pub use sheet::{register_font, save_and_report, text_width, Sheet, FONT_FAMILY};

/// Colour of a fitted skeleton: Okabe–Ito blue, the overlay's colour of
/// the person's left (so that no picture tells fit from truth by red
/// against green).
pub const FITTED: Rgb = okabe_ito::BLUE;
/// Colour of a ground-truth skeleton: Okabe–Ito vermillion, apart from the
/// fit's blue for every common colour-vision deficiency and from the
/// overlay's orange.
pub const TRUTH: Rgb = okabe_ito::VERMILLION;
/// Colour of GNG edges.
pub const EDGE: Rgb = [60, 100, 210];
/// Colour of GNG nodes.
pub const NODE: Rgb = [10, 35, 140];
/// Background of panels that show points.
pub const PAPER: Rgb = [255, 255, 255];
/// Text colour.
pub const INK: Rgb = [20, 20, 20];
