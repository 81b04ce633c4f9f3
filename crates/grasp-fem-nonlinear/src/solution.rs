//! The result of a nonlinear solve and its convergence record.

use grasp_geom::Vec2;

/// Which iterative method produced a [`Solution`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// Newton on the exact Hessian with load stepping.
    Newton,
    /// The paper's nonlinear conjugate gradient.
    ConjugateGradient,
}

/// What the equilibrium path met on its way to the requested force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum PathEventKind {
    /// A simple bifurcation: the critical mode moves p across the load (a sway), so the load
    /// does no work on it; the path switched onto the stable branch along that mode. Also an
    /// imperfect one (a shape close to a symmetric one): the mode nearly across the load, the
    /// path turning sharply into the sway with the force rising and every state stable, so
    /// that the path goes on continuously (`jump` 0) on the swayed side.
    Bifurcation,
    /// A limit point (fold): the critical mode moves p along the load; past it the loop jumps
    /// (snaps) to the stable equilibrium it reaches by descending in energy.
    Fold,
}

/// One critical point on the equilibrium path: where the reduced Hessian stopped being
/// positive definite, and what the path did there.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PathEvent {
    /// Bifurcation or fold.
    pub kind: PathEventKind,
    /// The critical force (N), located on the path (regula falsi on the signed eigenvalue
    /// nearest zero by `solve`, on dF/ds by `trace_path`) to a relative width of
    /// [`crate::NewtonParams::critical_tolerance`].
    pub force: f64,
    /// |u · φ(p)| / |φ(p)| of the critical mode φ: 0 for a pure sway, 1 for a mode along the
    /// load. Below [`crate::NewtonParams::bifurcation_alignment`] the event is a bifurcation.
    pub load_alignment: f64,
    /// The jump of p̃ (m) from the last state before the critical point to the state the
    /// path continued from.
    pub jump: f64,
    /// Sideways position cross(u, p̃ − p) (m) on the branch the path continued on (its sign
    /// says to which side p swayed).
    pub sway: f64,
}

/// How a solve went.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveInfo {
    /// The method.
    pub method: Method,
    /// Iterations in total (Newton steps or CG steps, over all load steps).
    pub iterations: usize,
    /// Load steps taken (1 for CG).
    pub load_steps: usize,
    /// Relative residual before each iteration and at the end, in the energy norm: with g the
    /// gradient of the total potential energy, F the load vector and H the tangent (reduced to
    /// the constraints), √|gᵀH⁻¹g| / √(Fᵀ H⁻¹ F) — the Newton decrement over the load's. Its
    /// rounding floor does not grow with N, unlike the force residual below.
    pub residual_history: Vec<f64>,
    /// Force residual ‖g + Cᵀλ‖₂ / ‖F‖₂ (least-squares multipliers λ) at the same iterates.
    /// Its rounding floor grows like N (about 2e-10 at N = 500 on the ring): the membrane strain
    /// of a stiff loop is a small difference of large displacements.
    pub force_residual_history: Vec<f64>,
    /// Total potential energy (J) of each accepted iterate, in order (dimensionless increments
    /// are exact, see `docs/mechanics.md`).
    pub energy_history: Vec<f64>,
    /// Indices into `energy_history` where a load level begins (the load, hence the potential,
    /// changes there); within a level the energy never increases.
    pub energy_step_starts: Vec<usize>,
    /// Final relative residual.
    pub relative_residual: f64,
    /// Total potential energy at the end (J).
    pub energy: f64,
    /// Whether the final state satisfies the tolerance (false only inside an error).
    pub converged: bool,
    /// Critical points the path passed, in order of force (empty for a path that stayed on
    /// its first stable branch).
    pub events: Vec<PathEvent>,
}

impl SolveInfo {
    /// The record of a plain Newton solve judged by one final residual: `iterations` steps,
    /// `load_steps` load steps, relative residual `residual` and energy `energy` (J) at the end.
    pub(crate) fn newton_once(
        iterations: usize,
        load_steps: usize,
        residual: f64,
        energy: f64,
        converged: bool,
    ) -> Self {
        Self {
            method: Method::Newton,
            iterations,
            load_steps,
            residual_history: vec![residual],
            force_residual_history: vec![residual],
            energy_history: vec![energy],
            energy_step_starts: vec![0],
            relative_residual: residual,
            energy,
            converged,
            events: Vec::new(),
        }
    }
}

/// A deformed equilibrium of one squeeze at one force, in the user's units.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The squeezing force f (N).
    pub force: f64,
    /// q on the mesh curve.
    pub q: Vec2,
    /// p on the mesh curve.
    pub p: Vec2,
    /// The displaced contact p̃.
    pub p_tilde: Vec2,
    /// Unit squeezing direction u = (q − p)/|q − p|.
    pub direction: Vec2,
    /// Deformed unit tangent at q.
    pub tangent_q: Vec2,
    /// Deformed unit tangent at p̃.
    pub tangent_p: Vec2,
    /// The couple (N m, counter-clockwise positive) that the still finger applies to hold q's
    /// tangent; `None` where no such constraint exists (`MeanRotation`). In the `Point` model it
    /// is the (G2) residual: it equals −(p̃ − q) × f exactly for the objective energy.
    pub couple_q: Option<f64>,
    /// The couple at p (N m) in the `Clamped` model.
    pub couple_p: Option<f64>,
    /// Dimensionless displacement unknowns (two per basis function, lengths over L).
    pub dofs: Vec<f64>,
    /// Convergence record.
    pub info: SolveInfo,
}
