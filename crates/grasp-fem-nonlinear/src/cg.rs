//! The paper's solver: nonlinear conjugate gradient on the constrained quartic energy.
//!
//! Polak–Ribière+ directions with an exact line search (the energy along a line is a quartic,
//! whose coefficients are summed exactly). Directions stay in the constraint null space: either
//! by the Euclidean projection (plain CG, as in the paper) or by preconditioning with the linear
//! stiffness, factorised once.

use crate::error::NonlinearError;
use crate::newton::{first_minimiser, poly};
use crate::solution::{Method, Solution, SolveInfo};
use crate::squeeze::{Squeeze, dot};

/// Parameters of [`Squeeze::solve_cg`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CgParams {
    /// Relative residual at which the solve has converged. Default 1e-10.
    pub tolerance: f64,
    /// Iteration cap. Default 20 000.
    pub max_iterations: usize,
    /// Precondition with the linear (undeformed) stiffness. Default true; without it (the
    /// paper's plain CG) 5 000 iterations reach only 4e-3 at N = 250 on the benchmark case.
    pub preconditioned: bool,
}

impl Default for CgParams {
    fn default() -> Self {
        Self {
            tolerance: 1e-10,
            max_iterations: 20_000,
            preconditioned: true,
        }
    }
}

impl Squeeze {
    /// Solves for the deformed equilibrium at `force` (N) by nonlinear conjugate gradient from
    /// the undeformed shape (no load stepping).
    ///
    /// # Errors
    /// [`NonlinearError::InvalidForce`], [`NonlinearError::InvalidParameter`],
    /// [`NonlinearError::SingularTangent`] when the preconditioner cannot be factorised,
    /// [`NonlinearError::NoConvergence`] (with the last iterate) at the iteration cap.
    pub fn solve_cg(&self, force: f64, params: &CgParams) -> Result<Solution, NonlinearError> {
        if !(force.is_finite() && force >= 0.0) {
            return Err(NonlinearError::InvalidForce { value: force });
        }
        if !(params.tolerance > 0.0 && params.tolerance < 1.0) {
            return Err(NonlinearError::InvalidParameter {
                name: "tolerance",
                value: params.tolerance,
            });
        }
        let fh = force / self.force_unit;
        let n = self.dof_count();
        let mut x = vec![0.0; n];
        let zero_c = vec![0.0; self.constraint_count()];
        // The linear stiffness K0 measures the residual (in its energy norm, like Newton's) and
        // optionally preconditions.
        let Some(k0) = self.factor_kkt(&x, 0.0) else {
            let last = self.cg_solution(x, fh, 0, vec![], vec![], vec![], false);
            return Err(NonlinearError::SingularTangent {
                force,
                last: Box::new(last),
            });
        };
        let direction = |g: &[f64]| -> Vec<f64> {
            if params.preconditioned {
                k0.solve(g, &zero_c).0
            } else {
                self.project(g).1
            }
        };
        let mut unit = vec![0.0; n];
        for &(i, c) in &self.load {
            unit[i] += c;
        }
        let load_energy = fh * dot(&unit, &k0.solve(&unit, &zero_c).0).abs().sqrt();
        let load_norm = self.load_norm() * fh.max(f64::MIN_POSITIVE);
        let mut residuals = Vec::new();
        let mut force_residuals = Vec::new();
        let mut energies = vec![self.energy(&x, fh) * self.energy_unit];
        let mut energy = energies[0] / self.energy_unit;
        let mut g = self.gradient(&x, fh);
        let mut z = direction(&g);
        let mut d: Vec<f64> = z.iter().map(|v| -v).collect();
        let mut iterations = 0;
        loop {
            let r = self.project(&g).1;
            force_residuals.push(dot(&r, &r).sqrt() / load_norm);
            let zr = if params.preconditioned {
                z.clone()
            } else {
                k0.solve(&g, &zero_c).0
            };
            let res = if load_energy > 0.0 {
                dot(&g, &zr).abs().sqrt() / load_energy
            } else {
                0.0
            };
            residuals.push(res);
            if res <= params.tolerance || fh == 0.0 {
                let sol = self.cg_solution(
                    x,
                    fh,
                    iterations,
                    residuals,
                    force_residuals,
                    energies,
                    true,
                );
                return Ok(sol);
            }
            if iterations >= params.max_iterations {
                let last = self.cg_solution(
                    x,
                    fh,
                    iterations,
                    residuals,
                    force_residuals,
                    energies,
                    false,
                );
                return Err(NonlinearError::NoConvergence {
                    iterations,
                    residual: res,
                    last: Box::new(last),
                });
            }
            iterations += 1;
            let mut slope = dot(&g, &d);
            if slope.is_nan() || slope >= 0.0 {
                d = z.iter().map(|v| -v).collect();
                slope = dot(&g, &d);
            }
            let c = self.energy_increment_along(&x, &d, fh);
            // Bracket the first minimiser of the quartic, then refine it.
            let mut a_max = 1.0;
            while poly_slope_end(&c, a_max) < 0.0 && a_max < 1e12 {
                a_max *= 2.0;
            }
            let alpha = first_minimiser(&c, a_max);
            let dec = poly(&c, alpha);
            if dec.is_nan() || dec >= 0.0 || slope.is_nan() || slope >= 0.0 {
                // Rounding has won: no further decrease is representable.
                let last = self.cg_solution(
                    x,
                    fh,
                    iterations,
                    residuals,
                    force_residuals,
                    energies,
                    false,
                );
                return Err(NonlinearError::NoConvergence {
                    iterations,
                    residual: res,
                    last: Box::new(last),
                });
            }
            for (xi, di) in x.iter_mut().zip(&d) {
                *xi += alpha * di;
            }
            energy += dec;
            energies.push(energy * self.energy_unit);
            let g_new = self.gradient(&x, fh);
            let z_new = direction(&g_new);
            let diff: Vec<f64> = g_new.iter().zip(&g).map(|(a, b)| a - b).collect();
            let beta = (dot(&z_new, &diff) / dot(&z, &g)).max(0.0);
            for (di, zi) in d.iter_mut().zip(&z_new) {
                *di = -zi + beta * *di;
            }
            g = g_new;
            z = z_new;
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn cg_solution(
        &self,
        x: Vec<f64>,
        fh: f64,
        iterations: usize,
        residuals: Vec<f64>,
        force_residuals: Vec<f64>,
        energies: Vec<f64>,
        converged: bool,
    ) -> Solution {
        let info = SolveInfo {
            method: Method::ConjugateGradient,
            iterations,
            load_steps: 1,
            relative_residual: residuals.last().copied().unwrap_or(0.0),
            residual_history: residuals,
            force_residual_history: force_residuals,
            energy_history: energies,
            energy_step_starts: vec![0],
            energy: self.energy(&x, fh) * self.energy_unit,
            converged,
            events: Vec::new(),
        };
        self.make_solution(x, fh * self.force_unit, None, info)
    }
}

fn poly_slope_end(c: &[f64; 4], a: f64) -> f64 {
    c[0] + a * (2.0 * c[1] + a * (3.0 * c[2] + a * 4.0 * c[3]))
}
