//! Linear elasticity of a thin closed curved rod squeezed by two fingers.
//!
//! Builds on `grasp-geom` (curves, arc length, frames). Two engines answer the same question —
//! the compliance of the squeezed contact p while the still contact q is held — behind the
//! [`LinearEngine`] trait:
//! - [`exact`]: the classical in-plane curved-beam solution by the unit-load method, O(1) per
//!   finger pair after O(N) prefix sums; no mesh, no discretisation error;
//! - [`fem`]: the paper's cubic B-spline finite element method (Sections V-A to V-C), with both
//!   contact models, the O(N) sweep over p for a fixed q, and the paper's dense inverse as a
//!   reference.
//!
//! This crate is not about synthesis (see `grasp-synth`) nor large deformation
//! (`grasp-fem-nonlinear`). The mathematics is in `docs/mechanics.md`.

pub mod exact;
pub mod fem;
mod model;

pub use model::{
    Compliance, ContactModel, EngineKind, FemError, FixedFinger, G2Measure, LinearEngine,
    MIN_SEPARATION, Material, g2_offset, linear_limit_factor,
};
