//! Large deformation of a thin closed elastic loop squeezed by two fingers (Section V-D of the
//! paper), solved by Newton's method.
//!
//! Builds on `grasp-geom` (curves, arc length, frames) and `grasp-fem-linear` (material,
//! contact models, the periodic B-spline basis of the FEM). The strains ε11 and ζ11 of
//! Section V-D make the strain energy a quartic in the nodal displacements; this crate assembles
//! its exact gradient and banded Hessian, solves the constrained equilibrium under a dead load
//! by Newton with an energy-decreasing line search and load stepping (or, for comparison, by the
//! paper's nonlinear conjugate gradient), and checks whether a finger placement is a grasp at a
//! given force. It does not do grasp synthesis (`grasp-synth`) and knows nothing of files.
//!
//! Everything inside is dimensionless (lengths over the perimeter L, forces over EI/L²), so the
//! same shape in mm or in m gives the same answer. The mathematics is in `docs/mechanics.md`,
//! section 4.

mod arclength;
mod banded;
mod cg;
mod constraints;
mod control;
mod energy;
mod error;
mod grasp;
mod kkt;
pub mod mesh;
mod model;
mod newton;
mod solution;
mod squeeze;
pub mod strain;

pub use arclength::{PathLimit, PathPoint, TracedPath};
pub use cg::CgParams;
pub use control::{BranchState, ContactReaction, ControlledSolution};
pub use error::NonlinearError;
pub use grasp::{ForceLimit, GraspCheck, GraspLimit, GraspParams, NearestGrasp, g2_offset};
pub use model::{NonlinearModel, Support};
pub use newton::NewtonParams;
pub use solution::{Method, PathEvent, PathEventKind, Solution, SolveInfo};
pub use squeeze::Squeeze;
pub use strain::Bending;
