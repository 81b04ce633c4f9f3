//! The paper's method taken literally (Section V-C): the dense inverse of the bordered
//! q-system per still contact, O(N³) per q. A reference for tests and the benchmark baseline,
//! never the method.
//!
//! Two dense LU factorisations can invert it ([`DenseLu`]): a blocked LU with partial pivoting
//! written here on nalgebra matrices (always built), and faer's (the `faer` feature, on by
//! default). Both are direct solves of the same equilibrated system, so they agree to its
//! rounding; only their speed differs.

use nalgebra::{DMatrix, SMatrix};

use crate::fem::FemEngine;
use crate::{Compliance, FemError};

/// The dense LU that inverts the bordered system.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DenseLu {
    /// Blocked LU with partial pivoting on nalgebra matrices: panels factorised column by
    /// column, the trailing updates and the triangular solves of the inverse done as matrix
    /// products (nalgebra's, which call the `matrixmultiply` kernels).
    Nalgebra,
    /// faer's LU with partial pivoting (`partial_piv_lu().inverse()`), with the `faer` feature.
    #[cfg(feature = "faer")]
    Faer,
}

impl DenseLu {
    /// faer's LU with the `faer` feature, the nalgebra one without it.
    #[cfg(feature = "faer")]
    pub const DEFAULT: Self = Self::Faer;
    /// faer's LU with the `faer` feature, the nalgebra one without it.
    #[cfg(not(feature = "faer"))]
    pub const DEFAULT: Self = Self::Nalgebra;

    /// Every LU this build has.
    pub fn available() -> &'static [DenseLu] {
        #[cfg(feature = "faer")]
        {
            &[DenseLu::Nalgebra, DenseLu::Faer]
        }
        #[cfg(not(feature = "faer"))]
        {
            &[DenseLu::Nalgebra]
        }
    }

    /// A short name for reports: `"nalgebra"` or `"faer"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Nalgebra => "nalgebra",
            #[cfg(feature = "faer")]
            Self::Faer => "faer",
        }
    }
}

impl Default for DenseLu {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The dense inverse of `[[K, Cᵀ], [C, 0]]` on the uniform mesh for one q.
#[derive(Debug, Clone)]
pub struct DenseReference<'a> {
    engine: &'a FemEngine,
    s_q: f64,
    inverse: DMatrix<f64>,
    n_dofs: usize,
    lu: DenseLu,
}

/// Refinement steps of [`DenseReference::refined`]; each gains about 16 − log10(cond) digits.
const REFINEMENT_STEPS: usize = 3;

/// Columns per panel of the blocked LU: a panel of the 1000-element system (2003 rows) is
/// 1 MB and stays in cache while it is factorised.
const PANEL: usize = 64;

/// I − A X with every entry accumulated in double-double (error-free products and sums), then
/// rounded once.
fn exact_residual(a: &DMatrix<f64>, x: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    // Row i of A as a contiguous column of Aᵀ, against column j of X.
    let a_t = a.transpose();
    DMatrix::<f64>::from_fn(n, n, |i, j| {
        let (mut hi, mut lo) = (if i == j { 1.0 } else { 0.0 }, 0.0);
        for (&aik, &xkj) in a_t.column(i).iter().zip(x.column(j).iter()) {
            let p = -aik * xkj;
            let p_err = (-aik).mul_add(xkj, -p);
            let s = hi + p;
            let bb = s - hi;
            let s_err = (hi - (s - bb)) + (p - bb);
            hi = s;
            lo += s_err + p_err;
        }
        hi + lo
    })
}

/// Factorises `a` in place as P A = L U (L unit lower, U upper, both stored in `a`) by
/// panels of [`PANEL`] columns; returns the row order (row i of P A is row `perm[i]` of A),
/// or `None` when a pivot column is zero or not finite.
fn blocked_lu(a: &mut DMatrix<f64>) -> Option<Vec<usize>> {
    let n = a.nrows();
    let mut perm: Vec<usize> = (0..n).collect();
    for k0 in (0..n).step_by(PANEL) {
        let kb = PANEL.min(n - k0);
        let k1 = k0 + kb;
        let mut swaps = Vec::with_capacity(kb);
        {
            // The panel, column by column; row swaps touch only its own columns here.
            let data = a.as_mut_slice();
            for j in k0..k1 {
                let col = &data[j * n..(j + 1) * n];
                let (mut p, mut big) = (j, 0.0);
                for (i, v) in col.iter().enumerate().skip(j) {
                    if v.abs() > big {
                        (p, big) = (i, v.abs());
                    }
                }
                if big == 0.0 || !big.is_finite() {
                    return None;
                }
                if p != j {
                    for c in k0..k1 {
                        data.swap(c * n + j, c * n + p);
                    }
                    perm.swap(j, p);
                }
                swaps.push((j, p));
                let (left, right) = data.split_at_mut((j + 1) * n);
                let col_j = &mut left[j * n..];
                let pivot = col_j[j];
                for v in &mut col_j[j + 1..] {
                    *v /= pivot;
                }
                for c in j + 1..k1 {
                    let col_c = &mut right[(c - j - 1) * n..(c - j) * n];
                    let f = col_c[j];
                    if f != 0.0 {
                        for (x, l) in col_c[j + 1..].iter_mut().zip(&col_j[j + 1..]) {
                            *x -= l * f;
                        }
                    }
                }
            }
            // The panel's row swaps in every other column.
            for c in (0..k0).chain(k1..n) {
                let col = &mut data[c * n..(c + 1) * n];
                for &(j, p) in &swaps {
                    col.swap(j, p);
                }
            }
        }
        if k1 == n {
            break;
        }
        // U₁₂ = L₁₁⁻¹ A₁₂, then A₂₂ ← A₂₂ − L₂₁ U₁₂ as one matrix product.
        let l11 = a.view((k0, k0), (kb, kb)).clone_owned();
        lower_unit_solve(&l11, &mut a.view_mut((k0, k1), (kb, n - k1)));
        let l21 = a.view((k1, k0), (n - k1, kb)).clone_owned();
        let u12 = a.view((k0, k1), (kb, n - k1)).clone_owned();
        a.view_mut((k1, k1), (n - k1, n - k1))
            .gemm(-1.0, &l21, &u12, 1.0);
    }
    Some(perm)
}

/// B ← L⁻¹ B for a small unit lower triangle L (one panel's).
fn lower_unit_solve<S>(
    l: &DMatrix<f64>,
    b: &mut nalgebra::Matrix<f64, nalgebra::Dyn, nalgebra::Dyn, S>,
) where
    S: nalgebra::StorageMut<f64, nalgebra::Dyn, nalgebra::Dyn>,
{
    let kb = l.nrows();
    for c in 0..b.ncols() {
        for j in 0..kb {
            let f = b[(j, c)];
            if f != 0.0 {
                for i in j + 1..kb {
                    b[(i, c)] -= l[(i, j)] * f;
                }
            }
        }
    }
}

/// B ← U⁻¹ B for a small upper triangle U (one panel's diagonal block).
fn upper_solve<S>(u: &DMatrix<f64>, b: &mut nalgebra::Matrix<f64, nalgebra::Dyn, nalgebra::Dyn, S>)
where
    S: nalgebra::StorageMut<f64, nalgebra::Dyn, nalgebra::Dyn>,
{
    let kb = u.nrows();
    for c in 0..b.ncols() {
        for j in (0..kb).rev() {
            b[(j, c)] /= u[(j, j)];
            let f = b[(j, c)];
            if f != 0.0 {
                for i in 0..j {
                    b[(i, c)] -= u[(i, j)] * f;
                }
            }
        }
    }
}

/// A⁻¹ = U⁻¹ L⁻¹ P from the blocked LU, both triangular solves by panels with matrix-product
/// updates; `None` if `a` is singular to working precision.
fn nalgebra_inverse(mut a: DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let perm = blocked_lu(&mut a)?;
    // Z = L⁻¹ (lower triangular: block column k of the right-hand side is zero above row k0,
    // so each update only touches columns 0..k1).
    let mut z = DMatrix::<f64>::identity(n, n);
    for k0 in (0..n).step_by(PANEL) {
        let kb = PANEL.min(n - k0);
        let k1 = k0 + kb;
        let l11 = a.view((k0, k0), (kb, kb)).clone_owned();
        lower_unit_solve(&l11, &mut z.view_mut((k0, 0), (kb, k1)));
        if k1 < n {
            let l21 = a.view((k1, k0), (n - k1, kb));
            let zk = z.view((k0, 0), (kb, k1)).clone_owned();
            z.view_mut((k1, 0), (n - k1, k1)).gemm(-1.0, &l21, &zk, 1.0);
        }
    }
    // Y = Z P: column perm[i] of Y is column i of Z.
    let mut y = DMatrix::<f64>::zeros(n, n);
    for (i, &c) in perm.iter().enumerate() {
        y.set_column(c, &z.column(i));
    }
    drop(z);
    // X = U⁻¹ Y, by panels from the bottom.
    let starts: Vec<usize> = (0..n).step_by(PANEL).collect();
    for &k0 in starts.iter().rev() {
        let kb = PANEL.min(n - k0);
        let u11 = a.view((k0, k0), (kb, kb)).clone_owned();
        upper_solve(&u11, &mut y.view_mut((k0, 0), (kb, n)));
        if k0 > 0 {
            let u01 = a.view((0, k0), (k0, kb));
            let yk = y.view((k0, 0), (kb, n)).clone_owned();
            y.view_mut((0, 0), (k0, n)).gemm(-1.0, &u01, &yk, 1.0);
        }
    }
    y.iter().all(|v| v.is_finite()).then_some(y)
}

/// A⁻¹ by faer's partial-pivoting LU.
#[cfg(feature = "faer")]
fn faer_inverse(a: &DMatrix<f64>) -> DMatrix<f64> {
    use faer::linalg::solvers::DenseSolveCore;
    let n = a.nrows();
    let m = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    let inv = m.partial_piv_lu().inverse();
    DMatrix::from_fn(n, n, |i, j| inv[(i, j)])
}

impl<'a> DenseReference<'a> {
    /// Builds and inverts the dense bordered system for q = σ(s_q) with [`DenseLu::DEFAULT`].
    ///
    /// # Errors
    /// [`FemError::NonFinite`] for a bad `s_q`, [`FemError::Singular`] if the inverse is not
    /// finite.
    pub fn new(engine: &'a FemEngine, s_q: f64) -> Result<Self, FemError> {
        Self::build(engine, s_q, DenseLu::DEFAULT, false)
    }

    /// [`DenseReference::new`] with the given LU.
    ///
    /// # Errors
    /// As [`DenseReference::new`].
    pub fn with_lu(engine: &'a FemEngine, s_q: f64, lu: DenseLu) -> Result<Self, FemError> {
        Self::build(engine, s_q, lu, false)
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
        Self::build(engine, s_q, DenseLu::DEFAULT, true)
    }

    /// The LU this inverse was computed with.
    pub fn lu(&self) -> DenseLu {
        self.lu
    }

    fn build(engine: &'a FemEngine, s_q: f64, lu: DenseLu, refine: bool) -> Result<Self, FemError> {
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
        let mut a = DMatrix::<f64>::zeros(n, n);
        for j in 0..2 * m {
            for i in 0..2 * m {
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
        let scaled = DMatrix::<f64>::from_fn(n, n, |i, j| d[i] * a[(i, j)] * d[j]);
        drop(a);
        let singular = FemError::Singular {
            what: "dense bordered system",
        };
        // The refinement needs the matrix again; the timed plain inverse hands it over.
        let (kept, given) = if refine {
            (Some(scaled.clone()), scaled)
        } else {
            (None, scaled)
        };
        let mut inv = match lu {
            DenseLu::Nalgebra => nalgebra_inverse(given).ok_or_else(|| singular.clone())?,
            #[cfg(feature = "faer")]
            DenseLu::Faer => faer_inverse(&given),
        };
        if let Some(scaled) = kept {
            for _ in 0..REFINEMENT_STEPS {
                let residual = exact_residual(&scaled, &inv);
                inv = &inv + &inv * &residual;
            }
        }
        let inverse = DMatrix::<f64>::from_fn(n, n, |i, j| d[i] * inv[(i, j)] * d[j]);
        if (0..n).any(|i| !inverse[(i, i)].is_finite()) {
            return Err(singular);
        }
        Ok(Self {
            engine,
            s_q,
            inverse,
            n_dofs: 2 * m,
            lu,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ContactModel, LinearEngine, Material};
    use grasp_geom::{Contour, CubicBSpline, Ellipse, Vec2};

    /// A deterministic matrix of entries in [−1, 1) (a linear congruential sequence), with a
    /// zero diagonal so that every column needs a row swap.
    fn scrambled(n: usize) -> DMatrix<f64> {
        let mut state: u64 = 0x2545_f491_4f6c_dd1d;
        DMatrix::from_fn(n, n, |i, j| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            if i == j {
                0.0
            } else {
                (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
            }
        })
    }

    #[test]
    fn blocked_lu_inverse_is_an_inverse_to_rounding() {
        // Sizes below, at and across panel boundaries (64, 128) and not a multiple of a panel.
        for n in [5, 64, 65, 150, 203] {
            let a = scrambled(n);
            let x = nalgebra_inverse(a.clone()).expect("regular matrix");
            let residual = (&a * &x - DMatrix::<f64>::identity(n, n)).norm();
            // Backward-stable LU: ‖A X − I‖ ≲ n ε ‖A‖ ‖X‖ (Frobenius norms, growth factor 1–10
            // for random matrices).
            let bound = 10.0 * n as f64 * f64::EPSILON * a.norm() * x.norm();
            assert!(
                residual <= bound,
                "n {n}: ‖AX − I‖ = {residual:.2e} > {bound:.2e}"
            );
        }
    }

    #[test]
    fn blocked_lu_refuses_singular_and_non_finite_matrices() {
        let mut a = scrambled(100);
        a.column_mut(70).fill(0.0);
        assert!(nalgebra_inverse(a).is_none());
        let mut a = scrambled(100);
        a[(3, 9)] = f64::NAN;
        assert!(nalgebra_inverse(a).is_none());
    }

    fn material() -> Material {
        Material::new(1e6, 1e-4, 1e-4).unwrap()
    }

    fn shapes() -> Vec<Contour> {
        let ellipse = Contour::new(Ellipse::new(Vec2::zeros(), 0.012, 0.007).unwrap()).unwrap();
        let pts = [
            (0.0, 0.0),
            (3.0, 0.5),
            (4.0, 3.0),
            (1.0, 2.0),
            (-1.0, 2.5),
            (-1.5, 1.0),
        ];
        let pts: Vec<Vec2> = pts.iter().map(|&(x, y)| Vec2::new(x, y) * 4e-3).collect();
        let blob = Contour::new(CubicBSpline::new(pts).unwrap()).unwrap();
        vec![ellipse, blob]
    }

    /// Rounding of a direct solve of the bordered system: unit roundoff times its condition
    /// estimate (EA L²/EI) N + N³ (the same bound as the sweep-against-dense property test).
    fn rounding(fem: &FemEngine, n: usize) -> f64 {
        let m = material();
        let l = fem.contour().perimeter();
        let cond =
            m.axial_stiffness() * l * l / m.bending_stiffness() * n as f64 + (n as f64).powi(3);
        f64::EPSILON * cond
    }

    fn same_compliance(a: &DenseReference<'_>, b: &DenseReference<'_>, rel: f64, l: f64) {
        for k in 1..8 {
            let s_p = l * k as f64 / 8.0 + 1e-4 * l;
            let (x, y) = (a.compliance(s_p).unwrap(), b.compliance(s_p).unwrap());
            let e = (x.matrix - y.matrix).norm();
            assert!(
                e <= rel * y.matrix.norm(),
                "{} vs {} at s_p = {s_p}: ‖ΔB‖ = {e:.2e}, tolerance {:.2e}",
                a.lu().name(),
                b.lu().name(),
                rel * y.matrix.norm()
            );
            let scale = y.couple_q.norm().max(y.couple_p.norm()).max(1e-300);
            assert!((x.couple_q - y.couple_q).norm() <= rel * scale);
            assert!((x.couple_p - y.couple_p).norm() <= rel * scale);
        }
    }

    #[test]
    fn nalgebra_lu_matches_the_refined_inverse() {
        // N = 100 (203 unknowns, four panels, so the blocked updates are exercised) once: the
        // double-double refinement is O(N³) unvectorised.
        let mut cases: Vec<(Contour, ContactModel, usize)> = Vec::new();
        for c in shapes() {
            for model in [ContactModel::Clamped, ContactModel::Point] {
                cases.push((c.clone(), model, 24));
            }
        }
        cases.push((shapes()[1].clone(), ContactModel::Clamped, 100));
        for (c, model, n) in cases {
            {
                {
                    let fem = FemEngine::new(c.clone(), material(), model, n).unwrap();
                    let rel = rounding(&fem, n);
                    let l = fem.contour().perimeter();
                    let s_q = 0.3 * l;
                    let plain = DenseReference::with_lu(&fem, s_q, DenseLu::Nalgebra).unwrap();
                    assert_eq!(plain.lu(), DenseLu::Nalgebra);
                    let refined = DenseReference::refined(&fem, s_q).unwrap();
                    same_compliance(&plain, &refined, rel, l);
                }
            }
        }
    }

    #[cfg(feature = "faer")]
    #[test]
    fn nalgebra_and_faer_lu_give_the_same_compliance() {
        for c in shapes() {
            for model in [ContactModel::Clamped, ContactModel::Point] {
                for n in [24, 100] {
                    let fem = FemEngine::new(c.clone(), material(), model, n).unwrap();
                    let rel = rounding(&fem, n);
                    let l = fem.contour().perimeter();
                    let s_q = 0.7 * l;
                    let ours = DenseReference::with_lu(&fem, s_q, DenseLu::Nalgebra).unwrap();
                    let faer = DenseReference::with_lu(&fem, s_q, DenseLu::Faer).unwrap();
                    assert_eq!(faer.lu(), DenseLu::Faer);
                    same_compliance(&ours, &faer, 2.0 * rel, l);
                }
            }
        }
    }
}
