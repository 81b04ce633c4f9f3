//! The cubic B-spline finite element method of the paper, Sections V-A to V-C.
//!
//! - [`mesh`]: the resampled middle curve, the displacement space with contact knots,
//!   quadrature points carrying geometry, and load/constraint rows at curve points (the stable
//!   interface shared with `grasp-fem-nonlinear`);
//! - [`basis`]: periodic cubic B-spline bases on arbitrary knots;
//! - [`element`]: strains (2), (3) and the stiffness of energy (4) at a quadrature point;
//! - [`assembly`]: the periodic block-banded stiffness K;
//! - [`constraint`]: the q-constrained system (border elimination, banded LDLᵀ, selected
//!   inversion);
//! - [`FemEngine`]: pair solves with contact knots and the O(N) fixed-finger sweep;
//! - [`dense`]: the paper's dense inverse per q, as a reference.
//!
//! The mathematics is in `docs/mechanics.md` §1–2.

pub mod assembly;
pub mod basis;
pub mod constraint;
pub mod dense;
pub mod element;
mod engine;
pub mod mesh;

pub use engine::{
    FemEngine, FemSolution, LINEAR_ROTATION_LIMIT, LINEAR_STRAIN_LIMIT, MIN_SEPARATION, SweepSpace,
    UniformFinger,
};
