//! The strength of a linear grasp: how hard it can be squeezed before it is lost under large
//! deformation (`docs/mechanics.md`, section 8).
//!
//! A linear grasp G(p, q) is force-independent; under the nonlinear model the root of the (G2)
//! offset in s_p moves with the force. [`strength`] follows that root from F = 0 (q held still,
//! p re-solved at each force step from the previous root) and reports the largest force F* up
//! to which the grasp exists, is a stable equilibrium of its own load path and satisfies (G1)
//! on the deformed shape, and what ends it. A critical point or a fold is named only when the
//! solver located or the offset showed it; a path the solver merely could not continue ends as
//! [`StrengthLimit::SolverFailure`], F* then a lower bound. For the placement held fixed it also
//! reports the force at which the offset first exceeds a tolerance.

use grasp_fem_nonlinear::{
    GraspCheck, GraspParams, NewtonParams, NonlinearError, NonlinearModel, PathEventKind, Squeeze,
};
use rayon::prelude::*;

use crate::{GraspAtlas, SynthError};

/// Dimensionless force of the solve that measures the linear compliance along u.
const LINEAR_PROBE: f64 = 1e-6;

/// Smallest load step (fraction of the target) of a solve along the followed path.
const PATH_MIN_LOAD_STEP: f64 = 2e-2;

/// A root equilibrium found by continuation is confirmed when the placement's load path from
/// rest reaches p̃ within this fraction of |pq| of it (both are solved to the Newton
/// tolerance; another equilibrium lies much farther).
const CONFIRM_DISTANCE: f64 = 1e-6;

/// First secant step of a continued root search (fraction of L): short, because next to a
/// critical point of the root curve the offset changes fast with s_p (the sway's sensitivity
/// to the placement grows as the eigenvalue vanishes), and the state of a nearby placement
/// must stay a good start for Newton.
const WARM_SECANT_STEP: f64 = 1e-5;

/// Continuation substeps tried within one force step before the root curve counts as lost.
const MAX_CUTS: usize = 6;

/// A continuation substep goes this fraction of the way to the step's force.
const SUBSTEP: f64 = 0.5;

/// Parameters of [`strength`]. Forces are relative to EI / L², lengths to the perimeter L.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrengthParams {
    /// Largest dimensionless force F L² / EI searched. Default 1e4.
    pub max_load: f64,
    /// The search also stops at the force at which linear theory would move p by this
    /// fraction of |pq| (1 = p̃ at q: the natural scale of a grasp's forces). Default 1.
    pub max_approach: f64,
    /// Equal force steps from 0 to `max_load` along which the root is followed before the end
    /// is bisected. Default 12.
    pub steps: usize,
    /// The end F* is located by bisection until the bracket is narrower than this fraction of
    /// its lower end. Default 1e-3.
    pub force_accuracy: f64,
    /// Largest fibre strain |ε11| + |ζ11| h / 2 accepted; beyond it the quartic energy is no
    /// longer a fair material model for most elastomers. Default 0.1.
    pub strain_limit: f64,
    /// Tolerance on |offset| (the distance of p̃ from the line pq over |pq|) for the placement
    /// held fixed. Default 1e-3.
    pub offset_tolerance: f64,
    /// The root search in s_p stops when |offset| falls below this (the rounding level of a
    /// converged solve). Default 1e-10.
    pub root_offset: f64,
    /// The root search also stops when its step is below this fraction of L. Default 1e-9.
    pub root_tolerance: f64,
    /// Farthest the root may move within one force step (fraction of L); a larger move means
    /// the root was lost (a fold in s_p) and another one caught. Default 0.02.
    pub max_shift_per_step: f64,
    /// Secant iterations per root. Default 20.
    pub max_root_iterations: usize,
    /// The nonlinear solver.
    pub newton: NewtonParams,
}

impl Default for StrengthParams {
    fn default() -> Self {
        Self {
            max_load: 1e4,
            max_approach: 1.0,
            steps: 12,
            force_accuracy: 1e-3,
            strain_limit: 0.1,
            offset_tolerance: 1e-3,
            root_offset: 1e-10,
            root_tolerance: 1e-9,
            max_shift_per_step: 0.02,
            max_root_iterations: 20,
            newton: NewtonParams::default(),
        }
    }
}

impl StrengthParams {
    /// Checks every field.
    ///
    /// # Errors
    /// [`StrengthError::InvalidParameter`] naming the first bad one.
    pub fn validate(&self) -> Result<(), StrengthError> {
        let bad = |name, value: f64| Err(StrengthError::InvalidParameter { name, value });
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(self.max_load) {
            return bad("max_load", self.max_load);
        }
        if !positive(self.max_approach) {
            return bad("max_approach", self.max_approach);
        }
        if self.steps == 0 {
            return bad("steps", 0.0);
        }
        if !(positive(self.force_accuracy) && self.force_accuracy < 1.0) {
            return bad("force_accuracy", self.force_accuracy);
        }
        if !positive(self.strain_limit) {
            return bad("strain_limit", self.strain_limit);
        }
        if !positive(self.offset_tolerance) {
            return bad("offset_tolerance", self.offset_tolerance);
        }
        if !(self.root_offset.is_finite() && self.root_offset >= 0.0) {
            return bad("root_offset", self.root_offset);
        }
        if !(positive(self.root_tolerance) && self.root_tolerance < 1e-2) {
            return bad("root_tolerance", self.root_tolerance);
        }
        if !(positive(self.max_shift_per_step) && self.max_shift_per_step <= 0.5) {
            return bad("max_shift_per_step", self.max_shift_per_step);
        }
        if self.max_root_iterations < 2 {
            return bad("max_root_iterations", self.max_root_iterations as f64);
        }
        self.newton.validate()?;
        Ok(())
    }

    /// The grasp check along the path: no branch switching, so the first loss of stability
    /// ends the solve at its last stable force (cheaper than locating and switching).
    fn grasp_params(&self, friction: f64) -> GraspParams {
        let newton = NewtonParams {
            switch_branches: false,
            // Past a critical point the load step is cut to this before the solve gives
            // up; the bisection, not the solver, locates the end.
            min_load_step: self.newton.min_load_step.max(PATH_MIN_LOAD_STEP),
            ..self.newton
        };
        GraspParams {
            newton,
            ..GraspParams::new(friction)
        }
    }
}

/// Everything that can go wrong in a strength computation.
#[derive(Debug, Clone, thiserror::Error)]
#[non_exhaustive]
pub enum StrengthError {
    /// A parameter is out of its documented range.
    #[error("strength parameter {name} is invalid: {value}")]
    InvalidParameter {
        /// Name of the field.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// The nonlinear layer refused the input (a bad placement or parameter).
    #[error(transparent)]
    Nonlinear(#[from] NonlinearError),
    /// The linear layer failed.
    #[error(transparent)]
    Synth(#[from] SynthError),
}

/// What ends the range of forces of a grasp.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum StrengthLimit {
    /// Still a grasp at the largest force searched.
    None,
    /// (G1) fails on the undeformed shape: not a grasp at any force.
    ForceClosure,
    /// The root of the offset in s_p disappears (a fold of the root curve in s_p), shown by the
    /// offset at the first lost force: one sign at the last root and on either side of it, and
    /// a parabola through the three whose minimum of |offset| stays above zero.
    RootFold,
    /// The equilibrium path of the placement meets a bifurcation (a sway): past it the loop
    /// leaves the branch on which p̃ stays on the line pq. Only from a located critical point
    /// ([`Strength::critical`]): one the solver located with its mode across the load, or one
    /// of the root curve (where its equilibria turn unstable) whose mode is across the load or
    /// past which the placement's traced path stays stable with the force rising.
    Bifurcation,
    /// The equilibrium path meets a limit point in force (a snap), or no stable equilibrium past
    /// a located critical point. Only from a located critical point ([`Strength::critical`]):
    /// one the solver located with its mode not across the load, or one of the root curve
    /// past which the placement's traced path folds.
    Instability,
    /// Segment p̃q leaves a friction cone of the deformed shape.
    FrictionCone,
    /// The largest fibre strain passes [`StrengthParams::strain_limit`].
    StrainLimit,
    /// p̃ reaches q, or the deformed loop passes through a finger.
    FingerReached,
    /// The solver gave up (no convergence, a load path cut to its smallest step with no
    /// critical point located, a root search lost with no fold shown): no verdict on the
    /// grasp, F* is only a lower bound of its strength.
    SolverFailure,
}

impl StrengthLimit {
    /// Lower-case name, as used in files and text.
    pub fn name(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::ForceClosure => "force_closure",
            Self::RootFold => "root_fold",
            Self::Bifurcation => "bifurcation",
            Self::Instability => "instability",
            Self::FrictionCone => "friction_cone",
            Self::StrainLimit => "strain_limit",
            Self::FingerReached => "finger_reached",
            Self::SolverFailure => "solver_failure",
        }
    }
}

/// One force step of the followed grasp.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StrengthPoint {
    /// Force (N).
    pub force: f64,
    /// Arc length of the root p at that force.
    pub s_p: f64,
    /// The (G2) offset there (≈ 0).
    pub offset: f64,
    /// (p̃ − p)·u / |pq|.
    pub along: f64,
    /// Smaller of the two deformed friction-cone margins (rad).
    pub deformed_margin: f64,
    /// Largest fibre strain.
    pub max_strain: f64,
}

/// The fixed placement's tolerance force.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FixedTolerance {
    /// The force (N) at which |offset| of the placement held fixed reaches
    /// [`StrengthParams::offset_tolerance`] (to the bisection accuracy), if it does before
    /// `searched_to`.
    pub force: Option<f64>,
    /// Largest force (N) at which the fixed placement's path was solved: the search's end, or
    /// where the path stopped being stable.
    pub searched_to: f64,
}

/// A critical point where a grasp's range ends: the eigenvalue of the reduced stiffness nearest
/// zero driven to zero between two converged states, its force located to
/// [`NewtonParams::critical_tolerance`], on a placement's equilibrium path (by the solver) or
/// along the root curve (by the continuation of [`strength`], between root equilibria).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CriticalPoint {
    /// The critical force (N).
    pub force: f64,
    /// A bifurcation (the critical mode moves p across the load) or a fold (along it).
    pub kind: PathEventKind,
    /// |u · φ(p)| / |φ(p)| of the critical mode φ (below
    /// [`NewtonParams::bifurcation_alignment`] for a bifurcation, or above it for an imperfect
    /// one, a point the path passes with the force rising); `None` when no stable
    /// equilibrium was found past the point, so the mode was not classified and the point
    /// counts as a fold.
    pub load_alignment: Option<f64>,
}

/// The strength of one grasp.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Strength {
    /// Arc length of q.
    pub s_q: f64,
    /// Arc length of p at F = 0 (the placement given).
    pub s_p: f64,
    /// F* (N): the grasp, followed along its root, holds for every force up to it (only a lower
    /// bound of the strength for [`StrengthLimit::SolverFailure`]).
    pub force: f64,
    /// The force (N) at which it was found lost (F* < `fails_at`; equal to F* for
    /// [`StrengthLimit::None`] and [`StrengthLimit::ForceClosure`]).
    pub fails_at: f64,
    /// What ends it.
    pub limited_by: StrengthLimit,
    /// The root p at F*.
    pub s_p_at_limit: f64,
    /// Its shift from the given p (arc length, signed).
    pub shift_at_limit: f64,
    /// The critical point the solver located where the path was lost, for
    /// [`StrengthLimit::Bifurcation`] and [`StrengthLimit::Instability`] (and only for them).
    pub critical: Option<CriticalPoint>,
    /// The followed root at each accepted force, in order of force.
    pub path: Vec<StrengthPoint>,
    /// The placement held fixed.
    pub fixed: FixedTolerance,
    /// Nonlinear solves used.
    pub solves: usize,
}

/// The outcome of one force for the followed root.
enum Verdict {
    Ok(StrengthPoint),
    Lost(StrengthLimit),
    /// The root curve, continued from the last accepted root, reached an equilibrium with zero
    /// offset that is not stable: a critical point of the root curve lies in between.
    Unstable(Warm),
}

/// A root equilibrium of the followed grasp (or a state of the continuation's root search),
/// the start of the continuation to the next force: the placement, its state, the direction
/// to predict along, and the signed eigenvalue of its reduced stiffness nearest zero with its
/// mode.
#[derive(Clone)]
struct Warm {
    force: f64,
    s: f64,
    /// The force across u (N) that holds p̃ on the line pq: zero at a root.
    side: f64,
    dofs: Vec<f64>,
    /// dx/dF to predict the next state along: the held load tangent, or once the root has
    /// been continued, the secant of the root curve ([`along_root`]).
    tangent: Vec<f64>,
    /// The eigenvalue of the free reduced Hessian nearest zero (signed).
    mu: f64,
    /// Its negative eigenvalues.
    unstable: usize,
    /// u · φ(p) / |φ(p)| of the mode of `mu`, signed (φ swaying p to the left of u).
    mode_along: f64,
    /// That unit mode.
    mode: Vec<f64>,
}

struct Follower<'a> {
    model: &'a NonlinearModel,
    s_q: f64,
    params: &'a StrengthParams,
    grasp: GraspParams,
    l: f64,
    solves: usize,
    /// The last stable force of the last placement found unstable.
    last_critical: Option<f64>,
    /// The last accepted root equilibrium, when the root curve is being continued.
    warm: Option<Warm>,
    /// The critical point of the root curve located by continuation, if any.
    located: Option<CriticalPoint>,
    /// The force, root and state of the last root accepted by a search from rest, from which
    /// the continuation restarts.
    rest_seed: Option<(f64, f64, Vec<f64>)>,
}

impl Follower<'_> {
    /// The check of placement (s_q, s) at force f; solver failures that are physics become
    /// verdicts.
    fn check(
        &mut self,
        s: f64,
        f: f64,
    ) -> Result<Result<GraspCheck, StrengthLimit>, StrengthError> {
        self.solves += 1;
        let sq = self.model.squeeze(self.s_q, s)?;
        match sq.check_grasp(f, &self.grasp) {
            Ok(c) => Ok(Ok(c)),
            Err(
                NonlinearError::LimitPoint { force, .. }
                | NonlinearError::NoStableEquilibrium { force, .. },
            ) => {
                self.last_critical = Some(force);
                Ok(Err(StrengthLimit::Instability))
            }
            Err(NonlinearError::NoConvergence { .. } | NonlinearError::SingularTangent { .. }) => {
                Ok(Err(StrengthLimit::SolverFailure))
            }
            Err(NonlinearError::ForceBeyondModel { .. }) => Ok(Err(StrengthLimit::StrainLimit)),
            Err(e) => Err(e.into()),
        }
    }

    /// Whether the root equilibrium `c` of squeeze `sq` is physical and within the model: p̃
    /// short of q and the loop clear of the fingers, the segment in both deformed friction
    /// cones, the strain below `strain_limit`. The largest fibre strain, or what fails first.
    fn physical(
        &self,
        sq: &Squeeze,
        c: &GraspCheck,
    ) -> Result<Result<f64, StrengthLimit>, StrengthError> {
        if c.g2_along >= 1.0 || sq.loop_crosses_fingers(&c.solution) {
            return Ok(Err(StrengthLimit::FingerReached));
        }
        if c.deformed_margin_p < 0.0 || c.deformed_margin_q < 0.0 {
            return Ok(Err(StrengthLimit::FrictionCone));
        }
        let strain = sq.max_strain(&c.solution)?;
        if strain > self.params.strain_limit {
            return Ok(Err(StrengthLimit::StrainLimit));
        }
        Ok(Ok(strain))
    }

    /// The root of the offset in s_p at force f by the secant method from `guess`, within
    /// `max_shift_per_step` of `from`.
    fn root(
        &mut self,
        from: f64,
        guess: f64,
        f: f64,
    ) -> Result<Result<(f64, GraspCheck), StrengthLimit>, StrengthError> {
        let p = self.params;
        let window = p.max_shift_per_step * self.l;
        let mut a = guess;
        let mut ca = match self.check(a, f)? {
            Ok(c) => c,
            Err(why) => return Ok(Err(why)),
        };
        if ca.g2_offset.abs() <= p.root_offset {
            return Ok(Ok((a, ca)));
        }
        let mut b = a + 1e-3 * self.l;
        for _ in 0..p.max_root_iterations {
            let cb = match self.check(b, f)? {
                Ok(c) => c,
                Err(why) => return Ok(Err(why)),
            };
            if cb.g2_offset.abs() <= p.root_offset || (b - a).abs() <= p.root_tolerance * self.l {
                return Ok(Ok((b, cb)));
            }
            let (fa, fb) = (ca.g2_offset, cb.g2_offset);
            if fa == fb {
                return Ok(Err(StrengthLimit::RootFold));
            }
            let next = b - fb * (b - a) / (fb - fa);
            if !next.is_finite() || (next - from).abs() > window {
                return Ok(Err(StrengthLimit::RootFold));
            }
            (a, ca, b) = (b, cb, next);
        }
        Ok(Err(StrengthLimit::RootFold))
    }

    /// Whether the offset at force `f` demonstrably has no root near `s0` (the root at the last
    /// force verified, just below f), i.e. the root curve folded back in s_p in between: the
    /// offset at s0 and s0 ± h (h a quarter of the step window) has one sign, and so has the
    /// parabola through the three at its minimum of |offset|, which lies within 2 h of s0. Anything else
    /// (a sign change, a failed solve, an extremum out of reach) is no demonstration.
    fn fold_in_s_p(&mut self, s0: f64, f: f64) -> Result<bool, StrengthError> {
        let h = 0.25 * self.params.max_shift_per_step * self.l;
        let mut o = [0.0; 3];
        for (k, ds) in [-h, 0.0, h].into_iter().enumerate() {
            match self.check(s0 + ds, f)? {
                Ok(c) => o[k] = c.g2_offset,
                Err(_) => return Ok(false),
            }
        }
        let same = o.iter().all(|v| *v > 0.0) || o.iter().all(|v| *v < 0.0);
        // o(s0 + t h) ≈ o0 + b t + c t² with b = (o₊ − o₋)/2, c = (o₊ + o₋)/2 − o0.
        let (b, c) = (0.5 * (o[2] - o[0]), 0.5 * (o[2] + o[0]) - o[1]);
        // A fold leaves |o| a minimum above zero: the parabola curves away from zero.
        if !same || c.signum() != o[1].signum() {
            return Ok(false);
        }
        let t = -b / (2.0 * c);
        let extremum = o[1] + b * t + c * t * t;
        Ok(t.abs() <= 2.0 && extremum.signum() == o[1].signum() && extremum != 0.0)
    }

    /// The equilibrium of placement (s_q, s) at force f on the branch through `guess` (plain
    /// Newton, stable or not), its grasp check and its continuation data; `None` when Newton
    /// does not converge there.
    fn settle(
        &mut self,
        s: f64,
        guess: &[f64],
        mode: Option<&[f64]>,
        f: f64,
    ) -> Result<Option<(GraspCheck, Warm)>, StrengthError> {
        self.solves += 1;
        let sq = self.model.squeeze(self.s_q, s)?;
        match sq.settle_on_line(guess, f, mode, &self.grasp.newton) {
            Ok(b) => {
                let m = b.mode_at_p;
                let mode_along = if m.norm() > 0.0 {
                    m.dot(&b.solution.direction) / m.norm()
                } else {
                    1.0
                };
                let warm = Warm {
                    force: f,
                    s,
                    side: b.side_force,
                    dofs: b.solution.dofs.clone(),
                    tangent: b.tangent,
                    mu: b.lowest_eigenvalue,
                    unstable: b.unstable_modes,
                    mode_along,
                    mode: b.mode,
                };
                Ok(Some((sq.grasp_of(b.solution, &self.grasp), warm)))
            }
            Err(
                NonlinearError::NoConvergence { .. }
                | NonlinearError::SingularTangent { .. }
                | NonlinearError::ForceBeyondModel { .. },
            ) => Ok(None),
            Err(e) => Err(e.into()),
        }
    }

    /// The root of the offset in s_p at force f continued from the root equilibrium `from`.
    /// Each placement is solved with p̃ held on the line pq ([`Squeeze::settle_on_line`]) and
    /// the root is where the holding force across u vanishes (then the held equilibrium is the
    /// free one, with zero offset): the secant method on that force from `guess`, stopping as
    /// [`Self::root`] does (the force below `root_offset` of f, or a step below
    /// `root_tolerance`), each iterate's equilibrium found by plain Newton from the previous
    /// one (the first from `from` moved along the root curve's tangent). Unlike the offset of
    /// the free equilibrium, which next to a critical point of the root curve changes faster
    /// and faster with s_p (the sway's response to a misplacement grows as the eigenvalue
    /// vanishes), the holding force stays a regular function of s_p there, so the root curve is
    /// followed through the critical point onto the unstable side. `None` when an iterate does
    /// not converge or the root leaves the step window.
    ///
    /// [`Squeeze::settle_on_line`]: grasp_fem_nonlinear::Squeeze::settle_on_line
    fn root_warm(
        &mut self,
        from: &Warm,
        guess: f64,
        f: f64,
    ) -> Result<Option<(f64, GraspCheck, Warm)>, StrengthError> {
        let p = self.params;
        let window = p.max_shift_per_step * self.l;
        let pred: Vec<f64> = from
            .dofs
            .iter()
            .zip(&from.tangent)
            .map(|(x, t)| x + (f - from.force) * t)
            .collect();
        let mut a = guess;
        let Some((ca, mut wa)) = self.settle(a, &pred, Some(&from.mode), f)? else {
            return Ok(None);
        };
        let small = p.root_offset * f;
        if wa.side.abs() <= small {
            return Ok(Some((a, ca, along_root(from, wa))));
        }
        let mut b = a + WARM_SECANT_STEP * self.l;
        for _ in 0..p.max_root_iterations {
            let Some((cb, wb)) = self.settle(b, &wa.dofs, Some(&wa.mode), f)? else {
                return Ok(None);
            };
            if wb.side.abs() <= small || (b - a).abs() <= p.root_tolerance * self.l {
                return Ok(Some((b, cb, along_root(from, wb))));
            }
            let (fa, fb) = (wa.side, wb.side);
            if fa == fb {
                return Ok(None);
            }
            let next = b - fb * (b - a) / (fb - fa);
            if !next.is_finite() || (next - from.s).abs() > window {
                return Ok(None);
            }
            (a, wa, b) = (b, wb, next);
        }
        Ok(None)
    }

    /// The verdict where the continued root curve reached the equilibrium `hi` that is not
    /// stable: the critical point located in between (also kept in `located`, its force as
    /// `last_critical` so that the end's bisection tries it first), or, if it cannot be
    /// located, an instability for the classification from rest to name.
    fn critical_verdict(&mut self, hi: Warm) -> Result<StrengthLimit, StrengthError> {
        Ok(match self.locate_critical(hi)? {
            Some(c) => {
                self.located = Some(c);
                self.last_critical = Some(c.force);
                limit_of(c.kind)
            }
            None => StrengthLimit::Instability,
        })
    }

    /// Follows the root to force f by continuation from the last accepted root equilibrium
    /// (see [`Self::root_warm`]); the root found is accepted only once the placement's own load
    /// path from rest reaches the same equilibrium (one solve from rest per force). Where the
    /// continuation fails or is not confirmed, the root is searched from rest ([`Self::at`]).
    fn at_warm(&mut self, f: f64, path: &[StrengthPoint]) -> Result<Verdict, StrengthError> {
        let last = path[path.len() - 1];
        if self.warm.is_none() {
            // Restart the continuation from the last root the search from rest accepted.
            if let Some((force, s, dofs)) = self.rest_seed.take() {
                if force == last.force && s == last.s_p {
                    self.warm = self.settle(s, &dofs, None, force)?.map(|(_, w)| w);
                }
            }
        }
        let Some(w) = self.warm.clone() else {
            return self.at(f, path);
        };
        let guess = extrapolated_root(path, f);
        // Continuation substeps (not part of the path) where the step is too long for Newton
        // from the tangent predictor.
        let mut from = w;
        let mut target = f;
        let mut cuts = 0;
        let (s, c, next) = loop {
            let slope = if from.force > last.force {
                (from.s - last.s_p) / (from.force - last.force)
            } else {
                (guess - last.s_p) / (f - last.force)
            };
            let g = from.s + slope * (target - from.force);
            match self.root_warm(&from, g, target)? {
                Some(r) if target == f => break r,
                Some((_, _, wm)) if wm.unstable > 0 => return Ok(Verdict::Unstable(wm)),
                Some((_, _, wm)) => {
                    from = wm;
                    target = f;
                }
                None if cuts < MAX_CUTS => {
                    cuts += 1;
                    target = from.force + SUBSTEP * (target - from.force);
                }
                // The continuation lost the root: the search from rest decides.
                None => {
                    self.warm = None;
                    return self.at(f, path);
                }
            }
        };
        if next.unstable > 0 {
            return Ok(Verdict::Unstable(next));
        }
        let sq = self.model.squeeze(self.s_q, s)?;
        let strain = match self.physical(&sq, &c)? {
            Ok(strain) => strain,
            Err(why) => return Ok(Verdict::Lost(why)),
        };
        // The load path from rest must reach this equilibrium.
        let pq = (c.solution.q - c.solution.p).norm();
        let confirmed = match self.check(s, f)? {
            Ok(c0) => {
                c0.solution.info.events.is_empty()
                    && (c0.solution.p_tilde - c.solution.p_tilde).norm() <= CONFIRM_DISTANCE * pq
            }
            // Load steps can give up where the path turns sharply (next to a critical point):
            // the path itself, traced from rest by pseudo-arclength steps, decides.
            Err(_) => {
                self.solves += 1;
                match sq.trace_path(
                    grasp_fem_nonlinear::PathLimit::Force(f),
                    &self.params.newton,
                ) {
                    Ok(t) => {
                        t.folds.is_empty()
                            && t.points.iter().all(|p| p.unstable_modes == 0)
                            && t.points.windows(2).all(|w| w[1].force >= w[0].force)
                            && (t.end.force - f).abs() <= 1e-9 * f
                            && (t.end.p_tilde - c.solution.p_tilde).norm() <= CONFIRM_DISTANCE * pq
                    }
                    Err(
                        NonlinearError::NoConvergence { .. }
                        | NonlinearError::SingularTangent { .. }
                        | NonlinearError::ForceBeyondModel { .. },
                    ) => false,
                    Err(e) => return Err(e.into()),
                }
            }
        };
        if !confirmed {
            self.warm = None;
            return self.at(f, path);
        }
        self.warm = Some(next);
        Ok(Verdict::Ok(point_of(f, s, &c, strain)))
    }

    /// Locates the critical point of the root curve between the last accepted root
    /// equilibrium (stable) and `hi` (a root equilibrium that is not): regula falsi (Illinois)
    /// on the signed eigenvalue nearest zero of the root equilibria, each found by continuation
    /// from the stable end, to a relative width `critical_tolerance`. The critical mode's load
    /// alignment there names it: below `bifurcation_alignment` the zero-offset equilibrium
    /// loses stability to a sway (the load does no work on the mode: a bifurcation of the
    /// placement's path, the sway growing on either side of it); otherwise a fold. `None` when
    /// a continuation step fails.
    fn locate_critical(&mut self, hi: Warm) -> Result<Option<CriticalPoint>, StrengthError> {
        let Some(mut lo) = self.warm.clone() else {
            return Ok(None);
        };
        let mut hi = hi;
        if !(lo.mu > 0.0 && hi.mu < 0.0) {
            return Ok(None);
        }
        let tol = self.params.newton.critical_tolerance;
        let (mut w_lo, mut w_hi, mut kept) = (1.0f64, 1.0f64, 0i8);
        let mut last_trial = f64::NAN;
        for _ in 0..60 {
            let width = hi.force - lo.force;
            if width <= tol * hi.force {
                break;
            }
            let (a, b) = (w_lo * lo.mu, w_hi * hi.mu);
            let guard = 0.25 * tol * hi.force;
            let trial = (lo.force + width * a / (a - b)).clamp(lo.force + guard, hi.force - guard);
            if (trial - last_trial).abs() <= tol * hi.force {
                break;
            }
            last_trial = trial;
            let t = (trial - lo.force) / width;
            let guess = lo.s + t * (hi.s - lo.s);
            let Some((_, _, w)) = self.root_warm(&lo, guess, trial)? else {
                return Ok(None);
            };
            if w.unstable == 0 && w.mu > 0.0 {
                lo = w;
                if kept == -1 {
                    w_hi *= 0.5;
                }
                (w_lo, kept) = (1.0, -1);
            } else if w.mu < 0.0 {
                hi = w;
                if kept == 1 {
                    w_lo *= 0.5;
                }
                (w_hi, kept) = (1.0, 1);
            } else {
                return Ok(None);
            }
        }
        let t = lo.mu / (lo.mu - hi.mu);
        let force = lo.force + t * (hi.force - lo.force);
        let along = lo.mode_along + t * (hi.mode_along - lo.mode_along);
        let alignment = along.abs();
        let kind = if alignment < self.params.newton.bifurcation_alignment {
            PathEventKind::Bifurcation
        } else {
            PathEventKind::Fold
        };
        Ok(Some(CriticalPoint {
            force,
            kind,
            load_alignment: Some(alignment),
        }))
    }

    /// Follows the root to force f from the last accepted (force, s_p) pair(s).
    fn at(&mut self, f: f64, path: &[StrengthPoint]) -> Result<Verdict, StrengthError> {
        let last = path[path.len() - 1];
        let guess = extrapolated_root(path, f);
        let (s, c) = match self.root(last.s_p, guess, f)? {
            Ok(r) => r,
            Err(why) => return Ok(Verdict::Lost(why)),
        };
        if let Some(e) = c.solution.info.events.first() {
            return Ok(Verdict::Lost(match e.kind {
                PathEventKind::Bifurcation => StrengthLimit::Bifurcation,
                PathEventKind::Fold => StrengthLimit::Instability,
            }));
        }
        let sq = self.model.squeeze(self.s_q, s)?;
        let strain = match self.physical(&sq, &c)? {
            Ok(strain) => strain,
            Err(why) => return Ok(Verdict::Lost(why)),
        };
        let point = point_of(f, s, &c, strain);
        self.rest_seed = Some((f, s, c.solution.dofs));
        Ok(Verdict::Ok(point))
    }
}

/// The root s_p at force `f` predicted from the followed path: the secant extrapolation of the
/// root curve s_p(F) through its last two points (the last root when there is one point).
fn extrapolated_root(path: &[StrengthPoint], f: f64) -> f64 {
    let last = path[path.len() - 1];
    match path.len() {
        1 => last.s_p,
        n => {
            let prev = path[n - 2];
            let slope = (last.s_p - prev.s_p) / (last.force - prev.force);
            last.s_p + slope * (f - last.force)
        }
    }
}

/// The accepted root `c` at force `f` (N) and s_p = `s`, with its largest fibre strain.
fn point_of(f: f64, s: f64, c: &GraspCheck, strain: f64) -> StrengthPoint {
    StrengthPoint {
        force: f,
        s_p: s,
        offset: c.g2_offset,
        along: c.g2_along,
        deformed_margin: c.deformed_margin_p.min(c.deformed_margin_q),
        max_strain: strain,
    }
}

/// The strength of the grasp (s_q, s_p) of `model` with friction coefficient `friction` (μ)
/// at both contacts (see the module docs and `docs/mechanics.md`, section 8). `s_p` should be
/// a linear grasp (a root of the linear (G2) residual); any placement is accepted, and one
/// that is not a root has its root searched near it at the first force step.
///
/// # Errors
/// [`StrengthError::InvalidParameter`] (also for a negative or non-finite `friction`); the
/// nonlinear layer's errors for a bad placement
/// (non-finite, coincident contacts). Solver failures along the path end the range instead
/// ([`StrengthLimit::SolverFailure`]).
///
/// ```
/// use grasp_fem_linear::Material;
/// use grasp_fem_nonlinear::{NonlinearModel, Support};
/// use grasp_geom::{Circle, Contour, Vec2};
/// use grasp_synth::{StrengthLimit, StrengthParams, strength};
/// let r = 4e-3;
/// let ring = Contour::new(Circle::new(Vec2::zeros(), r)?)?;
/// let material = Material::new(1e6, 1e-4, 1e-4)?;
/// let model = NonlinearModel::new(ring, material, 48, Support::Point)?;
/// let l = model.contour().perimeter();
/// let params = StrengthParams { steps: 4, force_accuracy: 1e-2, ..Default::default() };
/// let st = strength(&model, 0.0, 0.5 * l, 1.0, &params)?;
/// // A diametral grasp of a ring holds until the sway bifurcation, P R² / EI ≈ 1.946.
/// let load = st.force * r * r / material.bending_stiffness();
/// assert_eq!(st.limited_by, StrengthLimit::Bifurcation);
/// assert!((load / 1.946 - 1.0).abs() < 2e-2, "{load}");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn strength(
    model: &NonlinearModel,
    s_q: f64,
    s_p: f64,
    friction: f64,
    params: &StrengthParams,
) -> Result<Strength, StrengthError> {
    params.validate()?;
    check_friction(friction)?;
    let l = model.contour().perimeter();
    let unit = model.material().bending_stiffness() / (l * l);
    let mut f_max = params.max_load * unit;
    let mut fol = Follower {
        model,
        s_q,
        params,
        grasp: params.grasp_params(friction),
        l,
        solves: 0,
        last_critical: None,
        warm: None,
        located: None,
        rest_seed: None,
    };
    // (G1) on the undeformed shape, from the rest state.
    let rest = match fol.check(s_p, 0.0)? {
        Ok(c) => c,
        Err(why) => return Ok(ended(s_q, s_p, 0.0, 0.0, why, Vec::new(), fol.solves)),
    };
    if rest.g1_margin_p < 0.0 || rest.g1_margin_q < 0.0 {
        let fixed = FixedTolerance {
            force: None,
            searched_to: 0.0,
        };
        return Ok(Strength {
            fixed,
            ..ended(
                s_q,
                s_p,
                0.0,
                0.0,
                StrengthLimit::ForceClosure,
                Vec::new(),
                fol.solves,
            )
        });
    }
    // The linear compliance along u from one solve at a force far inside the linear range.
    let probe = LINEAR_PROBE * unit;
    if let Ok(c) = fol.check(s_p, probe)? {
        let sol = &c.solution;
        let along = (sol.p_tilde - sol.p).dot(&sol.direction);
        let pq = (sol.q - sol.p).norm();
        if along > 0.0 && pq > 0.0 {
            f_max = f_max.min(params.max_approach * pq * probe / along);
        }
    }
    let mut path = vec![StrengthPoint {
        force: 0.0,
        s_p,
        offset: 0.0,
        along: 0.0,
        deformed_margin: rest.deformed_margin_p.min(rest.deformed_margin_q),
        max_strain: 0.0,
    }];
    // The root curve is continued from the rest state.
    let rest_dofs = vec![0.0; model.squeeze(s_q, s_p)?.dof_count()];
    fol.warm = fol.settle(s_p, &rest_dofs, None, 0.0)?.map(|(_, w)| w);
    let mut end = None;
    for k in 1..=params.steps {
        let f = f_max * k as f64 / params.steps as f64;
        fol.last_critical = None;
        match fol.at_warm(f, &path)? {
            Verdict::Ok(point) => path.push(point),
            Verdict::Lost(why) => {
                end = Some((f, why));
                break;
            }
            Verdict::Unstable(w) => {
                end = Some((f, fol.critical_verdict(w)?));
                break;
            }
        }
    }
    let (force, fails_at, limited_by) = match end {
        None => (f_max, f_max, StrengthLimit::None),
        Some((mut hi, mut why)) => {
            // Bisect between the last accepted force and the first lost one. Where the path
            // lost stability, the solver's last stable force f_c of that placement is tried
            // first, just below and just above (the root moves little over the bracket).
            let acc = params.force_accuracy;
            let mut probes: Vec<f64> = Vec::new();
            let seed = |probes: &mut Vec<f64>, fc: Option<f64>| {
                if let Some(fc) = fc {
                    *probes = vec![fc * (1.0 + 0.25 * acc), fc * (1.0 - 0.25 * acc)];
                }
            };
            seed(&mut probes, fol.last_critical);
            loop {
                let lo = path[path.len() - 1].force;
                if hi - lo <= acc * lo.max(1e-3 * f_max) {
                    break;
                }
                let mid = loop {
                    match probes.pop() {
                        Some(p) if p > lo && p < hi => break p,
                        Some(_) => continue,
                        None => break 0.5 * (lo + hi),
                    }
                };
                fol.last_critical = None;
                match fol.at_warm(mid, &path)? {
                    Verdict::Ok(point) => path.push(point),
                    Verdict::Lost(w) => {
                        hi = mid;
                        why = w;
                        if w == StrengthLimit::Instability {
                            seed(&mut probes, fol.last_critical);
                        }
                    }
                    Verdict::Unstable(w) => {
                        hi = mid;
                        why = match fol.located {
                            Some(c) => limit_of(c.kind),
                            None => fol.critical_verdict(w)?,
                        };
                        seed(&mut probes, fol.last_critical);
                    }
                }
            }
            (path[path.len() - 1].force, hi, why)
        }
    };
    let last = path[path.len() - 1];
    let limited_by =
        if limited_by == StrengthLimit::RootFold && !fol.fold_in_s_p(last.s_p, fails_at)? {
            StrengthLimit::SolverFailure
        } else {
            limited_by
        };
    // A loss of stability, or a solve that gave up, is classified by one branch-switching
    // solve past the end: only a critical point it locates makes the verdict a bifurcation or
    // an instability (a solve that gives up next to a critical point is common, e.g. where
    // the load path needs more iterations than its budget).
    // That solve and the fixed placement's tolerance are independent: they run side by side
    // (a strength's last solves are then not one thread's tail in a parallel map).
    // A critical point of the root curve located by continuation, where the range ended.
    // Only where the range was verified up to it and lost at it (within the bisection's
    // accuracy): elsewhere the range ended for another reason.
    let located = fol.located.filter(|c| {
        limit_of(c.kind) == limited_by
            && c.force >= force * (1.0 - params.force_accuracy)
            && c.force <= fails_at * (1.0 + params.force_accuracy)
    });
    // A mode not across the load (on an asymmetric shape a sway is not exactly across it) is
    // a fold only if the placement's own load path has a limit point there: traced from rest
    // through the critical force, a path that stays stable with the force rising turned into
    // a sway (an imperfect bifurcation), one that turns back in force folds.
    let located = match located {
        Some(c) if c.kind == PathEventKind::Fold => {
            fol.solves += 1;
            let target = (1.0 + CLASSIFY_MARGIN) * fails_at;
            let verdict = traced_through(model, s_q, last.s_p, target, force, params)?;
            match verdict {
                Some(true) => Some(CriticalPoint {
                    kind: PathEventKind::Bifurcation,
                    ..c
                }),
                Some(false) => Some(c),
                None => None,
            }
        }
        other => other,
    };
    let limited_by = located.map_or(limited_by, |c| limit_of(c.kind));
    let classify = located.is_none()
        && matches!(
            limited_by,
            StrengthLimit::Instability | StrengthLimit::SolverFailure
        );
    let (mut classify_solves, mut fixed_solves) = (0, 0);
    let (classified, fixed) = rayon::join(
        || {
            if classify {
                classify_critical(
                    model,
                    s_q,
                    last.s_p,
                    (force, fails_at),
                    params,
                    &mut classify_solves,
                )
            } else {
                Ok((limited_by, None))
            }
        },
        || fixed_tolerance(model, s_q, s_p, fails_at, params, &mut fixed_solves),
    );
    let (limited_by, critical) = match located {
        Some(c) => (limited_by, Some(c)),
        None => classified?,
    };
    let fixed = fixed?;
    fol.solves += classify_solves + fixed_solves;
    Ok(Strength {
        s_q,
        s_p,
        force,
        fails_at,
        limited_by,
        s_p_at_limit: model.contour().wrap(last.s_p),
        shift_at_limit: last.s_p - s_p,
        critical,
        path,
        fixed,
        solves: fol.solves,
    })
}

/// The grasp (s_q, s_p), friction coefficient `friction` at both contacts, followed along its
/// root to `force` (N) in `params.steps` equal steps: the root p at that force, or why the
/// grasp was lost on the way (see [`strength`]).
///
/// # Errors
/// As [`strength`].
pub fn follow_grasp(
    model: &NonlinearModel,
    s_q: f64,
    s_p: f64,
    friction: f64,
    force: f64,
    params: &StrengthParams,
) -> Result<Result<StrengthPoint, StrengthLimit>, StrengthError> {
    params.validate()?;
    check_friction(friction)?;
    if !(force.is_finite() && force > 0.0) {
        return Err(StrengthError::InvalidParameter {
            name: "force",
            value: force,
        });
    }
    let mut fol = Follower {
        model,
        s_q,
        params,
        grasp: params.grasp_params(friction),
        l: model.contour().perimeter(),
        solves: 0,
        last_critical: None,
        warm: None,
        located: None,
        rest_seed: None,
    };
    let mut path = vec![StrengthPoint {
        force: 0.0,
        s_p,
        offset: 0.0,
        along: 0.0,
        deformed_margin: 0.0,
        max_strain: 0.0,
    }];
    for k in 1..=params.steps {
        let f = force * k as f64 / params.steps as f64;
        match fol.at(f, &path)? {
            Verdict::Ok(point) => path.push(point),
            Verdict::Lost(why) => return Ok(Err(why)),
            // The search from rest never continues the root curve past stability.
            Verdict::Unstable(_) => return Ok(Err(StrengthLimit::Instability)),
        }
    }
    Ok(Ok(path[path.len() - 1]))
}

/// How far past the first failing force the classification solve goes, so that its path
/// surely crosses a critical point that lies between F* and `fails_at`.
const CLASSIFY_MARGIN: f64 = 0.02;

/// What the solver itself saw where the followed grasp's load path stopped: a critical point it
/// located (the eigenvalue of the reduced stiffness nearest zero driven to zero and bracketed,
/// see [`grasp_fem_nonlinear::PathEvent`]) within the bracket [F*, `fails_at`], from one solve
/// of the placement (s_q, s_p) with branch switching to (1 + 2 %) `fails_at`. A `bifurcation`
/// or an `instability` verdict rests on such a point; without one the path stopped because
/// the solver gave up, which says nothing about the grasp: `solver_failure`.
fn classify_critical(
    model: &NonlinearModel,
    s_q: f64,
    s_p: f64,
    (f_lo, f_hi): (f64, f64),
    params: &StrengthParams,
    solves: &mut usize,
) -> Result<(StrengthLimit, Option<CriticalPoint>), StrengthError> {
    let newton = NewtonParams {
        switch_branches: true,
        ..params.newton
    };
    *solves += 1;
    let target = (1.0 + CLASSIFY_MARGIN) * f_hi;
    let (events, no_stable_at) = match model.squeeze(s_q, s_p)?.solve(target, &newton) {
        Ok(sol) => (sol.info.events, None),
        Err(NonlinearError::NoStableEquilibrium { force, last }) => (last.info.events, Some(force)),
        Err(
            NonlinearError::LimitPoint { last, .. }
            | NonlinearError::NoConvergence { last, .. }
            | NonlinearError::SingularTangent { last, .. },
        ) => (last.info.events, None),
        Err(NonlinearError::ForceBeyondModel { .. }) => (Vec::new(), None),
        Err(e) => return Err(e.into()),
    };
    // The followed path was verified stable up to F*, so an event the classification solve
    // reports below it (its own path can stop at a spurious one, with no sway, e.g. with p on
    // the mesh's seam) is not where the grasp was lost.
    let low = f_lo * (1.0 - params.force_accuracy);
    // The first critical point past F*: an event, or a located critical force past which no
    // stable equilibrium was found.
    let first = match (events.iter().find(|e| e.force >= low), no_stable_at) {
        (Some(e), _) => Some(CriticalPoint {
            force: e.force,
            kind: e.kind,
            load_alignment: Some(e.load_alignment),
        }),
        (None, Some(force)) => Some(CriticalPoint {
            force,
            kind: PathEventKind::Fold,
            load_alignment: None,
        }),
        (None, None) => None,
    };
    // It must lie where the followed path was lost: not beyond the classification's end.
    Ok(match first {
        Some(c) if c.force >= low && c.force <= target => {
            let limit = match c.kind {
                PathEventKind::Bifurcation => StrengthLimit::Bifurcation,
                PathEventKind::Fold => StrengthLimit::Instability,
            };
            (limit, Some(c))
        }
        _ => (StrengthLimit::SolverFailure, None),
    })
}

/// `to`, a root equilibrium continued from `from`, with the secant of the root curve between
/// the two as its predictor direction. The root curve is smooth through a critical point where
/// the load tangent K⁻¹F of a placement held fixed grows without bound (as 1/μ along the
/// critical mode when the load does work on it), so near one it is the better predictor.
fn along_root(from: &Warm, mut to: Warm) -> Warm {
    let df = to.force - from.force;
    if df > 0.0 && from.force > 0.0 {
        to.tangent = to
            .dofs
            .iter()
            .zip(&from.dofs)
            .map(|(a, b)| (a - b) / df)
            .collect();
    }
    to
}

/// The dead-load path of the placement (s_q, s_p) traced from rest by pseudo-arclength
/// continuation to `target` (N): `Some(true)` when it gets there with no fold, every point
/// stable and the force never falling; `Some(false)` when it passes a fold at or above
/// `f_lo` (1 − `force_accuracy`); `None` when the trace fails or shows neither.
fn traced_through(
    model: &NonlinearModel,
    s_q: f64,
    s_p: f64,
    target: f64,
    f_lo: f64,
    params: &StrengthParams,
) -> Result<Option<bool>, StrengthError> {
    let sq = model.squeeze(s_q, s_p)?;
    let traced = match sq.trace_path(
        grasp_fem_nonlinear::PathLimit::Force(target),
        &params.newton,
    ) {
        Ok(t) => t,
        Err(
            NonlinearError::NoConvergence { .. }
            | NonlinearError::SingularTangent { .. }
            | NonlinearError::ForceBeyondModel { .. },
        ) => return Ok(None),
        Err(e) => return Err(e.into()),
    };
    let low = f_lo * (1.0 - params.force_accuracy);
    if traced.folds.iter().any(|e| e.force >= low) {
        return Ok(Some(false));
    }
    let rising = traced.points.windows(2).all(|w| w[1].force >= w[0].force);
    let stable = traced.points.iter().all(|p| p.unstable_modes == 0);
    let reached = traced
        .points
        .last()
        .is_some_and(|p| p.force >= target * (1.0 - 1e-9));
    Ok((traced.folds.is_empty() && rising && stable && reached).then_some(true))
}

/// The verdict a located critical point gives: a bifurcation, or a fold (instability).
fn limit_of(kind: PathEventKind) -> StrengthLimit {
    match kind {
        PathEventKind::Bifurcation => StrengthLimit::Bifurcation,
        PathEventKind::Fold => StrengthLimit::Instability,
    }
}

/// A friction coefficient μ must be finite and non-negative.
fn check_friction(friction: f64) -> Result<(), StrengthError> {
    if friction.is_finite() && friction >= 0.0 {
        Ok(())
    } else {
        Err(StrengthError::InvalidParameter {
            name: "friction",
            value: friction,
        })
    }
}

fn ended(
    s_q: f64,
    s_p: f64,
    force: f64,
    fails_at: f64,
    why: StrengthLimit,
    path: Vec<StrengthPoint>,
    solves: usize,
) -> Strength {
    Strength {
        s_q,
        s_p,
        force,
        fails_at,
        limited_by: why,
        s_p_at_limit: s_p,
        shift_at_limit: 0.0,
        critical: None,
        path,
        fixed: FixedTolerance {
            force: None,
            searched_to: 0.0,
        },
        solves,
    }
}

/// The force at which the (G2) offset of the placement (s_q, s_p) held fixed first reaches
/// [`StrengthParams::offset_tolerance`], by continuation of its own load path up to `f_end`
/// (N) in `params.steps` steps (at least eight), then bisection to
/// [`StrengthParams::force_accuracy`].
///
/// # Errors
/// As [`strength`].
pub fn fixed_tolerance(
    model: &NonlinearModel,
    s_q: f64,
    s_p: f64,
    f_end: f64,
    params: &StrengthParams,
    solves: &mut usize,
) -> Result<FixedTolerance, StrengthError> {
    params.validate()?;
    if !(f_end.is_finite() && f_end >= 0.0) {
        return Err(StrengthError::InvalidParameter {
            name: "f_end",
            value: f_end,
        });
    }
    let sq = model.squeeze(s_q, s_p)?;
    let tol = params.offset_tolerance;
    let mut good = sq.rest_solution();
    let steps = params.steps.max(8);
    let offset = |s: &grasp_fem_nonlinear::Solution| {
        grasp_fem_nonlinear::g2_offset(s.p, s.q, s.p_tilde).abs()
    };
    let mut attempt = |from: &grasp_fem_nonlinear::Solution, f: f64| {
        *solves += 1;
        match sq.solve_from(from, f, &params.newton) {
            Ok(s) if s.info.events.is_empty() => Ok(Some(s)),
            Ok(_) => Ok(None),
            Err(
                NonlinearError::LimitPoint { .. }
                | NonlinearError::NoStableEquilibrium { .. }
                | NonlinearError::NoConvergence { .. }
                | NonlinearError::SingularTangent { .. }
                | NonlinearError::ForceBeyondModel { .. },
            ) => Ok(None),
            Err(e) => Err(StrengthError::from(e)),
        }
    };
    for k in 1..=steps {
        let f = f_end * k as f64 / steps as f64;
        let Some(s) = attempt(&good, f)? else {
            return Ok(FixedTolerance {
                force: None,
                searched_to: good.force,
            });
        };
        if offset(&s) < tol {
            good = s;
            continue;
        }
        let mut hi = f;
        while hi - good.force > params.force_accuracy * good.force.max(1e-3 * f_end) {
            let mid = 0.5 * (good.force + hi);
            match attempt(&good, mid)? {
                Some(s) if offset(&s) < tol => good = s,
                _ => hi = mid,
            }
        }
        return Ok(FixedTolerance {
            force: Some(0.5 * (good.force + hi)),
            searched_to: hi,
        });
    }
    Ok(FixedTolerance {
        force: None,
        searched_to: good.force,
    })
}

/// The strength of every grasp of a linear `atlas` (every root, in the atlas's order, with the
/// atlas's friction coefficient), in parallel; the result does not depend on the number of
/// threads. `progress` is called once per
/// grasp done (from any thread).
///
/// # Errors
/// As [`strength`], for the first grasp (in atlas order) that fails.
pub fn strength_map(
    model: &NonlinearModel,
    atlas: &GraspAtlas,
    params: &StrengthParams,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Strength>, StrengthError> {
    params.validate()?;
    let all: Vec<Result<Strength, StrengthError>> = atlas
        .grasps
        .par_iter()
        .map(|g| {
            let r = strength(model, g.s_q, g.s_p, atlas.friction, params);
            progress();
            r
        })
        .collect();
    all.into_iter().collect()
}
