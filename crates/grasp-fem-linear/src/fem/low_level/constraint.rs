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
//!
//! The fixed-finger sweep factorises only once: `SharedSystem` holds one support's
//! factorisation and gives any other support's windows through the rigid motions
//! (`MovedSupport`).

use nalgebra::DMatrix;
use rayon::prelude::*;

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
    /// `lt[i][d] = L(i + d, i)` for `d = 1..=7` (`[0]` unused, zero past the last row): the
    /// columns of L, contiguous for the backward substitution of the padded solve (gathered
    /// from seven rows of `l`, those loads were a third of a still finger's solve).
    lt: Vec<[f64; SCALAR_BANDWIDTH + 1]>,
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
        let lt = (0..n)
            .map(|i| std::array::from_fn(|dd| if dd == 0 { 0.0 } else { l[i + BW + dd][dd] }))
            .collect();
        Ok(Self { l, lt, d, inv_d })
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

    /// Solves A X = B in place for the C columns of `x` at once (the same operations, column by
    /// column, as [`BandLdlt::solve_in_place`], in one pass over the factor). Rows of B before
    /// `start` must be zero: forward substitution leaves them zero, so it starts there.
    fn solve_columns_in_place<const C: usize>(&self, x: &mut [[f64; C]], start: usize) {
        let n = self.d.len();
        let bw = SCALAR_BANDWIDTH;
        for i in start..n {
            let lo = i.saturating_sub(bw);
            let mut v = [-0.0; C];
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
            let mut v = [-0.0; C];
            let hi = (i + bw + 1).min(n);
            for (k, xk) in (i + 1..hi).zip(&x[i + 1..hi]) {
                let lki = self.l[k + bw][k - i];
                v.iter_mut().zip(xk).for_each(|(a, b)| *a += lki * b);
            }
            x[i].iter_mut().zip(&v).for_each(|(a, b)| *a -= b);
        }
    }

    /// As [`BandLdlt::solve_columns_in_place`] for a right-hand side that is zero but on the
    /// rows of `loads` (sorted by row, each row once), into a vector padded with
    /// `SCALAR_BANDWIDTH` rows before and after (row i at `xp[i + 7]`): every row's loop then
    /// has the same constant length (unrolled, one bounds check per row), with the virtual
    /// rows of L, zero, standing in for the entries before the first row and past the last.
    ///
    /// `xp` may hold anything on entry: the padding and the seven rows before the first load
    /// are zeroed, and every other row is written before it is read (the rows before the first
    /// load, zero after the forward pass, are subtracted from zero). The operations are those
    /// of the same solve on a zeroed vector with the loads added, so the result is too.
    ///
    /// Each row's sum takes the oldest rows first and the row just solved last, so a row
    /// waits for the one before it through one multiply-add, not a chain of seven: the solve
    /// is bound by that latency (summed newest first, a FEM atlas took 1.2x the CPU time).
    ///
    /// # Panics
    /// If `xp` is not `dim() + 14` rows long or a load's row is out of range.
    fn solve_padded_loads<const C: usize>(&self, xp: &mut [[f64; C]], loads: &[(usize, [f64; C])]) {
        const BW: usize = SCALAR_BANDWIDTH;
        let n = self.d.len();
        assert_eq!(xp.len(), n + 2 * BW, "padded solve: wrong length");
        debug_assert!(
            loads.windows(2).all(|w| w[0].0 < w[1].0),
            "loads not sorted"
        );
        let start = loads.first().map_or(n, |l| l.0);
        xp[..BW].fill([0.0; C]);
        xp[start..start + BW].fill([0.0; C]);
        xp[n + BW..].fill([0.0; C]);
        let mut pending = loads.iter().peekable();
        for i in start..n {
            let b = match pending.peek() {
                Some(&&(row, load)) if row == i => {
                    pending.next();
                    // As added to a zero entry.
                    load.map(|l| 0.0 + l)
                }
                _ => [0.0; C],
            };
            let row = &self.l[i + BW];
            let win: &mut [[f64; C]; BW + 1] =
                (&mut xp[i..=i + BW]).try_into().expect("eight rows");
            let mut v = [0.0; C];
            for k in 0..BW {
                // d = 7 − k: the row k places before, win[k].
                let w = row[BW - k];
                for (a, x) in v.iter_mut().zip(&win[k]) {
                    *a += w * x;
                }
            }
            for ((x, a), bi) in win[BW].iter_mut().zip(&v).zip(b) {
                *x = bi - a;
            }
        }
        for (xi, r) in xp[BW + start..BW + n].iter_mut().zip(&self.inv_d[start..]) {
            xi.iter_mut().for_each(|a| *a *= r);
        }
        // Rows from `start` on subtract from the forward pass's values, those before it from
        // zero (what 0 · 1/d would have left there).
        let back = |xp: &mut [[f64; C]], i: usize, solved: bool| {
            let win: &mut [[f64; C]; BW + 1] = (&mut xp[i + BW..=i + 2 * BW])
                .try_into()
                .expect("eight rows");
            // L(i + d, i) for d = 1..=7: column i of L.
            let col = &self.lt[i];
            let mut v = [0.0; C];
            for k in 0..BW {
                let d = BW - k;
                let ld = col[d];
                for (a, x) in v.iter_mut().zip(&win[d]) {
                    *a += ld * x;
                }
            }
            for (x, a) in win[0].iter_mut().zip(&v) {
                *x = if solved { *x } else { 0.0 } - a;
            }
        };
        for i in (start..n).rev() {
            back(xp, i, true);
        }
        for i in (0..start).rev() {
            back(xp, i, false);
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
        factor.solve_columns_in_place(&mut w, 0);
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

    /// Multiplier row `r` of M⁻¹ on the window's dofs.
    fn multiplier_row(&self, slots: &[Slot; 8], r: usize) -> [f64; 8] {
        let sr = &self.s_inv_rows[8 + r];
        slots.map(|slot| match slot {
            Slot::Border(p) => sr[p],
            Slot::Interior(a) => -(0..8).map(|q| sr[q] * self.w[a][q]).sum::<f64>(),
        })
    }

    /// Global dof of border slot `b` for supports on blocks `first .. first + 3`.
    fn local_dof(&self, first: usize, b: usize) -> usize {
        2 * ((first + b / 2) % self.m) + b % 2
    }

    /// The parts of `G [loads]` for the C load columns `loads[b]` on the dofs of blocks
    /// `first .. first + 3` (slot `b` as in [`BorderRow`]), in one banded solve: the interior
    /// solve `y = A⁻¹ (loads_I)` (padded: row a at `y[a + 7]`) and the border displacement
    /// `x_B`. The displacement at a dof
    /// is then `x_B` on the border and `y − W x_B` inside ([`ConstrainedSystem::displacement_at`]).
    /// Only the displacement is formed (the multipliers are not needed by the callers).
    fn solve_local_load_parts<const C: usize>(
        &self,
        first: usize,
        loads: &[[f64; C]; 8],
        mut y: Vec<[f64; C]>,
    ) -> (Vec<[f64; C]>, [[f64; C]; 8]) {
        const BW: usize = SCALAR_BANDWIDTH;
        let ni = self.factor.dim();
        // Padded: interior row a at y[a + BW] (see `BandLdlt::solve_padded_loads`). The
        // caller's buffer is used as it is: the solve writes every row before reading it.
        if y.len() != ni + 2 * BW {
            y.clear();
            y.resize(ni + 2 * BW, [0.0; C]);
        }
        let mut bb = [[0.0; C]; 8];
        let mut interior = [(0, [0.0; C]); 8];
        let mut count = 0;
        for (i, load) in loads.iter().enumerate() {
            let target = match self.slot(self.local_dof(first, i)) {
                Slot::Border(b) => &mut bb[b],
                Slot::Interior(a) => match interior[..count].iter().position(|l| l.0 == a) {
                    Some(k) => &mut interior[k].1,
                    None => {
                        interior[count] = (a, [0.0; C]);
                        count += 1;
                        &mut interior[count - 1].1
                    }
                },
            };
            target.iter_mut().zip(load).for_each(|(t, l)| *t += l);
        }
        let interior = &mut interior[..count];
        interior.sort_unstable_by_key(|l| l.0);
        self.factor.solve_padded_loads(&mut y, interior);
        for (a, row) in &self.kib {
            for (rb, kb) in bb.iter_mut().zip(row) {
                rb.iter_mut()
                    .zip(&y[*a + BW])
                    .for_each(|(r, ya)| *r -= kb * ya);
            }
        }
        // Border displacement: the first 8 rows of S⁻¹ against [rhs_B; 0].
        let xb: [[f64; C]; 8] = std::array::from_fn(|i| {
            let mut v = [0.0; C];
            for (sib, rb) in self.s_inv_rows[i].iter().zip(&bb) {
                v.iter_mut().zip(rb).for_each(|(a, r)| *a += sib * r);
            }
            v
        });
        (y, xb)
    }

    /// The displacement at global dof `dof` from the parts of
    /// [`ConstrainedSystem::solve_local_load_parts`].
    fn displacement_at<const C: usize>(
        &self,
        y: &[[f64; C]],
        xb: &[[f64; C]; 8],
        dof: usize,
    ) -> [f64; C] {
        match self.slot(dof) {
            Slot::Border(i) => xb[i],
            Slot::Interior(a) => {
                let mut v = y[a + SCALAR_BANDWIDTH];
                for (wq, xq) in self.w[a].iter().zip(xb) {
                    v.iter_mut().zip(xq).for_each(|(t, x)| *t -= wq * x);
                }
                v
            }
        }
    }

    /// The displacement part of `M⁻¹ [0; e_r]` for the three constraints, per global dof: the
    /// rigid motions R with `C R = I` (K R = 0, so a support's reactions follow from R by
    /// statics). `None` unless there are exactly three constraints.
    fn rigid_motions(&self) -> Option<Vec<[f64; 3]>> {
        if self.n_constraints != 3 {
            return None;
        }
        let col = |i: usize, r: usize| self.s_inv[(i, 8 + r)];
        Some(
            (0..2 * self.m)
                .map(|dof| match self.slot(dof) {
                    Slot::Border(i) => std::array::from_fn(|r| col(i, r)),
                    Slot::Interior(a) => std::array::from_fn(|r| {
                        -(0..8).map(|q| self.w[a][q] * col(q, r)).sum::<f64>()
                    }),
                })
                .collect(),
        )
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

/// K's bordered system at one reference support, factorised once, from which the system of any
/// other support (three constraint rows on any four consecutive blocks) follows without a new
/// factorisation (`docs/mechanics.md` §2.2).
///
/// The reference inverse is `M₀⁻¹ = [[G₀, R], [Rᵀ, Λ₀]]` (R: the displacements of the three
/// unit support motions, `C₀ R = I`). K's null space holds the two translations exactly but
/// not the rotation (a rigid rotation of the curve is not a cubic spline in the mesh's
/// parameter), so R is not a null space of K and `Λ₀ ≠ 0`. For a support C, with
/// `Z = G₀ Cᵀ` (three columns, one banded solve), the solution of `M [x; λ] = [b; 0]` is
/// `x = G₀ b − Z λ + R g`, where `[λ; g]` solves the 6 × 6 system
/// `[[(C R)ᵀ, −Λ₀], [C Z, −C R]] [λ; g] = [Rᵀ b; Zᵀ b]`, exactly, with no assumption on K's
/// null space. A window of G at p then needs the window of G₀ there (precomputed once per
/// block), and R and Z there.
///
/// Conditioning: each G entry is formed as G₀ minus terms of G₀'s size, so its absolute
/// rounding is that of G₀ (unit roundoff times the stiffness's condition, as for a direct
/// factorisation), not relative to G. Next to the support G is small (a cantilever of length
/// d: G ≈ d³/3 in L³/EI), so there the relative error grows by at most G₀ / G ≈ (L/d)³, which
/// at one element (d = L/N) is the N³ of the engine's stated rounding estimate.
#[derive(Debug, Clone)]
pub(crate) struct SharedSystem {
    reference: ConstrainedSystem,
    /// The 8 × 8 window of G₀ on blocks `first .. first + 3`, for every `first`.
    windows: Vec<nalgebra::SMatrix<f64, 8, 8>>,
    /// R per global dof.
    rigid: Vec<[f64; 3]>,
    /// Λ₀, the reactions of the three unit support motions (symmetrised).
    lam0: nalgebra::Matrix3<f64>,
}

impl SharedSystem {
    /// Factorises K (`band`: its [`PeriodicBandMatrix::lower_band`]) with the reference
    /// constraint rows `rows` on blocks `first .. first + 3`.
    ///
    /// # Errors
    /// [`FemError::Singular`] when the reference system is singular.
    pub(crate) fn new(
        band: &[[f64; 8]],
        first: usize,
        rows: &[BorderRow; 3],
    ) -> Result<Self, FemError> {
        let reference = ConstrainedSystem::from_lower_band(band, first, rows, true)?;
        let rigid = reference.rigid_motions().ok_or(FemError::Singular {
            what: "reference support",
        })?;
        // Independent per block, so in parallel (each window is computed as before).
        let windows = (0..reference.m)
            .into_par_iter()
            .map(|f| reference.window_g(f).1)
            .collect();
        let nc = 3;
        let mut lam0 = nalgebra::Matrix3::from_fn(|r, k| {
            0.5 * (reference.s_inv[(8 + r, 8 + k)] + reference.s_inv[(8 + k, 8 + r)])
        });
        let mut rigid = rigid;
        // One step of iterative refinement of [R; Λ₀] = M₀⁻¹ [0; I] with the residual
        // [−K R − C₀ᵀ Λ₀; I − C₀ R] summed in double-double (exact products by fma): R and Λ₀
        // enter every support's system, and the working-precision solve leaves them off by
        // K's condition times ε (measured: the drop's worst root 1.22e-6 -> 6.9e-7 L at N = 1000).
        // Once per engine, three band solves.
        let n = 2 * reference.m;
        let m = reference.m;
        let two_sum = |a: f64, b: f64| {
            let s = a + b;
            let bb = s - a;
            (s, (a - (s - bb)) + (b - bb))
        };
        let mut dx = vec![[0.0; 3]; n];
        let mut dl = nalgebra::Matrix3::zeros();
        for col in 0..nc {
            // r1 = −K R − C₀ᵀ Λ₀ (column col), r2 = e_col − C₀ R.
            let mut acc = vec![(0.0f64, 0.0f64); n];
            let mut add = |i: usize, a: f64, b: f64| {
                let p = a * b;
                let e = a.mul_add(b, -p);
                let (s1, e1) = two_sum(acc[i].0, -p);
                acc[i] = (s1, acc[i].1 + e1 - e);
            };
            for (i, band_i) in band.iter().enumerate() {
                for (d, &kij) in band_i.iter().enumerate() {
                    let j = (i + n - d) % n;
                    if kij == 0.0 {
                        continue;
                    }
                    add(i, kij, rigid[j][col]);
                    if d != 0 {
                        add(j, kij, rigid[i][col]);
                    }
                }
            }
            let mut r2 = [0.0; 3];
            for (r, row) in rows.iter().enumerate() {
                let mut a2 = (if r == col { 1.0 } else { 0.0 }, 0.0);
                for (b, &cb) in row.iter().enumerate() {
                    let dof = 2 * ((first + b / 2) % m) + b % 2;
                    let p = cb * rigid[dof][col];
                    let e = cb.mul_add(rigid[dof][col], -p);
                    let (s1, e1) = two_sum(a2.0, -p);
                    a2 = (s1, a2.1 + e1 - e);
                    // −C₀ᵀ Λ₀ on the structure rows.
                    let q = cb * lam0[(r, col)];
                    let eq = cb.mul_add(lam0[(r, col)], -q);
                    let (s2, e2) = two_sum(acc[dof].0, -q);
                    acc[dof] = (s2, acc[dof].1 + e2 - eq);
                }
                r2[r] = a2.0 + a2.1;
            }
            let r1: Vec<f64> = acc.iter().map(|(a, b)| a + b).collect();
            let (x, l) = reference.solve(&r1);
            for i in 0..n {
                dx[i][col] = x[i] + (0..3).map(|k| rigid[i][k] * r2[k]).sum::<f64>();
            }
            for r in 0..3 {
                dl[(r, col)] = l[r] + (0..3).map(|k| lam0[(r, k)] * r2[k]).sum::<f64>();
            }
        }
        for (ri, di) in rigid.iter_mut().zip(&dx) {
            ri.iter_mut().zip(di).for_each(|(a, b)| *a += b);
        }
        lam0 += (dl + dl.transpose()) * 0.5;
        Ok(Self {
            reference,
            windows,
            rigid,
            lam0,
        })
    }

    /// The system with the support rows `rows` on blocks `first .. first + 3`, in O(N).
    ///
    /// # Errors
    /// [`FemError::Singular`] when the rows do not hold the rigid motions (C R singular).
    pub(crate) fn support(
        &self,
        first: usize,
        rows: &[BorderRow; 3],
    ) -> Result<MovedSupport<'_>, FemError> {
        let sys = &self.reference;
        let loads: [[f64; 3]; 8] = std::array::from_fn(|b| std::array::from_fn(|r| rows[r][b]));
        // Z = G₀ Cᵀ, kept as the interior solve and the border displacement (Z at a dof is
        // formed only where it is read).
        let buffer = SUPPORT_BUFFER.with(|b| std::mem::take(&mut *b.borrow_mut()));
        let (y_int, xb) = sys.solve_local_load_parts(first, &loads, buffer);
        let z_border: [[f64; 3]; 8] =
            std::array::from_fn(|b| sys.displacement_at(&y_int, &xb, sys.local_dof(first, b)));
        let on_border = |v: &dyn Fn(usize) -> [f64; 3]| {
            nalgebra::Matrix3::from_fn(|r, k| (0..8).map(|b| rows[r][b] * v(b)[k]).sum::<f64>())
        };
        let hc = on_border(&|b| self.rigid[sys.local_dof(first, b)]);
        let y = on_border(&|b| z_border[b]);
        let singular = FemError::Singular {
            what: "support rows against the rigid motions",
        };
        // The reference multipliers of M₀⁻¹ [0; I] (zero only if R were an exact null space).
        let lam0 = self.lam0;
        let yc = (y + y.transpose()) * 0.5;
        // [λ; g] = A⁻¹ [Rᵀ b; Zᵀ b] with A = [[(C R)ᵀ, −Λ₀], [C Z, −C R]] (docs/mechanics.md §2.2).
        let mut a = nalgebra::Matrix6::<f64>::zeros();
        a.fixed_view_mut::<3, 3>(0, 0).copy_from(&hc.transpose());
        a.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-lam0));
        a.fixed_view_mut::<3, 3>(3, 0).copy_from(&yc);
        a.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-hc));
        // Equilibrate rows and columns (C Z has G₀'s scale, the rest C R's and Λ₀'s).
        let col_scale: [f64; 6] = std::array::from_fn(|k| {
            let big = (0..6).map(|i| a[(i, k)].abs()).fold(0.0, f64::max);
            if big > 0.0 { 1.0 / big } else { 1.0 }
        });
        let scaled = nalgebra::Matrix6::from_fn(|i, k| a[(i, k)] * col_scale[k]);
        let row_scale: [f64; 6] = std::array::from_fn(|i| {
            let big = (0..6).map(|k| scaled[(i, k)].abs()).fold(0.0, f64::max);
            if big > 0.0 { 1.0 / big } else { 1.0 }
        });
        let scaled = nalgebra::Matrix6::from_fn(|i, k| scaled[(i, k)] * row_scale[i]);
        let inv = scaled.try_inverse().ok_or(singular.clone())?;
        let b = nalgebra::Matrix6::from_fn(|i, k| col_scale[i] * inv[(i, k)] * row_scale[k]);
        if b.iter().chain(y.iter()).any(|v| !v.is_finite()) {
            return Err(singular);
        }
        // With w = [Z; R] per dof: G = G₀ + W S Wᵀ, S = [[−B₁₂, −B₁₁], [B₂₂, B₂₁]] (symmetric
        // in exact arithmetic; symmetrised), and the multiplier rows are B₁₁ Rᵀ + B₁₂ Zᵀ.
        let s_raw = nalgebra::Matrix6::from_fn(|i, k| {
            let (bi, bk) = (i % 3, k % 3);
            match (i < 3, k < 3) {
                (true, true) => -b[(bi, 3 + bk)],
                (true, false) => -b[(bi, bk)],
                (false, true) => b[(3 + bi, 3 + bk)],
                (false, false) => b[(3 + bi, bk)],
            }
        });
        let s: [[f64; 6]; 6] =
            std::array::from_fn(|i| std::array::from_fn(|k| 0.5 * (s_raw[(i, k)] + s_raw[(k, i)])));
        Ok(MovedSupport {
            shared: self,
            y: y_int,
            xb,
            s,
        })
    }
}

/// What the fixed finger needs at one node p of the uniform mesh, for any support: the three
/// functionals there (p's value rows along x and y and its rotation row, columns of
/// `E = [n_x, n_y, c]` over the 8 dofs of p's window) and their forms with the shared
/// factorisation's parts, prepared once per engine ([`SharedSystem::node_form`]).
#[derive(Debug, Clone)]
pub(crate) struct NodeForm {
    /// `E` by window dof (row i: `[n_x, n_y, c]` at dof `2 first + i`).
    e: [[f64; 3]; 8],
    /// Where each window dof's interior solve sits in a [`MovedSupport`]'s padded `y`
    /// (`usize::MAX` on the reference border).
    interior: [usize; 8],
    /// `Eᵀ G₀ E`.
    q0: [[f64; 3]; 3],
    /// `Σ_i R_i ⊗ E_i` (`[k][c]`: rigid motion k against functional c).
    rigid: [[f64; 3]; 3],
    /// `Σ_i M_i ⊗ E_i` (`[b][c]`), where a dof's displacement under border-slot loads is
    /// `y_i + Σ_b M_ib x_B,b` (`M_i = −W_i` inside, the unit vector on the reference border).
    border: [[f64; 3]; 8],
}

impl SharedSystem {
    /// The forms of node functionals `e` (rows by dof of the window on blocks
    /// `first .. first + 3`; columns n_x, n_y, c) with G₀, R and W.
    pub(crate) fn node_form(&self, first: usize, e: [[f64; 3]; 8]) -> NodeForm {
        let sys = &self.reference;
        let m = sys.m;
        let first = first % m;
        let g0 = &self.windows[first];
        let dofs: [usize; 8] = std::array::from_fn(|i| sys.local_dof(first, i));
        let q0 = std::array::from_fn(|c| {
            std::array::from_fn(|d| {
                let mut v = 0.0;
                for i in 0..8 {
                    for j in 0..8 {
                        v += e[i][c] * g0[(i, j)] * e[j][d];
                    }
                }
                v
            })
        });
        let rigid = std::array::from_fn(|k| {
            std::array::from_fn(|c| (0..8).map(|i| self.rigid[dofs[i]][k] * e[i][c]).sum())
        });
        let mut border = [[0.0; 3]; 8];
        let mut interior = [usize::MAX; 8];
        for (i, &dof) in dofs.iter().enumerate() {
            match sys.slot(dof) {
                Slot::Border(b) => {
                    for c in 0..3 {
                        border[b][c] += e[i][c];
                    }
                }
                Slot::Interior(a) => {
                    interior[i] = a + SCALAR_BANDWIDTH;
                    for (bb, wb) in border.iter_mut().zip(&sys.w[a]) {
                        for c in 0..3 {
                            bb[c] -= wb * e[i][c];
                        }
                    }
                }
            }
        }
        NodeForm {
            e,
            interior,
            q0,
            rigid,
            border,
        }
    }
}

/// The bordered system of one support, read through a [`SharedSystem`]: windows of its
/// inverse in O(1) (the same answers as [`ConstrainedSystem::window`] up to rounding).
#[derive(Debug, Clone)]
pub(crate) struct MovedSupport<'a> {
    shared: &'a SharedSystem,
    /// `Z = G₀ Cᵀ` as the reference's interior solve and border displacement (see
    /// [`ConstrainedSystem::solve_local_load_parts`]).
    y: Vec<[f64; 3]>,
    xb: [[f64; 3]; 8],
    /// S of `G = G₀ + W S Wᵀ` (`docs/mechanics.md` §2.2), symmetrised.
    s: [[f64; 6]; 6],
}

thread_local! {
    /// The thread's solve vector for [`SharedSystem::support`], handed back by the
    /// [`MovedSupport`] that held it: one still finger after another, no allocation and no
    /// zeroing of the whole vector.
    static SUPPORT_BUFFER: std::cell::RefCell<Vec<[f64; 3]>> =
        const { std::cell::RefCell::new(Vec::new()) };
}

impl Drop for MovedSupport<'_> {
    fn drop(&mut self) {
        let y = std::mem::take(&mut self.y);
        // `try_with`: nothing to keep once the thread's locals are being destroyed.
        let _ = SUPPORT_BUFFER.try_with(|b| {
            if let Ok(mut b) = b.try_borrow_mut()
                && b.capacity() < y.capacity()
            {
                *b = y;
            }
        });
    }
}

impl MovedSupport<'_> {
    /// `w = [Z; R]` at global dof `dof`.
    fn dof_w(&self, dof: usize) -> [f64; 6] {
        let z = self
            .shared
            .reference
            .displacement_at(&self.y, &self.xb, dof);
        let r = self.shared.rigid[dof];
        [z[0], z[1], z[2], r[0], r[1], r[2]]
    }

    /// The 8 × 8 block of G on blocks `first .. first + 3` and the multiplier rows there
    /// (`U = R H`, column r for constraint r).
    fn window_parts(&self, first: usize) -> (nalgebra::SMatrix<f64, 8, 8>, [[f64; 3]; 8]) {
        let m = self.shared.reference.m;
        let first = first % m;
        let g0 = &self.shared.windows[first];
        let w: [[f64; 6]; 8] =
            std::array::from_fn(|i| self.dof_w(self.shared.reference.local_dof(first, i)));
        let t: [[f64; 6]; 8] = std::array::from_fn(|i| {
            std::array::from_fn(|r| (0..6).map(|k| self.s[r][k] * w[i][k]).sum::<f64>())
        });
        // G = G₀ + W S Wᵀ.
        let mut g = *g0;
        for i in 0..8 {
            for j in i..8 {
                let c = (0..6).map(|k| w[i][k] * t[j][k]).sum::<f64>();
                let val = g0[(i, j)] + c;
                g[(i, j)] = val;
                g[(j, i)] = val;
            }
        }
        // The multiplier rows B₁₁ Rᵀ + B₁₂ Zᵀ are the first half of −t (S's first block row).
        (g, t.map(|r| [-r[0], -r[1], -r[2]]))
    }

    /// As [`ConstrainedSystem::window`].
    pub(crate) fn window(&self, first: usize) -> (nalgebra::SMatrix<f64, 8, 8>, DMatrix<f64>) {
        let (g, u) = self.window_parts(first);
        (g, DMatrix::from_fn(3, 8, |r, j| u[j][r]))
    }

    /// As [`MovedSupport::window`] with only multiplier row `r` (no allocation).
    ///
    /// # Panics
    /// If `r` is not one of the three constraints.
    #[cfg(test)]
    pub(crate) fn window_row(
        &self,
        first: usize,
        r: usize,
    ) -> (nalgebra::SMatrix<f64, 8, 8>, nalgebra::SMatrix<f64, 1, 8>) {
        assert!(r < 3, "no constraint row {r}");
        let (g, u) = self.window_parts(first);
        (g, nalgebra::SMatrix::<f64, 1, 8>::from_fn(|_, j| u[j][r]))
    }

    /// At a node: `Eᵀ G E` (3 × 3, symmetric) and `E` against the multiplier row of q's
    /// rotation constraint, in O(1) without forming the window of G.
    ///
    /// With `P = Wᵀ E = [Σ Z_i ⊗ E_i; Σ R_i ⊗ E_i]` (6 × 3), `Eᵀ G E = Eᵀ G₀ E + Pᵀ S P`, and
    /// the multiplier row is `−(S w_j)₂` per dof, so its products with E are `−(S P)₂`.
    pub(crate) fn node_forms(&self, form: &NodeForm) -> ([[f64; 3]; 3], [f64; 3]) {
        let mut p = [[0.0; 3]; 6];
        // Σ_i y_i ⊗ E_i over the window's interior dofs, then the border part through M.
        for (&a, e) in form.interior.iter().zip(&form.e) {
            if a != usize::MAX {
                let y = &self.y[a];
                for k in 0..3 {
                    for c in 0..3 {
                        p[k][c] += y[k] * e[c];
                    }
                }
            }
        }
        for (xb, bv) in self.xb.iter().zip(&form.border) {
            for k in 0..3 {
                for c in 0..3 {
                    p[k][c] += xb[k] * bv[c];
                }
            }
        }
        p[3..].copy_from_slice(&form.rigid);
        let sp: [[f64; 3]; 6] = std::array::from_fn(|r| {
            std::array::from_fn(|c| (0..6).map(|k| self.s[r][k] * p[k][c]).sum::<f64>())
        });
        let mut q = form.q0;
        for c in 0..3 {
            for d in c..3 {
                let v = q[c][d] + (0..6).map(|r| p[r][c] * sp[r][d]).sum::<f64>();
                q[c][d] = v;
                q[d][c] = v;
            }
        }
        (q, [-sp[2][0], -sp[2][1], -sp[2][2]])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shared factorisation against each support's own factorisation, on a loop without
    /// symmetry and for supports at and between nodes, in both spaces: every window of G and
    /// of the multiplier rows agrees to the solve's rounding (unit roundoff times the condition
    /// estimate (EA L²/EI) N + N³, relative to the support's largest window entry).
    #[test]
    fn one_factorisation_answers_every_support_like_its_own() {
        use crate::fem::{FemEngine, SweepSpace};
        use crate::{ContactModel, Material};
        use grasp_geom::{Contour, CubicBSpline, Vec2};
        let pts: Vec<Vec2> = [
            [5.0, 0.0],
            [3.5, 3.0],
            [0.0, 2.2],
            [-3.5, 3.2],
            [-5.5, 0.0],
            [-3.5, -3.2],
            [0.0, -2.6],
            [3.5, -3.0],
        ]
        .iter()
        .map(|p| Vec2::new(p[0], p[1]) * 1e-3)
        .collect();
        let contour = Contour::new(CubicBSpline::interpolating(&pts).unwrap()).unwrap();
        let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
        // At N = 800 the reference multipliers matter: without them (treating R as K's null
        // space, which the discrete rotation is not) the windows are off by 1.8e9 ε, over tol.
        for n in [40, 800] {
            let l = contour.perimeter();
            let ratio = material.axial_stiffness() * l * l / material.bending_stiffness();
            let tol = f64::EPSILON * (ratio * n as f64 + (n as f64).powi(3));
            for space in [SweepSpace::Hermite, SweepSpace::Spline] {
                let fem = FemEngine::with_space(
                    contour.clone(),
                    material,
                    ContactModel::Clamped,
                    n,
                    space,
                )
                .unwrap();
                let band = fem.uniform_stiffness().lower_band();
                let m = band.len() / 2;
                let (f0, r0) = fem.uniform_q_rows(0.0);
                let shared = SharedSystem::new(&band, f0, &r0).unwrap();
                for s_q in [0.0, 0.137 * l, 0.5 * l, 0.83 * l] {
                    let u_q = fem.mesh().param_at_user_arc_length(s_q).unwrap();
                    let (first, rows) = fem.uniform_q_rows(u_q);
                    let own =
                        ConstrainedSystem::from_lower_band(&band, first, &rows, true).unwrap();
                    let moved = shared.support(first, &rows).unwrap();
                    let windows: Vec<_> =
                        (0..m).map(|f| (own.window(f), moved.window(f))).collect();
                    let scale = windows
                        .iter()
                        .map(|((g, _), _)| g.amax())
                        .fold(0.0, f64::max);
                    for (f, ((g, lam), (g2, lam2))) in windows.iter().enumerate() {
                        let dg = (g - g2).amax();
                        eprintln!(
                            "RATIO {:e} {:e}",
                            dg / (f64::EPSILON * scale),
                            tol / f64::EPSILON
                        );
                        assert!(dg <= tol * scale, "{space:?} s_q {s_q} block {f}: {dg:e}");
                        let dl = (lam - lam2).amax();
                        assert!(
                            dl <= tol * lam.amax().max(1.0),
                            "{space:?} block {f}: {dl:e}"
                        );
                        let (gr, lr) = moved.window_row(f, 2);
                        assert_eq!(&gr, g2);
                        assert!((0..8).all(|j| lr[(0, j)] == lam2[(2, j)]));
                        // The node forms Eᵀ G E and Eᵀ λ_rot (no window formed) against the
                        // support's own window, for functionals E of unit size.
                        let e: [[f64; 3]; 8] = std::array::from_fn(|i| {
                            std::array::from_fn(|c| (((i * 7 + c * 3 + f) % 11) as f64 - 5.0) / 5.0)
                        });
                        let (q, l) = moved.node_forms(&shared.node_form(f, e));
                        for c in 0..3 {
                            for d in 0..3 {
                                let want: f64 = (0..8)
                                    .map(|i| {
                                        (0..8).map(|j| e[i][c] * g[(i, j)] * e[j][d]).sum::<f64>()
                                    })
                                    .sum();
                                let err = (q[c][d] - want).abs();
                                assert!(
                                    err <= 64.0 * tol * scale,
                                    "{space:?} block {f}: Q {err:e}"
                                );
                            }
                            let want: f64 = (0..8).map(|j| e[j][c] * lam[(2, j)]).sum();
                            let err = (l[c] - want).abs();
                            assert!(
                                err <= 8.0 * tol * lam.amax().max(1.0),
                                "{space:?} block {f}: l {err:e}"
                            );
                        }
                    }
                }
            }
        }
    }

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
        // The padded solve of a few loaded rows, on a reused buffer full of garbage: every
        // row is written before it is read (no NaN survives), the result does not depend on
        // what the buffer held, and it is A⁻¹ b.
        const BW: usize = SCALAR_BANDWIDTH;
        for loads in [
            vec![(0, [1.0, -2.0])],
            vec![(3, [1.0, 0.5]), (4, [-1.0, 2.0]), (9, [0.25, 0.0])],
            vec![(17, [2.0, 1.0]), (36, [-3.0, 1.0])],
            vec![(n - 1, [1.0, 1.0])],
            vec![],
        ] {
            let mut nan = vec![[f64::NAN; 2]; n + 2 * BW];
            f.solve_padded_loads(&mut nan, &loads);
            let mut zero = vec![[0.0; 2]; n + 2 * BW];
            f.solve_padded_loads(&mut zero, &loads);
            for c in 0..2 {
                let mut b = nalgebra::DVector::zeros(n);
                for (row, v) in &loads {
                    b[*row] = v[c];
                }
                let want = &inv * b;
                for i in 0..n {
                    let got = nan[i + BW][c];
                    assert_eq!(got.to_bits(), zero[i + BW][c].to_bits(), "{loads:?} {i}");
                    assert!((got - want[i]).abs() < 1e-14, "{loads:?} {i} {c}");
                }
            }
        }
    }
}
