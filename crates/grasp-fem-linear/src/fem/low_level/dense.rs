//! The paper's method taken literally (Section V-C): the dense inverse of the bordered
//! q-system per still contact, O(N³) per q. A reference for tests and the benchmark baseline,
//! never the method.

use faer::Mat;
use faer::linalg::solvers::DenseSolveCore;
use nalgebra::{DMatrix, SMatrix};

use crate::fem::FemEngine;
use crate::{Compliance, FemError};

/// The dense inverse of `[[K, Cᵀ], [C, 0]]` on the uniform mesh for one q (faer LU).
#[derive(Debug, Clone)]
pub struct DenseReference<'a> {
    engine: &'a FemEngine,
    s_q: f64,
    inverse: Mat<f64>,
    n_dofs: usize,
}

/// Refinement steps of [`DenseReference::refined`]; each gains about 16 − log10(cond) digits.
const REFINEMENT_STEPS: usize = 3;

/// I − A X with every entry accumulated in double-double (error-free products and sums), then
/// rounded once.
fn exact_residual(a: &Mat<f64>, x: &Mat<f64>) -> Mat<f64> {
    let n = a.nrows();
    Mat::<f64>::from_fn(n, n, |i, j| {
        let (mut hi, mut lo) = (if i == j { 1.0 } else { 0.0 }, 0.0);
        for k in 0..n {
            let p = -a[(i, k)] * x[(k, j)];
            let p_err = (-a[(i, k)]).mul_add(x[(k, j)], -p);
            let s = hi + p;
            let bb = s - hi;
            let s_err = (hi - (s - bb)) + (p - bb);
            hi = s;
            lo += s_err + p_err;
        }
        hi + lo
    })
}

impl<'a> DenseReference<'a> {
    /// Builds and inverts the dense bordered system for q = σ(s_q).
    ///
    /// # Errors
    /// [`FemError::NonFinite`] for a bad `s_q`, [`FemError::Singular`] if the inverse is not
    /// finite.
    pub fn new(engine: &'a FemEngine, s_q: f64) -> Result<Self, FemError> {
        Self::build(engine, s_q, false)
    }

    /// [`DenseReference::new`] followed by iterative refinement X ← X + X (I − A X) on the
    /// equilibrated system, with the residual I − A X accumulated in double-double: the
    /// reference for accuracy tests. The bordered system's condition number reaches ~1e8 on
    /// random shapes (membrane against bending stiffness, (L/h)²), so the plain LU inverse can
    /// be off by ~1e-8 relative (visible as an asymmetric B); refinement with an exactly
    /// computed residual converges to rounding level whatever the condition, while a
    /// working-precision residual would not.
    ///
    /// # Errors
    /// As [`DenseReference::new`].
    pub fn refined(engine: &'a FemEngine, s_q: f64) -> Result<Self, FemError> {
        Self::build(engine, s_q, true)
    }

    fn build(engine: &'a FemEngine, s_q: f64, refine: bool) -> Result<Self, FemError> {
        if !s_q.is_finite() {
            return Err(FemError::NonFinite {
                name: "s_q",
                value: s_q,
            });
        }
        let u_q = engine.mesh().param_at_user_arc_length(s_q)?;
        let k = engine.uniform_stiffness();
        let m = k.n_blocks();
        let (first, rows) = engine.uniform_q_rows(u_q);
        let n = 2 * m + 3;
        let mut a = Mat::<f64>::zeros(n, n);
        for i in 0..2 * m {
            for j in 0..2 * m {
                a[(i, j)] = k.entry(i, j);
            }
        }
        for (r, row) in rows.iter().enumerate() {
            for (b, v) in row.iter().enumerate() {
                let dof = 2 * ((first + b / 2) % m) + b % 2;
                a[(2 * m + r, dof)] = *v;
                a[(dof, 2 * m + r)] = *v;
            }
        }
        // Symmetric equilibration D M D (unit diagonal on K, unit-size constraint rows): K's
        // entries span ~12 L²/h² · N⁴ while the constraint rows are O(1), and an unscaled LU
        // loses ~1e-9 relative on B.
        let mut d = vec![1.0; n];
        for (i, di) in d.iter_mut().enumerate().take(2 * m) {
            *di = 1.0 / a[(i, i)].abs().sqrt();
        }
        for r in 0..3 {
            let big = (0..2 * m)
                .map(|j| (a[(2 * m + r, j)] * d[j]).abs())
                .fold(0.0, f64::max);
            d[2 * m + r] = 1.0 / big;
        }
        let scaled = Mat::<f64>::from_fn(n, n, |i, j| d[i] * a[(i, j)] * d[j]);
        let mut inv = scaled.partial_piv_lu().inverse();
        if refine {
            for _ in 0..REFINEMENT_STEPS {
                let residual = exact_residual(&scaled, &inv);
                inv = &inv + &inv * &residual;
            }
        }
        let inverse = Mat::<f64>::from_fn(n, n, |i, j| d[i] * inv[(i, j)] * d[j]);
        if (0..n).any(|i| !inverse[(i, i)].is_finite()) {
            return Err(FemError::Singular {
                what: "dense bordered system",
            });
        }
        Ok(Self {
            engine,
            s_q,
            inverse,
            n_dofs: 2 * m,
        })
    }

    /// Compliance of p read from the inverse (same formulas as the sweep).
    ///
    /// # Errors
    /// As [`crate::FixedFinger::compliance`].
    pub fn compliance(&self, s_p: f64) -> Result<Compliance, FemError> {
        if !s_p.is_finite() {
            return Err(FemError::NonFinite {
                name: "s_p",
                value: s_p,
            });
        }
        let m = self.n_dofs / 2;
        let q = crate::LinearEngine::contour(self.engine).point(self.s_q);
        self.engine.window_compliance(self.s_q, s_p, q, |first| {
            let dofs: [usize; 8] = std::array::from_fn(|i| 2 * ((first + i / 2) % m) + i % 2);
            let g = SMatrix::<f64, 8, 8>::from_fn(|i, j| self.inverse[(dofs[i], dofs[j])]);
            let lam = DMatrix::from_fn(3, 8, |r, j| self.inverse[(self.n_dofs + r, dofs[j])]);
            (g, lam)
        })
    }
}
