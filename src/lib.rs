//! Two-finger squeeze grasps of deformable planar loops: the facade of `squeeze-grasp`.
//!
//! This package is the top layer. It re-exports the four library crates under short names
//! and adds what a user of the project needs without writing Rust:
//! - [`format`](mod@format): the shape file (JSON), validated and converted to SI once;
//! - `svg_path` (with the default `svg` feature, which the `grasp` command always has): SVG
//!   path data for shapes drawn in a vector editor;
//! - [`plot`]: SVG pictures in the style of the paper's figures, and their PNG rendering;
//! - [`commands`]: what the `grasp` command computes, as serialisable reports;
//! - `output` (with the default `cli` feature): atomic file writes (a failed run leaves no
//!   partial file).
//!
//! The numerics live in the layers below: [`geom`] (curves, frames, friction cones, force
//! closure), [`fem_linear`] (exact curved-beam engine and B-spline FEM), [`fem_nonlinear`]
//! (large deformation), [`synth`] (the grasp atlas). Nothing here changes their results; it
//! only reads files, converts units and draws.
//!
//! ```
//! use std::path::Path;
//! use grasp::{Shape, ShapeFile};
//! let text = r#"{"units": "mm", "curve": {"type": "circle", "radius": 5},
//!     "material": {"youngs_modulus": 1e6, "width": 0.1, "height": 0.1}, "friction": 1}"#;
//! let path = Path::new("ring.json");
//! let shape = Shape::from_file(ShapeFile::from_json(text, path)?, path)?;
//! // SI inside (metres), the file's units outside (millimetres).
//! assert!((shape.contour.perimeter() - 0.01 * std::f64::consts::PI).abs() < 1e-15);
//! let report = grasp::commands::shape_report(&shape);
//! assert!((report.perimeter - 10.0 * std::f64::consts::PI).abs() < 1e-12);
//! assert!(report.inflections.is_empty());
//! # Ok::<(), grasp::Error>(())
//! ```

pub use grasp_fem_linear as fem_linear;
pub use grasp_fem_nonlinear as fem_nonlinear;
pub use grasp_geom as geom;
pub use grasp_synth as synth;

pub mod commands;
pub mod error;
pub mod format;
mod grasps;
pub mod json;
pub mod numfmt;
// The command's atomic file output; `cargo xtask reproduce-paper` writes its own files and
// builds the library without it (and without its temporary-file dependency).
#[cfg(feature = "cli")]
pub mod output;
pub mod plot;
#[cfg(feature = "svg")]
pub mod svg_path;

pub use error::Error;
pub use format::{Shape, ShapeFile, Units};
pub use grasp_fem_linear::ContactModel;
