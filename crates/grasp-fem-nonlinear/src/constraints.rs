//! What a squeeze adds to its mesh: the dead load at p, the constraint rows of the support
//! (the position of q, the held tangents, the mean rotation), and the scale that balances the
//! rows against the stiffness in the KKT matrix.

use grasp_geom::Vec2;

use crate::mesh::Mesh;
use crate::squeeze::{Squeeze, Support};

/// A sparse constraint row over the displacement unknowns.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Row {
    pub entries: Vec<(usize, f64)>,
}

/// The generalised unit load of a force along `direction` at mesh parameter `u_p`: W = −f̂
/// load · x.
pub(crate) fn unit_load(mesh: &Mesh, u_p: f64, direction: Vec2) -> Vec<(usize, f64)> {
    let m = mesh.dim();
    let bp = mesh.basis_at(u_p);
    let mut load = Vec::with_capacity(8);
    for r in 0..4 {
        let j = (bp.first + r) % m;
        load.push((2 * j, bp.ders[0][r] * direction.x));
        load.push((2 * j + 1, bp.ders[0][r] * direction.y));
    }
    load
}

/// The sparse rows of `support`, in order: the two components of δ(q) = 0, then the held
/// tangents (q's unless the support is the mean rotation, then p's if both are clamped).
pub(crate) fn sparse_rows(mesh: &Mesh, support: Support, u_q: f64, u_p: f64) -> Vec<Row> {
    let m = mesh.dim();
    let bq = mesh.basis_at(u_q);
    let mut rows = Vec::new();
    for c in 0..2 {
        rows.push(Row {
            entries: (0..4)
                .map(|r| (2 * ((bq.first + r) % m) + c, bq.ders[0][r]))
                .collect(),
        });
    }
    if support != Support::MeanRotation {
        rows.push(tangent_row(mesh, u_q));
    }
    if support == Support::Clamped {
        rows.push(tangent_row(mesh, u_p));
    }
    rows
}

/// The rotation of the tangent at `u`: cross(t, δ_s) with δ_s = δ_u / v.
fn tangent_row(mesh: &Mesh, u: f64) -> Row {
    let m = mesh.dim();
    let b = mesh.basis_at(u);
    let d1 = mesh.jet(u).d1;
    let v = d1.norm();
    let t = d1 / v;
    let mut entries = Vec::with_capacity(8);
    for r in 0..4 {
        let j = (b.first + r) % m;
        entries.push((2 * j, -t.y * b.ders[1][r] / v));
        entries.push((2 * j + 1, t.x * b.ders[1][r] / v));
    }
    Row { entries }
}

/// The mean-rotation (Tisserand) row about q, ∫ (σ − q) × δ ds over ∫ |σ − q|² ds: dense.
pub(crate) fn mean_rotation_row(mesh: &Mesh, q_hat: Vec2) -> Row {
    let m = mesh.dim();
    let mut coef = vec![0.0; 2 * m];
    let mut inertia = 0.0;
    for qp in mesh.points() {
        let a = qp.position - q_hat;
        let ds = qp.weight * qp.geometry.speed();
        inertia += a.norm_squared() * ds;
        for r in 0..4 {
            let j = (qp.basis.first + r) % m;
            let b = qp.basis.ders[0][r] * ds;
            coef[2 * j] -= a.y * b;
            coef[2 * j + 1] += a.x * b;
        }
    }
    Row {
        entries: coef
            .iter()
            .enumerate()
            .map(|(i, &c)| (i, c / inertia))
            .collect(),
    }
}

/// The scale of the constraint rows in the KKT matrix: the largest diagonal entry of the
/// Hessian at rest over the largest row entry (1 if either is zero), so that neither block
/// dominates the factorisation's pivots.
pub(crate) fn row_scale(sq: &Squeeze, dofs: usize) -> f64 {
    let zero = vec![0.0; dofs];
    let mut diag = vec![0.0; dofs];
    sq.for_each_point(&zero, |_, _, dens, idx, ders| {
        for (a, &i) in idx.iter().enumerate() {
            let (r, c) = (a / 2, a % 2);
            let (b1, b2) = (ders[1][r], ders[2][r]);
            diag[i] += b1 * b1 * dens.hessian[c][c]
                + 2.0 * b1 * b2 * dens.hessian[c][2 + c]
                + b2 * b2 * dens.hessian[2 + c][2 + c];
        }
    });
    let hmax = diag.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
    let cmax = sq
        .rows
        .iter()
        .flat_map(|r| r.entries.iter().map(|e| e.1.abs()))
        .fold(0.0f64, f64::max);
    if hmax > 0.0 && cmax > 0.0 {
        hmax / cmax
    } else {
        1.0
    }
}
