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
use crate::solution::{Method, Solution, SolveInfo};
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
        let info = SolveInfo {
            method: Method::Newton,
            iterations,
            load_steps: steps,
            residual_history: vec![res],
            force_residual_history: vec![res],
            energy_history: vec![energy],
            energy_step_starts: vec![0],
            relative_residual: res,
            energy,
            converged: true,
            events: Vec::new(),
        };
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
