//! The KKT system of a Newton step, its layout (the symbolic pass, once per squeeze) and its
//! symmetric indefinite factorisation (the numeric pass, once per step), which also counts the
//! negative eigenvalues of the reduced Hessian.
//!
//! With H the Hessian of the energy and C the m × n constraint rows (full row rank), the KKT
//! matrix K = [H, s Cᵀ; s C, 0] has exactly m more negative (and m more positive) eigenvalues
//! than the reduced Hessian Zᵀ H Z on the null space of C. The band LDLᵀ counts the negative
//! eigenvalues of K, so the reduced count is that minus m: zero at a stable equilibrium.

// Index loops follow the block formulas of `docs/mechanics.md` §4.
#![allow(clippy::needless_range_loop)]

use std::sync::Arc;

use crate::banded::{BandLdlt, BorderedBand};
#[cfg(test)]
use crate::energy::element_hessian;
use crate::energy::{element_hessian_entry, hessian_jet_product};
use crate::error::NonlinearError;
use crate::mesh::Mesh;
use crate::squeeze::{Row, Squeeze, dot};
use crate::strain::LinePoint;

/// Where every unknown sits in the bordered band matrix.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    /// Slot of every natural unknown (dofs, then the band rows' multipliers, then the dense
    /// row's): `< band` is a band position, `≥ band` a border position.
    pub slot: Arc<[usize]>,
    /// Number of band unknowns.
    pub band: usize,
    /// Number of border unknowns.
    pub border: usize,
    pub bandwidth: usize,
    /// For every quadrature point, an index into `scatter`.
    pub point_pattern: Vec<usize>,
    /// Per distinct element pattern: where the stored entries of its 8 × 8 Hessian block go
    /// (the symbolic pass of the assembly).
    pub scatter: Vec<Scatter>,
}

/// The stored entries of one element pattern's 8 × 8 Hessian block: those of the band part,
/// row by row of the block, as (column, position into the band storage), apart from the few
/// of the border and corner, as (8 row + column, flat position of
/// [`BorderedBand::position_in`]), so that the common case is one indexed add. Each position
/// occurs once per block, so the split keeps the order in which every stored entry receives
/// its terms.
#[derive(Debug, Clone, Default)]
pub(crate) struct Scatter {
    pub band: Vec<(u8, u32)>,
    /// Row a of the block has the band entries `band[row_ends[a − 1]..row_ends[a]]`.
    pub row_ends: [u16; 8],
    pub other: Vec<(u8, usize)>,
}

impl Layout {
    /// Interleaves the cyclic blocks (0, 1, m−1, 2, m−2, …) so that the periodic coupling
    /// becomes a band, and puts each multiplier after the last block of its row. A dense row
    /// goes to the border together with the two unknowns of the control point `far` (chosen
    /// away from the held contact), so that the band part keeps no rigid mode.
    pub fn new(mesh: &Mesh, rows: &[Row], dense: bool, far: usize) -> Self {
        let m = mesh.dim();
        let mut block_rank = vec![0usize; m];
        let (mut lo, mut hi, mut rank) = (1usize, m - 1, 1usize);
        while lo <= hi {
            block_rank[lo] = rank;
            rank += 1;
            if hi != lo {
                block_rank[hi] = rank;
                rank += 1;
            }
            lo += 1;
            hi -= 1;
        }
        let dofs = 2 * m;
        let total = dofs + rows.len() + usize::from(dense);
        let in_border = |i: usize| dense && (i >= dofs + rows.len() || (i < dofs && i / 2 == far));
        let mut keys: Vec<(f64, usize)> = Vec::with_capacity(total);
        for i in 0..dofs {
            if !in_border(i) {
                keys.push((block_rank[i / 2] as f64 + 0.1 * (i % 2) as f64, i));
            }
        }
        for (k, row) in rows.iter().enumerate() {
            let last = row
                .entries
                .iter()
                .map(|&(i, _)| block_rank[i / 2])
                .max()
                .unwrap_or(0);
            keys.push((last as f64 + 0.5 + 0.01 * k as f64, dofs + k));
        }
        keys.sort_by(|a, b| a.0.total_cmp(&b.0));
        let band = keys.len();
        let mut slot = vec![usize::MAX; total];
        for (pos, &(_, i)) in keys.iter().enumerate() {
            slot[i] = pos;
        }
        let mut next = band;
        for (i, s) in slot.iter_mut().enumerate() {
            if in_border(i) {
                *s = next;
                next += 1;
            }
        }
        let border = total - band;
        let mut bandwidth = 0usize;
        let mut widen = |a: usize, b: usize| {
            if a < band && b < band {
                bandwidth = bandwidth.max(a.abs_diff(b));
            }
        };
        // The 8 unknowns of the element whose first basis function is f (f < m, so one
        // subtraction wraps f + r).
        let unknowns = |f: usize| -> [usize; 8] {
            std::array::from_fn(|a| {
                let j = f + a / 2;
                2 * (if j >= m { j - m } else { j }) + a % 2
            })
        };
        let mut firsts: Vec<usize> = mesh.points().iter().map(|q| q.basis.first).collect();
        firsts.dedup();
        for &f in &firsts {
            // The widest pair of an element's band unknowns is its lowest and highest slot.
            let slots = unknowns(f).map(|i| slot[i]);
            let inside = slots.iter().filter(|&&v| v < band);
            if let (Some(lo), Some(hi)) = (inside.clone().min(), inside.max()) {
                widen(*lo, *hi);
            }
        }
        for (k, row) in rows.iter().enumerate() {
            for &(i, _) in &row.entries {
                widen(slot[i], slot[dofs + k]);
            }
        }
        // The assembly pattern of every element block: which of its 64 entries are stored
        // (one triangle) and where.
        let shape = (band, bandwidth, border);
        let band_len = BorderedBand::storage_lengths(shape).0;
        let mut point_pattern = Vec::with_capacity(mesh.points().len());
        let mut scatter: Vec<Scatter> = Vec::new();
        let mut pattern_of = vec![usize::MAX; m];
        for qp in mesh.points() {
            let f = qp.basis.first;
            if pattern_of[f] == usize::MAX {
                // 36 of the 64 entries are stored (one triangle of the block).
                let mut entries = Scatter {
                    band: Vec::with_capacity(36),
                    row_ends: [0; 8],
                    other: Vec::new(),
                };
                let slots = unknowns(f).map(|i| slot[i]);
                for a in 0..8 {
                    for b in 0..8 {
                        let flat = (8 * a + b) as u8;
                        match BorderedBand::position_in(shape, slots[a], slots[b]) {
                            Some(pos) if pos < band_len => {
                                let pos = u32::try_from(pos).expect("band storage below 2³²");
                                entries.band.push((b as u8, pos));
                            }
                            Some(pos) => entries.other.push((flat, pos)),
                            None => {}
                        }
                    }
                    entries.row_ends[a] = entries.band.len() as u16;
                }
                scatter.push(entries);
                pattern_of[f] = scatter.len() - 1;
            }
            point_pattern.push(pattern_of[f]);
        }
        Self {
            slot: slot.into(),
            band,
            border,
            bandwidth,
            point_pattern,
            scatter,
        }
    }
}

/// A factorised KKT matrix [H + shift I, s Cᵀ; s C, 0].
#[derive(Debug, Clone)]
pub(crate) struct Kkt {
    matrix: BorderedBand,
    factors: BandLdlt,
    slot: Arc<[usize]>,
    dofs: usize,
    constraints: usize,
    scale: f64,
    /// The constraint rows C (unscaled, natural order), to make every solve meet them.
    rows: Vec<Vec<(usize, f64)>>,
}

impl Squeeze {
    /// Assembles and factorises the KKT matrix at `x`; `None` when it is singular.
    pub(crate) fn factor_kkt(&self, x: &[f64], shift: f64) -> Option<Kkt> {
        self.assemble_kkt(x, shift, None, None).0
    }

    /// The gradient of the energy at `x` and dimensionless force `force_hat`, and the
    /// factorised KKT matrix there (`None` when singular), from one pass over the
    /// quadrature points (the strains are computed once for both).
    pub(crate) fn gradient_and_kkt(&self, x: &[f64], force_hat: f64) -> (Vec<f64>, Option<Kkt>) {
        let mut g = vec![0.0; x.len()];
        let (kkt, _) = self.assemble_kkt(x, 0.0, Some(&mut g), None);
        for &(i, c) in &self.load {
            g[i] -= force_hat * c;
        }
        (g, kkt)
    }

    /// [`Squeeze::gradient_and_kkt`], and on the same pass the energy at `x` (the bits of
    /// [`Squeeze::energy`]) and the strains of every quadrature point for the line search
    /// ([`Squeeze::energy_increment_along_from`]), into `line`.
    pub(crate) fn newton_system(
        &self,
        x: &[f64],
        force_hat: f64,
        line: &mut Vec<LinePoint>,
    ) -> (f64, Vec<f64>, Option<Kkt>) {
        let mut g = vec![0.0; x.len()];
        line.clear();
        let (kkt, u) = self.assemble_kkt(x, 0.0, Some(&mut g), Some(line));
        for &(i, c) in &self.load {
            g[i] -= force_hat * c;
        }
        let energy = u - force_hat * self.load.iter().map(|&(i, c)| c * x[i]).sum::<f64>();
        (energy, g, kkt)
    }

    /// Assembles and factorises the KKT matrix at `x`, adding the internal-force gradient
    /// into `gradient` and pushing every point's strains onto `line` on the same pass when
    /// asked; also returns the strain energy Û at `x` (summed as [`Squeeze::energy`] sums it).
    fn assemble_kkt(
        &self,
        x: &[f64],
        shift: f64,
        mut gradient: Option<&mut Vec<f64>>,
        mut line: Option<&mut Vec<LinePoint>>,
    ) -> (Option<Kkt>, f64) {
        let dofs = self.dof_count();
        let lay = &self.layout;
        let mut a = BorderedBand::zeros(lay.band, lay.bandwidth, lay.border);
        let slot = &lay.slot;
        let mut point = 0usize;
        let mut u = 0.0;
        self.for_each_point(x, |ds, st, dens, idx, ders| {
            u += ds * dens.value;
            if let Some(line) = line.as_deref_mut() {
                line.push(LinePoint { ds, strains: *st });
            }
            // Only the stored entries of the block are formed (entry 8 a + b is row a = 2 ra +
            // ca, so ra = f / 16 and 8 ca + b = f mod 16), each by the expression that forms
            // the whole block in `element_hessian`: the same bits.
            let g = hessian_jet_product(dens, ders);
            let pattern = &lay.scatter[lay.point_pattern[point]];
            let band = a.band_mut();
            let mut start = 0usize;
            for (row, &end) in pattern.row_ends.iter().enumerate() {
                let end = usize::from(end);
                // Row 2 ra + ca: entry (row, b) is element_hessian_entry(g, ders, ra, 8 ca + b).
                let (ra, ca) = (row / 2, row % 2);
                let (a1, a2) = (ders[1][ra], ders[2][ra]);
                let (g1, g2) = (&g[8 * ca..8 * ca + 8], &g[16 + 8 * ca..24 + 8 * ca]);
                for &(b, pos) in &pattern.band[start..end] {
                    let b = usize::from(b) & 7;
                    band[pos as usize] += ds * (a1 * g1[b] + a2 * g2[b]);
                }
                start = end;
            }
            for &(f, pos) in &pattern.other {
                let f = usize::from(f);
                a.add_at(pos, ds * element_hessian_entry(&g, ders, f >> 4, f & 15));
            }
            if let Some(g) = gradient.as_deref_mut() {
                for (k, &i) in idx.iter().enumerate() {
                    let (r, c) = (k / 2, k % 2);
                    g[i] +=
                        ds * (ders[1][r] * dens.gradient[c] + ders[2][r] * dens.gradient[2 + c]);
                }
            }
            point += 1;
        });
        if shift != 0.0 {
            for i in 0..dofs {
                a.add(slot[i], slot[i], shift);
            }
        }
        let s = self.row_scale;
        for (k, row) in self.active_rows().into_iter().enumerate() {
            for &(i, c) in &row.entries {
                a.add(slot[dofs + k], slot[i], s * c);
                a.add(slot[i], slot[dofs + k], s * c);
            }
        }
        let Some(factors) = a.factor() else {
            return (None, u);
        };
        let kkt = Kkt {
            matrix: a,
            factors,
            slot: Arc::clone(slot),
            dofs,
            constraints: self.constraint_count(),
            scale: s,
            rows: self
                .active_rows()
                .into_iter()
                .map(|r| r.entries.clone())
                .collect(),
        };
        (Some(kkt), u)
    }
}

impl Squeeze {
    /// Number of negative eigenvalues of the reduced Hessian Zᵀ (H(x) + shift I) Z of the
    /// energy at the dimensionless unknowns `x`, with Z any basis of the null space of the
    /// constraints (the count does not depend on the basis). At an equilibrium with `shift` = 0
    /// it is the number of independent directions along which the energy decreases: zero
    /// exactly when the equilibrium is stable. A negative `shift` counts the eigenvalues below
    /// −shift (spectrum slicing).
    ///
    /// # Errors
    /// [`NonlinearError::InvalidParameter`] when `x` has the wrong length or `shift` is not
    /// finite; [`NonlinearError::NonFinite`] for non-finite unknowns;
    /// [`NonlinearError::SingularTangent`] when the matrix is singular (an eigenvalue is zero
    /// to working precision) at force 0.
    pub fn negative_eigenvalues(&self, x: &[f64], shift: f64) -> Result<usize, NonlinearError> {
        if x.len() != self.dof_count() {
            return Err(NonlinearError::InvalidParameter {
                name: "x.len",
                value: x.len() as f64,
            });
        }
        if !shift.is_finite() {
            return Err(NonlinearError::InvalidParameter {
                name: "shift",
                value: shift,
            });
        }
        if let Some(&v) = x.iter().find(|v| !v.is_finite()) {
            return Err(NonlinearError::NonFinite {
                name: "x",
                value: v,
            });
        }
        match self.factor_kkt(x, shift) {
            Some(k) => Ok(k.negative_eigenvalues()),
            None => Err(NonlinearError::SingularTangent {
                force: 0.0,
                last: Box::new(self.rest_solution()),
            }),
        }
    }

    /// The constraint rows C (unscaled, over the displacement unknowns) as sparse
    /// (index, coefficient) lists: the position of q, then the held tangents, then the mean
    /// rotation in the `MeanRotation` model. Equilibria satisfy C x = 0.
    pub fn constraint_rows(&self) -> Vec<Vec<(usize, f64)>> {
        self.active_rows()
            .into_iter()
            .map(|r| r.entries.clone())
            .collect()
    }
}

impl Kkt {
    /// Number of negative eigenvalues of the reduced Hessian (zero at a stable equilibrium).
    pub(crate) fn negative_eigenvalues(&self) -> usize {
        self.factors
            .negative_eigenvalues()
            .saturating_sub(self.constraints)
    }

    /// (H + shift I) v for displacement unknowns `v` in natural order (the Hessian block of the
    /// factorised matrix; for v in the null space of the constraints, vᵀ(H + shift I)v is the
    /// reduced Hessian's quadratic form).
    pub(crate) fn hessian_times(&self, v: &[f64]) -> Vec<f64> {
        let mut b = vec![0.0; self.slot.len()];
        for (i, &vi) in v.iter().enumerate() {
            b[self.slot[i]] = vi;
        }
        let y = self.matrix.mul(&b);
        (0..self.dofs).map(|i| y[self.slot[i]]).collect()
    }

    /// Solves K [dx; μ] = [r_x; r_c] for natural-order right-hand sides, where the constraint
    /// part is in unscaled units; returns dx and the (unscaled) multipliers λ. One step of
    /// iterative refinement recovers the digits that an unpivoted factorisation loses, and a
    /// least change Cᵀ μ of dx makes the constraint rows hold to rounding.
    pub(crate) fn solve(&self, r_x: &[f64], r_c: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let n = self.slot.len();
        let mut b = vec![0.0; n];
        for (i, &v) in r_x.iter().enumerate() {
            b[self.slot[i]] = v;
        }
        for (k, &v) in r_c.iter().enumerate() {
            b[self.slot[self.dofs + k]] = v * self.scale;
        }
        let mut y = b.clone();
        self.factors.solve_in_place(&mut y);
        let ay = self.matrix.mul(&y);
        let mut r: Vec<f64> = b.iter().zip(&ay).map(|(bi, ai)| bi - ai).collect();
        if dot(&r, &r).is_finite() {
            self.factors.solve_in_place(&mut r);
            for (yi, ri) in y.iter_mut().zip(&r) {
                *yi += ri;
            }
        }
        let mut dx: Vec<f64> = (0..self.dofs).map(|i| y[self.slot[i]]).collect();
        // The rigid motions of H are free but for the constraint rows, and the unpivoted
        // factorisation can leave C dx off by far more than rounding there (the Fig. 4 shape at
        // 2 f₁, p a quarter element past s = 0: the load path ended with q translated by
        // 1.2e-3 L, which Newton's projected residual does not see): make C dx = r_c hold.
        self.meet_constraints(&mut dx, r_c);
        let lambda = (0..self.constraints)
            .map(|k| y[self.slot[self.dofs + k]] * self.scale)
            .collect();
        (dx, lambda)
    }

    /// [`Kkt::solve`] of two right-hand sides with no constraint part (r_c = 0), sharing the
    /// passes over the factors and the matrix: each result has the bits that `solve` gives it.
    pub(crate) fn solve_pair(&self, r1: &[f64], r2: &[f64]) -> [(Vec<f64>, Vec<f64>); 2] {
        let n = self.slot.len();
        let zeros = vec![0.0; self.constraints];
        let place = |r_x: &[f64]| {
            let mut b = vec![0.0; n];
            for (i, &v) in r_x.iter().enumerate() {
                b[self.slot[i]] = v;
            }
            // The constraint part: 0 · scale, as `solve` writes it.
            for (k, &v) in zeros.iter().enumerate() {
                b[self.slot[self.dofs + k]] = v * self.scale;
            }
            b
        };
        let (b1, b2) = (place(r1), place(r2));
        let (mut y1, mut y2) = (b1.clone(), b2.clone());
        self.factors.solve_pair_in_place(&mut y1, &mut y2);
        let (a1, a2) = self.matrix.mul_pair(&y1, &y2);
        let residual = |b: &[f64], a: &[f64]| -> Vec<f64> {
            b.iter().zip(a).map(|(bi, ai)| bi - ai).collect()
        };
        let (mut q1, mut q2) = (residual(&b1, &a1), residual(&b2, &a2));
        let (ok1, ok2) = (dot(&q1, &q1).is_finite(), dot(&q2, &q2).is_finite());
        match (ok1, ok2) {
            (true, true) => self.factors.solve_pair_in_place(&mut q1, &mut q2),
            (true, false) => self.factors.solve_in_place(&mut q1),
            (false, true) => self.factors.solve_in_place(&mut q2),
            (false, false) => {}
        }
        let finish = |mut y: Vec<f64>, q: &[f64], ok: bool| {
            if ok {
                for (yi, qi) in y.iter_mut().zip(q) {
                    *yi += qi;
                }
            }
            let mut dx: Vec<f64> = (0..self.dofs).map(|i| y[self.slot[i]]).collect();
            self.meet_constraints(&mut dx, &zeros);
            let lambda = (0..self.constraints)
                .map(|k| y[self.slot[self.dofs + k]] * self.scale)
                .collect();
            (dx, lambda)
        };
        [finish(y1, &q1, ok1), finish(y2, &q2, ok2)]
    }

    /// Moves `dx` by the least change, Cᵀ μ, that makes C dx = `r_c` hold to rounding: the
    /// unpivoted factorisation can leave C dx off by far more than rounding where a rigid
    /// mode of H is nearly free, and Newton's projected residual would not see it.
    fn meet_constraints(&self, dx: &mut [f64], r_c: &[f64]) {
        let k = self.rows.len();
        let miss: Vec<f64> = self
            .rows
            .iter()
            .zip(r_c)
            .map(|(row, &t)| row.iter().map(|&(i, c)| c * dx[i]).sum::<f64>() - t)
            .collect();
        if miss.iter().all(|&v| v == 0.0) {
            return;
        }
        let mut gram = vec![vec![0.0; k]; k];
        for a in 0..k {
            for b in 0..k {
                let mut sum = 0.0;
                for &(i, ca) in &self.rows[a] {
                    for &(j, cb) in &self.rows[b] {
                        if i == j {
                            sum += ca * cb;
                        }
                    }
                }
                gram[a][b] = sum;
            }
        }
        if let Some(mu) = crate::squeeze::solve_small(gram, miss)
            && mu.iter().all(|v| v.is_finite())
        {
            for (row, m) in self.rows.iter().zip(&mu) {
                for &(i, c) in row {
                    dx[i] -= m * c;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{NonlinearModel, Support};
    use grasp_fem_linear::Material;
    use grasp_geom::{Contour, Ellipse, Vec2};

    /// The layout's half-bandwidth is the widest pair of band unknowns that an element block
    /// or a constraint row couples (every pair checked, as first written), for each support
    /// and placements on both sides of the seam.
    #[test]
    fn layout_bandwidth_is_the_widest_coupled_pair() {
        let shape = Contour::new(Ellipse::new(Vec2::zeros(), 4e-3, 2.5e-3).unwrap()).unwrap();
        let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
        for support in [Support::Point, Support::Clamped, Support::MeanRotation] {
            let model = NonlinearModel::new(shape.clone(), material, 24, support).unwrap();
            let l = model.contour().perimeter();
            for (q, p) in [(0.1, 0.55), (0.0, 0.5), (0.93, 0.3)] {
                let sq = model.squeeze(q * l, p * l).unwrap();
                let lay = &sq.layout;
                let m = sq.mesh.dim();
                let n = sq.dof_count();
                let mut want = 0usize;
                let mut widen = |a: usize, b: usize| {
                    if a < lay.band && b < lay.band {
                        want = want.max(a.abs_diff(b));
                    }
                };
                for qp in sq.mesh.points() {
                    let f = qp.basis.first;
                    for a in 0..8 {
                        for b in 0..8 {
                            let i = 2 * ((f + a / 2) % m) + a % 2;
                            let j = 2 * ((f + b / 2) % m) + b % 2;
                            widen(lay.slot[i], lay.slot[j]);
                        }
                    }
                }
                for (k, row) in sq.active_rows().into_iter().enumerate() {
                    for &(i, _) in &row.entries {
                        widen(lay.slot[i], lay.slot[n + k]);
                    }
                }
                assert_eq!(lay.bandwidth, want, "{support:?} q {q} p {p}");
            }
        }
    }

    /// One pass of the Newton assembly gives what the separate passes give, to the bit: the
    /// gradient and factorised matrix of `gradient_and_kkt`, the energy of `Squeeze::energy`,
    /// and (from the strains it stores) the line search's quartic of
    /// `Squeeze::energy_increment_along`, for each support and both bendings.
    #[test]
    fn newton_system_matches_the_separate_passes_to_the_bit() {
        let shape = Contour::new(Ellipse::new(Vec2::zeros(), 4e-3, 2.5e-3).unwrap()).unwrap();
        let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
        for support in [Support::Point, Support::Clamped, Support::MeanRotation] {
            for bending in [crate::Bending::Paper, crate::Bending::Objective] {
                let model = NonlinearModel::new(shape.clone(), material, 24, support)
                    .unwrap()
                    .with_bending(bending);
                let l = model.contour().perimeter();
                let sq = model.squeeze(0.1 * l, 0.55 * l).unwrap();
                let n = sq.dof_count();
                let x: Vec<f64> = (0..n).map(|i| 1e-2 * (1.3 * i as f64).sin()).collect();
                let d: Vec<f64> = (0..n).map(|i| 1e-2 * (0.7 * i as f64).cos()).collect();
                let f = 3.5;
                let mut line = Vec::new();
                let (e, g, kkt) = sq.newton_system(&x, f, &mut line);
                let (g_want, kkt_want) = sq.gradient_and_kkt(&x, f);
                assert_eq!(e.to_bits(), sq.energy(&x, f).to_bits(), "{support:?}");
                assert_eq!(g, g_want);
                let kkt = kkt.unwrap();
                assert!(kkt.matrix == kkt_want.unwrap().matrix);
                let zeros = vec![0.0; sq.constraint_count()];
                let [one, two] = kkt.solve_pair(&x, &d);
                assert_eq!(one, kkt.solve(&x, &zeros), "{support:?}");
                assert_eq!(two, kkt.solve(&d, &zeros), "{support:?}");
                let got = sq.energy_increment_along_from(&line, &d, f);
                let want = sq.energy_increment_along(&x, &d, f);
                assert_eq!(got, want, "{support:?} {bending:?}");
            }
        }
    }

    /// The split scatter (band entries by one indexed add, the rest by position) fills the same
    /// matrix, bit for bit, as adding every entry of every 8 × 8 block through
    /// [`BorderedBand::add`] (which keeps the stored triangle), for each support (the mean
    /// rotation has a border); and that matrix is the Hessian of the energy: H v agrees with
    /// the independently summed triplets of [`Squeeze::hessian_triplets`].
    #[test]
    fn split_scatter_assembles_the_entrywise_sum_and_the_hessian() {
        let shape = Contour::new(Ellipse::new(Vec2::zeros(), 4e-3, 2.5e-3).unwrap()).unwrap();
        let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
        for support in [Support::Point, Support::Clamped, Support::MeanRotation] {
            let model = NonlinearModel::new(shape.clone(), material, 24, support).unwrap();
            let l = model.contour().perimeter();
            let sq = model.squeeze(0.1 * l, 0.55 * l).unwrap();
            let n = sq.dof_count();
            let x: Vec<f64> = (0..n).map(|i| 1e-2 * (1.3 * i as f64).sin()).collect();
            let shift = 0.25;
            let kkt = sq.factor_kkt(&x, shift).expect("non-singular");
            let lay = &sq.layout;
            let mut want = BorderedBand::zeros(lay.band, lay.bandwidth, lay.border);
            sq.for_each_point(&x, |ds, _, dens, idx, ders| {
                let block = element_hessian(dens, ders);
                for a in 0..8 {
                    for b in 0..8 {
                        want.add(lay.slot[idx[a]], lay.slot[idx[b]], ds * block[a][b]);
                    }
                }
            });
            for i in 0..n {
                want.add(lay.slot[i], lay.slot[i], shift);
            }
            for (k, row) in sq.active_rows().into_iter().enumerate() {
                for &(i, c) in &row.entries {
                    let v = sq.row_scale * c;
                    want.add(lay.slot[n + k], lay.slot[i], v);
                    want.add(lay.slot[i], lay.slot[n + k], v);
                }
            }
            assert!(kkt.matrix == want, "{support:?}");
            let mut h = vec![vec![0.0; n]; n];
            for (i, j, v) in sq.hessian_triplets(&x) {
                h[i][j] += v;
            }
            let v: Vec<f64> = (0..n).map(|i| (0.37 * i as f64).cos()).collect();
            let hv = kkt.hessian_times(&v);
            let scale = h.iter().flatten().fold(0.0f64, |m, a| m.max(a.abs()));
            for i in 0..n {
                let want: f64 = (0..n).map(|j| h[i][j] * v[j]).sum::<f64>() + shift * v[i];
                assert!(
                    (hv[i] - want).abs() <= 1e-12 * scale * n as f64,
                    "{support:?} row {i}: {} vs {want}",
                    hv[i]
                );
            }
        }
    }
}
