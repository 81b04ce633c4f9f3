//! The typed error of the nonlinear layer.

use grasp_fem_linear::FemError;
use grasp_geom::GeomError;

use crate::solution::Solution;

/// Everything that can go wrong in a nonlinear squeeze.
///
/// Solver failures carry the last iterate (a [`Solution`] whose info says how far it got), so a
/// caller can inspect it; it is never reported as converged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum NonlinearError {
    /// A geometry error from `grasp-geom`.
    #[error(transparent)]
    Geom(#[from] GeomError),
    /// An error from the linear layer (material validation).
    #[error(transparent)]
    Fem(#[from] FemError),
    /// The mesh has too few elements.
    #[error("{got} elements requested, at least {min} are needed")]
    TooFewElements {
        /// Number requested.
        got: usize,
        /// Minimum.
        min: usize,
    },
    /// The two contacts coincide or are closer than two elements.
    #[error("contacts closer than two elements of the mesh: s_q = {s_q} m, s_p = {s_p} m")]
    CoincidentContacts {
        /// Arc length of q.
        s_q: f64,
        /// Arc length of p.
        s_p: f64,
    },
    /// A scalar argument is NaN or infinite.
    #[error("{name} is not finite: {value}")]
    NonFinite {
        /// Name of the argument.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A force magnitude is not finite and non-negative.
    #[error("force must be finite and non-negative, got {value}")]
    InvalidForce {
        /// The value given.
        value: f64,
    },
    /// A solver parameter is out of range.
    #[error("solver parameter {name} is out of range: {value}")]
    InvalidParameter {
        /// Name of the parameter.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// The iteration cap was reached before the residual fell below the tolerance.
    #[error("no convergence after {iterations} iterations (relative residual {residual:e})")]
    NoConvergence {
        /// Iterations used.
        iterations: usize,
        /// Last relative residual.
        residual: f64,
        /// The last iterate.
        last: Box<Solution>,
    },
    /// The tangent (KKT) matrix is singular to working precision.
    #[error("singular tangent at force {force:e} N")]
    SingularTangent {
        /// Force at which it happened (N).
        force: f64,
        /// The last iterate.
        last: Box<Solution>,
    },
    /// Load stepping passed a limit (or bifurcation) point: the equilibrium stopped being a
    /// stable minimum, or the load step could not be cut small enough to continue.
    #[error("limit point in load stepping near force {force:e} N")]
    LimitPoint {
        /// Largest force (N) at which a stable equilibrium was found.
        force: f64,
        /// The last stable equilibrium.
        last: Box<Solution>,
    },
    /// No stable equilibrium exists past a critical point of the path: neither branch
    /// switching nor an energy descent from the last stable state found one.
    #[error("no stable equilibrium past force {force:e} N (the path's last stable state)")]
    NoStableEquilibrium {
        /// Largest force (N) at which a stable equilibrium was found.
        force: f64,
        /// The last stable equilibrium.
        last: Box<Solution>,
    },
    /// The force is so large that the membrane strain f / EA would exceed 1: no elastic rod
    /// model applies (the solver is not attempted).
    #[error("force {force:e} N exceeds the axial stiffness EA = {limit:e} N: strains beyond 1")]
    ForceBeyondModel {
        /// The force given (N).
        force: f64,
        /// EA (N).
        limit: f64,
    },
}
