//! One squeeze G(p, q): mesh, constraints, dead load, and the total potential energy with its
//! exact gradient and Hessian (assembled into a banded KKT matrix).

// Index loops follow the block formulas of `docs/mechanics.md` §4.
#![allow(clippy::needless_range_loop)]

use std::sync::Arc;

use grasp_fem_linear::fem::low_level::mesh::Mesh as FemMesh;
use grasp_fem_linear::{ContactModel, Material};
use grasp_geom::{Contour, CubicBSpline, Vec2};

use crate::error::NonlinearError;
use crate::kkt::Layout;
use crate::mesh::Mesh;
use crate::strain::Bending;

/// How the fingers hold the loop in the nonlinear model: one of the linear layer's
/// [`ContactModel`]s, or the paper's Fig. 6 support that only the nonlinear model offers.
///
/// Every support fixes q (two scalar constraints, δ(q) = 0) and removes the rigid rotation with
/// one more scalar constraint; `Clamped` adds a fourth. In the nonlinear model:
/// - [`ContactModel::Clamped`], the paper's (C1)+(C2): the tangents at q and at p do not
///   rotate, r'(q) × t(q) = 0 and r'(p) × t(p) = 0 (both exactly linear in δ);
/// - [`ContactModel::Point`], physical point contact: q's tangent is held (r'(q) × t(q) = 0),
///   p's is free. The holding couple at q is the (G2) residual.
///
/// [`Support::Clamped`] and [`Support::Point`] name the first two (and match them in patterns).
///
/// ```
/// use grasp_fem_linear::ContactModel;
/// use grasp_fem_nonlinear::Support;
/// assert_eq!(Support::from(ContactModel::Point), Support::Point);
/// assert_eq!(Support::Point.contact_model(), Some(ContactModel::Point));
/// assert_eq!(Support::MeanRotation.contact_model(), None);
/// assert_eq!(Support::MeanRotation.name(), "mean_rotation");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Support {
    /// A contact model shared with the linear layer.
    Contact(ContactModel),
    /// Footnote 5 of the paper (its Fig. 6): both contact tangents free; rotation is removed by
    /// the mean-rotation (Tisserand) condition ∫ (σ − q) × δ ds = 0 about q.
    MeanRotation,
}

#[allow(non_upper_case_globals)]
impl Support {
    /// [`ContactModel::Clamped`]: both contact tangents held (the paper's).
    pub const Clamped: Support = Support::Contact(ContactModel::Clamped);
    /// [`ContactModel::Point`]: q's tangent held, p's free.
    pub const Point: Support = Support::Contact(ContactModel::Point);
}

impl Default for Support {
    fn default() -> Self {
        Support::Contact(ContactModel::default())
    }
}

impl From<ContactModel> for Support {
    fn from(m: ContactModel) -> Self {
        Support::Contact(m)
    }
}

impl Support {
    /// Lower-case name, as used in files and on the command line (the contact model's name
    /// for a contact model).
    pub fn name(self) -> &'static str {
        match self {
            Support::Contact(m) => m.name(),
            Support::MeanRotation => "mean_rotation",
        }
    }

    /// The linear layer's contact model this support is, if it is one.
    pub fn contact_model(self) -> Option<ContactModel> {
        match self {
            Support::Contact(m) => Some(m),
            Support::MeanRotation => None,
        }
    }
}

/// Serialised by name (`clamped`, `point`, `mean_rotation`), as before the contact models
/// were shared.
#[cfg(feature = "serde")]
impl serde::Serialize for Support {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

#[cfg(feature = "serde")]
impl<'de> serde::Deserialize<'de> for Support {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = <std::borrow::Cow<'de, str>>::deserialize(d)?;
        match name.as_ref() {
            "clamped" => Ok(Support::Clamped),
            "point" => Ok(Support::Point),
            "mean_rotation" => Ok(Support::MeanRotation),
            other => Err(serde::de::Error::unknown_variant(
                other,
                &["clamped", "point", "mean_rotation"],
            )),
        }
    }
}

/// A shape, a material and a mesh size: the nonlinear model of one loop.
#[derive(Debug, Clone)]
pub struct NonlinearModel {
    contour: Contour,
    material: Material,
    elements: usize,
    /// The FEM mesh of the contour, built once and shared by every squeeze.
    mesh: Arc<FemMesh>,
    /// Its curve in units of the perimeter, origin at σ(0).
    geometry: Arc<CubicBSpline>,
    support: Support,
    bending: Bending,
}

impl NonlinearModel {
    /// A model with `elements` finite elements and the default [`Bending::Objective`].
    ///
    /// Builds the FEM mesh of `contour` (the resampled curve) once; every
    /// [`NonlinearModel::squeeze`] only adds its contact knots and quadrature.
    ///
    /// # Errors
    /// [`NonlinearError::Fem`] for an invalid material or a resampled curve that is rejected
    /// (e.g. self-intersecting on a very coarse mesh), [`NonlinearError::TooFewElements`].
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
        let mesh = Arc::new(FemMesh::new(&contour, elements)?);
        let geometry = Arc::new(mesh.spline_in_frame(contour.point(0.0), contour.perimeter())?);
        Ok(Self {
            contour,
            material,
            elements,
            mesh,
            geometry,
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
        Squeeze::new(
            SqueezeSetup {
                fem: Arc::clone(&self.mesh),
                geometry: Arc::clone(&self.geometry),
                origin: self.contour.point(0.0),
                support: self.support,
                bending: self.bending,
                material: self.material,
            },
            s_q,
            s_p,
            None,
        )
    }

    /// The FEM mesh of the contour (physical units), shared by every squeeze of the model.
    pub fn fem_mesh(&self) -> &FemMesh {
        &self.mesh
    }
}

/// What a squeeze needs of its model: the shared mesh and the mechanics.
#[derive(Debug, Clone)]
struct SqueezeSetup {
    fem: Arc<FemMesh>,
    geometry: Arc<CubicBSpline>,
    origin: Vec2,
    support: Support,
    bending: Bending,
    material: Material,
}

/// [`Contour::wrap`] from the perimeter alone (the same arithmetic, so the same bits).
fn wrap(s: f64, l: f64) -> f64 {
    let w = s.rem_euclid(l);
    if w >= l { 0.0 } else { w }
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
    fn new(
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
        if model.support != Support::MeanRotation {
            rows.push(tangent_row(u_q));
        }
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

        // Symbolic pass: the band layout of the KKT matrix, once.
        let far = (bq.first + 1 + m / 2) % m;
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

    /// Moves the pushing finger to p = σ(s_p), q staying where it is: the model's mesh is
    /// reused, the quadrature points are evaluated again only near the knots that moved, and
    /// the constraint rows and band layout are rebuilt. The result is the squeeze that [`NonlinearModel::squeeze`] builds
    /// for (s_q, s_p), bit for bit. On error `self` is unchanged.
    ///
    /// # Errors
    /// As [`NonlinearModel::squeeze`].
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
