//! The q-constrained system, factorised once: border elimination around q, a banded LDLᵀ of the
//! rest, and selected inversion for the near-diagonal entries of its inverse.
//!
//! Numbering (see `docs/mechanics.md` §2): the four dof blocks whose functions are non-zero at
//! the still contact q form the *border*; the other `m − 4` blocks, numbered cyclically from the
//! one after the border, form the *interior*. Removing the border cuts the loop open, so the
//! interior matrix `A` is banded (no periodic corners; scalar half-bandwidth 7) and positive
//! definite (K's null space is the rigid motions, and no rigid motion vanishes on four blocks).
//! With `W = A⁻¹ K_IB` and the small Schur complement
//! `S = [[K_BB − K_BI W, Cᵀ], [C, 0]]` (C: the constraint rows at q, acting on the border only),
//! the inverse of the bordered system `M = [[K, Cᵀ], [C, 0]]` is
//! `G_II = A⁻¹ + W S_BB Wᵀ`, `G_IB = −W S_BB`, `G_BB = S_BB`; the multiplier rows are
//! `−S_λB Wᵀ` and `S_λB`. Near-diagonal entries of `A⁻¹` come from the Takahashi recurrence.

use nalgebra::DMatrix;

use super::assembly::{PeriodicBandMatrix, lower_band_entry};
use crate::FemError;

/// Scalar half-bandwidth of the interior matrix (blocks j, j+3 couple: 2·3 + 1).
pub const SCALAR_BANDWIDTH: usize = 7;

/// Banded LDLᵀ factorisation of a symmetric positive definite matrix.
#[derive(Debug, Clone)]
pub struct BandLdlt {
    /// `l[i + 7][d] = L(i, i − d)` for `d = 1..=7` (`[0]` unused), with seven zero rows
    /// before the first and after the last.
    l: Vec<[f64; SCALAR_BANDWIDTH + 1]>,
    d: Vec<f64>,
    /// 1 / d, for the solves.
    inv_d: Vec<f64>,
}

impl BandLdlt {
    /// Factorises the band given by `entry(i, i − d)` for `d = 0..=7`.
    ///
    /// Row by row ("up-looking"): with `y_e = L(i, i − e) d_{i−e}` for the entries of row i
    /// already found, `L(i, i − d) = (A(i, i − d) − Σ_{e > d} y_e L(i − d, i − e)) / d_{i−d}`
    /// for d = 7, …, 1, and `d_i = A(i, i) − Σ_e y_e L(i, i − e)`. Seven virtual rows before
    /// the first (L = 0, d = 1) make every row's loops the same constant length, so they
    /// unroll; one reciprocal per pivot replaces seven divisions.
    ///
    /// # Errors
    /// [`FemError::Singular`] if a pivot is not positive and finite (relative to the diagonal).
    pub fn factor(n: usize, entry: impl Fn(usize, usize) -> f64) -> Result<Self, FemError> {
        const BW: usize = SCALAR_BANDWIDTH;
        const {
            assert!(
                BW == 7,
                "the factor's steps below are written out for BW = 7"
            )
        };
        // Rows 0..BW are virtual; matrix row i is padded row i + BW.
        let mut l = vec![[0.0; BW + 1]; n + BW];
        let mut inv_d = vec![1.0; n + BW];
        let mut d = vec![0.0; n];
        for (i, d_i) in d.iter_mut().enumerate() {
            let a: [f64; BW + 1] =
                std::array::from_fn(|dd| if dd <= i { entry(i, dd) } else { 0.0 });
            let ip = i + BW;
            let mut y = [0.0; BW + 1];
            let mut row = [0.0; BW + 1];
            // d = 7, …, 1 with constant bounds each (BW = 7 is checked at compile time below).
            let mut step = |dd: usize, lj: &[f64; BW + 1], inv: f64| {
                let mut v = a[dd];
                for e in dd + 1..=BW {
                    v -= y[e] * lj[e - dd];
                }
                y[dd] = v;
                row[dd] = v * inv;
            };
            step(7, &l[ip - 7], inv_d[ip - 7]);
            step(6, &l[ip - 6], inv_d[ip - 6]);
            step(5, &l[ip - 5], inv_d[ip - 5]);
            step(4, &l[ip - 4], inv_d[ip - 4]);
            step(3, &l[ip - 3], inv_d[ip - 3]);
            step(2, &l[ip - 2], inv_d[ip - 2]);
            step(1, &l[ip - 1], inv_d[ip - 1]);
            let mut di = a[0];
            for e in 1..=BW {
                di -= y[e] * row[e];
            }
            if !(di.is_finite() && di > 1e-14 * a[0].abs()) {
                return Err(FemError::Singular {
                    what: "interior stiffness (banded LDLᵀ)",
                });
            }
            row[0] = 1.0;
            l[ip] = row;
            *d_i = di;
            inv_d[ip] = 1.0 / di;
        }
        // Keep the virtual rows (matrix row i is `l[i + BW]`) and pad the end: the selected
        // inverse reads L below the last row as zero.
        l.extend(std::iter::repeat_n([0.0; BW + 1], BW));
        inv_d.drain(..BW);
        Ok(Self { l, d, inv_d })
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.d.len()
    }

    /// Solves A x = b in place.
    pub fn solve_in_place(&self, x: &mut [f64]) {
        let n = self.d.len();
        let bw = SCALAR_BANDWIDTH;
        for i in 0..n {
            let lo = i.saturating_sub(bw);
            let v: f64 = (lo..i).map(|k| self.l[i + bw][i - k] * x[k]).sum();
            x[i] -= v;
        }
        for (xi, r) in x.iter_mut().zip(&self.inv_d) {
            *xi *= r;
        }
        for i in (0..n).rev() {
            let v: f64 = (i + 1..(i + bw + 1).min(n))
                .map(|k| self.l[k + bw][k - i] * x[k])
                .sum();
            x[i] -= v;
        }
    }

    /// Solves A X = B in place for the 8 columns of `x` at once (the same operations, column by
    /// column, as [`BandLdlt::solve_in_place`], in one pass over the factor).
    fn solve_columns_in_place(&self, x: &mut [BorderRow]) {
        let n = self.d.len();
        let bw = SCALAR_BANDWIDTH;
        for i in 0..n {
            let lo = i.saturating_sub(bw);
            let mut v = [-0.0; 8];
            for (k, xk) in (lo..i).zip(&x[lo..i]) {
                let lik = self.l[i + bw][i - k];
                v.iter_mut().zip(xk).for_each(|(a, b)| *a += lik * b);
            }
            x[i].iter_mut().zip(&v).for_each(|(a, b)| *a -= b);
        }
        for (xi, r) in x.iter_mut().zip(&self.inv_d) {
            xi.iter_mut().for_each(|a| *a *= r);
        }
        for i in (0..n).rev() {
            let mut v = [-0.0; 8];
            let hi = (i + bw + 1).min(n);
            for (k, xk) in (i + 1..hi).zip(&x[i + 1..hi]) {
                let lki = self.l[k + bw][k - i];
                v.iter_mut().zip(xk).for_each(|(a, b)| *a += lki * b);
            }
            x[i].iter_mut().zip(&v).for_each(|(a, b)| *a -= b);
        }
    }

    /// Entries of A⁻¹ within the band: `z[i][d] = A⁻¹(i, i + d)`, `d = 0..=7` (Takahashi).
    ///
    /// From the last row up: `Z(i, i + u) = −Σ_t L(i + t, i) Z(i + t, i + u)` for u ≥ 1 and
    /// `Z(i, i) = 1/d_i − Σ_t L(i + t, i) Z(i, i + t)`, t = 1..=7, reading the rows below i,
    /// which are final. Each stored `Z(i + t, i + t + e)` is read once for both of its places
    /// in the symmetric sum. Rows past the last are zero (in L and in Z), so every loop has
    /// constant bounds.
    pub fn selected_inverse(&self) -> Vec<[f64; SCALAR_BANDWIDTH + 1]> {
        const BW: usize = SCALAR_BANDWIDTH;
        let n = self.d.len();
        let mut z = vec![[0.0; BW + 1]; n + BW];
        for i in (0..n).rev() {
            let lc: [f64; BW + 1] =
                std::array::from_fn(|t| if t == 0 { 0.0 } else { self.l[i + BW + t][t] });
            let mut row = [0.0; BW + 1];
            for t in 1..=BW {
                let zt = &z[i + t];
                // Z(i + t, i + t + e) sits at u = t + e (weight L(i + t, i)) and, off the
                // diagonal, at u = t (weight L(i + t + e, i)).
                row[t] -= lc[t] * zt[0];
                for e in 1..=BW - t {
                    row[t + e] -= lc[t] * zt[e];
                    row[t] -= lc[t + e] * zt[e];
                }
            }
            let mut v = 1.0 / self.d[i];
            for t in 1..=BW {
                v -= lc[t] * row[t];
            }
            row[0] = v;
            z[i] = row;
        }
        z.truncate(n);
        z
    }
}

/// Constraint rows at the still contact, over the 8 border dofs.
pub type BorderRow = [f64; 8];

/// Where a global dof sits in the border elimination.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Slot {
    Border(usize),
    Interior(usize),
}

/// The bordered system `[[K, Cᵀ], [C, 0]]` with the constraints C at q, factorised.
#[derive(Debug, Clone)]
pub struct ConstrainedSystem {
    m: usize,
    border_first: usize,
    n_constraints: usize,
    factor: BandLdlt,
    /// Non-zero rows of K_IB: (interior dof, row over the 8 border dofs).
    kib: Vec<(usize, BorderRow)>,
    /// W = A⁻¹ K_IB, row-major n_I × 8.
    w: Vec<BorderRow>,
    /// S⁻¹, (8 + nc) square.
    s_inv: DMatrix<f64>,
    /// The first 8 columns of S⁻¹ by rows (the window reads them per node).
    s_inv_rows: Vec<BorderRow>,
    /// Band of A⁻¹ and W S_BB (only when requested).
    selected: Option<Selected>,
}

/// What the window reads besides W and S⁻¹, prepared once per factorisation.
#[derive(Debug, Clone)]
struct Selected {
    /// Band of A⁻¹: `z[i][d] = A⁻¹(i, i + d)`.
    z: Vec<[f64; SCALAR_BANDWIDTH + 1]>,
    /// Rows of W S_BB, n_I × 8 (shared by the four windows that contain an interior dof).
    ws: Vec<BorderRow>,
}

impl ConstrainedSystem {
    /// Factorises K with constraint rows on the border blocks `border_first .. border_first + 3`.
    /// With `selected_inverse`, also prepares near-diagonal entries of the inverse
    /// ([`ConstrainedSystem::window`]).
    ///
    /// # Errors
    /// [`FemError::Singular`] when the interior or the Schur complement is singular.
    pub fn new(
        k: &PeriodicBandMatrix,
        border_first: usize,
        constraints: &[BorderRow],
        selected_inverse: bool,
    ) -> Result<Self, FemError> {
        Self::from_lower_band(&k.lower_band(), border_first, constraints, selected_inverse)
    }

    /// [`ConstrainedSystem::new`] from K's [`PeriodicBandMatrix::lower_band`] (read once per
    /// engine for the sweep).
    pub(crate) fn from_lower_band(
        band: &[[f64; 8]],
        border_first: usize,
        constraints: &[BorderRow],
        selected_inverse: bool,
    ) -> Result<Self, FemError> {
        let m = band.len() / 2;
        let ni = 2 * (m - 4);
        // Interior dofs are numbered cyclically from the one after the border.
        let g0 = 2 * ((border_first + 4) % m);
        let gdof = |a: usize| (g0 + a) % (2 * m);
        let bdof = |b: usize| 2 * ((border_first + b / 2) % m) + b % 2;
        let entry = |a: usize, b: usize| lower_band_entry(band, a, b);
        let factor = BandLdlt::factor(ni, |i, d| band[gdof(i)][d])?;
        // Interior dofs coupled to the border: the first and last 6.
        let mut kib = Vec::new();
        for a in (0..6.min(ni)).chain(ni.saturating_sub(6).max(6)..ni) {
            let row: BorderRow = std::array::from_fn(|b| entry(gdof(a), bdof(b)));
            kib.push((a, row));
        }
        let mut w = vec![[0.0; 8]; ni];
        for (a, row) in &kib {
            w[*a] = *row;
        }
        factor.solve_columns_in_place(&mut w);
        let nc = constraints.len();
        let mut s = DMatrix::<f64>::zeros(8 + nc, 8 + nc);
        for b in 0..8 {
            for c in 0..8 {
                let mut v = entry(bdof(b), bdof(c));
                for (a, row) in &kib {
                    v -= row[b] * w[*a][c];
                }
                s[(b, c)] = v;
            }
        }
        for (r, row) in constraints.iter().enumerate() {
            for b in 0..8 {
                s[(8 + r, b)] = row[b];
                s[(b, 8 + r)] = row[b];
            }
        }
        // Equilibrate before inverting (unit diagonal on the border, unit-size constraint rows).
        let mut d = vec![1.0; 8 + nc];
        for (b, db) in d.iter_mut().enumerate().take(8) {
            *db = 1.0 / s[(b, b)].abs().sqrt();
        }
        for r in 0..nc {
            let big = (0..8)
                .map(|b| (s[(8 + r, b)] * d[b]).abs())
                .fold(0.0, f64::max);
            d[8 + r] = 1.0 / big;
        }
        let scaled = DMatrix::from_fn(8 + nc, 8 + nc, |i, j| d[i] * s[(i, j)] * d[j]);
        let inv = scaled.try_inverse().ok_or(FemError::Singular {
            what: "constraint Schur complement",
        })?;
        let s_inv = DMatrix::from_fn(8 + nc, 8 + nc, |i, j| d[i] * inv[(i, j)] * d[j]);
        if s_inv.iter().any(|v| !v.is_finite()) {
            return Err(FemError::Singular {
                what: "constraint Schur complement",
            });
        }
        let s_inv_rows: Vec<BorderRow> = (0..8 + nc)
            .map(|i| std::array::from_fn(|j| s_inv[(i, j)]))
            .collect();
        let selected = selected_inverse.then(|| Selected {
            z: factor.selected_inverse(),
            ws: w
                .iter()
                .map(|wa| {
                    let mut r = [0.0; 8];
                    for (wk, sk) in wa.iter().zip(&s_inv_rows[..8]) {
                        r.iter_mut().zip(sk).for_each(|(a, b)| *a += wk * b);
                    }
                    r
                })
                .collect(),
        });
        Ok(Self {
            m,
            border_first,
            n_constraints: nc,
            factor,
            kib,
            w,
            s_inv,
            s_inv_rows,
            selected,
        })
    }

    /// Number of dof blocks.
    pub fn n_blocks(&self) -> usize {
        self.m
    }

    fn slot(&self, dof: usize) -> Slot {
        let blk = dof / 2;
        let r = (blk + self.m - self.border_first) % self.m;
        if r < 4 {
            Slot::Border(2 * r + dof % 2)
        } else {
            Slot::Interior(2 * (r - 4) + dof % 2)
        }
    }

    /// Solves `M [x; λ] = [b; 0]`: the displacement x (2m) and the multipliers λ of the
    /// constraints (the constraint force on the structure is `−Cᵀλ`).
    pub fn solve(&self, b: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let ni = self.factor.dim();
        let mut y = vec![0.0; ni];
        let mut bb = [0.0; 8];
        for (dof, &v) in b.iter().enumerate() {
            match self.slot(dof) {
                Slot::Border(i) => bb[i] = v,
                Slot::Interior(a) => y[a] = v,
            }
        }
        self.factor.solve_in_place(&mut y);
        let nc = self.n_constraints;
        let mut rhs = nalgebra::DVector::<f64>::zeros(8 + nc);
        for (i, v) in bb.iter().enumerate() {
            rhs[i] = *v;
        }
        for (a, row) in &self.kib {
            for i in 0..8 {
                rhs[i] -= row[i] * y[*a];
            }
        }
        let sol = &self.s_inv * rhs;
        let mut x = vec![0.0; 2 * self.m];
        for (dof, xv) in x.iter_mut().enumerate() {
            *xv = match self.slot(dof) {
                Slot::Border(i) => sol[i],
                Slot::Interior(a) => y[a] - (0..8).map(|i| self.w[a][i] * sol[i]).sum::<f64>(),
            };
        }
        (x, (0..nc).map(|r| sol[8 + r]).collect())
    }

    /// The 8 × 8 block of G (the displacement part of M⁻¹) on the dof blocks
    /// `first .. first + 3`, and the multiplier rows (nc × 8) there, in O(1).
    ///
    /// # Panics
    /// If the system was built without the selected inverse.
    pub fn window(&self, first: usize) -> (nalgebra::SMatrix<f64, 8, 8>, DMatrix<f64>) {
        let (slots, g) = self.window_g(first);
        let nc = self.n_constraints;
        let mut lam = DMatrix::<f64>::zeros(nc, 8);
        for r in 0..nc {
            let row = self.multiplier_row(&slots, r);
            for (i, v) in row.iter().enumerate() {
                lam[(r, i)] = *v;
            }
        }
        (g, lam)
    }

    /// [`ConstrainedSystem::window`] with only multiplier row `r` (no allocation; the sweep).
    ///
    /// # Panics
    /// If the system was built without the selected inverse, or `r` is not a constraint.
    pub(crate) fn window_row(
        &self,
        first: usize,
        r: usize,
    ) -> (nalgebra::SMatrix<f64, 8, 8>, nalgebra::SMatrix<f64, 1, 8>) {
        assert!(r < self.n_constraints, "no constraint row {r}");
        let (slots, g) = self.window_g(first);
        let row = self.multiplier_row(&slots, r);
        (g, nalgebra::SMatrix::<f64, 1, 8>::from_fn(|_, j| row[j]))
    }

    /// Multiplier row `r` of M⁻¹ on the window's dofs.
    fn multiplier_row(&self, slots: &[Slot; 8], r: usize) -> [f64; 8] {
        let sr = &self.s_inv_rows[8 + r];
        slots.map(|slot| match slot {
            Slot::Border(p) => sr[p],
            Slot::Interior(a) => -(0..8).map(|q| sr[q] * self.w[a][q]).sum::<f64>(),
        })
    }

    /// The slots of the window's dofs and the 8 × 8 block of G there.
    fn window_g(&self, first: usize) -> ([Slot; 8], nalgebra::SMatrix<f64, 8, 8>) {
        let sel = self
            .selected
            .as_ref()
            .expect("ConstrainedSystem built without selected inverse");
        let z = &sel.z;
        // Same slots as `self.slot` on the window's dofs, with one modulo.
        let r0 = (first + self.m - self.border_first % self.m) % self.m;
        let slots: [Slot; 8] = std::array::from_fn(|i| {
            let r = r0 + i / 2;
            let r = if r >= self.m { r - self.m } else { r };
            if r < 4 {
                Slot::Border(2 * r + i % 2)
            } else {
                Slot::Interior(2 * (r - 4) + i % 2)
            }
        });
        let sbb = |i: usize, j: usize| self.s_inv_rows[i][j];
        // W S_BB rows for the interior dofs of the window.
        const ZERO: BorderRow = [0.0; 8];
        let ws: [&BorderRow; 8] = std::array::from_fn(|i| match slots[i] {
            Slot::Interior(a) => &sel.ws[a],
            Slot::Border(_) => &ZERO,
        });
        let mut g = nalgebra::SMatrix::<f64, 8, 8>::zeros();
        for i in 0..8 {
            for j in i..8 {
                let v = match (slots[i], slots[j]) {
                    (Slot::Border(p), Slot::Border(q)) => sbb(p, q),
                    (Slot::Interior(_), Slot::Border(q)) => -ws[i][q],
                    (Slot::Border(p), Slot::Interior(_)) => -ws[j][p],
                    (Slot::Interior(a), Slot::Interior(b)) => {
                        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
                        z[lo][hi - lo] + (0..8).map(|q| ws[i][q] * self.w[b][q]).sum::<f64>()
                    }
                };
                g[(i, j)] = v;
                g[(j, i)] = v;
            }
        }
        (slots, g)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_ldlt_solves_and_inverts_a_random_spd_band() {
        let n = 40;
        // A = diagonally dominant symmetric band with deterministic pseudo-random entries.
        let val = |i: usize, j: usize| {
            let (a, b) = if i >= j { (i, j) } else { (j, i) };
            if a == b {
                20.0 + (a % 5) as f64
            } else {
                ((a * 31 + b * 17) % 11) as f64 / 11.0 - 0.5
            }
        };
        let f = BandLdlt::factor(n, |i, d| val(i, i - d)).unwrap();
        let dense = nalgebra::DMatrix::from_fn(n, n, |i, j| {
            if i.abs_diff(j) <= SCALAR_BANDWIDTH {
                val(i, j)
            } else {
                0.0
            }
        });
        let inv = dense.clone().try_inverse().unwrap();
        let mut x: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let b = nalgebra::DVector::from_vec(x.clone());
        f.solve_in_place(&mut x);
        let want = &inv * b;
        for i in 0..n {
            assert!((x[i] - want[i]).abs() < 1e-14);
        }
        let z = f.selected_inverse();
        for i in 0..n {
            for d in 0..=SCALAR_BANDWIDTH.min(n - 1 - i) {
                assert!((z[i][d] - inv[(i, i + d)]).abs() < 1e-15, "{i} {d}");
            }
        }
    }
}
