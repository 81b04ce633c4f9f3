//! Project tasks behind `cargo xtask`: the fixtures of Section VI and the paper reproduction.
//!
//! This crate sits above the facade `grasp` and uses only its public API (and the layers it
//! re-exports). It is not part of the library: nothing here is needed to compute a grasp.

/// Whether this build writes a PNG copy of every SVG picture (the `png` feature).
pub const WRITES_PNG: bool = cfg!(feature = "png");

pub mod beyond_paper;
pub mod figures;
pub mod fixtures;
pub mod report;
pub mod reproduce;
pub mod strength_map;
pub mod study;

use std::path::{Path, PathBuf};

/// Everything that can stop a task.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum XtaskError {
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A JSON document could not be produced or read.
    #[error("JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// A fixture's geometry is invalid.
    #[error("geometry: {0}")]
    Geom(#[from] grasp_geom::GeomError),
    /// The facade (shape file, plotting) failed; its whole source chain is printed.
    #[error("{}", .0.line())]
    Grasp(#[from] grasp::Error),
    /// The linear layer failed.
    #[error("linear mechanics: {0}")]
    Fem(#[from] grasp::fem_linear::FemError),
    /// The synthesis layer failed.
    #[error("synthesis: {0}")]
    Synth(#[from] grasp::synth::SynthError),
    /// The nonlinear layer failed.
    #[error("nonlinear mechanics: {0}")]
    Nonlinear(#[from] grasp::fem_nonlinear::NonlinearError),
    /// A computation produced no usable result (e.g. no grasp to show).
    #[error("{0}")]
    Missing(String),
    /// Some items of the reproduction failed; the report was still written and says which.
    #[error("the report was written, but these items failed:\n  {}", .0.join("\n  "))]
    Failed(Vec<String>),
    /// The command line is wrong.
    #[error("{0}")]
    Usage(String),
}

impl XtaskError {
    /// An I/O error at `path`.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
