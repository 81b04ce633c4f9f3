//! Synthesis of every two-finger squeeze grasp of a deformable planar loop (Section IV of the
//! paper).
//!
//! Builds on `grasp-geom` (arc length, friction cones, the (G1) arcs) and on the linear engines
//! of `grasp-fem-linear` (the compliance B at p while q is held, whose eigenvectors decide
//! (G2)). Given a shape, a material, μ, a contact model and a discretisation N, it:
//! - places the still finger at s_q = i L / N, i = 0..N−1 (in parallel, deterministically),
//!   finds the (G1) arcs of p, samples the (G2) residual on them and refines every sign change
//!   in continuous arc length (Section IV-A);
//! - reports a degenerate graspable region where the residual vanishes identically (a circle in
//!   the `Clamped` model), decided with the engine's own error bound;
//! - traces maximal pairs of graspable segments and the function ω on each (Section IV-B), by
//!   following the zero curves of the residual through the grid of samples (folds included).
//!
//! It does not solve large deformations (`grasp-fem-nonlinear` verifies a grasp under a given
//! force), read files or plot. The method is described in `docs/mechanics.md`, section 5.

mod at_force;
mod atlas;
mod error;
mod grasps;
mod params;
mod rank;
mod root;
mod strength;
mod sweep;
#[cfg(test)]
mod test_shapes;
mod trace;

pub use at_force::{DEFAULT_P_SAMPLES, ForceAtlas, ForceGrasp, ForceInfo, ForceParams};
pub use atlas::{AtlasWarning, GraspAtlas, SynthInfo};
pub use error::SynthError;
pub use grasp_fem_linear::EngineKind;
pub use grasp_geom::ArcInterval;
pub use grasps::{ChartPoint, Grasp, GraspRegion, RegionRow, SegmentPair};
/// The arc type of earlier versions: the geometry layer's [`ArcInterval`], under its old name.
pub type ArcSpan = ArcInterval;
pub use params::{AtlasParams, MIN_FINGERS};
pub use rank::{
    HeldGrasp, RankParams, RankedGrasp, Ranking, Resistance, placement_tolerance, rank, resistance,
};
pub use strength::{
    CriticalPoint, FixedTolerance, Strength, StrengthError, StrengthLimit, StrengthParams,
    StrengthPoint, fixed_tolerance, follow_grasp, strength, strength_map,
};
