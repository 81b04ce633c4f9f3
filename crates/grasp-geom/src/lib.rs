//! Geometry of closed planar curves for two-finger squeeze grasping.
//!
//! This crate is the bottom layer of `squeeze-grasp`. It owns everything that is pure geometry:
//! closed curves (uniform periodic cubic B-splines, exact circles and ellipses), their arc-length
//! parametrisation, tangent, inward normal, curvature and its rate, friction cones and the
//! force-closure condition (G1) of the paper, and resampling a curve into the finite-element
//! mesh. It knows nothing of mechanics, files or plotting.
//!
//! Conventions (binding for every layer, see `docs/architecture.md`):
//! - SI units; the crate itself is unit-agnostic but every length is in one unit.
//! - Arc length s = 0 at curve parameter u = 0 and increases with u.
//! - The normal n points into the enclosed region whatever the orientation, and κ is defined by
//!   dt/ds = κ n, so κ > 0 where the curve is locally convex.
//!
//! Main entry points: [`Contour`] (validated curve with its arc-length parametrisation),
//! [`force_closure`] and [`g1_arcs`] / [`G1Solver`] (condition (G1) and, for a fixed finger q,
//! the arcs of p that satisfy it), [`inflections`] and [`monotone_pieces`], and, behind the
//! `proptest` feature, bounded shape strategies in `strategies`.

pub mod arc;
pub mod bspline;
pub mod closure;
pub mod cone;
pub mod conic;
pub mod contour;
pub mod curve;
pub mod error;
pub mod fit;
pub mod frame;
pub mod inflection;
mod intersect;
pub mod parametric;
pub mod quadrature;
#[cfg(feature = "proptest")]
pub mod strategies;

pub use arc::{ArcInterval, wrap_arc_length};
pub use bspline::CubicBSpline;
#[allow(deprecated)]
pub use closure::force_closure;
pub use closure::{ForceClosure, G1Solver, force_closure_at, force_closure_of, g1_arcs};
pub use cone::FrictionCone;
pub use conic::{Circle, Ellipse};
pub use contour::{Contour, CurvePoint, Orientation, Piece};
pub use curve::Curve;
pub use error::GeomError;
pub use fit::{FitParams, FittedCurve, fit_closed};
pub use frame::CentredFrame;
pub use inflection::{inflections, monotone_pieces};
pub use parametric::{CurveJet, ParametricCurve, RigidMotion, cross};

/// Planar vector type used throughout the workspace.
pub type Vec2 = nalgebra::Vector2<f64>;
