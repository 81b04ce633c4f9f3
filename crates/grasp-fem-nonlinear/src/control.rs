//! Displacement control: the approach of p toward q along u is prescribed (a frictionless
//! finger pushing along u, p free sideways) and the force is the multiplier of that constraint.
//!
//! The prescribed approach is one more linear constraint, u · δ(p) = d, whose row is the unit
//! load F itself. At an equilibrium ∇E + Cᵀλ + λ_d F = 0, which is the dead-load equilibrium
//! ∇E + Cᵀλ − f F = 0 with f = −λ_d: the two formulations share their solutions, but under
//! displacement control the load may turn (fold) without the path turning back, and the
//! stability test is on the smaller space u · δ(p) = 0.

use grasp_geom::Vec2;

use crate::error::NonlinearError;
use crate::grasp::{GraspCheck, GraspParams};
use crate::kkt::Layout;
use crate::newton::NewtonParams;
use crate::solution::{Solution, SolveInfo};
use crate::squeeze::{Row, Squeeze, dot};

/// The reaction a finger applies to the loop at one contact of a deformed equilibrium, split
/// along the deformed frame there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactReaction {
    /// The force (N) the finger applies to the loop.
    pub force: Vec2,
    /// Deformed unit tangent at the contact.
    pub tangent: Vec2,
    /// Deformed inward unit normal at the contact.
    pub normal: Vec2,
}

impl ContactReaction {
    /// Component of the force along the inward normal (N); positive when the finger pushes.
    pub fn normal_force(&self) -> f64 {
        self.force.dot(&self.normal)
    }

    /// Component of the force along the tangent (N), the part friction must carry.
    pub fn tangential_force(&self) -> f64 {
        self.force.dot(&self.tangent)
    }

    /// Whether the reaction lies inside the friction cone of coefficient `mu` about the
    /// deformed inward normal (the contact sticks); false means the finger would slip (or pull).
    pub fn sticks(&self, mu: f64) -> bool {
        let n = self.normal_force();
        n > 0.0 && self.tangential_force().abs() <= mu * n
    }
}

/// A displacement-controlled equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlledSolution {
    /// The equilibrium; its `force` is the force the finger needs for the prescribed approach.
    pub solution: Solution,
    /// The prescribed approach u · (p̃ − p) (user's units).
    pub approach: f64,
    /// Reactions at q (the still finger) and at p (the pushing finger).
    pub reactions: [ContactReaction; 2],
    /// Every (approach, force) pair the displacement path converged at, in order, ending at
    /// the requested approach.
    pub path: Vec<(f64, f64)>,
    /// Where the displacement path lost stability and switched onto the stable branch along
    /// the critical mode: the last stable (approach, force) before the switch, `None` if it
    /// never did. It is bracketed by one step of at most `min_load_step` of the approach, not
    /// located further. A critical mode that does not move p along u (a sway) is not held by
    /// the prescribed approach, so a bifurcation of the dead load is one here too; only folds
    /// (modes along the load) are held.
    pub critical: Option<(f64, f64)>,
}

impl Squeeze {
    /// This squeeze with the approach of p along u as one more (last) constraint row.
    fn with_approach_row(&self) -> Squeeze {
        let mut s = self.clone();
        s.rows.push(Row {
            entries: self.load.clone(),
        });
        let m = s.mesh.dim();
        let far = (s.mesh.basis_at(s.u_q).first + 1 + m / 2) % m;
        s.layout = Layout::new(&s.mesh, &s.rows, s.dense.is_some(), far);
        s
    }

    /// The equilibrium reached when the finger at p, free to slide sideways, is pushed toward
    /// q by `approach` (user's units) along u, following the displacement path from rest.
    /// The force (the constraint's multiplier) is `solution.force`.
    ///
    /// Uses `params.tolerance` (on the Newton decrement relative to the work done),
    /// `max_iterations`, `max_total_iterations`, `min_load_step` (smallest step as a fraction
    /// of `approach`) and `max_rotation_step`.
    ///
    /// # Errors
    /// [`NonlinearError::InvalidParameter`] for an approach that is negative, not finite or
    /// not shorter than |pq|, or bad `params`; [`NonlinearError::NoStableEquilibrium`] when the
    /// displacement path itself loses stability (the last stable state is kept);
    /// [`NonlinearError::NoConvergence`] when a step cannot be converged.
    ///
    /// ```
    /// use grasp_fem_linear::Material;
    /// use grasp_fem_nonlinear::{NewtonParams, NonlinearModel, Support};
    /// use grasp_geom::{Circle, Contour, Vec2};
    /// let r = 4e-3;
    /// let ring = Contour::new(Circle::new(Vec2::zeros(), r)?)?;
    /// let material = Material::new(1e6, 1e-4, 1e-4)?;
    /// let model = NonlinearModel::new(ring, material, 64, Support::Point)?;
    /// let squeeze = model.squeeze(0.0, 0.5 * model.contour().perimeter())?;
    /// // Move p by 1 % of R toward q: a small approach, so the force is linear theory's,
    /// // P = d EI / ((π/4 − 2/π) R³) for a thin ring squeezed across a diameter.
    /// let d = 0.01 * r;
    /// let ctl = squeeze.solve_squeeze(d, &NewtonParams::default())?;
    /// let k = std::f64::consts::FRAC_PI_4 - 2.0 / std::f64::consts::PI;
    /// let linear = d * material.bending_stiffness() / (k * r.powi(3));
    /// assert!((ctl.solution.force / linear - 1.0).abs() < 2e-2, "{}", ctl.solution.force);
    /// let moved = ctl.solution.p_tilde - ctl.solution.p;
    /// assert!((moved.norm() / d - 1.0).abs() < 1e-6);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn solve_squeeze(
        &self,
        approach: f64,
        params: &NewtonParams,
    ) -> Result<ControlledSolution, NonlinearError> {
        params.validate()?;
        let l = self.mesh.perimeter();
        let gap = (self.q_hat - self.p_hat).norm() * l;
        if !(approach.is_finite() && approach >= 0.0 && approach < gap) {
            return Err(NonlinearError::InvalidParameter {
                name: "approach",
                value: approach,
            });
        }
        let aug = self.with_approach_row();
        let k = aug.constraint_count();
        let d1 = approach / l;
        let mut e_last = vec![0.0; k];
        e_last[k - 1] = 1.0;
        let zero_load = vec![0.0; aug.dof_count()];
        let mut x = vec![0.0; aug.dof_count()];
        let mut d = 0.0f64;
        let mut step = 1.0f64;
        let mut iterations = 0usize;
        let mut steps = 0usize;
        let mut path = vec![(0.0, 0.0)];
        let mut last_force = 0.0f64;
        let mut critical = None;
        let fail = |x: Vec<f64>, force_hat: f64, iterations: usize, steps: usize| {
            self.controlled_solution(&aug, x, force_hat, iterations, steps)
        };
        while d < d1 {
            // Predictor: dx/dd from the tangent at the current state.
            let Some(kkt) = aug.factor_kkt(&x, 0.0) else {
                return Err(NonlinearError::SingularTangent {
                    force: last_force,
                    last: Box::new(fail(x, last_force / self.force_unit, iterations, steps)),
                });
            };
            let (tan, _) = kkt.solve(&zero_load, &e_last);
            let rate = self.max_rotation_rate(&tan) * d1;
            if rate > 0.0 {
                step = step.min((params.max_rotation_step / rate).max(params.min_load_step));
            }
            let target = (d + step * d1).min(d1);
            let pred: Vec<f64> = x
                .iter()
                .zip(&tan)
                .map(|(a, t)| a + (target - d) * t)
                .collect();
            match aug.newton_controlled(pred, target, params, &mut iterations) {
                Some((xn, kkt, f_hat)) => {
                    let mut accepted = Some((xn.clone(), f_hat));
                    if kkt.negative_eigenvalues() != 0 {
                        accepted = None;
                        // A critical point within the step. Once the step is as short as
                        // allowed, leave the unstable branch along the critical mode: descend
                        // in energy at the same approach (the constraint is kept exactly).
                        if step <= params.min_load_step {
                            let (phi, _) = aug.lowest_mode(&kkt);
                            let r = self.max_rotation_rate(&phi);
                            let amp = if r > 0.0 { 0.05 / r } else { 0.0 };
                            for sign in [1.0, -1.0] {
                                let start: Vec<f64> = xn
                                    .iter()
                                    .zip(&phi)
                                    .map(|(a, b)| a + sign * amp * b)
                                    .collect();
                                let Some((xs, _, it)) = aug.descend(start, 0.0, params) else {
                                    continue;
                                };
                                iterations += it;
                                if let Some((xp, kp, fp)) =
                                    aug.newton_controlled(xs, target, params, &mut iterations)
                                {
                                    if kp.negative_eigenvalues() == 0 {
                                        accepted = Some((xp, fp));
                                        critical = Some((d * l, last_force));
                                        break;
                                    }
                                }
                            }
                        }
                    }
                    if let Some((xn, f_hat)) = accepted {
                        x = xn;
                        d = target;
                        steps += 1;
                        last_force = f_hat * self.force_unit;
                        path.push((d * l, last_force));
                        step = (2.0 * step).min(1.0);
                        continue;
                    }
                    {
                        if step <= params.min_load_step {
                            return Err(NonlinearError::NoStableEquilibrium {
                                force: last_force,
                                last: Box::new(fail(
                                    x,
                                    last_force / self.force_unit,
                                    iterations,
                                    steps,
                                )),
                            });
                        }
                        step = (0.5 * step).max(params.min_load_step);
                    }
                }
                None => {
                    if step <= params.min_load_step || iterations >= params.max_total_iterations {
                        return Err(NonlinearError::NoConvergence {
                            iterations,
                            residual: f64::NAN,
                            last: Box::new(fail(
                                x,
                                last_force / self.force_unit,
                                iterations,
                                steps,
                            )),
                        });
                    }
                    step = (0.5 * step).max(params.min_load_step);
                }
            }
        }
        let solution =
            self.controlled_solution(&aug, x, last_force / self.force_unit, iterations, steps);
        let sign = self.mesh.orientation();
        let perp = |t: Vec2| sign * Vec2::new(-t.y, t.x);
        let f = solution.force;
        let reactions = [
            ContactReaction {
                force: -f * self.direction,
                tangent: solution.tangent_q,
                normal: perp(solution.tangent_q),
            },
            ContactReaction {
                force: f * self.direction,
                tangent: solution.tangent_p,
                normal: perp(solution.tangent_p),
            },
        ];
        Ok(ControlledSolution {
            solution,
            approach,
            reactions,
            path,
            critical,
        })
    }

    /// [`Squeeze::solve_squeeze`] with `params.newton`, then the grasp test of
    /// [`Squeeze::check_grasp`] on the state it reaches, at the force it needs.
    ///
    /// # Errors
    /// As [`Squeeze::solve_squeeze`]; [`NonlinearError::InvalidParameter`] for a bad friction
    /// coefficient or tolerance.
    pub fn check_squeeze(
        &self,
        approach: f64,
        params: &GraspParams,
    ) -> Result<(GraspCheck, ControlledSolution), NonlinearError> {
        crate::grasp::validate(params)?;
        let ctl = self.solve_squeeze(approach, &params.newton)?;
        Ok((self.grasp_of(ctl.solution.clone(), params), ctl))
    }

    /// Packs a displacement-controlled state as a dead-load [`Solution`] of `self` at the
    /// force it needs (the multipliers of the original rows carry over unchanged).
    fn controlled_solution(
        &self,
        aug: &Squeeze,
        x: Vec<f64>,
        force_hat: f64,
        iterations: usize,
        steps: usize,
    ) -> Solution {
        let g = aug.gradient(&x, 0.0);
        let (lambda, r) = aug.project(&g);
        let k = self.constraint_count();
        let res = dot(&r, &r).sqrt() / (self.load_norm() * force_hat.abs()).max(f64::MIN_POSITIVE);
        let energy = self.energy(&x, force_hat) * self.energy_unit;
        let info = SolveInfo::newton_once(iterations, steps, res, energy, true);
        let mut multipliers = lambda;
        multipliers.truncate(k);
        self.make_solution(x, force_hat * self.force_unit, Some(multipliers), info)
    }

    /// Plain Newton on the displacement-controlled system (this squeeze carries the approach
    /// row last) at approach `d` (dimensionless) from `x`; returns the state, its factorised
    /// tangent and the dimensionless force. `None` when it does not converge.
    fn newton_controlled(
        &self,
        mut x: Vec<f64>,
        d: f64,
        params: &NewtonParams,
        iterations: &mut usize,
    ) -> Option<(Vec<f64>, crate::kkt::Kkt, f64)> {
        let k = self.constraint_count();
        let last = self.rows.len() - 1;
        for _ in 0..=params.max_iterations.min(30) {
            let g = self.gradient(&x, 0.0);
            let kkt = self.factor_kkt(&x, 0.0)?;
            let mut r_c = vec![0.0; k];
            let cx: f64 = self.rows[last].entries.iter().map(|&(i, c)| c * x[i]).sum();
            r_c[last] = d - cx;
            let neg_g: Vec<f64> = g.iter().map(|v| -v).collect();
            let (dx, mu) = kkt.solve(&neg_g, &r_c);
            let f_hat = -mu[last];
            // Newton decrement against the work f d done by the finger.
            let work = (f_hat * d).abs();
            let dec = dot(&g, &dx).abs() + (mu[last] * r_c[last]).abs();
            if !(dec.is_finite() && f_hat.is_finite()) {
                return None;
            }
            if work > 0.0 && dec.sqrt() <= params.tolerance * work.sqrt() {
                return Some((x, kkt, f_hat));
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
}

/// An equilibrium at a fixed force with p̃ held on the line through p along u
/// ([`Squeeze::settle_on_line`]), and what it takes and tells there.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchState {
    /// The equilibrium with p̃ on the line pq (its `info.converged` is true; `info.iterations`
    /// the Newton steps). It is an equilibrium of the squeeze itself when `side_force` is zero.
    pub solution: Solution,
    /// The force across u (N, along the left normal of u) that a frictionless guide would
    /// have to apply at p to keep p̃ on the line pq: zero exactly where the placement is a
    /// root of the (G2) offset. Unlike the offset of the free equilibrium, a smooth function
    /// of the placement through a critical point of the root curve.
    pub side_force: f64,
    /// The eigenvalue of the squeeze's own reduced Hessian (p̃ free) nearest zero at this
    /// state, with its sign (dimensionless, the Rayleigh quotient of its mode): negative on an
    /// unstable branch.
    pub lowest_eigenvalue: f64,
    /// Negative eigenvalues of that reduced Hessian (0: a stable minimum).
    pub unstable_modes: usize,
    /// The displacement of p in that eigenvalue's unit mode φ, signed so that p moves to the
    /// left of u (or along u when it moves along u only): |u · φ(p)| / |φ(p)| is the mode's
    /// load alignment (0 a pure sway, across the load; 1 along it).
    pub mode_at_p: Vec2,
    /// dx/dF (per N) of the held problem at this state: its load path's tangent.
    pub tangent: Vec<f64>,
    /// The unit mode φ of `lowest_eigenvalue` (a start for the next state's, see
    /// [`Squeeze::settle_on_line`]).
    pub mode: Vec<f64>,
}

impl Squeeze {
    /// This squeeze with the sideways displacement of p, u⊥ · δ(p) = 0, as one more (last)
    /// constraint row: p̃ stays on the line through p along u.
    fn with_line_row(&self) -> Squeeze {
        let mut s = self.clone();
        let perp = Vec2::new(-self.direction.y, self.direction.x);
        s.rows.push(Row {
            entries: crate::constraints::unit_load(&self.mesh, self.u_p, perp),
        });
        let m = s.mesh.dim();
        let far = (s.mesh.basis_at(s.u_q).first + 1 + m / 2) % m;
        s.layout = Layout::new(&s.mesh, &s.rows, s.dense.is_some(), far);
        s
    }

    /// The equilibrium at `force` (N) with p̃ held on the line pq (a frictionless guide at p
    /// across u), by plain Newton from `guess` (projected onto the constraints first), to
    /// `params.tolerance` in at most `min(params.max_iterations, 25)` steps; with the guide's
    /// force and the stability of the squeeze itself (p̃ free) there.
    ///
    /// Meant for following the root of the (G2) offset in s_p: a root is a placement whose
    /// guide force is zero, and that force is a smooth function of the placement even where
    /// the free equilibrium turns sharply into a sway (next to a critical point of the root
    /// curve), since the guide holds the sway. The guess is the state of a nearby placement and
    /// force (same unknowns). Newton does not descend in energy, so the root curve is followed
    /// through a critical point, where the eigenvalue changes sign. The eigenvalue nearest zero
    /// is found by inverse iteration from a fixed generic vector and, if given, from
    /// `mode_start` (the mode of the nearby state): the smaller in magnitude is kept, so that
    /// the eigenvalue followed along a branch is the one that vanishes there even where the
    /// generic start converges slowly (nearly equal eigenvalues of a symmetric loop).
    ///
    /// # Errors
    /// [`NonlinearError::InvalidForce`], [`NonlinearError::ForceBeyondModel`],
    /// [`NonlinearError::InvalidParameter`] (also for a guess of the wrong length),
    /// [`NonlinearError::NonFinite`] for a non-finite guess; [`NonlinearError::NoConvergence`]
    /// when Newton does not converge; [`NonlinearError::SingularTangent`] at a singular KKT
    /// matrix.
    pub fn settle_on_line(
        &self,
        guess: &[f64],
        force: f64,
        mode_start: Option<&[f64]>,
        params: &NewtonParams,
    ) -> Result<BranchState, NonlinearError> {
        params.validate()?;
        self.check_force(force)?;
        self.check_guess(guess)?;
        let aug = self.with_line_row();
        let f_hat = force / self.force_unit;
        let (_, mut x) = aug.project(guess);
        let unit_load = self.unit_load();
        let zeros = vec![0.0; aug.constraint_count()];
        let last = aug.constraint_count() - 1;
        let mut iterations = 0usize;
        let mut res = f64::INFINITY;
        let state = |x: Vec<f64>, iterations: usize, res: f64, converged: bool| {
            let energy = self.energy(&x, f_hat) * self.energy_unit;
            let info =
                SolveInfo::newton_once(iterations, usize::from(converged), res, energy, converged);
            self.make_solution(x, force, None, info)
        };
        let fail = |x: Vec<f64>, iterations: usize, res: f64| NonlinearError::NoConvergence {
            iterations,
            residual: res,
            last: Box::new(state(x, iterations, res, false)),
        };
        for _ in 0..=params.max_iterations.min(25) {
            let (g, kkt) = aug.gradient_and_kkt(&x, f_hat);
            let Some(kkt) = kkt else {
                return Err(NonlinearError::SingularTangent {
                    force,
                    last: Box::new(state(x, iterations, res, false)),
                });
            };
            let neg_g: Vec<f64> = g.iter().map(|v| -v).collect();
            let (dx, lambda) = kkt.solve(&neg_g, &zeros);
            let (t, _) = kkt.solve(&unit_load, &zeros);
            let num = dot(&g, &dx).abs().sqrt();
            let den = f_hat.abs() * dot(&unit_load, &t).abs().sqrt();
            res = if den > 0.0 { num / den } else { num };
            if !(res.is_finite() && lambda[last].is_finite()) {
                return Err(fail(x, iterations, res));
            }
            if res <= params.tolerance {
                // K dx + Cᵀλ = −g: λ of the line row is the guide's reaction on the loop
                // (per unit of the generalised load u⊥ at p), so the guide pushes with −λ.
                let side_force = -lambda[last] * self.force_unit;
                let free =
                    self.factor_kkt(&x, 0.0)
                        .ok_or_else(|| NonlinearError::SingularTangent {
                            force,
                            last: Box::new(state(x.clone(), iterations, res, false)),
                        })?;
                let (mut phi, mut mu) = self.critical_mode(&free, None);
                if let Some(start) = mode_start.filter(|m| m.len() == x.len()) {
                    let (phi_w, mu_w) = self.critical_mode(&free, Some(start));
                    if mu_w.abs() < mu.abs() {
                        (phi, mu) = (phi_w, mu_w);
                    }
                }
                let (dp, _) = self.mesh.displacement(&phi, self.u_p);
                let u = self.direction;
                let side = u.x * dp.y - u.y * dp.x;
                let flip = side < 0.0 || (side == 0.0 && u.dot(&dp) < 0.0);
                return Ok(BranchState {
                    side_force,
                    lowest_eigenvalue: mu,
                    unstable_modes: free.negative_eigenvalues(),
                    mode_at_p: if flip { -dp } else { dp },
                    tangent: t.iter().map(|v| v / self.force_unit).collect(),
                    mode: phi,
                    solution: state(x, iterations, res, true),
                });
            }
            iterations += 1;
            for (xi, di) in x.iter_mut().zip(&dx) {
                *xi += di;
            }
        }
        Err(fail(x, iterations, res))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{NonlinearModel, Support};
    use grasp_fem_linear::Material;
    use grasp_geom::{Circle, Contour};

    /// The diametral ring grasp (`Point`) with p̃ held on the line pq: below the sway
    /// bifurcation (P R² / EI = 1.946, two independent discrete rods) the held state is the free
    /// equilibrium (no holding force, stable); past it the held branch goes on, unstable with
    /// one negative eigenvalue, while the free solve sways off it. Off the antipode the holding
    /// force is not zero and changes sign with the side of the misplacement.
    #[test]
    fn held_ring_grasp_is_the_free_one_below_the_sway_and_unstable_past_it() {
        let r = 4e-3;
        let ring = Contour::new(Circle::new(Vec2::zeros(), r).unwrap()).unwrap();
        let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
        let model = NonlinearModel::new(ring, material, 48, Support::Point).unwrap();
        let l = model.contour().perimeter();
        let pc = 1.946 * material.bending_stiffness() / (r * r);
        let params = NewtonParams::default();
        let sq = model.squeeze(0.0, 0.5 * l).unwrap();
        let mut x = vec![0.0; sq.dof_count()];
        let mut t = sq.settle_on_line(&x, 0.0, None, &params).unwrap().tangent;
        let mut f0 = 0.0;
        let mut states = Vec::new();
        for k in [0.25, 0.5, 0.75, 0.9, 0.98, 1.02] {
            let f = k * pc;
            let guess: Vec<f64> = x.iter().zip(&t).map(|(a, b)| a + (f - f0) * b).collect();
            let b = sq.settle_on_line(&guess, f, None, &params).unwrap();
            (x, t, f0) = (b.solution.dofs.clone(), b.tangent.clone(), f);
            states.push((k, b));
        }
        for (k, b) in &states {
            let sol = &b.solution;
            let off = crate::g2_offset(sol.p, sol.q, sol.p_tilde);
            assert!(off.abs() < 1e-12, "{k}: offset {off}");
            assert!(b.side_force.abs() < 1e-9 * k * pc, "{k}: {}", b.side_force);
            if *k < 1.0 {
                assert_eq!(b.unstable_modes, 0, "{k}");
                assert!(b.lowest_eigenvalue > 0.0, "{k}");
                let free = sq.solve(k * pc, &params).unwrap();
                assert!((free.p_tilde - sol.p_tilde).norm() < 1e-9 * r, "{k}");
            } else {
                assert_eq!(b.unstable_modes, 1, "{k}");
                assert!(b.lowest_eigenvalue < 0.0, "{k}");
                // The mode is the sway: across the load.
                let m = b.mode_at_p;
                assert!(m.dot(&sol.direction).abs() < 1e-6 * m.norm(), "{m:?}");
                let free = sq.solve(k * pc, &params).unwrap();
                assert!(!free.info.events.is_empty());
                assert!((free.p_tilde - sol.p_tilde).norm() > 1e-3 * r);
            }
        }
        // The eigenvalue falls toward zero on the way.
        let mus: Vec<f64> = states.iter().map(|(_, b)| b.lowest_eigenvalue).collect();
        assert!(mus.windows(2).all(|w| w[1] < w[0]), "{mus:?}");
        // Misplaced by ±1 % of L at half the critical force: opposite holding forces.
        let side = |ds: f64| {
            let sq = model.squeeze(0.0, (0.5 + ds) * l).unwrap();
            let guess = sq.solve(0.5 * pc, &params).unwrap().dofs;
            sq.settle_on_line(&guess, 0.5 * pc, None, &params)
                .unwrap()
                .side_force
        };
        let (plus, minus) = (side(0.01), side(-0.01));
        assert!(
            plus.abs() > 1e-6 * pc && minus.abs() > 1e-6 * pc,
            "{plus} {minus}"
        );
        assert!(plus.signum() == -minus.signum(), "{plus} {minus}");
    }
}
