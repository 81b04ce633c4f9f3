//! Newton's method on the constrained quartic energy, with an energy-decreasing line search and
//! load stepping from the linear solution.

use crate::error::NonlinearError;
use crate::kkt::Kkt;
use crate::solution::{Method, PathEvent, PathEventKind, Solution, SolveInfo};
use crate::squeeze::{Squeeze, Support, deformed_jet, dot};

/// Parameters of [`Squeeze::solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonParams {
    /// Relative residual in the energy norm, ‖g + Cᵀλ‖_{H⁻¹} / ‖f F‖_{H⁻¹} (see
    /// [`SolveInfo::residual_history`]), at which a load step has converged. Default 1e-10.
    pub tolerance: f64,
    /// Newton iterations allowed per load step. Default 40.
    pub max_iterations: usize,
    /// Newton iterations allowed over the whole solve. Default 400.
    pub max_total_iterations: usize,
    /// First load step as a fraction of the target force (1 = try the full force at once, from
    /// the linear solution). Default 1.
    pub initial_load_step: f64,
    /// Smallest load step (fraction of the target) before load stepping gives up. Default 1e-3.
    pub min_load_step: f64,
    /// Armijo constant of the line search. Default 1e-4.
    pub armijo: f64,
    /// Largest rotation (radians) of any tangent that the tangent predictor may take in one load
    /// step; it sizes the steps so that Newton starts close to the path. Default 0.25.
    pub max_rotation_step: f64,
    /// Check after each load step that the equilibrium is a stable minimum (the reduced tangent
    /// is positive definite), and report a limit point otherwise. Default true.
    pub check_stability: bool,
    /// Past a critical point (the reduced Hessian's negative-eigenvalue count becomes
    /// non-zero), locate it and continue on the stable branch the loop reaches: along the
    /// critical mode at a bifurcation, by energy descent past a fold. When false, the solve
    /// stops there with [`NonlinearError::LimitPoint`]. Default true.
    pub switch_branches: bool,
    /// Relative width (or secant step) to which a critical force is located (regula falsi on
    /// the signed lowest eigenvalue, see `docs/mechanics.md` §4.4). Default 1e-6.
    pub critical_tolerance: f64,
    /// Largest |u · φ(p)| / |φ(p)| of the critical mode φ for which a critical point counts as
    /// a bifurcation (a sway, orthogonal to the load) rather than a fold. Default 1e-3.
    pub bifurcation_alignment: f64,
    /// Fail a load step as soon as its residual stalls on its rounding floor, well above the
    /// tolerance (a few iterations after entering Newton's quadratic basin, see
    /// `docs/mechanics.md` §4.3), instead of spending the step's whole `max_iterations` first; the
    /// step is then cut as for any failure. Much cheaper where no equilibrium can be reached to
    /// the tolerance, but a step that would have dipped below it by rounding luck late in its
    /// budget now fails, so results near critical points can differ. Default false.
    pub fail_stalled_steps: bool,
    /// Hold `max_total_iterations` over the whole solve, the search for a critical force and
    /// the switch past it included: once the budget is spent the solve fails with
    /// [`NonlinearError::NoConvergence`]. By default the search's plain Newton corrections are
    /// counted but never stop it, and each energy descent past a critical point gets a fresh
    /// 400 iterations, so a path that finds no stable equilibrium (such as p within a few
    /// elements of q) can spend thousands of iterations before it gives up. A solve that
    /// needs more than the budget now fails, so set the budget above what the solves that
    /// succeed take. Default false.
    pub strict_iteration_budget: bool,
}

impl Default for NewtonParams {
    fn default() -> Self {
        Self {
            tolerance: 1e-10,
            max_iterations: 40,
            max_total_iterations: 400,
            initial_load_step: 1.0,
            min_load_step: 1e-3,
            armijo: 1e-4,
            max_rotation_step: 0.25,
            check_stability: true,
            switch_branches: true,
            critical_tolerance: 1e-6,
            bifurcation_alignment: 1e-3,
            fail_stalled_steps: false,
            strict_iteration_budget: false,
        }
    }
}

impl NewtonParams {
    /// Whether a strict budget (`strict_iteration_budget`) is spent after `iterations`.
    fn budget_spent(&self, iterations: usize) -> bool {
        self.strict_iteration_budget && iterations >= self.max_total_iterations
    }

    /// Checks every parameter.
    ///
    /// # Errors
    /// [`NonlinearError::InvalidParameter`] naming the first bad one.
    pub fn validate(&self) -> Result<(), NonlinearError> {
        let bad = |name, value: f64| Err(NonlinearError::InvalidParameter { name, value });
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            return bad("tolerance", self.tolerance);
        }
        if self.max_iterations == 0 {
            return bad("max_iterations", 0.0);
        }
        if !(self.initial_load_step > 0.0 && self.initial_load_step <= 1.0) {
            return bad("initial_load_step", self.initial_load_step);
        }
        if !(self.min_load_step > 0.0 && self.min_load_step <= self.initial_load_step) {
            return bad("min_load_step", self.min_load_step);
        }
        if !(self.armijo > 0.0 && self.armijo < 0.5) {
            return bad("armijo", self.armijo);
        }
        if !(self.max_rotation_step > 0.0 && self.max_rotation_step.is_finite()) {
            return bad("max_rotation_step", self.max_rotation_step);
        }
        if !(self.critical_tolerance > 0.0 && self.critical_tolerance < 0.1) {
            return bad("critical_tolerance", self.critical_tolerance);
        }
        if !(self.bifurcation_alignment > 0.0 && self.bifurcation_alignment < 1.0) {
            return bad("bifurcation_alignment", self.bifurcation_alignment);
        }
        Ok(())
    }
}

/// How far past a critical force (relative) the path switches branch.
const SWITCH_MARGIN: f64 = 0.01;

/// How much the smallest eigenvalue must have dropped over the search for its end to count as
/// a critical point.
const CRITICAL_DROP: f64 = 0.05;

/// Pseudo-arclength steps allowed on a stable branch after a switch.
const PATH_STEPS: usize = 200;

/// Pseudo-arclength steps allowed when switching onto a secondary branch.
const BRANCH_STEPS: usize = 40;

/// Fraction of the extrapolated distance to a fold that a trial state goes.
const FOLD_AIM: f64 = 0.9;

/// Inverse-iteration solves allowed for the critical mode.
const MODE_ITERATIONS: usize = 30;

/// Relative change of the Rayleigh quotient at which inverse iteration stops.
const MODE_TOLERANCE: f64 = 1e-8;

/// Newton iterations allowed in a load step after its residual first falls below √tolerance.
/// From there a quadratically convergent Newton reaches the tolerance in one or two steps; if it
/// has not after this many, the residual sits on its rounding floor (above the tolerance; high
/// where the tangent is ill-conditioned, near a critical point), and more iterations at this
/// force do not lower it: the step fails at once and the load step is cut as for any failure,
/// instead of spending the step's whole iteration budget first.
const STALL_ITERATIONS: usize = 4;

/// A step counts as stalled only if the smallest residual it reached in the basin is above this
/// multiple of the tolerance: a floor just above the tolerance is rounding noise that some later
/// iterate may still dip below, as it did before this test existed, so such steps keep their
/// whole budget.
const STALL_FLOOR: f64 = 10.0;

/// Why one load step failed.
enum StepFailure {
    NoConvergence,
    Singular,
    /// The residual stalled on its rounding floor, above the tolerance (see
    /// `STALL_ITERATIONS`).
    Stalled,
}

/// A converged state on the branch being searched for its critical point.
struct BranchPoint {
    x: Vec<f64>,
    f: f64,
    tan: Vec<f64>,
    /// |μ| of the eigenvalue nearest zero.
    mu: f64,
    phi: Vec<f64>,
    kkt: Kkt,
}

/// Euclidean distance.
fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Running record of a solve.
#[derive(Default)]
struct Record {
    iterations: usize,
    iterations_here: usize,
    force_residuals: Vec<f64>,
    step_starts: Vec<usize>,
    load_steps: usize,
    residuals: Vec<f64>,
    energies: Vec<f64>,
    events: Vec<PathEvent>,
    /// The dimensionless energy at the unknowns the last successful `newton_at` returned (its
    /// last assembly's sum, the bits of `Squeeze::energy` there).
    converged_energy: Option<f64>,
}

impl Squeeze {
    /// Solves for the deformed equilibrium under the squeezing force `force` (N) by Newton's
    /// method with load stepping, starting from the undeformed shape (the first iterate is the
    /// linear solution).
    ///
    /// # Errors
    /// [`NonlinearError::InvalidForce`], [`NonlinearError::InvalidParameter`];
    /// [`NonlinearError::LimitPoint`] when the equilibrium path stops being a stable minimum or
    /// cannot be continued; [`NonlinearError::NoConvergence`] and
    /// [`NonlinearError::SingularTangent`] otherwise. Each failure keeps the last iterate.
    ///
    /// ```
    /// use grasp_fem_linear::{ContactModel, Material};
    /// use grasp_fem_nonlinear::{NewtonParams, NonlinearError, NonlinearModel, Support};
    /// use grasp_geom::{Circle, Contour, Vec2};
    /// let ring = Contour::new(Circle::new(Vec2::zeros(), 4e-3)?)?;
    /// let material = Material::new(1e6, 1e-4, 1e-4)?;
    /// let model = NonlinearModel::new(ring, material, 64, ContactModel::Clamped.into())?;
    /// let l = model.contour().perimeter();
    /// let squeeze = model.squeeze(0.0, 0.5 * l)?;
    /// // A small load: the ring answers as linear theory says, (π/4 − 2/π) P R³ / EI.
    /// let force = 1e-2 * material.bending_stiffness() / (4e-3f64).powi(2);
    /// let sol = squeeze.solve(force, &NewtonParams::default())?;
    /// let linear = (std::f64::consts::FRAC_PI_4 - 2.0 / std::f64::consts::PI) * 1e-2 * 4e-3;
    /// assert!(((sol.p_tilde - sol.p).norm() / linear - 1.0).abs() < 1e-2);
    /// // Too few iterations: a typed error that keeps the last iterate.
    /// let starved = NewtonParams { max_total_iterations: 1, ..NewtonParams::default() };
    /// match squeeze.solve(100.0 * force, &starved) {
    ///     Err(NonlinearError::NoConvergence { last, .. }) => assert!(!last.info.converged),
    ///     other => panic!("{other:?}"),
    /// }
    /// # Ok::<(), NonlinearError>(())
    /// ```
    pub fn solve(&self, force: f64, params: &NewtonParams) -> Result<Solution, NonlinearError> {
        let zero = self.rest_solution();
        self.solve_from(&zero, force, params)
    }

    /// The undeformed state (force 0) as a [`Solution`], the start of every load path.
    pub fn rest_solution(&self) -> Solution {
        let x = vec![0.0; self.dof_count()];
        let info = SolveInfo {
            method: Method::Newton,
            iterations: 0,
            load_steps: 0,
            residual_history: vec![0.0],
            force_residual_history: vec![0.0],
            energy_history: vec![0.0],
            energy_step_starts: vec![0],
            relative_residual: 0.0,
            energy: 0.0,
            converged: true,
            events: Vec::new(),
        };
        self.make_solution(x, 0.0, None, info)
    }

    /// Continues the load path from a converged `start` (of this squeeze) to `force` (N).
    ///
    /// # Errors
    /// A force the model can take: finite, not negative, and not above the cross-section's
    /// EA (where the thin-rod model ends).
    pub(crate) fn check_force(&self, force: f64) -> Result<(), NonlinearError> {
        if !(force.is_finite() && force >= 0.0) {
            return Err(NonlinearError::InvalidForce { value: force });
        }
        let axial = self.ea * self.force_unit;
        if force > axial {
            return Err(NonlinearError::ForceBeyondModel {
                force,
                limit: axial,
            });
        }
        Ok(())
    }

    /// # Errors
    /// A start state `guess` of this squeeze's unknowns: as many values as
    /// [`Squeeze::dof_count`] ([`NonlinearError::InvalidParameter`]), all finite
    /// ([`NonlinearError::NonFinite`]).
    pub(crate) fn check_guess(&self, guess: &[f64]) -> Result<(), NonlinearError> {
        if guess.len() != self.dof_count() {
            return Err(NonlinearError::InvalidParameter {
                name: "guess.len",
                value: guess.len() as f64,
            });
        }
        if let Some(bad) = guess.iter().find(|v| !v.is_finite()) {
            return Err(NonlinearError::NonFinite {
                name: "guess",
                value: *bad,
            });
        }
        Ok(())
    }

    /// As [`Squeeze::solve`].
    pub fn solve_from(
        &self,
        start: &Solution,
        force: f64,
        params: &NewtonParams,
    ) -> Result<Solution, NonlinearError> {
        params.validate()?;
        self.check_force(force)?;
        if start.dofs.len() != self.dof_count() {
            return Err(NonlinearError::InvalidParameter {
                name: "start.dofs.len",
                value: start.dofs.len() as f64,
            });
        }
        let f0 = start.force / self.force_unit;
        let f1 = force / self.force_unit;
        let mut rec = Record::default();
        let mut x = start.dofs.clone();
        let mut lam = 0.0f64; // fraction of the way from f0 to f1
        let mut step = params.initial_load_step;
        let mut last_multipliers: Option<Vec<f64>> = None;
        // Tangent dx/df̂ at the last converged state, for the predictor.
        let mut tangent: Option<Vec<f64>> = None;
        if f1 == f0 {
            step = 1.0;
        }
        while lam < 1.0 {
            let f_now = f0 + lam * (f1 - f0);
            // Predictor: the tangent at the last state (from rest this is the linear solution).
            let tan = match &tangent {
                Some(t) => t.clone(),
                None => match self.factor_kkt(&x, 0.0).and_then(|k| self.load_tangent(&k)) {
                    Some(t) => t,
                    None => {
                        let sol = self.record_solution(x, f_now, None, &rec, false);
                        return Err(NonlinearError::SingularTangent {
                            force: f_now * self.force_unit,
                            last: Box::new(sol),
                        });
                    }
                },
            };
            // Size the step so that no tangent is predicted to turn by more than the cap.
            let rate = self.max_rotation_rate(&tan) * (f1 - f0).abs();
            if rate > 0.0 {
                step = step.min((params.max_rotation_step / rate).max(params.min_load_step));
            }
            let target = (lam + step).min(1.0);
            let f_next = f0 + target * (f1 - f0);
            let df = f_next - f_now;
            let x_pred: Vec<f64> = x.iter().zip(&tan).map(|(a, t)| a + df * t).collect();
            let pred_norm = (df * df * dot(&tan, &tan)).sqrt();
            match self.newton_at(x_pred.clone(), f_next, params, true, &mut rec) {
                Ok((x_new, lambda, kkt)) => {
                    // A corrector much longer than the predictor means the iterates left the
                    // branch (a snap past a limit point): cut the step instead of accepting.
                    let jump = x_new
                        .iter()
                        .zip(&x_pred)
                        .map(|(a, b)| (a - b).powi(2))
                        .sum::<f64>();
                    let far = jump.sqrt() > pred_norm.max(1e-300);
                    let stable = !params.check_stability || kkt.negative_eigenvalues() == 0;
                    // An unstable end state means a critical point lies within the step: locate
                    // it. A stable one that merely jumped is first treated by cutting the step.
                    if (!stable || (far && step <= params.min_load_step))
                        && params.switch_branches
                        && !params.budget_spent(rec.iterations)
                    {
                        // The unstable end state, if it stayed near the predictor, is on the
                        // branch beyond the critical point: the search can start from it.
                        let beyond = (!far && !stable).then_some(&kkt);
                        (x, lam, tangent, step) = self.restart_past_critical(
                            &x,
                            (f_now, f_next),
                            &tan,
                            (f0, f1),
                            beyond,
                            params,
                            &mut rec,
                        )?;
                        last_multipliers = None;
                        continue;
                    }
                    if far || !stable {
                        if step <= params.min_load_step {
                            let sol = self.record_solution(x, f_now, last_multipliers, &rec, true);
                            return Err(NonlinearError::LimitPoint {
                                force: f_now * self.force_unit,
                                last: Box::new(sol),
                            });
                        }
                        step = (0.5 * (target - lam)).max(params.min_load_step);
                        continue;
                    }
                    x = x_new;
                    lam = target;
                    rec.load_steps += 1;
                    last_multipliers = Some(lambda);
                    tangent = if lam < 1.0 {
                        self.load_tangent(&kkt)
                    } else {
                        None
                    };
                    step = (2.0 * step).min(params.initial_load_step.max(step));
                }
                Err(fail) => {
                    // A stall is rounding, not a sign of a critical point: it only cuts the step.
                    if params.switch_branches
                        && step <= params.min_load_step
                        && rec.iterations < params.max_total_iterations
                        && !matches!(fail, StepFailure::Stalled)
                    {
                        (x, lam, tangent, step) = self.restart_past_critical(
                            &x,
                            (f_now, f_next),
                            &tan,
                            (f0, f1),
                            None,
                            params,
                            &mut rec,
                        )?;
                        last_multipliers = None;
                        continue;
                    }
                    if rec.iterations >= params.max_total_iterations || step <= params.min_load_step
                    {
                        let residual = rec.residuals.last().copied().unwrap_or(f64::NAN);
                        let sol = self.record_solution(x, f_now, last_multipliers, &rec, false);
                        let capped = rec.iterations >= params.max_total_iterations;
                        return Err(match fail {
                            // The iteration cap says nothing about the path.
                            _ if capped => NonlinearError::NoConvergence {
                                iterations: rec.iterations,
                                residual,
                                last: Box::new(sol),
                            },
                            // A tangent that turns singular along the path is a limit point.
                            StepFailure::Singular if lam > 0.0 => NonlinearError::LimitPoint {
                                force: f_now * self.force_unit,
                                last: Box::new(sol),
                            },
                            StepFailure::Singular => NonlinearError::SingularTangent {
                                force: f_now * self.force_unit,
                                last: Box::new(sol),
                            },
                            StepFailure::NoConvergence | StepFailure::Stalled
                                if step <= params.min_load_step =>
                            {
                                NonlinearError::LimitPoint {
                                    force: f_now * self.force_unit,
                                    last: Box::new(sol),
                                }
                            }
                            StepFailure::NoConvergence | StepFailure::Stalled => {
                                NonlinearError::NoConvergence {
                                    iterations: rec.iterations,
                                    residual,
                                    last: Box::new(sol),
                                }
                            }
                        });
                    }
                    step = (0.5 * (target - lam)).max(params.min_load_step);
                }
            }
        }
        Ok(self.record_solution(x, f1, last_multipliers, &rec, true))
    }

    /// Newton iterations at one dimensionless force from `x`; returns the converged unknowns
    /// and multipliers. With `stall`, a step stuck on the residual's rounding floor fails early
    /// (see `STALL_ITERATIONS`); an energy descent from a saddle (which may plateau before it
    /// finds its way down) keeps its whole budget.
    fn newton_at(
        &self,
        mut x: Vec<f64>,
        force_hat: f64,
        params: &NewtonParams,
        stall: bool,
        rec: &mut Record,
    ) -> Result<(Vec<f64>, Vec<f64>, Kkt), StepFailure> {
        let load_norm = self.load_norm() * force_hat.abs().max(f64::MIN_POSITIVE);
        rec.iterations_here = 0;
        // The energy at the start comes from the first assembly (the same sum).
        let mut energy = f64::NAN;
        rec.step_starts.push(rec.energies.len());
        let unit_load = self.unit_load();
        let zeros = vec![0.0; self.constraint_count()];
        let basin = params.tolerance.sqrt();
        // Iterations since the residual first fell below √tolerance, and the smallest since.
        let mut in_basin: Option<(usize, f64)> = None;
        // The strains at x, for the line search (every shifted factorisation is at the same x).
        let mut line = Vec::with_capacity(self.mesh.points().len());
        for iteration in 0..=params.max_iterations {
            let (e_here, g, mut unshifted) = self.newton_system(&x, force_hat, &mut line);
            if iteration == 0 {
                energy = e_here;
                rec.energies.push(energy * self.energy_unit);
            }
            let (lambda, r) = self.project(&g);
            rec.force_residuals.push(dot(&r, &r).sqrt() / load_norm);
            // The constraints are linear and every step solves C dx = 0, so iterates stay
            // feasible to rounding. (Correcting the drift C x here would pollute the slope g·dx
            // with λ·(C x), which near convergence outweighs the true decrease.)
            let drift = &zeros;
            let neg_g: Vec<f64> = g.iter().map(|v| -v).collect();
            // Newton direction; if it is not a descent direction of positive curvature (the
            // reduced Hessian is indefinite), shift the Hessian (Levenberg) until it is.
            let mut shift = 0.0;
            let mut dir = None;
            let mut res = f64::INFINITY;
            for attempt in 0..30 {
                let factored = if attempt == 0 {
                    unshifted.take()
                } else {
                    self.factor_kkt(&x, shift)
                };
                if let Some(kkt) = factored {
                    // At the first attempt the unit load's solve shares the passes (`drift`
                    // is zero, as `solve_pair` assumes).
                    let (dx, t) = if attempt == 0 {
                        let [(dx, _), (t, _)] = kkt.solve_pair(&neg_g, &unit_load);
                        (dx, t)
                    } else {
                        (kkt.solve(&neg_g, drift).0, Vec::new())
                    };
                    if attempt == 0 {
                        // Relative residual in the energy norm: ‖r‖_{H⁻¹} / ‖f̂ F‖_{H⁻¹}.
                        let num = dot(&g, &dx).abs().sqrt();
                        let den = force_hat.abs() * dot(&unit_load, &t).abs().sqrt();
                        res = if den > 0.0 { num / den } else { num };
                        rec.residuals.push(res);
                        if res <= params.tolerance {
                            rec.converged_energy = Some(e_here);
                            return Ok((x, lambda, kkt));
                        }
                        if !(stall && params.fail_stalled_steps) {
                        } else if let Some((k, best)) = in_basin.as_mut() {
                            *k += 1;
                            *best = best.min(res);
                            if *k > STALL_ITERATIONS && *best > STALL_FLOOR * params.tolerance {
                                return Err(StepFailure::Stalled);
                            }
                        } else if res <= basin {
                            in_basin = Some((0, res));
                        }
                        if rec.iterations >= params.max_total_iterations
                            || rec.iterations_here >= params.max_iterations
                        {
                            return Err(StepFailure::NoConvergence);
                        }
                    }
                    let slope = dot(&g, &dx);
                    if dx.iter().all(|v| v.is_finite()) && slope < 0.0 {
                        let c = self.energy_increment_along_from(&line, &dx, force_hat);
                        // Prefer a direction of positive curvature (a Newton-like step); after
                        // enough shifting any descent direction will do: the quartic is bounded
                        // below along every line, so the line search still finds a decrease.
                        if c[1] > 0.0 || attempt >= 12 {
                            dir = Some((dx, slope, c));
                            break;
                        }
                    }
                } else if attempt == 0 {
                    rec.residuals.push(res);
                }
                shift = if shift == 0.0 {
                    1e-10 * self.row_scale
                } else {
                    10.0 * shift
                };
            }
            let Some((dx, slope, c)) = dir else {
                return Err(StepFailure::Singular);
            };
            rec.iterations += 1;
            rec.iterations_here += 1;
            let full = c.iter().sum::<f64>();
            let alpha = if full <= params.armijo * slope && c[1] > 0.0 {
                1.0
            } else {
                // Exact line search on the quartic, bracketing past α = 1 if need be.
                let mut a_max = 1.0;
                while poly_slope(&c, a_max) < 0.0 && a_max < 1e12 {
                    a_max *= 2.0;
                }
                first_minimiser(&c, a_max)
            };
            let decrease = poly(&c, alpha);
            if decrease.is_nan() || decrease >= 0.0 {
                // No decrease is representable along a descent direction: rounding has won.
                return Err(StepFailure::NoConvergence);
            }
            for (xi, di) in x.iter_mut().zip(&dx) {
                *xi += alpha * di;
            }
            energy += decrease;
            rec.energies.push(energy * self.energy_unit);
        }
        Err(StepFailure::NoConvergence)
    }

    /// From the stable state `x` at `f_lo` (dimensionless, with load tangent `tan`), something
    /// went wrong on the way to `f_hi`: the state there is unstable, far from the predictor, or
    /// not found. Bisects on the stability of the path (plain Newton, which follows the branch
    /// whether stable or not) to locate the critical force; if the path is regular all the way,
    /// returns the state at `f_hi`. Otherwise classifies the critical mode, switches onto the
    /// stable branch just past the critical force, records the event and returns that state.
    /// Crosses the critical point inside the load step from `forces.0` to `forces.1` (see
    /// [`Self::cross_critical`]) and restarts the path beyond it: the new state, its load
    /// fraction within `span`, its load tangent and a fresh step.
    #[allow(clippy::type_complexity, clippy::too_many_arguments)]
    fn restart_past_critical(
        &self,
        x: &[f64],
        forces: (f64, f64),
        tan: &[f64],
        span: (f64, f64),
        beyond: Option<&Kkt>,
        params: &NewtonParams,
        rec: &mut Record,
    ) -> Result<(Vec<f64>, f64, Option<Vec<f64>>, f64), NonlinearError> {
        let events_before = rec.events.len();
        let (x_new, f_new, kkt) =
            self.cross_critical(x, forces.0, tan, (forces.1, beyond), params, rec)?;
        let mut lam = ((f_new - span.0) / (span.1 - span.0)).min(1.0);
        rec.load_steps += 1;
        // Past a bifurcation, go on along the new branch by pseudo-arclength steps (a plain
        // corrector, no line search) as long as it stays stable with the force rising; else
        // (or if it fails) load stepping takes over from the switched state.
        let switched = rec.events.len() > events_before
            && rec
                .events
                .last()
                .is_some_and(|e| e.kind == PathEventKind::Bifurcation);
        if switched && lam < 1.0 {
            let psi2 = self.path_metric();
            let dir = psi2.and_then(|psi2| self.path_direction(&kkt, psi2));
            if let (Some(psi2), Some(dir)) = (psi2, dir) {
                let r = self.follow_to_force(
                    (x_new.clone(), f_new, kkt.clone()),
                    dir,
                    span.1,
                    psi2,
                    PATH_STEPS,
                    true,
                    params,
                    &mut rec.iterations,
                );
                if let Some((x_end, k_end, res)) = r {
                    if k_end.negative_eigenvalues() == 0 {
                        self.record_state(rec, &x_end, span.1, res);
                        rec.load_steps += 1;
                        lam = 1.0;
                        return Ok((x_end, lam, None, params.min_load_step));
                    }
                }
            }
        }
        let tangent = (lam < 1.0).then(|| self.load_tangent(&kkt)).flatten();
        let step = params.initial_load_step.min(0.05).max(params.min_load_step);
        Ok((x_new, lam, tangent, step))
    }

    fn cross_critical(
        &self,
        x: &[f64],
        f_lo: f64,
        tan: &[f64],
        hi_end: (f64, Option<&Kkt>),
        params: &NewtonParams,
        rec: &mut Record,
    ) -> Result<(Vec<f64>, f64, Kkt), NonlinearError> {
        let (f_hi, beyond) = hi_end;
        // The branch through a converged state: plain Newton at force `f` from the tangent
        // predictor of `from`, accepted when it stays near the predictor (else it left the
        // branch).
        let branch_at = |from: &BranchPoint, f: f64, rec: &mut Record| {
            let pred: Vec<f64> = from
                .x
                .iter()
                .zip(&from.tan)
                .map(|(a, b)| a + (f - from.f) * b)
                .collect();
            let (xn, kkt) = self.newton_plain(pred.clone(), f, params, rec)?;
            let jump = dist(&xn, &pred);
            let step = dist(&from.x, &pred);
            (jump <= step.max(1e-300)).then_some((xn, kkt))
        };
        let singular = |x: &[f64], f: f64, rec: &Record| NonlinearError::SingularTangent {
            force: f * self.force_unit,
            last: Box::new(self.record_solution(x.to_vec(), f, None, rec, true)),
        };
        // A strict iteration budget spent: the solve fails here, keeping the last stable state.
        let spent = |x: &[f64], f: f64, rec: &Record| NonlinearError::NoConvergence {
            iterations: rec.iterations,
            residual: rec.residuals.last().copied().unwrap_or(f64::NAN),
            last: Box::new(self.record_solution(x.to_vec(), f, None, rec, false)),
        };
        let kkt0 = self
            .factor_kkt(x, 0.0)
            .ok_or_else(|| singular(x, f_lo, rec))?;
        let (phi0, mu0) = self.critical_mode(&kkt0, None);
        let mut lo = BranchPoint {
            x: x.to_vec(),
            f: f_lo,
            tan: tan.to_vec(),
            mu: mu0.abs(),
            phi: phi0,
            kkt: kkt0,
        };
        let mu_start = lo.mu;
        // The end beyond the critical point: its force, and the signed eigenvalue there when
        // the branch still exists (a bifurcation; none past a fold).
        let (mut hi, mut hi_mu) = (f_hi, None);
        if let Some(kkt) = beyond {
            hi_mu = Some(-self.critical_mode(kkt, Some(&lo.phi)).1.abs());
        } else {
            let end = branch_at(&lo, f_hi, rec);
            if let Some((xn, kkt)) = end {
                if kkt.negative_eigenvalues() == 0 {
                    return Ok((xn, f_hi, kkt));
                }
                hi_mu = Some(-self.critical_mode(&kkt, Some(&lo.phi)).1.abs());
            } else if params.budget_spent(rec.iterations) {
                return Err(spent(&lo.x, lo.f, rec));
            }
        }
        // Locate the critical force where the eigenvalue μ nearest zero vanishes, from the
        // bracketing states: regula falsi on μ(f) (Illinois: the end kept twice has its value
        // halved) while the branch exists on both sides; past a fold, where μ² ≈ c (f_c − f),
        // the linear extrapolation of μ² from the last two stable states, aimed a little short
        // so that the next state is still on the branch; bisection otherwise.
        let tol = params.critical_tolerance;
        let (mut w_lo, mut w_hi, mut kept) = (1.0f64, 1.0f64, 0i8);
        let mut prev_lo: Option<(f64, f64)> = None;
        let mut f_c = f_lo;
        let mut last_trial = f64::NAN;
        for _ in 0..200 {
            let width = hi - lo.f;
            if width <= tol * hi.abs() {
                f_c = match hi_mu {
                    Some(mh) => lo.f + width * lo.mu / (lo.mu - mh),
                    None => lo.f,
                };
                break;
            }
            let mid = 0.5 * (lo.f + hi);
            let trial = match (hi_mu, prev_lo) {
                (Some(mh), _) => {
                    let (a, b) = (w_lo * lo.mu, w_hi * mh);
                    lo.f + width * a / (a - b)
                }
                (None, Some((f1, m1))) if m1 > lo.mu => {
                    let est = lo.f + lo.mu * lo.mu * (lo.f - f1) / (m1 * m1 - lo.mu * lo.mu);
                    if est - lo.f <= tol * hi.abs() {
                        f_c = est.min(hi);
                        break;
                    }
                    if est < hi {
                        lo.f + FOLD_AIM * (est - lo.f)
                    } else {
                        mid
                    }
                }
                _ => mid,
            };
            let guard = 0.25 * tol * hi.abs();
            let trial = trial.clamp(lo.f + guard, hi - guard);
            if (trial - last_trial).abs() <= tol * hi.abs() {
                f_c = trial;
                break;
            }
            last_trial = trial;
            let found = branch_at(&lo, trial, rec);
            if params.budget_spent(rec.iterations) {
                return Err(spent(&lo.x, lo.f, rec));
            }
            match found {
                Some((xn, kkt)) if kkt.negative_eigenvalues() == 0 => {
                    let (phi, mu) = self.critical_mode(&kkt, Some(&lo.phi));
                    let t = self.load_tangent(&kkt).unwrap_or_else(|| lo.tan.clone());
                    prev_lo = Some((lo.f, lo.mu));
                    lo = BranchPoint {
                        x: xn,
                        f: trial,
                        tan: t,
                        mu: mu.abs(),
                        phi,
                        kkt,
                    };
                    if kept == -1 {
                        w_hi *= 0.5;
                    }
                    (w_lo, kept) = (1.0, -1);
                }
                Some((_, kkt)) => {
                    let mu = self.critical_mode(&kkt, Some(&lo.phi)).1;
                    hi = trial;
                    hi_mu = Some(-mu.abs());
                    if kept == 1 {
                        w_lo *= 0.5;
                    }
                    (w_hi, kept) = (1.0, 1);
                }
                None => {
                    hi = trial;
                    hi_mu = None;
                    kept = 0;
                }
            }
        }
        let BranchPoint {
            x: x_c,
            f: f_lo_end,
            mu: mu_c,
            mut phi,
            kkt,
            ..
        } = lo;
        let last = |rec: &Record| self.record_solution(x_c.clone(), f_lo_end, None, rec, true);
        // A critical point has a (near-)zero eigenvalue; if the smallest one at the end of the
        // search is not much smaller than at its start, the step was merely too long for
        // Newton: continue from there as a regular point.
        if mu_c > CRITICAL_DROP * mu_start {
            return Ok((x_c, f_lo_end, kkt));
        }
        let f_c = f_c.max(f_lo_end);
        let (dp, _) = self.mesh.displacement(&phi, self.u_p);
        let (dir, normal) = (
            self.direction,
            grasp_geom::Vec2::new(-self.direction.y, self.direction.x),
        );
        let alignment = if dp.norm() > 0.0 {
            dir.dot(&dp).abs() / dp.norm()
        } else {
            1.0
        };
        let kind = if alignment < params.bifurcation_alignment {
            PathEventKind::Bifurcation
        } else {
            PathEventKind::Fold
        };
        // One sign convention for the mode: p moves to the left of u.
        if normal.dot(&dp) < 0.0 {
            phi.iter_mut().for_each(|v| *v = -*v);
        }
        // Start the descent a small rotation along the mode. At a bifurcation the two sides
        // are mirror images (a symmetric problem): take the first side that reaches a stable
        // state. At a fold try both and keep the stable end state of lower energy (the first
        // on a tie, so the choice is deterministic).
        let rate = self.max_rotation_rate(&phi);
        let amp = if rate > 0.0 { 0.05 / rate } else { 0.0 };
        // Switch a little past the critical force: right at it the Hessian is singular along
        // the mode and Newton would converge only linearly.
        let f_s = f_hi.min(f_c + SWITCH_MARGIN * f_c.abs()).max(hi);
        // A fold is a maximum of the force along the path. Where the mode is nearly across
        // the load (an imperfect bifurcation: a shape close to a symmetric one) the path can
        // instead turn sharply into a sway with no maximum: the eigenvalue dips close to zero
        // and the load steps, which stay near their tangent predictor, lose the path, but the
        // equilibrium stays stable and the force keeps rising. Pseudo-arclength continuation
        // from the last stable state along the path's tangent tells the two apart: when it
        // gets past the critical force stable with the force rising, the path turned into a
        // sway there (an imperfect bifurcation, recorded as a bifurcation with no jump) and
        // the load path goes on from the state it reached.
        if kind == PathEventKind::Fold {
            let psi2 = self.path_metric();
            let dir = psi2.and_then(|psi2| self.path_direction(&kkt, psi2));
            if let (Some(psi2), Some(direction)) = (psi2, dir) {
                let passed = self.follow_to_force(
                    (x_c.clone(), f_lo_end, kkt.clone()),
                    direction,
                    f_s,
                    psi2,
                    BRANCH_STEPS,
                    true,
                    params,
                    &mut rec.iterations,
                );
                if let Some((xs, k, _)) = passed {
                    if k.negative_eigenvalues() == 0 {
                        let (p_s, _) = deformed_jet(self, &xs, self.u_p);
                        rec.events.push(PathEvent {
                            kind: PathEventKind::Bifurcation,
                            force: f_c * self.force_unit,
                            load_alignment: alignment,
                            jump: 0.0,
                            sway: crate::grasp::g2_offset_raw(self.direction, p_s - self.p_hat)
                                * self.mesh.perimeter(),
                        });
                        return Ok((xs, f_s, k));
                    }
                }
                if params.budget_spent(rec.iterations) {
                    return Err(spent(&x_c, f_lo_end, rec));
                }
            }
        }
        let mut descent = *params;
        descent.max_iterations = params.max_iterations.max(200);
        let mut best: Option<(Vec<f64>, Kkt, f64)> = None;
        // At a bifurcation, follow the secondary branch itself: pseudo-arclength steps from
        // the critical state along the mode (the hyperplanes normal to it cut that branch,
        // not the primary one) up to the switching force. Much cheaper than descending from
        // the saddle, and the same equilibrium when it is stable there.
        if kind == PathEventKind::Bifurcation {
            if let Some(psi2) = self.path_metric() {
                let start = (x_c.clone(), f_lo_end, kkt.clone());
                let r = self.follow_to_force(
                    start,
                    (phi.clone(), 0.0),
                    f_s,
                    psi2,
                    BRANCH_STEPS,
                    false,
                    params,
                    &mut rec.iterations,
                );
                if let Some((xs, k, res)) = r {
                    if k.negative_eigenvalues() == 0 {
                        let e = self.record_state(rec, &xs, f_s, res);
                        best = Some((xs, k, e));
                    }
                }
            }
        }
        for sign in [1.0, -1.0] {
            if best.is_some() && kind == PathEventKind::Bifurcation {
                break;
            }
            descent.max_total_iterations = if params.strict_iteration_budget {
                params.max_total_iterations
            } else {
                rec.iterations + 400
            };
            let start: Vec<f64> = x_c
                .iter()
                .zip(&phi)
                .map(|(a, b)| a + sign * amp * b)
                .collect();
            let r = self.newton_at(start, f_s, &descent, false, rec);
            if let Ok((xs, _, k)) = r {
                if k.negative_eigenvalues() == 0 {
                    let e = self.energy(&xs, f_s);
                    let better = best
                        .as_ref()
                        .is_none_or(|b| e < b.2 - 1e-9 * b.2.abs().max(1e-300));
                    if better {
                        best = Some((xs, k, e));
                    }
                    if kind == PathEventKind::Bifurcation {
                        break;
                    }
                }
            }
        }
        let Some((xs, k, _)) = best else {
            if params.budget_spent(rec.iterations) {
                return Err(spent(&x_c, f_lo_end, rec));
            }
            return Err(NonlinearError::NoStableEquilibrium {
                force: f_c * self.force_unit,
                last: Box::new(last(rec)),
            });
        };
        let (p_c, _) = deformed_jet(self, &x_c, self.u_p);
        let (p_s, _) = deformed_jet(self, &xs, self.u_p);
        let l = self.mesh.perimeter();
        rec.events.push(PathEvent {
            kind,
            force: f_c * self.force_unit,
            load_alignment: alignment,
            jump: (p_s - p_c).norm() * l,
            sway: crate::grasp::g2_offset_raw(self.direction, p_s - self.p_hat) * l,
        });
        Ok((xs, f_s, k))
    }

    /// Energy-descending Newton (line search, Levenberg shift) at one dimensionless force from
    /// `x`: the stable equilibrium it reaches, with its factorised tangent and the iterations
    /// it took. `None` when it does not converge.
    pub(crate) fn descend(
        &self,
        x: Vec<f64>,
        force_hat: f64,
        params: &NewtonParams,
    ) -> Option<(Vec<f64>, Kkt, usize)> {
        let mut rec = Record::default();
        let mut p = *params;
        p.max_iterations = params.max_iterations.max(200);
        p.max_total_iterations = 400;
        let (x, _, kkt) = self.newton_at(x, force_hat, &p, false, &mut rec).ok()?;
        Some((x, kkt, rec.iterations))
    }

    /// The eigenvector of the reduced Hessian whose eigenvalue is smallest in magnitude, and
    /// that magnitude, by fifteen steps of inverse iteration from a fixed generic vector (see
    /// [`Self::critical_mode`]).
    pub(crate) fn lowest_mode(&self, kkt: &Kkt) -> (Vec<f64>, f64) {
        let zeros = vec![0.0; self.constraint_count()];
        let mut phi: Vec<f64> = (0..self.dof_count())
            .map(|i| (1.7 * i as f64 + 0.3).sin())
            .collect();
        let mut mu = f64::INFINITY;
        for _ in 0..15 {
            let (v, _) = kkt.solve(&phi, &zeros);
            let norm = dot(&v, &v).sqrt();
            if !(norm.is_finite() && norm > 0.0) {
                break;
            }
            // φ has unit norm after the first pass, so 1/|K⁻¹φ| estimates |μ|.
            mu = dot(&phi, &phi).sqrt() / norm;
            phi = v.iter().map(|a| a / norm).collect();
        }
        (phi, mu)
    }

    /// The unit eigenvector φ of the reduced Hessian whose eigenvalue is smallest in
    /// magnitude, and that eigenvalue with its sign (the Rayleigh quotient φᵀHφ), by inverse
    /// iteration: the KKT solve keeps iterates in the null space of the constraints, so it
    /// applies the inverse of the reduced Hessian. Starts from `start` (the mode of a nearby
    /// state, which makes it converge in a few solves) or from a fixed generic vector.
    pub(crate) fn critical_mode(&self, kkt: &Kkt, start: Option<&[f64]>) -> (Vec<f64>, f64) {
        let zeros = vec![0.0; self.constraint_count()];
        let mut phi: Vec<f64> = match start {
            Some(s) if s.len() == self.dof_count() => s.to_vec(),
            _ => (0..self.dof_count())
                .map(|i| (1.7 * i as f64 + 0.3).sin())
                .collect(),
        };
        let mut mu = f64::INFINITY;
        for _ in 0..MODE_ITERATIONS {
            let (v, _) = kkt.solve(&phi, &zeros);
            let norm = dot(&v, &v).sqrt();
            if !(norm.is_finite() && norm > 0.0) {
                break;
            }
            phi = v.iter().map(|a| a / norm).collect();
            let hv = kkt.hessian_times(&phi);
            let next = dot(&phi, &hv);
            let settled = (next - mu).abs() <= MODE_TOLERANCE * next.abs();
            mu = next;
            if settled {
                break;
            }
        }
        (phi, mu)
    }

    /// Plain Newton (no line search, no shift) at one dimensionless force from `x`: follows the
    /// branch through the start whatever its stability. `None` when it does not converge.
    fn newton_plain(
        &self,
        mut x: Vec<f64>,
        force_hat: f64,
        params: &NewtonParams,
        rec: &mut Record,
    ) -> Option<(Vec<f64>, Kkt)> {
        let unit_load = self.unit_load();
        for _ in 0..=params.max_iterations.min(25) {
            let (g, kkt) = self.gradient_and_kkt(&x, force_hat);
            let kkt = kkt?;
            let neg_g: Vec<f64> = g.iter().map(|v| -v).collect();
            let [(dx, _), (t, _)] = kkt.solve_pair(&neg_g, &unit_load);
            let num = dot(&g, &dx).abs().sqrt();
            let den = force_hat.abs() * dot(&unit_load, &t).abs().sqrt();
            let res = if den > 0.0 { num / den } else { num };
            if !res.is_finite() {
                return None;
            }
            if res <= params.tolerance {
                return Some((x, kkt));
            }
            if params.budget_spent(rec.iterations) {
                return None;
            }
            rec.iterations += 1;
            for (xi, di) in x.iter_mut().zip(&dx) {
                *xi += di;
            }
        }
        None
    }

    /// Records a state converged outside `newton_at` as a load level of its own: its
    /// residual, force residual and energy. Returns the dimensionless energy.
    fn record_state(&self, rec: &mut Record, x: &[f64], force_hat: f64, res: f64) -> f64 {
        let g = self.gradient(x, force_hat);
        let (_, r) = self.project(&g);
        let load_norm = self.load_norm() * force_hat.abs().max(f64::MIN_POSITIVE);
        rec.residuals.push(res);
        rec.force_residuals.push(dot(&r, &r).sqrt() / load_norm);
        let e = self.energy(x, force_hat);
        rec.step_starts.push(rec.energies.len());
        rec.energies.push(e * self.energy_unit);
        e
    }

    /// The generalised unit load F (W = −f̂ F·x).
    pub(crate) fn unit_load(&self) -> Vec<f64> {
        let mut f = vec![0.0; self.dof_count()];
        for &(i, c) in &self.load {
            f[i] += c;
        }
        f
    }

    /// Largest |δ_s| (the rotation of a tangent, to first order) of the field `t` over the
    /// quadrature points.
    pub(crate) fn max_rotation_rate(&self, t: &[f64]) -> f64 {
        let m = self.mesh.dim();
        let mut best = 0.0f64;
        for qp in self.mesh.points() {
            let b = &qp.basis;
            let mut du = grasp_geom::Vec2::zeros();
            for r in 0..4 {
                let j = (b.first + r) % m;
                du += b.ders[1][r] * grasp_geom::Vec2::new(t[2 * j], t[2 * j + 1]);
            }
            best = best.max(du.norm() / qp.geometry.speed());
        }
        best
    }

    /// dx/df̂ from a factorised tangent: the solution of the KKT system with the unit load.
    fn load_tangent(&self, kkt: &Kkt) -> Option<Vec<f64>> {
        let zeros = vec![0.0; self.constraint_count()];
        let (dx, _) = kkt.solve(&self.unit_load(), &zeros);
        dx.iter().all(|v| v.is_finite()).then_some(dx)
    }

    /// The unit direction (dx/df̂, 1) / ‖·‖ of the path through the state factorised in `kkt`,
    /// in the path metric with force weight `psi2`: where pseudo-arclength steps along the
    /// load path start.
    fn path_direction(&self, kkt: &Kkt, psi2: f64) -> Option<(Vec<f64>, f64)> {
        let b = self.load_tangent(kkt)?;
        let norm = (dot(&b, &b) + psi2).sqrt();
        Some((b.iter().map(|v| v / norm).collect(), 1.0 / norm))
    }

    fn record_solution(
        &self,
        x: Vec<f64>,
        force_hat: f64,
        multipliers: Option<Vec<f64>>,
        rec: &Record,
        converged: bool,
    ) -> Solution {
        let energy = self.energy(&x, force_hat);
        self.record_solution_with_energy(x, force_hat, multipliers, rec, converged, energy)
    }

    /// [`Self::record_solution`] with the dimensionless energy at `x` already known.
    fn record_solution_with_energy(
        &self,
        x: Vec<f64>,
        force_hat: f64,
        multipliers: Option<Vec<f64>>,
        rec: &Record,
        converged: bool,
        energy: f64,
    ) -> Solution {
        let info = SolveInfo {
            method: Method::Newton,
            iterations: rec.iterations,
            load_steps: rec.load_steps,
            residual_history: rec.residuals.clone(),
            force_residual_history: rec.force_residuals.clone(),
            energy_history: rec.energies.clone(),
            energy_step_starts: rec.step_starts.clone(),
            relative_residual: rec.residuals.last().copied().unwrap_or(0.0),
            energy: energy * self.energy_unit,
            converged,
            events: rec.events.clone(),
        };
        self.make_solution(x, force_hat * self.force_unit, multipliers, info)
    }

    /// Packs unknowns and multipliers into a [`Solution`] in the user's units.
    pub(crate) fn make_solution(
        &self,
        x: Vec<f64>,
        force: f64,
        multipliers: Option<Vec<f64>>,
        info: SolveInfo,
    ) -> Solution {
        let (p_def, rp) = deformed_jet(self, &x, self.u_p);
        let (_, rq) = deformed_jet(self, &x, self.u_q);
        let lambda = multipliers.unwrap_or_else(|| {
            let g = self.gradient(&x, force / self.force_unit);
            self.project(&g).0
        });
        // The tangent rows measure r' × t = |r'| sin ψ, so the work-conjugate couple of a
        // multiplier λ is −λ |r'|/v (per unit of the row's δ_u / v normalisation: |r'| = |R_u|/v).
        let couple = |row: usize, u: f64, ru: grasp_geom::Vec2| {
            let v = self.mesh.jet(u).d1.norm();
            -lambda[row] * ru.norm() / v * self.energy_unit
        };
        let couple_q = match self.support {
            Support::MeanRotation => None,
            _ => Some(couple(2, self.u_q, rq)),
        };
        let couple_p = (self.support == Support::Clamped).then(|| couple(3, self.u_p, rp));
        Solution {
            force,
            q: self.to_physical(self.q_hat),
            p: self.to_physical(self.p_hat),
            p_tilde: self.to_physical(p_def),
            direction: self.direction,
            tangent_q: rq.normalize(),
            tangent_p: rp.normalize(),
            couple_q,
            couple_p,
            dofs: x,
            info,
        }
    }
}

/// c1 α + c2 α² + c3 α³ + c4 α⁴.
pub(crate) fn poly(c: &[f64; 4], a: f64) -> f64 {
    a * (c[0] + a * (c[1] + a * (c[2] + a * c[3])))
}

fn poly_slope(c: &[f64; 4], a: f64) -> f64 {
    c[0] + a * (2.0 * c[1] + a * (3.0 * c[2] + a * 4.0 * c[3]))
}

/// The first local minimiser in (0, a_max] of the quartic increment (c1 < 0 assumed), or a_max
/// when the increment decreases all the way.
pub(crate) fn first_minimiser(c: &[f64; 4], a_max: f64) -> f64 {
    const SAMPLES: usize = 64;
    let mut lo = 0.0;
    for k in 1..=SAMPLES {
        let a = a_max * k as f64 / SAMPLES as f64;
        if poly_slope(c, a) >= 0.0 {
            let mut hi = a;
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if poly_slope(c, mid) < 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            return if lo > 0.0 { lo } else { hi };
        }
        lo = a;
    }
    a_max
}

impl Squeeze {
    /// Newton at one fixed force (N) from a guess of the unknowns, with no load path: the
    /// guess is first projected onto the constraints, then corrected by the same
    /// energy-descending Newton as a load step. Meant for a warm start from the converged
    /// state of a neighbouring placement (same number of unknowns), which is much closer to
    /// this squeeze's equilibrium than the rest state when the placements are close.
    ///
    /// The result is an equilibrium of this squeeze to `params.tolerance`, but not necessarily
    /// the one its load path from rest reaches ([`Squeeze::solve`]): where several stable
    /// equilibria exist, the caller decides which one it wants.
    ///
    /// # Errors
    /// [`NonlinearError::InvalidForce`], [`NonlinearError::ForceBeyondModel`],
    /// [`NonlinearError::InvalidParameter`] (also for a guess of the wrong length);
    /// [`NonlinearError::NoConvergence`] when Newton does not converge within
    /// `params.max_iterations`; [`NonlinearError::LimitPoint`] when it converges to a state
    /// that is not a stable minimum (with `params.check_stability`).
    pub fn solve_near(
        &self,
        guess: &[f64],
        force: f64,
        params: &NewtonParams,
    ) -> Result<Solution, NonlinearError> {
        params.validate()?;
        self.check_force(force)?;
        self.check_guess(guess)?;
        let f_hat = force / self.force_unit;
        let mut rec = Record::default();
        // The component of the guess in the null space of the (linear) constraints.
        let (_, x0) = self.project(guess);
        match self.newton_at(x0.clone(), f_hat, params, true, &mut rec) {
            Ok((x, lambda, kkt)) => {
                rec.load_steps = 1;
                let stable = !params.check_stability || kkt.negative_eigenvalues() == 0;
                // newton_at's last assembly summed the energy at x.
                let sol = match rec.converged_energy {
                    Some(e) => {
                        self.record_solution_with_energy(x, f_hat, Some(lambda), &rec, stable, e)
                    }
                    None => self.record_solution(x, f_hat, Some(lambda), &rec, stable),
                };
                if stable {
                    Ok(sol)
                } else {
                    Err(NonlinearError::LimitPoint {
                        force,
                        last: Box::new(sol),
                    })
                }
            }
            Err(_) => {
                let residual = rec.residuals.last().copied().unwrap_or(f64::INFINITY);
                Err(NonlinearError::NoConvergence {
                    iterations: rec.iterations,
                    residual,
                    last: Box::new(self.record_solution(x0, f_hat, None, &rec, false)),
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::NonlinearModel;
    use grasp_fem_linear::{ContactModel, Material};
    use grasp_geom::{Circle, Contour, Vec2};

    /// `solve_near` takes the energy from Newton's last assembly instead of a pass of its own:
    /// it must be `Squeeze::energy` at the returned unknowns, to the bit, and the start of the
    /// energy history the energy at the projected guess.
    #[test]
    fn a_warm_start_records_the_energy_of_its_equilibrium() {
        let ring = Contour::new(Circle::new(Vec2::zeros(), 4e-3).unwrap()).unwrap();
        let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
        let model = NonlinearModel::new(ring, material, 64, ContactModel::Clamped.into()).unwrap();
        let l = model.contour().perimeter();
        let force = 0.5 * material.bending_stiffness() / (4e-3f64).powi(2);
        let near = model.squeeze(0.0, 0.5 * l).unwrap();
        let guess = near.solve(force, &NewtonParams::default()).unwrap();
        let sq = model.squeeze(0.0, 0.52 * l).unwrap();
        let sol = sq
            .solve_near(&guess.dofs, force, &NewtonParams::default())
            .unwrap();
        assert!(sol.info.iterations > 0);
        let f_hat = force / sq.force_unit();
        let want = sq.energy(&sol.dofs, f_hat) * sq.energy_unit();
        assert_eq!(sol.info.energy.to_bits(), want.to_bits());
        let (_, x0) = sq.project(&guess.dofs);
        let start = sq.energy(&x0, f_hat) * sq.energy_unit();
        assert_eq!(sol.info.energy_history[0].to_bits(), start.to_bits());
    }

    /// A tolerance below the rounding floor of the residual cannot be met at any load step:
    /// each step must fail as soon as Newton stalls on the floor (a handful of iterations), not
    /// after the step's whole budget of 40, so the solve gives up within about ten cuts of a
    /// few iterations each instead of at the cap of 400.
    #[test]
    fn stall_on_rounding_floor_fails_each_step_at_once() {
        let ring = Contour::new(Circle::new(Vec2::zeros(), 4e-3).unwrap()).unwrap();
        let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
        let model = NonlinearModel::new(ring, material, 64, ContactModel::Clamped.into()).unwrap();
        let l = model.contour().perimeter();
        let squeeze = model.squeeze(0.0, 0.5 * l).unwrap();
        let force = 0.5 * material.bending_stiffness() / (4e-3f64).powi(2);
        // Reachable tolerance: converges.
        let ok = squeeze.solve(force, &NewtonParams::default()).unwrap();
        assert!(ok.info.converged);
        let budget = NewtonParams {
            tolerance: 1e-15,
            ..NewtonParams::default()
        };
        // Without the stall test every step spends its whole budget: the cap of 400.
        match squeeze.solve(force, &budget) {
            Err(NonlinearError::NoConvergence { iterations, .. }) => assert_eq!(iterations, 400),
            other => panic!("expected NoConvergence at the cap, got {other:?}"),
        }
        let params = NewtonParams {
            fail_stalled_steps: true,
            ..budget
        };
        let last = match squeeze.solve(force, &params) {
            Err(
                NonlinearError::LimitPoint { last, .. }
                | NonlinearError::NoConvergence { last, .. },
            ) => last,
            other => panic!("expected a failure, got {other:?}"),
        };
        let iterations = last.info.iterations;
        assert!(iterations <= 100, "{iterations} iterations");
        // Every step reached the floor, far below the default tolerance, before it stalled.
        let best = last
            .info
            .residual_history
            .iter()
            .skip(1)
            .fold(f64::INFINITY, |a, &b| a.min(b));
        assert!(best < 1e-10, "{best}");
    }
}
