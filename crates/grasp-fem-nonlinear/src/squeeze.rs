//! One squeeze G(p, q): mesh, constraints, dead load, and the total potential energy with its
//! exact gradient and Hessian (assembled into a banded KKT matrix).

// Index loops follow the block formulas of `docs/mechanics.md` §4.
#![allow(clippy::needless_range_loop)]

use grasp_fem_linear::{ContactModel, Material};
use grasp_geom::{Contour, Vec2};

use crate::banded::{BandLu, BandMatrix};
use crate::error::NonlinearError;
use crate::mesh::Mesh;
use crate::strain::{Bending, density, density_increment_along, strains};

/// How the fingers hold the loop in the nonlinear model.
///
/// Every variant fixes q (two scalar constraints, δ(q) = 0) and removes the rigid rotation with
/// one more scalar constraint; `Clamped` adds a fourth.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Support {
    /// The paper's (C1)+(C2): the tangents at q and at p do not rotate, r'(q) × t(q) = 0 and
    /// r'(p) × t(p) = 0 (both exactly linear in δ).
    #[default]
    Clamped,
    /// Physical point contact: q's tangent is held (r'(q) × t(q) = 0), p's is free. The holding
    /// couple at q is the (G2) residual.
    Point,
    /// Footnote 5 of the paper (its Fig. 6): both contact tangents free; rotation is removed by
    /// the mean-rotation (Tisserand) condition ∫ (σ − q) × δ ds = 0 about q.
    MeanRotation,
}

impl From<ContactModel> for Support {
    fn from(m: ContactModel) -> Self {
        match m {
            ContactModel::Clamped => Support::Clamped,
            ContactModel::Point => Support::Point,
        }
    }
}

impl Support {
    /// Lower-case name, as used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Support::Clamped => "clamped",
            Support::Point => "point",
            Support::MeanRotation => "mean_rotation",
        }
    }
}

/// A shape, a material and a mesh size: the nonlinear model of one loop.
#[derive(Debug, Clone)]
pub struct NonlinearModel {
    contour: Contour,
    material: Material,
    elements: usize,
    support: Support,
    bending: Bending,
}

impl NonlinearModel {
    /// A model with `elements` finite elements and the default [`Bending::Objective`].
    ///
    /// # Errors
    /// [`NonlinearError::Fem`] for an invalid material, [`NonlinearError::TooFewElements`].
    ///
    /// ```
    /// use grasp_fem_linear::Material;
    /// use grasp_fem_nonlinear::{NewtonParams, NonlinearModel, Support};
    /// use grasp_geom::{Circle, Contour, Vec2};
    /// let ring = Contour::new(Circle::new(Vec2::zeros(), 4e-3)?)?;
    /// let material = Material::new(1e6, 1e-4, 1e-4)?;
    /// let model = NonlinearModel::new(ring, material, 64, Support::Point)?;
    /// let l = model.contour().perimeter();
    /// // Squeeze across a diameter with P R² / EI = 1.
    /// let force = material.bending_stiffness() / (4e-3f64).powi(2);
    /// let sol = model.squeeze(0.0, 0.5 * l)?.solve(force, &NewtonParams::default())?;
    /// assert!(sol.info.relative_residual <= 1e-10);
    /// // The loaded diameter shortens by 0.1669 R (planar elastica; linear theory: 0.1488 R).
    /// let shortening = (sol.p_tilde - sol.p).norm() / 4e-3;
    /// assert!((shortening / 0.1669 - 1.0).abs() < 5e-3, "{shortening}");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(
        contour: Contour,
        material: Material,
        elements: usize,
        support: Support,
    ) -> Result<Self, NonlinearError> {
        material.validate()?;
        if elements < crate::mesh::MIN_ELEMENTS {
            return Err(NonlinearError::TooFewElements {
                got: elements,
                min: crate::mesh::MIN_ELEMENTS,
            });
        }
        Ok(Self {
            contour,
            material,
            elements,
            support,
            bending: Bending::default(),
        })
    }

    /// The same model with another bending strain.
    pub fn with_bending(mut self, bending: Bending) -> Self {
        self.bending = bending;
        self
    }

    /// The shape.
    pub fn contour(&self) -> &Contour {
        &self.contour
    }

    /// The material.
    pub fn material(&self) -> &Material {
        &self.material
    }

    /// Number of elements.
    pub fn elements(&self) -> usize {
        self.elements
    }

    /// The contact model.
    pub fn support(&self) -> Support {
        self.support
    }

    /// The bending strain.
    pub fn bending(&self) -> Bending {
        self.bending
    }

    /// Prepares the squeeze with q = σ(s_q) held and p = σ(s_p) pushed toward q: builds the
    /// mesh, the constraints and the band layout once (the symbolic pass); every solve at any
    /// force reuses them.
    ///
    /// # Errors
    /// [`NonlinearError::NonFinite`], [`NonlinearError::CoincidentContacts`] when the contacts
    /// are closer than two elements.
    pub fn squeeze(&self, s_q: f64, s_p: f64) -> Result<Squeeze, NonlinearError> {
        Squeeze::new(self, s_q, s_p)
    }
}

/// A sparse constraint row over the displacement unknowns.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Row {
    pub entries: Vec<(usize, f64)>,
}

/// One squeeze G(p, q) of a [`NonlinearModel`], ready to be solved at any force.
///
/// Internally everything is dimensionless: lengths over the perimeter L, forces over EI/L²,
/// energies over EI/L.
#[derive(Debug, Clone)]
pub struct Squeeze {
    pub(crate) mesh: Mesh,
    pub(crate) support: Support,
    pub(crate) bending: Bending,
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
    /// Constraint rows in the band (position of q, then tangents).
    pub(crate) rows: Vec<Row>,
    /// Index into `rows` of q's tangent row (`None` in `Clamped`/`Point` it is a real row; in
    /// `MeanRotation` it is the auxiliary row replaced by `dense`).
    pub(crate) tangent_q_row: Option<usize>,
    /// The mean-rotation row (only in `MeanRotation`).
    pub(crate) dense: Option<Row>,
    /// Band position of every unknown (dofs first, then multipliers).
    pub(crate) position: Vec<usize>,
    pub(crate) bandwidth: usize,
    /// Scale of the constraint rows in the KKT matrix (balances them against the Hessian).
    pub(crate) row_scale: f64,
}

impl Squeeze {
    fn new(model: &NonlinearModel, s_q: f64, s_p: f64) -> Result<Self, NonlinearError> {
        for (name, value) in [("s_q", s_q), ("s_p", s_p)] {
            if !value.is_finite() {
                return Err(NonlinearError::NonFinite { name, value });
            }
        }
        let contour = &model.contour;
        let l = contour.perimeter();
        let n = model.elements as f64;
        let (sq, sp) = (contour.wrap(s_q), contour.wrap(s_p));
        let gap = (sq - sp).abs().min(l - (sq - sp).abs());
        if gap < 2.0 * l / n {
            return Err(NonlinearError::CoincidentContacts { s_q, s_p });
        }
        let held: Vec<f64> = match model.support {
            Support::Clamped => vec![sq, sp],
            Support::Point => vec![sq],
            Support::MeanRotation => vec![],
        };
        let mesh = Mesh::new(contour, model.elements, &held)?;
        let (u_q, u_p) = (mesh.param_of(sq), mesh.param_of(sp));
        let q_hat = mesh.jet(u_q).position;
        let p_hat = mesh.jet(u_p).position;
        let direction = (q_hat - p_hat).normalize();
        let m = mesh.dim();

        let bp = mesh.basis_at(u_p);
        let mut load = Vec::with_capacity(8);
        for r in 0..4 {
            let j = (bp.first + r) % m;
            load.push((2 * j, bp.ders[0][r] * direction.x));
            load.push((2 * j + 1, bp.ders[0][r] * direction.y));
        }

        let bq = mesh.basis_at(u_q);
        let mut rows = Vec::new();
        for c in 0..2 {
            rows.push(Row {
                entries: (0..4)
                    .map(|r| (2 * ((bq.first + r) % m) + c, bq.ders[0][r]))
                    .collect(),
            });
        }
        // Tangent rows: cross(t, δ_s) with δ_s = δ_u / v, the rotation of the tangent.
        let tangent_row = |u: f64| {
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
        };
        rows.push(tangent_row(u_q));
        let tangent_q_row = Some(2);
        if model.support == Support::Clamped {
            rows.push(tangent_row(u_p));
        }
        let dense = (model.support == Support::MeanRotation).then(|| {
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
        });

        // Symbolic pass: interleave the cyclic blocks (0, 1, m−1, 2, m−2, …) so that the
        // periodic coupling becomes a band; each multiplier sits after its last block.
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
        let total = dofs + rows.len();
        let mut keys: Vec<(f64, usize)> = Vec::with_capacity(total);
        for i in 0..dofs {
            keys.push((block_rank[i / 2] as f64 + 0.1 * (i % 2) as f64, i));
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
        let mut position = vec![0usize; total];
        for (pos, &(_, i)) in keys.iter().enumerate() {
            position[i] = pos;
        }
        let mut bandwidth = 0usize;
        let mut firsts: Vec<usize> = mesh.points().iter().map(|q| q.basis.first).collect();
        firsts.dedup();
        for f in firsts {
            for a in 0..8 {
                for b in 0..8 {
                    let i = 2 * ((f + a / 2) % m) + a % 2;
                    let j = 2 * ((f + b / 2) % m) + b % 2;
                    bandwidth = bandwidth.max(position[i].abs_diff(position[j]));
                }
            }
        }
        for (k, row) in rows.iter().enumerate() {
            for &(i, _) in &row.entries {
                bandwidth = bandwidth.max(position[i].abs_diff(position[dofs + k]));
            }
        }

        let material = model.material;
        let ei = material.bending_stiffness();
        let ea = material.axial_stiffness() * l * l / ei;
        let mut sq_model = Self {
            mesh,
            support: model.support,
            bending: model.bending,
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
            tangent_q_row,
            dense,
            position,
            bandwidth,
            row_scale: 1.0,
        };
        // Balance the constraint rows against the largest stiffness entry.
        let zero = vec![0.0; dofs];
        let mut diag = vec![0.0; dofs];
        sq_model.for_each_point(&zero, |_, _, dens, idx, ders| {
            for (a, &i) in idx.iter().enumerate() {
                let (r, c) = (a / 2, a % 2);
                let (b1, b2) = (ders[1][r], ders[2][r]);
                diag[i] += b1 * b1 * dens.hessian[c][c]
                    + 2.0 * b1 * b2 * dens.hessian[c][2 + c]
                    + b2 * b2 * dens.hessian[2 + c][2 + c];
            }
        });
        let hmax = diag.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
        let cmax = sq_model
            .rows
            .iter()
            .flat_map(|r| r.entries.iter().map(|e| e.1.abs()))
            .fold(0.0f64, f64::max);
        if hmax > 0.0 && cmax > 0.0 {
            sq_model.row_scale = hmax / cmax;
        }
        Ok(sq_model)
    }

    /// Number of displacement unknowns (two per basis function).
    pub fn dof_count(&self) -> usize {
        2 * self.mesh.dim()
    }

    /// Number of scalar constraints (3, or 4 in `Clamped`).
    pub fn constraint_count(&self) -> usize {
        self.rows.len()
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
        let (r, _) = deformed_jet(self, &solution.dofs, self.mesh.param_of(s));
        Ok(self.to_physical(r))
    }

    pub(crate) fn to_physical(&self, v: Vec2) -> Vec2 {
        self.mesh.origin() + self.mesh.perimeter() * v
    }

    /// Calls `f(strains, jet index, density, dof indices, basis derivatives, ds)` at every
    /// quadrature point; `ds` scaling is applied inside the closure's caller.
    fn for_each_point(
        &self,
        x: &[f64],
        mut f: impl FnMut(
            f64,
            &crate::strain::Strains,
            &crate::strain::Density,
            &[usize; 8],
            &[[f64; 4]; 4],
        ),
    ) {
        let m = self.mesh.dim();
        for qp in self.mesh.points() {
            let b = &qp.basis;
            let mut idx = [0usize; 8];
            let mut du = Vec2::zeros();
            let mut duu = Vec2::zeros();
            for r in 0..4 {
                let j = (b.first + r) % m;
                idx[2 * r] = 2 * j;
                idx[2 * r + 1] = 2 * j + 1;
                let d = Vec2::new(x[2 * j], x[2 * j + 1]);
                du += b.ders[1][r] * d;
                duu += b.ders[2][r] * d;
            }
            let st = strains(&qp.geometry, self.bending, du, duu);
            let dens = density(&st, self.ea);
            let ds = qp.weight * qp.geometry.speed();
            f(ds, &st, &dens, &idx, &b.ders);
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
                let j = (b.first + r) % m;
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

    /// The active rows (with the dense row substituted), unscaled.
    pub(crate) fn active_rows(&self) -> Vec<&Row> {
        let mut rows: Vec<&Row> = self.rows.iter().collect();
        if let (Some(d), Some(k)) = (&self.dense, self.tangent_q_row) {
            rows[k] = d;
        }
        rows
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

    /// Assembles and factorises the KKT matrix [H + shift I, s Cᵀ; s C, 0] at `x`.
    pub(crate) fn factor_kkt(&self, x: &[f64], shift: f64) -> Option<Kkt> {
        let dofs = self.dof_count();
        let total = dofs + self.rows.len();
        let bw = self.bandwidth;
        let mut band = BandMatrix::zeros(total, bw, bw);
        let pos = &self.position;
        self.for_each_point(x, |ds, _, dens, idx, ders| {
            let block = element_hessian(dens, ders);
            for a in 0..8 {
                for b in 0..8 {
                    band.add(pos[idx[a]], pos[idx[b]], ds * block[a][b]);
                }
            }
        });
        if shift != 0.0 {
            for i in 0..dofs {
                band.add(pos[i], pos[i], shift);
            }
        }
        let s = self.row_scale;
        for (k, row) in self.rows.iter().enumerate() {
            for &(i, c) in &row.entries {
                band.add(pos[dofs + k], pos[i], s * c);
                band.add(pos[i], pos[dofs + k], s * c);
            }
        }
        let original = self.dense.is_some().then(|| band.clone());
        let lu = band.factor()?;
        let mut kkt = Kkt {
            lu,
            original,
            woodbury: None,
            position: self.position.clone(),
            dofs,
            scale: s,
        };
        if let (Some(d), Some(k)) = (&self.dense, self.tangent_q_row) {
            // Replace row/column `aux` (q's tangent) by the dense row: a rank-2 update.
            let aux = dofs + k;
            let mut dvec = vec![0.0; total];
            for &(i, c) in &d.entries {
                dvec[i] += s * c;
            }
            for &(i, c) in &self.rows[k].entries {
                dvec[i] -= s * c;
            }
            let mut e = vec![0.0; total];
            e[aux] = 1.0;
            let z1 = kkt.solve_plain(&e);
            let z2 = kkt.solve_plain(&dvec);
            let cap = [
                [1.0 + dot(&dvec, &z1), dot(&dvec, &z2)],
                [z1[aux], 1.0 + z2[aux]],
            ];
            let det = cap[0][0] * cap[1][1] - cap[0][1] * cap[1][0];
            // Cancellation in the 2 × 2 determinant is what would make it singular.
            let size = (cap[0][0] * cap[1][1]).abs() + (cap[0][1] * cap[1][0]).abs();
            if !det.is_finite() || det.abs() <= 1e-12 * size {
                return None;
            }
            let inv = [
                [cap[1][1] / det, -cap[0][1] / det],
                [-cap[1][0] / det, cap[0][0] / det],
            ];
            kkt.woodbury = Some(Woodbury {
                aux,
                d: dvec,
                z1,
                z2,
                inv,
                det_negative: det < 0.0,
            });
        }
        Some(kkt)
    }

    /// The expected sign of det(KKT) when the reduced Hessian is positive definite: (−1)^m.
    pub(crate) fn stable_det_negative(&self) -> bool {
        self.rows.len() % 2 == 1
    }
}

/// The 8 × 8 Hessian block of one quadrature point (per unit ds) in the unknowns of its four
/// basis functions, from the density Hessian in y = (δ_u, δ_uu).
fn element_hessian(dens: &crate::strain::Density, ders: &[[f64; 4]; 4]) -> [[f64; 8]; 8] {
    // out = Jᵀ H J with J the 4 × 8 map from the unknowns to y = (δ_u, δ_uu): each column of J
    // has two non-zeros (B'_r and B''_r), so form G = H J first (64 products, then 128).
    let h = &dens.hessian;
    let mut g = [[0.0; 8]; 4];
    for k in 0..4 {
        for r in 0..4 {
            let (b1, b2) = (ders[1][r], ders[2][r]);
            for c in 0..2 {
                g[k][2 * r + c] = h[k][c] * b1 + h[k][2 + c] * b2;
            }
        }
    }
    let mut out = [[0.0; 8]; 8];
    for ra in 0..4 {
        let (a1, a2) = (ders[1][ra], ders[2][ra]);
        for ca in 0..2 {
            let row = &mut out[2 * ra + ca];
            for col in 0..8 {
                row[col] = a1 * g[ca][col] + a2 * g[2 + ca][col];
            }
        }
    }
    out
}

#[derive(Debug, Clone)]
struct Woodbury {
    aux: usize,
    d: Vec<f64>,
    z1: Vec<f64>,
    z2: Vec<f64>,
    inv: [[f64; 2]; 2],
    det_negative: bool,
}

/// A factorised KKT matrix (unknowns in natural order: dofs, then scaled multipliers).
#[derive(Debug, Clone)]
pub(crate) struct Kkt {
    lu: BandLu,
    /// The unfactorised band, kept for iterative refinement when a Woodbury update is used.
    original: Option<BandMatrix>,
    woodbury: Option<Woodbury>,
    position: Vec<usize>,
    dofs: usize,
    scale: f64,
}

impl Kkt {
    fn solve_plain(&self, rhs: &[f64]) -> Vec<f64> {
        let mut b = vec![0.0; rhs.len()];
        for (i, &v) in rhs.iter().enumerate() {
            b[self.position[i]] = v;
        }
        self.lu.solve_in_place(&mut b);
        (0..rhs.len()).map(|i| b[self.position[i]]).collect()
    }

    /// Solves with the updated matrix (band plus the Woodbury rank-2 term, if any).
    fn solve_updated(&self, rhs: &[f64]) -> Vec<f64> {
        let mut y = self.solve_plain(rhs);
        if let Some(w) = &self.woodbury {
            let vy = [dot(&w.d, &y), y[w.aux]];
            let c = [
                w.inv[0][0] * vy[0] + w.inv[0][1] * vy[1],
                w.inv[1][0] * vy[0] + w.inv[1][1] * vy[1],
            ];
            for i in 0..y.len() {
                y[i] -= w.z1[i] * c[0] + w.z2[i] * c[1];
            }
        }
        y
    }

    /// Solves KKT [dx; μ] = [r_x; r_c] for natural-order right-hand sides, where the constraint
    /// part is in unscaled units; returns dx and the (unscaled) multipliers λ.
    pub(crate) fn solve(&self, r_x: &[f64], r_c: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let mut rhs = r_x.to_vec();
        rhs.extend(r_c.iter().map(|v| v * self.scale));
        let mut y = self.solve_updated(&rhs);
        if let (Some(w), Some(a)) = (&self.woodbury, &self.original) {
            // The rank-2 correction cancels large terms (its capacitance entries reach 1e16
            // because the rotation mode is soft): two steps of iterative refinement restore
            // the accuracy of the banded solve.
            for _ in 0..2 {
                let mut permuted = vec![0.0; y.len()];
                for (i, &v) in y.iter().enumerate() {
                    permuted[self.position[i]] = v;
                }
                let ap = a.mul(&permuted);
                let (dy, ya) = (dot(&w.d, &y), y[w.aux]);
                let mut r = vec![0.0; y.len()];
                for i in 0..y.len() {
                    r[i] = rhs[i] - ap[self.position[i]] - w.d[i] * ya;
                }
                r[w.aux] -= dy;
                let corr = self.solve_updated(&r);
                for (yi, ci) in y.iter_mut().zip(&corr) {
                    *yi += ci;
                }
            }
        }
        let lambda = y[self.dofs..].iter().map(|v| v * self.scale).collect();
        y.truncate(self.dofs);
        (y, lambda)
    }

    /// Whether det(KKT) < 0.
    pub(crate) fn determinant_is_negative(&self) -> bool {
        let w = self.woodbury.as_ref().is_some_and(|w| w.det_negative);
        self.lu.determinant_is_negative() != w
    }
}

pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Gaussian elimination with partial pivoting for a small dense system.
fn solve_small(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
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
