//! The typed error of the synthesis layer.

use grasp_fem_linear::FemError;
use grasp_fem_nonlinear::NonlinearError;
use grasp_geom::GeomError;

/// Everything that can go wrong while synthesising the grasps of a shape.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SynthError {
    /// An error of a linear engine.
    #[error(transparent)]
    Fem(#[from] FemError),
    /// An error of the nonlinear model (the atlas at a force) other than a placement without
    /// a stable equilibrium, which only leaves a gap in the samples.
    #[error(transparent)]
    Nonlinear(#[from] NonlinearError),
    /// A geometry error (friction cones, force closure, arc length).
    #[error(transparent)]
    Geom(#[from] GeomError),
    /// A parameter of [`crate::AtlasParams`] is out of its documented range.
    #[error("atlas parameter {name} is invalid: {value} ({reason})")]
    InvalidParameter {
        /// Name of the field.
        name: &'static str,
        /// The value given (as a float; counts are converted).
        value: f64,
        /// What the valid range is.
        reason: &'static str,
    },
    /// An engine returned a non-finite (G2) residual.
    #[error("non-finite (G2) residual at s_q = {s_q}, s_p = {s_p}")]
    NonFiniteResidual {
        /// Arc length of the still finger.
        s_q: f64,
        /// Arc length of the squeezing finger.
        s_p: f64,
    },
    /// Root refinement did not reach its tolerance within the iteration cap.
    #[error(
        "root refinement did not converge at s_q = {s_q}: bracket [{lower}, {upper}] after \
         {iterations} iterations, residual {residual}"
    )]
    RootNotConverged {
        /// Arc length of the still finger.
        s_q: f64,
        /// Lower end of the last bracket (arc length of p, possibly beyond L).
        lower: f64,
        /// Upper end of the last bracket.
        upper: f64,
        /// Iterations spent.
        iterations: usize,
        /// Residual at the last iterate.
        residual: f64,
    },
}
