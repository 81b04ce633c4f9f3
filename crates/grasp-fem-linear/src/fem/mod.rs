//! The cubic B-spline finite element method of the paper, Sections V-A to V-C.
//!
//! - [`FemEngine`]: pair solves with contact knots and the O(N) fixed-finger sweep, the API;
//! - [`low_level`]: the mesh, bases, element, assembly, constrained system and the paper's
//!   dense reference it is built from, for code that assembles its own systems.
//!
//! The mathematics is in `docs/mechanics.md` §1–2.

mod engine;
pub mod low_level;

pub use crate::MIN_SEPARATION;
pub use engine::{
    FemEngine, FemSolution, LINEAR_ROTATION_LIMIT, LINEAR_STRAIN_LIMIT, SweepSpace, UniformFinger,
};
