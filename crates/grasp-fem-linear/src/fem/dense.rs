//! The paper's method taken literally (Section V-C): the dense inverse of the bordered
//! q-system per still contact, O(N³) per q. A reference for tests and the benchmark baseline,
//! never the method.

use faer::Mat;
use faer::linalg::solvers::DenseSolveCore;
use nalgebra::{DMatrix, SMatrix};

use super::engine::FemEngine;
use crate::{Compliance, FemError};

/// The dense inverse of `[[K, Cᵀ], [C, 0]]` on the uniform mesh for one q (faer LU).
#[derive(Debug, Clone)]
pub struct DenseReference<'a> {
    engine: &'a FemEngine,
    s_q: f64,
    inverse: Mat<f64>,
    n_dofs: usize,
}

impl<'a> DenseReference<'a> {
    /// Builds and inverts the dense bordered system for q = σ(s_q).
    ///
    /// # Errors
    /// [`FemError::NonFinite`] for a bad `s_q`, [`FemError::Singular`] if the inverse is not
    /// finite.
    pub fn new(engine: &'a FemEngine, s_q: f64) -> Result<Self, FemError> {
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
        let inv = scaled.partial_piv_lu().inverse();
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
