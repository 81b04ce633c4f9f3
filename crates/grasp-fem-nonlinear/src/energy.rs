//! The total potential energy of a squeeze (Section V-D strains, dead load), its exact
//! gradient and Hessian, and its exact quartic increment along a line.

// Index loops follow the block formulas of `docs/mechanics.md` §4.
#![allow(clippy::needless_range_loop)]

use grasp_geom::Vec2;

use crate::squeeze::Squeeze;
use crate::strain::{LinePoint, density_increment_along, point_strains, strains};

impl Squeeze {
    /// Calls `f(ds, strains, density, dof indices, basis derivatives)` at every quadrature
    /// point; `ds` scaling is applied inside the closure's caller. The strains and density are
    /// those of [`strains`] and [`density`] (the same values), from the rest geometry computed
    /// once per mesh and with the structural zeros of their Hessians left out.
    pub(crate) fn for_each_point(
        &self,
        x: &[f64],
        mut f: impl FnMut(
            f64,
            &crate::strain::PointStrains,
            &crate::strain::Density,
            &[usize; 8],
            &[[f64; 4]; 4],
        ),
    ) {
        let m = self.mesh.dim();
        for (qp, rest) in self.mesh.points().iter().zip(self.mesh.rest()) {
            let b = &qp.basis;
            let mut idx = [0usize; 8];
            let mut du = Vec2::zeros();
            let mut duu = Vec2::zeros();
            for r in 0..4 {
                // b.first < m: one subtraction wraps it (no division per point).
                let j = wrap_index(b.first + r, m);
                idx[2 * r] = 2 * j;
                idx[2 * r + 1] = 2 * j + 1;
                let d = Vec2::new(x[2 * j], x[2 * j + 1]);
                du += b.ders[1][r] * d;
                duu += b.ders[2][r] * d;
            }
            let st = point_strains(&qp.geometry, rest, self.bending, du, duu);
            let dens = st.density(self.ea);
            f(rest.ds, &st, &dens, &idx, &b.ders);
        }
    }

    /// Dimensionless total potential energy Π̂ = Û − f̂ u·δ̂(p) at the unknowns `x` and the
    /// dimensionless force `force_hat` = f L² / EI.
    pub fn energy(&self, x: &[f64], force_hat: f64) -> f64 {
        let mut u = 0.0;
        self.for_each_point(x, |ds, _, dens, _, _| u += ds * dens.value);
        u - force_hat * self.load.iter().map(|&(i, c)| c * x[i]).sum::<f64>()
    }

    /// Exact gradient of [`Squeeze::energy`] with respect to `x`.
    pub fn gradient(&self, x: &[f64], force_hat: f64) -> Vec<f64> {
        let mut g = vec![0.0; x.len()];
        self.for_each_point(x, |ds, _, dens, idx, ders| {
            for (a, &i) in idx.iter().enumerate() {
                let (r, c) = (a / 2, a % 2);
                g[i] += ds * (ders[1][r] * dens.gradient[c] + ders[2][r] * dens.gradient[2 + c]);
            }
        });
        for &(i, c) in &self.load {
            g[i] -= force_hat * c;
        }
        g
    }

    /// Exact Hessian of [`Squeeze::energy`] as (row, column, value) triplets (duplicates are to
    /// be summed). The force does not enter: the load is dead.
    pub fn hessian_triplets(&self, x: &[f64]) -> Vec<(usize, usize, f64)> {
        let mut t = Vec::new();
        self.for_each_point(x, |ds, _, dens, idx, ders| {
            let block = element_hessian(dens, ders);
            for a in 0..8 {
                for b in 0..8 {
                    t.push((idx[a], idx[b], ds * block[a][b]));
                }
            }
        });
        t
    }

    /// Increment Π̂(x + α d) − Π̂(x) as the coefficients of α, α², α³, α⁴ (exact: Π̂ is a quartic;
    /// summed term by term so that no large energies cancel).
    pub fn energy_increment_along(&self, x: &[f64], d: &[f64], force_hat: f64) -> [f64; 4] {
        let m = self.mesh.dim();
        let mut c = [0.0; 4];
        for qp in self.mesh.points() {
            let b = &qp.basis;
            let (mut du, mut duu, mut ddu, mut dduu) =
                (Vec2::zeros(), Vec2::zeros(), Vec2::zeros(), Vec2::zeros());
            for r in 0..4 {
                let j = wrap_index(b.first + r, m);
                let xv = Vec2::new(x[2 * j], x[2 * j + 1]);
                let dv = Vec2::new(d[2 * j], d[2 * j + 1]);
                du += b.ders[1][r] * xv;
                duu += b.ders[2][r] * xv;
                ddu += b.ders[1][r] * dv;
                dduu += b.ders[2][r] * dv;
            }
            let st = strains(&qp.geometry, self.bending, du, duu);
            let inc = density_increment_along(&st, self.ea, &[ddu.x, ddu.y, dduu.x, dduu.y]);
            let ds = qp.weight * qp.geometry.speed();
            for k in 0..4 {
                c[k] += ds * inc[k];
            }
        }
        c[0] -= force_hat * self.load.iter().map(|&(i, w)| w * d[i]).sum::<f64>();
        c
    }
}

impl Squeeze {
    /// [`Squeeze::energy_increment_along`] at the unknowns whose strains `line` holds (one
    /// entry per quadrature point, as the Newton assembly stores them): the same values, without
    /// computing the strains again.
    pub(crate) fn energy_increment_along_from(
        &self,
        line: &[LinePoint],
        d: &[f64],
        force_hat: f64,
    ) -> [f64; 4] {
        debug_assert_eq!(line.len(), self.mesh.points().len());
        let m = self.mesh.dim();
        let mut c = [0.0; 4];
        for (qp, p) in self.mesh.points().iter().zip(line) {
            let b = &qp.basis;
            let (mut ddu, mut dduu) = (Vec2::zeros(), Vec2::zeros());
            for r in 0..4 {
                let j = wrap_index(b.first + r, m);
                let dv = Vec2::new(d[2 * j], d[2 * j + 1]);
                ddu += b.ders[1][r] * dv;
                dduu += b.ders[2][r] * dv;
            }
            let inc = p.density_increment_along(self.ea, &[ddu.x, ddu.y, dduu.x, dduu.y]);
            for k in 0..4 {
                c[k] += p.ds * inc[k];
            }
        }
        c[0] -= force_hat * self.load.iter().map(|&(i, w)| w * d[i]).sum::<f64>();
        c
    }
}

/// `j mod m` for `j < 2 m` (a basis index past the seam wraps once).
#[inline]
fn wrap_index(j: usize, m: usize) -> usize {
    debug_assert!(j < 2 * m);
    if j >= m { j - m } else { j }
}

/// The 8 × 8 Hessian block of one quadrature point (per unit ds) in the unknowns of its four
/// basis functions, from the density Hessian in y = (δ_u, δ_uu).
pub(crate) fn element_hessian(
    dens: &crate::strain::Density,
    ders: &[[f64; 4]; 4],
) -> [[f64; 8]; 8] {
    let g = hessian_jet_product(dens, ders);
    let mut out = [[0.0; 8]; 8];
    for a in 0..8 {
        for b in 0..8 {
            out[a][b] = element_hessian_entry(&g, ders, a / 2, 8 * (a % 2) + b);
        }
    }
    out
}

/// G = H J, flattened as `g[8 k + col]` (k = 0..4 the jet component, col = 2 r + c the
/// unknown), with J the 4 × 8 map from the unknowns to y = (δ_u, δ_uu): each column of J has
/// two non-zeros (B'_r and B''_r), so this is 64 products.
#[inline]
pub(crate) fn hessian_jet_product(
    dens: &crate::strain::Density,
    ders: &[[f64; 4]; 4],
) -> [f64; 32] {
    let h = &dens.hessian;
    let mut g = [0.0; 32];
    for k in 0..4 {
        for r in 0..4 {
            let (b1, b2) = (ders[1][r], ders[2][r]);
            for c in 0..2 {
                g[8 * k + 2 * r + c] = h[k][c] * b1 + h[k][2 + c] * b2;
            }
        }
    }
    g
}

/// Entry (2 ra + ca, col) of the element block Jᵀ G, with `k` = 8 ca + col < 16: the row's
/// two non-zeros of Jᵀ (B'_ra and B''_ra) against rows ca and 2 + ca of G. Every entry is
/// formed by this one expression, so a caller that forms only the entries it stores gets the
/// same bits as the whole block.
#[inline]
pub(crate) fn element_hessian_entry(
    g: &[f64; 32],
    ders: &[[f64; 4]; 4],
    ra: usize,
    k: usize,
) -> f64 {
    let (ra, k) = (ra & 3, k & 15);
    ders[1][ra] * g[k] + ders[2][ra] * g[k + 16]
}
