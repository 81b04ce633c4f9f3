//! Pseudo-arclength continuation of the dead-load equilibrium path in (state, force), through
//! folds where the force turns back (`docs/mechanics.md` §4.4).
//!
//! The unknowns are the displacements x and the dimensionless force f̂; the path is
//! parametrised by its length s in the metric ‖(dx, df̂)‖² = dxᵀdx + ψ² df̂², with ψ = ‖dx/df̂‖ at
//! rest (so the linear part of the path weighs state and force alike). Each step predicts along
//! the unit tangent t = (t_x, t_f) and corrects on the hyperplane orthogonal to it through the
//! predictor: equilibrium K δx − F δf = −g together with t_xᵀ δx + ψ² t_f δf = −h. That
//! bordered system is solved with the same banded KKT factorisation by block elimination with
//! two solves, a = K⁻¹(−g) and b = K⁻¹F: δf = −(h + t_xᵀ a)/(t_xᵀ b + ψ² t_f), δx = a + δf b.
//! The tangent at a converged point is (b, 1) normalised, oriented along the previous one, so
//! the path goes on through a fold where dF/ds = t_f changes sign; the fold is located by
//! regula falsi on t_f between the two points that bracket it.

use crate::error::NonlinearError;
use crate::kkt::Kkt;
use crate::newton::NewtonParams;
use crate::solution::{PathEvent, PathEventKind, Solution};
use crate::squeeze::{Squeeze, deformed_jet, dot};

/// One converged point of a traced equilibrium path.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PathPoint {
    /// The dead load f (N).
    pub force: f64,
    /// Approach u · (p̃ − p) of the pushed contact toward q (user's units).
    pub approach: f64,
    /// Sideways position cross(u, p̃ − p) (user's units).
    pub sway: f64,
    /// Negative eigenvalues of the reduced Hessian there (0: a stable equilibrium).
    pub unstable_modes: usize,
    /// Dimensionless pseudo-arclength from rest.
    pub arc_length: f64,
}

/// A dead-load equilibrium path traced by pseudo-arclength continuation.
#[derive(Debug, Clone, PartialEq)]
pub struct TracedPath {
    /// Every converged point from rest, in order along the path.
    pub points: Vec<PathPoint>,
    /// The folds passed (kind [`PathEventKind::Fold`], `jump` 0: the traced path is
    /// continuous), located to a relative width of [`NewtonParams::critical_tolerance`] in
    /// arclength; `sway` is the sideways position at the fold.
    pub folds: Vec<PathEvent>,
    /// The last point as a [`Solution`]: the equilibrium at the requested force on the traced
    /// branch (stable or not; see its `unstable_modes` in `points`).
    pub end: Solution,
}

/// Where [`Squeeze::trace_path`] stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PathLimit {
    /// At the first point of the path where the dead load equals this force (N); the last
    /// point is corrected onto it exactly.
    Force(f64),
    /// At the first converged point whose approach u · (p̃ − p) is at least this (user's
    /// units; it must be shorter than |pq|).
    Approach(f64),
}

/// Relative residual to which the intermediate points of an internal branch-following run
/// are converged (its end point gets the caller's tolerance).
const WAYPOINT_TOLERANCE: f64 = 1e-6;

/// Largest number of continuation steps of one trace.
const MAX_STEPS: usize = 2000;

/// Corrector iterations allowed per step.
const CORRECTOR_ITERATIONS: usize = 12;

/// Steps are grown by this factor after a corrector that converged in few iterations.
const GROWTH: f64 = 1.5;

/// A converged point with its factorisation and unit tangent.
struct ArcPoint {
    x: Vec<f64>,
    f: f64,
    kkt: Kkt,
    t_x: Vec<f64>,
    t_f: f64,
}

impl Squeeze {
    /// ψ² = ‖dx/df̂‖² at rest, the weight of the force in the path metric; `None` when the
    /// rest state is singular.
    pub(crate) fn path_metric(&self) -> Option<f64> {
        let x0 = vec![0.0; self.dof_count()];
        let kkt = self.factor_kkt(&x0, 0.0)?;
        let (b, _) = kkt.solve(&self.unit_load(), &vec![0.0; self.constraint_count()]);
        let psi2 = dot(&b, &b);
        (psi2.is_finite() && psi2 > 0.0).then_some(psi2)
    }

    /// Follows the branch through (`x`, `f`) that leaves it along the unit direction
    /// (`t_x`, `t_f`) of the path metric, by pseudo-arclength steps, until its force first
    /// reaches `f_end` (dimensionless), and corrects onto that force: the state there and its
    /// factorisation, or `None` when a step fails or the path does not get there within
    /// `max_steps` steps. At a bifurcation, (φ, 0) with φ the critical mode starts the
    /// secondary branch (the hyperplane φ · (x − x_c) = ds cuts it transversally). With
    /// `stable_rising`, every point on the way must be stable with the force rising (the path
    /// a dead load follows); otherwise `None` as soon as one is not. Also returns the final
    /// relative residual.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn follow_to_force(
        &self,
        start: (Vec<f64>, f64, Kkt),
        direction: (Vec<f64>, f64),
        f_end: f64,
        psi2: f64,
        max_steps: usize,
        stable_rising: bool,
        params: &NewtonParams,
        iterations: &mut usize,
    ) -> Option<(Vec<f64>, Kkt, f64)> {
        let (x, f, kkt) = start;
        let (t_x, t_f) = direction;
        let mut here = ArcPoint {
            x,
            f,
            kkt,
            t_x,
            t_f,
        };
        // Only the end point is wanted to the full tolerance: the points on the way are
        // predictors for the next step.
        let loose = NewtonParams {
            tolerance: params.tolerance.max(WAYPOINT_TOLERANCE),
            ..*params
        };
        let mut ds = f64::INFINITY;
        let mut min_step = 0.0;
        for _ in 0..max_steps {
            if params.strict_iteration_budget && *iterations >= params.max_total_iterations {
                return None;
            }
            let rate = self.max_rotation_rate(&here.t_x);
            if rate > 0.0 {
                ds = ds.min(params.max_rotation_step / rate);
            }
            if here.t_f > 0.0 && here.f < f_end {
                ds = ds.min(GROWTH * (f_end - here.f) / here.t_f);
            }
            if !ds.is_finite() {
                return None;
            }
            if min_step == 0.0 {
                min_step = params.min_load_step * ds;
            }
            let Some((next, taken)) = self.arc_step(&here, ds, psi2, &loose, iterations) else {
                if ds <= min_step || *iterations >= params.max_total_iterations {
                    return None;
                }
                ds = (0.5 * ds).max(min_step);
                continue;
            };
            if stable_rising && (next.t_f <= 0.0 || next.kkt.negative_eigenvalues() != 0) {
                return None;
            }
            if (here.f - f_end) * (next.f - f_end) <= 0.0 && next.f != here.f {
                let w = (f_end - here.f) / (next.f - here.f);
                let guess: Vec<f64> = here
                    .x
                    .iter()
                    .zip(&next.x)
                    .map(|(a, b)| a + w * (b - a))
                    .collect();
                return self.fixed_force_corrector(guess, f_end, params, iterations);
            }
            here = next;
            ds = GROWTH * taken;
        }
        None
    }

    /// Traces the dead-load equilibrium path from rest by pseudo-arclength continuation in
    /// (state, force) until `limit` (a force or an approach of p), through any folds on the way
    /// (where the force turns back), whatever the stability of the branch. Unlike
    /// [`Squeeze::solve`], it does not leave the path: past a fold it follows the unstable
    /// part, and it does not switch branch at a bifurcation.
    ///
    /// Uses `params.tolerance`, `max_iterations` (per step, at most 12), `max_total_iterations`
    /// (over the trace), `max_rotation_step` (the step length's cap: no tangent predicted to
    /// turn by more than it), `min_load_step` (the smallest step, as a fraction of the first)
    /// and `critical_tolerance` (how closely folds are located).
    ///
    /// # Errors
    /// [`NonlinearError::InvalidForce`] for a bad force limit, [`NonlinearError::InvalidParameter`]
    /// for a bad approach (negative, not finite, not shorter than |pq|) or `params`,
    /// [`NonlinearError::ForceBeyondModel`]; [`NonlinearError::NoConvergence`] when a step
    /// cannot be converged even at the smallest length or the iteration cap is reached (the
    /// last point is kept); [`NonlinearError::SingularTangent`] at a singular KKT matrix.
    pub fn trace_path(
        &self,
        limit: PathLimit,
        params: &NewtonParams,
    ) -> Result<TracedPath, NonlinearError> {
        params.validate()?;
        let l = self.mesh.perimeter();
        let gap = (self.q_hat - self.p_hat).norm() * l;
        // The force target (dimensionless; infinite when the limit is an approach) and the
        // approach target (user's units; infinite when the limit is a force).
        let (target, reach) = match limit {
            PathLimit::Force(force) => {
                self.check_force(force)?;
                (force / self.force_unit, f64::INFINITY)
            }
            PathLimit::Approach(d) => {
                if !(d.is_finite() && d >= 0.0 && d < gap) {
                    return Err(NonlinearError::InvalidParameter {
                        name: "approach",
                        value: d,
                    });
                }
                (f64::INFINITY, d)
            }
        };
        let unit_load = self.unit_load();
        let zeros = vec![0.0; self.constraint_count()];
        let mut iterations = 0usize;
        let dofs = self.dof_count();
        let fail_singular = |x: Vec<f64>, f: f64, it: usize| NonlinearError::SingularTangent {
            force: f * self.force_unit,
            last: Box::new(self.arc_solution(x, f, it, Vec::new())),
        };
        let x0 = vec![0.0; dofs];
        let kkt0 = self
            .factor_kkt(&x0, 0.0)
            .ok_or_else(|| fail_singular(x0.clone(), 0.0, 0))?;
        let (b0, _) = kkt0.solve(&unit_load, &zeros);
        let psi2 = dot(&b0, &b0);
        if !(psi2.is_finite() && psi2 > 0.0) {
            return Err(fail_singular(x0, 0.0, 0));
        }
        let norm0 = (psi2 + psi2).sqrt();
        let mut here = ArcPoint {
            t_x: b0.iter().map(|v| v / norm0).collect(),
            t_f: 1.0 / norm0,
            x: x0,
            f: 0.0,
            kkt: kkt0,
        };
        let mut s = 0.0f64;
        let mut points = vec![self.path_point(&here, s)];
        let mut folds = Vec::new();
        if target == 0.0 || reach == 0.0 {
            let end = self.arc_solution(here.x, 0.0, 0, folds.clone());
            return Ok(TracedPath { points, folds, end });
        }
        // The first step is sized by the rotation cap, or by the target force if that is
        // nearer; later steps adapt.
        let first = {
            let rate = self.max_rotation_rate(&here.t_x);
            let by_rotation = if rate > 0.0 {
                params.max_rotation_step / rate
            } else {
                f64::INFINITY
            };
            by_rotation.min(target / here.t_f)
        };
        let min_step = params.min_load_step * first;
        let mut ds = first;
        for _ in 0..MAX_STEPS {
            let rate = self.max_rotation_rate(&here.t_x);
            if rate > 0.0 {
                ds = ds.min(params.max_rotation_step / rate);
            }
            let next = match self.arc_step(&here, ds, psi2, params, &mut iterations) {
                Some(p) => p,
                None => {
                    if ds <= min_step || iterations >= params.max_total_iterations {
                        let residual = self.residual_at(&here.x, here.f);
                        return Err(NonlinearError::NoConvergence {
                            iterations,
                            residual,
                            last: Box::new(self.arc_solution(here.x, here.f, iterations, folds)),
                        });
                    }
                    ds = (0.5 * ds).max(min_step);
                    continue;
                }
            };
            let (next, taken) = next;
            let turned = here.t_f > 0.0 && next.t_f <= 0.0 || here.t_f < 0.0 && next.t_f >= 0.0;
            // Stability changes by one mode at a fold (where dF/ds turns) and by a mode at a
            // bifurcation, which only a short step can cross without landing on another
            // branch: a longer step that changes it otherwise, or by more than one, is cut.
            let (n0, n1) = (
                here.kkt.negative_eigenvalues(),
                next.kkt.negative_eigenvalues(),
            );
            let regular = n0 == n1 || (turned && n0.abs_diff(n1) == 1);
            if !regular && ds > min_step {
                ds = (0.5 * ds).max(min_step);
                continue;
            }
            // A fold between the two points: dF/ds changed sign.
            if turned {
                let fold = self.locate_fold(&here, &next, taken, psi2, params, &mut iterations);
                folds.push(fold);
            }
            // The target force is crossed within the step: correct onto it.
            let crosses = (here.f - target) * (next.f - target) <= 0.0 && next.f != here.f;
            if crosses {
                let w = (target - here.f) / (next.f - here.f);
                let guess: Vec<f64> = here
                    .x
                    .iter()
                    .zip(&next.x)
                    .map(|(a, b)| a + w * (b - a))
                    .collect();
                if let Some((x, kkt, _)) =
                    self.fixed_force_corrector(guess, target, params, &mut iterations)
                {
                    let end = ArcPoint {
                        x,
                        f: target,
                        kkt,
                        t_x: next.t_x.clone(),
                        t_f: next.t_f,
                    };
                    points.push(self.path_point(&end, s + w * taken));
                    let end = self.arc_solution(end.x, target, iterations, folds.clone());
                    return Ok(TracedPath { points, folds, end });
                }
            }
            s += taken;
            let point = self.path_point(&next, s);
            points.push(point);
            if point.approach >= reach {
                let end = self.arc_solution(next.x, next.f, iterations, folds.clone());
                return Ok(TracedPath { points, folds, end });
            }
            here = next;
            ds = (GROWTH * taken).max(min_step);
        }
        Err(NonlinearError::NoConvergence {
            iterations,
            residual: self.residual_at(&here.x, here.f),
            last: Box::new(self.arc_solution(here.x, here.f, iterations, folds)),
        })
    }

    /// One predictor–corrector step of length `ds` from `from`: the converged point with its
    /// tangent (oriented along `from`'s) and the step length, or `None` when the corrector
    /// fails.
    fn arc_step(
        &self,
        from: &ArcPoint,
        ds: f64,
        psi2: f64,
        params: &NewtonParams,
        iterations: &mut usize,
    ) -> Option<(ArcPoint, f64)> {
        let x_pred: Vec<f64> = from
            .x
            .iter()
            .zip(&from.t_x)
            .map(|(a, t)| a + ds * t)
            .collect();
        let f_pred = from.f + ds * from.t_f;
        let (x, f, kkt, b) = self.arc_corrector(
            x_pred,
            f_pred,
            (&from.t_x, from.t_f),
            psi2,
            params,
            iterations,
        )?;
        let (t_x, t_f) = unit_tangent(&b, psi2, (&from.t_x, from.t_f))?;
        Some((
            ArcPoint {
                x,
                f,
                kkt,
                t_x,
                t_f,
            },
            ds,
        ))
    }

    /// Newton on equilibrium plus the hyperplane t · ((x, f) − predictor) = 0 (block
    /// elimination with two KKT solves per iteration). Returns the point, its factorisation
    /// and b = K⁻¹F there.
    #[allow(clippy::type_complexity)]
    fn arc_corrector(
        &self,
        mut x: Vec<f64>,
        mut f: f64,
        tangent: (&[f64], f64),
        psi2: f64,
        params: &NewtonParams,
        iterations: &mut usize,
    ) -> Option<(Vec<f64>, f64, Kkt, Vec<f64>)> {
        let (t_x, t_f) = tangent;
        let unit_load = self.unit_load();
        let zeros = vec![0.0; self.constraint_count()];
        for _ in 0..=params.max_iterations.min(CORRECTOR_ITERATIONS) {
            let (g, kkt) = self.gradient_and_kkt(&x, f);
            let kkt = kkt?;
            let neg_g: Vec<f64> = g.iter().map(|v| -v).collect();
            let (a, _) = kkt.solve(&neg_g, &zeros);
            let (b, _) = kkt.solve(&unit_load, &zeros);
            // The energy-norm residual of Squeeze::solve (the hyperplane condition is linear,
            // so it holds exactly after the first iteration).
            let num = dot(&g, &a).abs().sqrt();
            let den = f.abs() * dot(&unit_load, &b).abs().sqrt();
            let res = if den > 0.0 { num / den } else { num };
            if !res.is_finite() {
                return None;
            }
            if res <= params.tolerance {
                return Some((x, f, kkt, b));
            }
            if *iterations >= params.max_total_iterations {
                return None;
            }
            *iterations += 1;
            // The hyperplane residual is zero after the predictor and stays zero: each step
            // solves its linearisation, which is exact.
            let den = dot(t_x, &b) + psi2 * t_f;
            if !(den.is_finite() && den != 0.0) {
                return None;
            }
            let df = -dot(t_x, &a) / den;
            for ((xi, ai), bi) in x.iter_mut().zip(&a).zip(&b) {
                *xi += ai + df * bi;
            }
            f += df;
        }
        None
    }

    /// Plain Newton at the fixed dimensionless force `f` from `x` (follows the branch through
    /// the start, whatever its stability).
    fn fixed_force_corrector(
        &self,
        mut x: Vec<f64>,
        f: f64,
        params: &NewtonParams,
        iterations: &mut usize,
    ) -> Option<(Vec<f64>, Kkt, f64)> {
        let unit_load = self.unit_load();
        let zeros = vec![0.0; self.constraint_count()];
        for _ in 0..=params.max_iterations.min(CORRECTOR_ITERATIONS) {
            let (g, kkt) = self.gradient_and_kkt(&x, f);
            let kkt = kkt?;
            let neg_g: Vec<f64> = g.iter().map(|v| -v).collect();
            let (dx, _) = kkt.solve(&neg_g, &zeros);
            let (b, _) = kkt.solve(&unit_load, &zeros);
            let num = dot(&g, &dx).abs().sqrt();
            let den = f.abs() * dot(&unit_load, &b).abs().sqrt();
            let res = if den > 0.0 { num / den } else { num };
            if !res.is_finite() {
                return None;
            }
            if res <= params.tolerance {
                return Some((x, kkt, res));
            }
            if *iterations >= params.max_total_iterations {
                return None;
            }
            *iterations += 1;
            for (xi, di) in x.iter_mut().zip(&dx) {
                *xi += di;
            }
        }
        None
    }

    /// Regula falsi (Illinois) on dF/ds = t_f along the step of length `taken` from `lo` (t_f of
    /// one sign) to `hi` (the other): the fold as a path event.
    fn locate_fold(
        &self,
        lo: &ArcPoint,
        hi: &ArcPoint,
        taken: f64,
        psi2: f64,
        params: &NewtonParams,
        iterations: &mut usize,
    ) -> PathEvent {
        let (mut a, mut fa) = (0.0f64, lo.t_f);
        let (mut b, mut fb) = (taken, hi.t_f);
        let mut best = (hi.x.clone(), hi.f, hi.t_x.clone());
        let mut kept = 0i8;
        let mut last = f64::NAN;
        for _ in 0..60 {
            if (b - a).abs() <= params.critical_tolerance * taken || fa == fb {
                break;
            }
            let c = a + (b - a) * fa / (fa - fb);
            if (c - last).abs() <= params.critical_tolerance * taken {
                break;
            }
            last = c;
            let Some((p, _)) = self.arc_step(lo, c, psi2, params, iterations) else {
                break;
            };
            best = (p.x.clone(), p.f, p.t_x.clone());
            if (p.t_f > 0.0) == (fa > 0.0) {
                (a, fa) = (c, p.t_f);
                if kept == -1 {
                    fb *= 0.5;
                }
                kept = -1;
            } else {
                (b, fb) = (c, p.t_f);
                if kept == 1 {
                    fa *= 0.5;
                }
                kept = 1;
            }
        }
        let (x, f, t_x) = best;
        let (mode_p, _) = self.mesh.displacement(&t_x, self.u_p);
        let alignment = if mode_p.norm() > 0.0 {
            self.direction.dot(&mode_p).abs() / mode_p.norm()
        } else {
            1.0
        };
        let (p_tilde, _) = deformed_jet(self, &x, self.u_p);
        let l = self.mesh.perimeter();
        PathEvent {
            kind: PathEventKind::Fold,
            force: f * self.force_unit,
            load_alignment: alignment,
            jump: 0.0,
            sway: crate::grasp::g2_offset_raw(self.direction, p_tilde - self.p_hat) * l,
        }
    }

    fn path_point(&self, p: &ArcPoint, s: f64) -> PathPoint {
        let (p_tilde, _) = deformed_jet(self, &p.x, self.u_p);
        let d = (p_tilde - self.p_hat) * self.mesh.perimeter();
        PathPoint {
            force: p.f * self.force_unit,
            approach: self.direction.dot(&d),
            sway: crate::grasp::g2_offset_raw(self.direction, d),
            unstable_modes: p.kkt.negative_eigenvalues(),
            arc_length: s,
        }
    }

    /// The energy-norm relative residual of [`Squeeze::solve`] at (`x`, `f`) (dimensionless);
    /// `f64::MAX` when the KKT matrix there is singular (so that nothing non-finite is reported).
    fn residual_at(&self, x: &[f64], f: f64) -> f64 {
        let (g, kkt) = self.gradient_and_kkt(x, f);
        let Some(kkt) = kkt else {
            return f64::MAX;
        };
        let zeros = vec![0.0; self.constraint_count()];
        let neg_g: Vec<f64> = g.iter().map(|v| -v).collect();
        let (a, _) = kkt.solve(&neg_g, &zeros);
        let (b, _) = kkt.solve(&self.unit_load(), &zeros);
        let num = dot(&g, &a).abs().sqrt();
        let den = f.abs() * dot(&self.unit_load(), &b).abs().sqrt();
        let res = if den > 0.0 { num / den } else { num };
        if res.is_finite() { res } else { f64::MAX }
    }

    fn arc_solution(
        &self,
        x: Vec<f64>,
        f: f64,
        iterations: usize,
        folds: Vec<PathEvent>,
    ) -> Solution {
        let energy = self.energy(&x, f) * self.energy_unit;
        let residual = self.residual_at(&x, f);
        let info = crate::solution::SolveInfo {
            method: crate::solution::Method::Newton,
            iterations,
            load_steps: 0,
            residual_history: vec![residual],
            force_residual_history: Vec::new(),
            energy_history: vec![energy],
            energy_step_starts: vec![0],
            relative_residual: residual,
            energy,
            converged: residual < f64::MAX,
            events: folds,
        };
        self.make_solution(x, f * self.force_unit, None, info)
    }
}

/// (b, 1) normalised in the path metric, oriented along `prev`; `None` if not finite.
fn unit_tangent(b: &[f64], psi2: f64, prev: (&[f64], f64)) -> Option<(Vec<f64>, f64)> {
    let norm = (dot(b, b) + psi2).sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        return None;
    }
    let along = dot(b, prev.0) + psi2 * prev.1;
    let sign = if along < 0.0 { -1.0 } else { 1.0 };
    Some((b.iter().map(|v| sign * v / norm).collect(), sign / norm))
}
