//! Low level: the building blocks of the finite element method, for code that assembles its
//! own systems (the nonlinear layer shares [`basis`] and [`mesh`]) or checks the engine
//! against the paper's literal method ([`dense`]).
//!
//! Nothing here is needed to compute a compliance or a grasp: [`FemEngine`](super::FemEngine)
//! and the [`LinearEngine`](crate::LinearEngine) trait are the API for that. These modules
//! follow the method's internals and may change with them.
//!
//! - [`mesh`]: the resampled middle curve, the displacement space with contact knots,
//!   quadrature points carrying geometry, and load/constraint rows at curve points;
//! - [`basis`]: periodic cubic B-spline bases on arbitrary knots;
//! - [`element`]: strains (2), (3) and the stiffness of energy (4) at a quadrature point;
//! - [`assembly`]: the periodic block-banded stiffness K;
//! - [`constraint`]: the q-constrained system (border elimination, banded LDLᵀ, selected
//!   inversion);
//! - [`dense`]: the paper's dense inverse per q, as a reference.

pub mod assembly;
pub mod basis;
pub mod constraint;
pub mod dense;
pub mod element;
pub mod mesh;
