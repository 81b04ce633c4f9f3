//! One squeeze G(p, q) of a model: its contacts on the mesh, its dead load and constraint rows
//! (built in `constraints`), the band layout of its KKT matrix, and what a solution of it
//! means on the loop (deformed points and curve, strain). The energy is in `energy`, the KKT
//! assembly in `kkt`, the model in `model`.

// Index loops follow the block formulas of `docs/mechanics.md` §4.
#![allow(clippy::needless_range_loop)]

use std::sync::Arc;

use grasp_fem_linear::{ContactModel, Material};
use grasp_geom::Vec2;

use crate::constraints;
pub(crate) use crate::constraints::Row;
use crate::error::NonlinearError;
use crate::kkt::Layout;
use crate::mesh::Mesh;
use crate::model::SqueezeSetup;
pub(crate) use crate::model::Support;
use crate::strain::Bending;

/// [`Contour::wrap`](grasp_geom::Contour::wrap) from the perimeter alone (the same arithmetic, so the same bits).
fn wrap(s: f64, l: f64) -> f64 {
    let w = s.rem_euclid(l);
    if w >= l { 0.0 } else { w }
}

/// One squeeze G(p, q) of a [`NonlinearModel`](crate::NonlinearModel), ready to be solved at any force.
///
/// Internally everything is dimensionless: lengths over the perimeter L, forces over EI/L²,
/// energies over EI/L.
#[derive(Debug, Clone)]
pub struct Squeeze {
    pub(crate) mesh: Mesh,
    pub(crate) support: Support,
    pub(crate) bending: Bending,
    pub(crate) material: Material,
    /// EA L² / EI.
    pub(crate) ea: f64,
    /// EI / L² (N): the force unit.
    pub(crate) force_unit: f64,
    /// EI / L (J): the energy unit.
    pub(crate) energy_unit: f64,
    pub(crate) s_q: f64,
    pub(crate) s_p: f64,
    pub(crate) u_q: f64,
    pub(crate) u_p: f64,
    /// Dimensionless mesh points q and p.
    pub(crate) q_hat: Vec2,
    pub(crate) p_hat: Vec2,
    /// Unit squeezing direction.
    pub(crate) direction: Vec2,
    /// Generalised unit load: W = −f̂ load · x.
    pub(crate) load: Vec<(usize, f64)>,
    /// Sparse constraint rows (position of q, then the held tangents).
    pub(crate) rows: Vec<Row>,
    /// The mean-rotation row (only in `MeanRotation`), after the sparse rows.
    pub(crate) dense: Option<Row>,
    /// Where every unknown sits in the KKT matrix.
    pub(crate) layout: Layout,
    /// Scale of the constraint rows in the KKT matrix (balances them against the Hessian).
    pub(crate) row_scale: f64,
    /// Cross-section height over L (for the fibre strain).
    pub(crate) height_hat: f64,
}

impl Squeeze {
    /// Builds the squeeze in steps: contacts on the mesh, the dead load at p, the constraint
    /// rows of the support, the band layout of the KKT matrix, the scale of the rows.
    pub(crate) fn new(
        model: SqueezeSetup,
        s_q: f64,
        s_p: f64,
        previous: Option<&Mesh>,
    ) -> Result<Self, NonlinearError> {
        for (name, value) in [("s_q", s_q), ("s_p", s_p)] {
            if !value.is_finite() {
                return Err(NonlinearError::NonFinite { name, value });
            }
        }
        let l = model.fem.user_perimeter();
        let n = model.fem.n_elements() as f64;
        let (sq, sp) = (wrap(s_q, l), wrap(s_p, l));
        let gap = (sq - sp).abs().min(l - (sq - sp).abs());
        if gap < 2.0 * l / n {
            return Err(NonlinearError::CoincidentContacts { s_q, s_p });
        }
        let u_q = model.fem.param_at_user_arc_length(sq)?;
        let u_p = model.fem.param_at_user_arc_length(sp)?;
        let held: Vec<f64> = match model.support {
            Support::Contact(ContactModel::Clamped) => vec![u_q, u_p],
            Support::Contact(ContactModel::Point) => vec![u_q],
            Support::MeanRotation => vec![],
        };
        let mesh = Mesh::new(model.fem, model.geometry, model.origin, &held, previous)?;
        let q_hat = mesh.jet(u_q).position;
        let p_hat = mesh.jet(u_p).position;
        let direction = (q_hat - p_hat).normalize();
        let m = mesh.dim();

        let load = constraints::unit_load(&mesh, u_p, direction);
        let rows = constraints::sparse_rows(&mesh, model.support, u_q, u_p);
        let dense = (model.support == Support::MeanRotation)
            .then(|| constraints::mean_rotation_row(&mesh, q_hat));

        // Symbolic pass: the band layout of the KKT matrix, once.
        let far = (mesh.basis_at(u_q).first + 1 + m / 2) % m;
        let layout = Layout::new(&mesh, &rows, dense.is_some(), far);
        let dofs = 2 * m;

        let material = model.material;
        let ei = material.bending_stiffness();
        let ea = material.axial_stiffness() * l * l / ei;
        let mut sq_model = Self {
            mesh,
            support: model.support,
            bending: model.bending,
            material,
            ea,
            force_unit: ei / (l * l),
            energy_unit: ei / l,
            s_q: sq,
            s_p: sp,
            u_q,
            u_p,
            q_hat,
            p_hat,
            direction,
            load,
            rows,
            dense,
            layout,
            row_scale: 1.0,
            height_hat: material.height / l,
        };
        sq_model.row_scale = constraints::row_scale(&sq_model, dofs);
        Ok(sq_model)
    }

    /// Moves the pushing finger to p = σ(s_p), q staying where it is: the model's mesh is
    /// reused, the quadrature points are evaluated again only near the knots that moved, and
    /// the constraint rows and band layout are rebuilt. The result is the squeeze that [`NonlinearModel::squeeze`](crate::NonlinearModel::squeeze) builds
    /// for (s_q, s_p), bit for bit. On error `self` is unchanged.
    ///
    /// # Errors
    /// As [`NonlinearModel::squeeze`](crate::NonlinearModel::squeeze).
    ///
    /// ```
    /// use grasp_fem_linear::Material;
    /// use grasp_fem_nonlinear::{NonlinearModel, Support};
    /// use grasp_geom::{Contour, Ellipse, Vec2};
    /// let shape = Contour::new(Ellipse::new(Vec2::zeros(), 4e-3, 2.5e-3)?)?;
    /// let model = NonlinearModel::new(shape, Material::new(1e6, 1e-4, 1e-4)?, 64, Support::Point)?;
    /// let l = model.contour().perimeter();
    /// let mut sq = model.squeeze(0.0, 0.4 * l)?;
    /// sq.move_p(0.55 * l)?;
    /// assert_eq!(sq.arc_lengths(), model.squeeze(0.0, 0.55 * l)?.arc_lengths());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn move_p(&mut self, s_p: f64) -> Result<(), NonlinearError> {
        let setup = SqueezeSetup {
            fem: Arc::clone(self.mesh.fem_arc()),
            geometry: Arc::clone(self.mesh.geometry_arc()),
            origin: self.mesh.origin(),
            support: self.support,
            bending: self.bending,
            material: self.material,
        };
        *self = Squeeze::new(setup, self.s_q, s_p, Some(&self.mesh))?;
        Ok(())
    }

    /// Number of displacement unknowns (two per basis function).
    pub fn dof_count(&self) -> usize {
        2 * self.mesh.dim()
    }

    /// Number of scalar constraints (3, or 4 in `Clamped`).
    pub fn constraint_count(&self) -> usize {
        self.rows.len() + usize::from(self.dense.is_some())
    }

    /// The mesh (dimensionless).
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// The contact model.
    pub fn support(&self) -> Support {
        self.support
    }

    /// Arc length of q and p (wrapped into `[0, L)`).
    pub fn arc_lengths(&self) -> (f64, f64) {
        (self.s_q, self.s_p)
    }

    /// The force unit EI / L² (N): a force f is f / this internally.
    pub fn force_unit(&self) -> f64 {
        self.force_unit
    }

    /// The energy unit EI / L (J).
    pub fn energy_unit(&self) -> f64 {
        self.energy_unit
    }

    /// The contacts q and p on the mesh curve and the unit squeezing direction u, in the user's
    /// units.
    pub fn contacts(&self) -> (Vec2, Vec2, Vec2) {
        (
            self.to_physical(self.q_hat),
            self.to_physical(self.p_hat),
            self.direction,
        )
    }

    /// The displaced position (user's units) of the curve point at arc length `s` in `solution`
    /// (a solution of this squeeze).
    ///
    /// # Errors
    /// [`NonlinearError::NonFinite`] for a bad `s`; [`NonlinearError::InvalidParameter`] when
    /// `solution` belongs to another squeeze (wrong number of unknowns).
    pub fn deformed_point(
        &self,
        solution: &crate::Solution,
        s: f64,
    ) -> Result<Vec2, NonlinearError> {
        if !s.is_finite() {
            return Err(NonlinearError::NonFinite {
                name: "s",
                value: s,
            });
        }
        if solution.dofs.len() != self.dof_count() {
            return Err(NonlinearError::InvalidParameter {
                name: "solution.dofs.len",
                value: solution.dofs.len() as f64,
            });
        }
        let (r, _) = deformed_jet(self, &solution.dofs, self.mesh.param_of(s)?);
        Ok(self.to_physical(r))
    }

    /// The deformed loop of `solution` at `samples` points evenly spaced in undeformed arc
    /// length from s = 0 (user's units).
    ///
    /// # Errors
    /// As [`Squeeze::deformed_point`].
    pub fn deformed_curve(
        &self,
        solution: &crate::Solution,
        samples: usize,
    ) -> Result<Vec<Vec2>, NonlinearError> {
        let l = self.mesh.perimeter();
        (0..samples)
            .map(|k| self.deformed_point(solution, k as f64 * l / samples as f64))
            .collect()
    }

    /// Largest fibre strain |ε11| + |ζ11| h / 2 of `solution` over the quadrature points
    /// (dimensionless; the bending strain is the model's [`Bending`]).
    ///
    /// # Errors
    /// [`NonlinearError::InvalidParameter`] when `solution` belongs to another squeeze.
    pub fn max_strain(&self, solution: &crate::Solution) -> Result<f64, NonlinearError> {
        let x = &solution.dofs;
        if x.len() != self.dof_count() {
            return Err(NonlinearError::InvalidParameter {
                name: "solution.dofs.len",
                value: x.len() as f64,
            });
        }
        let m = self.mesh.dim();
        let mut best = 0.0f64;
        for qp in self.mesh.points() {
            let (mut du, mut duu) = (Vec2::zeros(), Vec2::zeros());
            for r in 0..4 {
                let j = (qp.basis.first + r) % m;
                let dj = Vec2::new(x[2 * j], x[2 * j + 1]);
                du += qp.basis.ders[1][r] * dj;
                duu += qp.basis.ders[2][r] * dj;
            }
            let st = crate::strain::strains(&qp.geometry, self.bending, du, duu);
            let e = st.membrane.value.abs() + 0.5 * self.height_hat * st.bending.value.abs();
            if e.is_finite() {
                best = best.max(e);
            }
        }
        Ok(best)
    }

    pub(crate) fn to_physical(&self, v: Vec2) -> Vec2 {
        self.mesh.origin() + self.mesh.perimeter() * v
    }

    /// Every constraint row (the sparse ones, then the dense one), unscaled.
    pub(crate) fn active_rows(&self) -> Vec<&Row> {
        self.rows.iter().chain(self.dense.as_ref()).collect()
    }

    /// Least-squares multipliers λ for g + Cᵀλ ≈ 0 and the projected gradient g + Cᵀλ.
    pub(crate) fn project(&self, g: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let rows = self.active_rows();
        let k = rows.len();
        let mut dense_rows = vec![vec![0.0; g.len()]; k];
        for (a, r) in rows.iter().enumerate() {
            for &(i, c) in &r.entries {
                dense_rows[a][i] += c;
            }
        }
        let mut a = vec![vec![0.0; k]; k];
        let mut rhs = vec![0.0; k];
        for i in 0..k {
            for j in 0..k {
                a[i][j] = dot(&dense_rows[i], &dense_rows[j]);
            }
            rhs[i] = -dot(&dense_rows[i], g);
        }
        let lambda = solve_small(a, rhs).unwrap_or_else(|| vec![0.0; k]);
        let mut r = g.to_vec();
        for (a, l) in lambda.iter().enumerate() {
            for (ri, ci) in r.iter_mut().zip(&dense_rows[a]) {
                *ri += l * ci;
            }
        }
        (lambda, r)
    }

    /// Norm of the generalised unit load (the reference for relative residuals).
    pub(crate) fn load_norm(&self) -> f64 {
        let mut v = vec![0.0; self.dof_count()];
        for &(i, c) in &self.load {
            v[i] += c;
        }
        dot(&v, &v).sqrt()
    }
}

pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Gaussian elimination with partial pivoting for a small dense system.
pub(crate) fn solve_small(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for k in 0..n {
        let p = (k..n).max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))?;
        if a[p][k] == 0.0 {
            return None;
        }
        a.swap(k, p);
        b.swap(k, p);
        for i in k + 1..n {
            let l = a[i][k] / a[k][k];
            for j in k..n {
                a[i][j] -= l * a[k][j];
            }
            b[i] -= l * b[k];
        }
    }
    let mut x = vec![0.0; n];
    for k in (0..n).rev() {
        let s: f64 = (k + 1..n).map(|j| a[k][j] * x[j]).sum();
        x[k] = (b[k] - s) / a[k][k];
    }
    Some(x)
}

/// The deformed position and tangent at mesh parameter `u` for the unknowns `x`, dimensionless.
pub(crate) fn deformed_jet(sq: &Squeeze, x: &[f64], u: f64) -> (Vec2, Vec2) {
    let (d, du) = sq.mesh.displacement(x, u);
    let j = sq.mesh.jet(u);
    (j.position + d, j.d1 + du)
}
