//! Pictures in the style of the paper's figures (Section VI): a small SVG writer of our own
//! and PNG rendering of the same SVG.
//!
//! Everything here takes plain coordinates in the shape file's units, so tick labels and
//! titles read in those units. World coordinates have y pointing up; the writer flips them.
//! Output is deterministic: coordinates are printed with fixed precision.
//!
//! One file per concept: `style` (palette, stroke and fill, text anchor and font), `svg` (the
//! writer: world bounds, panels with their own world-to-pixel map, the whole figure), `ticks`
//! (axis ticks and their labels), `scenes` (what a picture shows, in plain coordinates),
//! `figures` (a scene laid out as a figure) and `png` (rendering an SVG document to PNG, kept
//! apart because it alone needs the renderer).

mod figures;
mod png;
mod scenes;
mod style;
mod svg;
#[cfg(test)]
mod tests;
mod ticks;

pub use figures::{CHART_FRAME, atlas_figure, chart_panel, deform_figure, shape_figure};
pub use png::svg_to_png;
pub use scenes::{AtlasScene, ContactMark, DeformScene, SegmentPairScene, ShapeScene};
pub use style::{Anchor, Font, PALETTE, Style, pair_colour};
pub use svg::{Bounds, Figure, Panel};
pub use ticks::{nice_ticks, tick_label};

/// A point in world (file) units.
pub type Point = [f64; 2];
