//! [`FemEngine`]: the FEM behind the [`LinearEngine`] trait, pair solves with contact knots,
//! and the O(N) fixed-finger sweep on the uniform mesh.

use grasp_geom::{Contour, Vec2, cross};
use rayon::prelude::*;
use std::sync::OnceLock;

use nalgebra::{Matrix2, SMatrix};

use super::low_level::assembly::{PeriodicBandMatrix, assemble_stiffness};
use super::low_level::basis::PeriodicBasis;
use super::low_level::constraint::{
    BorderRow, ConstrainedSystem, MovedSupport, NodeForm, SharedSystem,
};
use super::low_level::element::strains;
use super::low_level::mesh::{ContactKnot, Discretisation, Mesh, RotationRow, ValueRow};
use crate::{
    Compliance, ContactModel, EngineKind, FemError, FixedFinger, LinearEngine, MIN_SEPARATION,
    Material,
};

/// Largest |ε| up to which a solution is reported as inside linear theory's range.
pub const LINEAR_STRAIN_LIMIT: f64 = 1e-2;
/// Largest |φ| (radians) up to which a solution is reported as inside linear theory's range.
pub const LINEAR_ROTATION_LIMIT: f64 = 0.1;
/// C in the fourth-order part of the fixed finger's (G2) bound, C (L max|κ| / N)⁴
/// (`docs/mechanics.md` §2.3).
const DISCRETISATION_CONSTANT: f64 = 4.0;
/// Smallest element count [`FemEngine::accurate_elements`] reports.
const MIN_ACCURATE_SEARCH: usize = 8;

/// The displacement space of the fixed-finger sweep ([`LinearEngine::fixed_finger`],
/// [`FemEngine::sweep`]), on the N-element mesh of the resampled curve.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub enum SweepSpace {
    /// C¹ cubics, a double knot at every node (2N dof blocks): the moment may jump at any
    /// node, so contacts at nodes are represented exactly and B and the (G2) sine converge at
    /// fourth order in both contact models. Between nodes the fixed finger interpolates the
    /// node values (cubic Lagrange in s), which keeps that order. The default.
    #[default]
    Hermite,
    /// C² cubic B-splines on the nodes (N dof blocks): the paper's discretisation. A held
    /// tangent cannot carry its moment jump, so in `Clamped` B and the sine converge like 1/N
    /// (`docs/mechanics.md` §2.3); in `Point` the sine still converges fast.
    Spline,
}

/// The cubic B-spline FEM of one shape, material and contact model on an N-element mesh.
///
/// - [`FemEngine::solve`] and [`LinearEngine::compliance`] solve one finger pair on the mesh
///   refined with contact knots (the contact couples are carried, so both models converge at
///   fourth order in N);
/// - [`LinearEngine::fixed_finger`] factorises the mesh's fixed-finger space once for q and
///   then answers any p in O(1) (the paper's method made fast). In the default
///   [`SweepSpace::Hermite`] it is fourth order for contacts at nodes and, by interpolation,
///   between them; the paper's [`SweepSpace::Spline`] has an O(1/N) error in `Clamped`
///   (`docs/mechanics.md` §2.3).
///
/// ```
/// use grasp_fem_linear::fem::FemEngine;
/// use grasp_fem_linear::{ContactModel, LinearEngine, Material};
/// use grasp_geom::{Circle, Contour, Vec2};
/// let r = 4e-3;
/// let ring = Contour::new(Circle::new(Vec2::zeros(), r)?)?;
/// let material = Material::new(1e6, 1e-4, 1e-4)?;
/// let fem = FemEngine::new(ring, material, ContactModel::Clamped, 64)?;
/// let c = fem.compliance(0.0, std::f64::consts::PI * r)?;
/// let pi = std::f64::consts::PI;
/// let (ei, ea) = (material.bending_stiffness(), material.axial_stiffness());
/// let want = (pi / 4.0 - 2.0 / pi) * r.powi(3) / ei + pi / 4.0 * r / ea;
/// let u = c.direction();
/// assert!(((c.matrix * u).dot(&u) / want - 1.0).abs() < 5e-4); // 3e-5 measured
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct FemEngine {
    user: Contour,
    material: Material,
    model: ContactModel,
    space: SweepSpace,
    mesh: Mesh,
    uniform: Discretisation,
    uniform_k: PeriodicBandMatrix,
    /// Scalar lower band of `uniform_k` (each q's factorisation reads it).
    uniform_band: Vec<[f64; 8]>,
    /// Length unit L of the dimensionless solve (mesh perimeter).
    length: f64,
    /// EA L² / EI.
    axial_ratio: f64,
    /// L max |κ| over the mesh's quadrature points (how finely N elements resolve the shape).
    curvature_scale: f64,
    /// Curve data at the uniform mesh's nodes, built on the first sweep (see [`UniformNode`]).
    nodes: OnceLock<Vec<UniformNode>>,
    /// The uniform mesh's stiffness factorised once for every still finger, built on the
    /// first fixed finger.
    shared: OnceLock<Result<SharedSystem, FemError>>,
    /// The node functionals' forms with the shared factorisation, one per node (built with
    /// the first grid compliance).
    forms: OnceLock<Vec<NodeForm>>,
}

/// What the sweep needs at node i of the uniform mesh (s = i L/N), evaluated once per engine
/// with the same calls as the generic path, so that the sweep's results are unchanged.
#[derive(Debug, Clone, Copy)]
struct UniformNode {
    s: f64,
    p: Vec2,
    vp: ValueRow,
    cp: RotationRow,
}

impl FemEngine {
    /// The engine with `n_elements` elements and the default fixed-finger space,
    /// [`SweepSpace::Hermite`].
    ///
    /// # Errors
    /// [`FemError::InvalidMaterial`], [`FemError::TooFewElements`], [`FemError::Geom`].
    ///
    /// ```
    /// use grasp_fem_linear::fem::FemEngine;
    /// use grasp_fem_linear::{ContactModel, FemError, LinearEngine, Material};
    /// use grasp_geom::{Circle, Contour, Vec2};
    /// let ring = Contour::new(Circle::new(Vec2::zeros(), 4e-3)?)?;
    /// let m = Material::new(1e6, 1e-4, 1e-4)?;
    /// let coarse = FemEngine::new(ring.clone(), m, ContactModel::Point, 32)?;
    /// let fine = FemEngine::new(ring.clone(), m, ContactModel::Point, 64)?;
    /// // The stated (G2) error bound falls with the mesh (fourth order while discretisation
    /// // dominates), and a mesh needs a minimum number of elements.
    /// assert!(fine.g2_sine_error_bound() < coarse.g2_sine_error_bound());
    /// assert!(matches!(
    ///     FemEngine::new(ring, m, ContactModel::Point, 2),
    ///     Err(FemError::TooFewElements { got: 2, .. })
    /// ));
    /// # Ok::<(), FemError>(())
    /// ```
    pub fn new(
        contour: Contour,
        material: Material,
        model: ContactModel,
        n_elements: usize,
    ) -> Result<Self, FemError> {
        Self::with_space(contour, material, model, n_elements, SweepSpace::default())
    }

    /// The engine with `n_elements` elements whose fixed finger works in `space`.
    ///
    /// # Errors
    /// As [`FemEngine::new`].
    pub fn with_space(
        contour: Contour,
        material: Material,
        model: ContactModel,
        n_elements: usize,
        space: SweepSpace,
    ) -> Result<Self, FemError> {
        material.validate()?;
        let mesh = Mesh::new(&contour, n_elements)?;
        let length = mesh.contour().perimeter();
        let axial_ratio =
            material.axial_stiffness() * length * length / material.bending_stiffness();
        let uniform = mesh.discretise(match space {
            SweepSpace::Hermite => mesh.hermite_basis(),
            SweepSpace::Spline => mesh.uniform_basis(),
        });
        let curvature_scale = uniform
            .points()
            .iter()
            .map(|q| q.geometry.curvature.abs())
            .fold(0.0, f64::max)
            * length;
        let uniform_k = assemble_stiffness(&uniform, axial_ratio, length);
        let uniform_band = uniform_k.lower_band();
        Ok(Self {
            user: contour,
            material,
            model,
            space,
            mesh,
            uniform,
            uniform_k,
            uniform_band,
            length,
            axial_ratio,
            curvature_scale,
            nodes: OnceLock::new(),
            shared: OnceLock::new(),
            forms: OnceLock::new(),
        })
    }

    /// The discretisation part of [`LinearEngine::g2_sine_error_bound`] for a mesh of `n`
    /// elements of this shape: C (L max|κ| / n)⁴, or 10 / n for [`SweepSpace::Spline`] in
    /// `Clamped`.
    pub fn discretisation_bound(&self, n: usize) -> f64 {
        let n = n.max(1) as f64;
        match (self.space, self.model) {
            (SweepSpace::Spline, ContactModel::Clamped) => 10.0 / n,
            _ => DISCRETISATION_CONSTANT * (self.curvature_scale / n).powi(4),
        }
    }

    /// The rounding part of [`LinearEngine::g2_sine_error_bound`] for `n` elements:
    /// 16 ε ((EA L² / EI) n + n³), the condition estimate of the solve times the unit roundoff.
    pub fn rounding_bound(&self, n: usize) -> f64 {
        let n = n as f64;
        16.0 * f64::EPSILON * (self.axial_ratio * n + n.powi(3))
    }

    /// The largest element count at which the estimated rounding error does not exceed the
    /// discretisation error (beyond it a finer mesh makes the (G2) residual worse, not better).
    /// The rounding part grows with N and the discretisation part falls, so this is where
    /// they cross.
    pub fn accurate_elements(&self) -> usize {
        let ok = |n: usize| self.rounding_bound(n) <= self.discretisation_bound(n);
        if !ok(MIN_ACCURATE_SEARCH) {
            return MIN_ACCURATE_SEARCH;
        }
        let (mut lo, mut hi) = (MIN_ACCURATE_SEARCH, 2 * MIN_ACCURATE_SEARCH);
        while ok(hi) {
            lo = hi;
            if hi > usize::MAX / 4 {
                return hi;
            }
            hi *= 2;
        }
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if ok(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// Whether this mesh is finer than [`FemEngine::accurate_elements`]: its stated error is
    /// then mostly rounding.
    pub fn rounding_dominates(&self) -> bool {
        let n = self.mesh.n_elements();
        self.rounding_bound(n) > self.discretisation_bound(n)
    }

    /// The node table of the uniform mesh, built once.
    fn uniform_nodes(&self) -> Result<&[UniformNode], FemError> {
        if let Some(nodes) = self.nodes.get() {
            return Ok(nodes);
        }
        let n = self.mesh.n_elements();
        let h = self.user.perimeter() / n as f64;
        let nodes = (0..n)
            .map(|i| {
                let s = i as f64 * h;
                let u = self.mesh.param_at_user_arc_length(s)?;
                Ok(UniformNode {
                    s,
                    p: self.user.point(s),
                    vp: self.uniform.value_row(u),
                    cp: self.scaled_rotation_row(&self.uniform, u),
                })
            })
            .collect::<Result<Vec<_>, FemError>>()?;
        Ok(self.nodes.get_or_init(|| nodes))
    }

    /// The mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// The space of the fixed-finger sweep.
    pub fn space(&self) -> SweepSpace {
        self.space
    }

    /// Stiffness of the uniform mesh, dimensionless (lengths over L, stiffness over EI).
    pub fn uniform_stiffness(&self) -> &PeriodicBandMatrix {
        &self.uniform_k
    }

    /// Quadrature of the uniform mesh.
    pub fn uniform_discretisation(&self) -> &Discretisation {
        &self.uniform
    }

    /// Length unit of the dimensionless system (the mesh perimeter).
    pub fn length_scale(&self) -> f64 {
        self.length
    }

    /// Compliance unit L³/EI (m/N) of the dimensionless system.
    fn compliance_unit(&self) -> f64 {
        self.length.powi(3) / self.material.bending_stiffness()
    }

    /// [`FemError::CoincidentContacts`] unless the contacts are more than [`MIN_SEPARATION`]
    /// of the perimeter apart (cyclically).
    fn check_separation(&self, s_q: f64, s_p: f64) -> Result<(), FemError> {
        let l = self.user.perimeter();
        let gap = (s_p - s_q).rem_euclid(l);
        if gap.min(l - gap) <= MIN_SEPARATION * l {
            return Err(FemError::CoincidentContacts { s_q, s_p });
        }
        Ok(())
    }

    /// Checks a pair and locates it on the mesh: (u_q, u_p, q, p).
    fn locate_pair(&self, s_q: f64, s_p: f64) -> Result<(f64, f64, Vec2, Vec2), FemError> {
        for (name, v) in [("s_q", s_q), ("s_p", s_p)] {
            if !v.is_finite() {
                return Err(FemError::NonFinite { name, value: v });
            }
        }
        self.check_separation(s_q, s_p)?;
        let u_q = self.mesh.param_at_user_arc_length(s_q)?;
        let u_p = self.mesh.param_at_user_arc_length(s_p)?;
        Ok((u_q, u_p, self.user.point(s_q), self.user.point(s_p)))
    }

    /// Constraint rows at q (two value rows, one rotation row) over the border blocks.
    fn q_rows(&self, disc: &Discretisation, u_q: f64) -> (usize, [BorderRow; 3]) {
        let v = disc.value_row(u_q);
        let r = self.scaled_rotation_row(disc, u_q);
        let mut rows = [[0.0; 8]; 3];
        for j in 0..4 {
            rows[0][2 * j] = v.coeffs[j];
            rows[1][2 * j + 1] = v.coeffs[j];
            rows[2][2 * j] = r.coeffs[j].x;
            rows[2][2 * j + 1] = r.coeffs[j].y;
        }
        (v.first, rows)
    }

    /// Rotation row for dimensionless dofs (δ/L against s/L).
    fn scaled_rotation_row(&self, disc: &Discretisation, u: f64) -> RotationRow {
        let mut r = disc.rotation_row(&self.mesh, u);
        for c in &mut r.coeffs {
            *c *= self.length;
        }
        r
    }

    /// As [`FemEngine::scaled_rotation_row`], the left limit at a knot.
    fn scaled_rotation_row_left(&self, disc: &Discretisation, u: f64) -> RotationRow {
        let mut r = disc.rotation_row_left(&self.mesh, u);
        for c in &mut r.coeffs {
            *c *= self.length;
        }
        r
    }

    /// Factorises the mesh refined with contact knots for one pair and returns the unit-load
    /// responses.
    ///
    /// Each contact gets a triple knot: the field is only C⁰ there, so that the membrane strain
    /// ε = t·δ' can jump with the axial force (a finger's force has a component along the
    /// tangent) and, in `Clamped`, the bending moment with the couple. The rotation φ = n·δ'
    /// is kept continuous by one constraint per contact (without it a triple knot is a hinge),
    /// imposed with p's held tangent in `Clamped` as generalised forces on the q-constrained
    /// system (a Schur complement of at most 3 × 3); `docs/mechanics.md` §2.
    fn pair(&self, u_q: f64, u_p: f64) -> Result<PairResponse, FemError> {
        let basis = self.mesh.basis_with_contacts(&[
            ContactKnot {
                u: u_q,
                multiplicity: 3,
            },
            ContactKnot {
                u: u_p,
                multiplicity: 3,
            },
        ])?;
        let disc = self.mesh.discretise(basis);
        let k = assemble_stiffness(&disc, self.axial_ratio, self.length);
        let (first, rows) = self.q_rows(&disc, u_q);
        let system = ConstrainedSystem::new(&k, first, &rows, false)?;
        let m = disc.n_blocks();
        let vp = disc.value_row(u_p);
        let mut cols = Vec::with_capacity(2);
        for dir in [Vec2::x(), Vec2::y()] {
            let mut b = vec![0.0; 2 * m];
            vp.add_load(dir, &mut b);
            cols.push(system.solve(&b));
        }
        // Constraint rows d_i · x = 0: φ continuous at q and at p; p's tangent held in Clamped.
        let mut extra = Vec::with_capacity(3);
        for u in [u_q, u_p] {
            let mut d = vec![0.0; 2 * m];
            self.scaled_rotation_row(&disc, u).add_load(1.0, &mut d);
            let mut left = self.scaled_rotation_row_left(&disc, u);
            left.coeffs.iter_mut().for_each(|c| *c = -*c);
            left.add_load(1.0, &mut d);
            extra.push(d);
        }
        if self.model == ContactModel::Clamped {
            let mut d = vec![0.0; 2 * m];
            self.scaled_rotation_row(&disc, u_p).add_load(1.0, &mut d);
            extra.push(d);
        }
        let responses: Vec<(Vec<f64>, Vec<f64>)> = extra.iter().map(|d| system.solve(d)).collect();
        let nc = extra.len();
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let schur = nalgebra::DMatrix::from_fn(nc, nc, |i, j| dot(&extra[i], &responses[j].0));
        let schur = schur
            .cholesky()
            .filter(|c| c.l().iter().all(|v| v.is_finite()))
            .ok_or(FemError::Singular {
                what: "rotation constraints at the contacts",
            })?;
        let orientation = self.mesh.contour().orientation().sign();
        let mut couple_p = Vec2::zeros();
        for (i, (x, l)) in cols.iter_mut().enumerate() {
            // Generalised forces ν_j d_j make every d_i · x vanish.
            let r = nalgebra::DVector::from_fn(nc, |j, _| -dot(&extra[j], x));
            let nu = schur.solve(&r);
            for (j, (xj, lj)) in responses.iter().enumerate() {
                x.iter_mut().zip(xj).for_each(|(a, b)| *a += nu[j] * b);
                l.iter_mut().zip(lj).for_each(|(a, b)| *a += nu[j] * b);
            }
            // The continuity forces are internal (equal and opposite on the two sides); the
            // held tangent's force is p's couple.
            if self.model == ContactModel::Clamped {
                couple_p[i] = orientation * nu[2];
            }
        }
        let couple_q = Vec2::new(-orientation * cols[0].1[2], -orientation * cols[1].1[2]);
        let [(x0, _), (x1, _)] = <[(Vec<f64>, Vec<f64>); 2]>::try_from(cols)
            .map_err(|_| FemError::Singular { what: "pair solve" })?;
        Ok(PairResponse {
            disc,
            k,
            columns: [x0, x1],
            couple_q,
            couple_p,
            u_p,
        })
    }

    fn compliance_from_pair(
        &self,
        s_q: f64,
        s_p: f64,
        q: Vec2,
        p: Vec2,
        r: &PairResponse,
    ) -> Compliance {
        let vp = r.disc.value_row(r.u_p);
        let c0 = vp.apply(&r.columns[0]);
        let c1 = vp.apply(&r.columns[1]);
        // Not symmetrised: symmetry of B is a property to test, not to impose.
        let b = Matrix2::from_columns(&[c0, c1]) * self.compliance_unit();
        Compliance {
            s_q,
            s_p,
            q,
            p,
            matrix: b,
            couple_q: r.couple_q * self.length,
            couple_p: r.couple_p * self.length,
        }
    }

    /// Solves one pair squeezed by `force` (N) along u = (q − p)/|q − p|, on the mesh refined
    /// with contact knots.
    ///
    /// # Errors
    /// [`FemError::InvalidForce`], [`FemError::NonFinite`], [`FemError::CoincidentContacts`],
    /// [`FemError::Singular`].
    ///
    /// ```
    /// use grasp_fem_linear::exact::ExactEngine;
    /// use grasp_fem_linear::fem::FemEngine;
    /// use grasp_fem_linear::{ContactModel, FemError, Material};
    /// use grasp_geom::{Contour, Ellipse, Vec2};
    /// let oval = Contour::new(Ellipse::new(Vec2::zeros(), 6e-3, 4e-3)?)?;
    /// let m = Material::new(1e6, 1e-4, 1e-4)?;
    /// let l = oval.perimeter();
    /// let (s_q, s_p, f) = (0.1 * l, 0.55 * l, 1e-7);
    /// let fem = FemEngine::new(oval.clone(), m, ContactModel::Clamped, 128)?;
    /// let exact = ExactEngine::new(oval, m, ContactModel::Clamped)?;
    /// let d_fem = fem.solve(s_q, s_p, f)?.displacement_p();
    /// let d_exact = exact.solve(s_q, s_p, f)?.displacement_p();
    /// // The mesh converges to the exact curved beam (fourth order; 128 elements here).
    /// assert!((d_fem - d_exact).norm() < 1e-5 * d_exact.norm());
    /// assert!(matches!(fem.solve(s_q, s_q, f), Err(FemError::CoincidentContacts { .. })));
    /// # Ok::<(), FemError>(())
    /// ```
    pub fn solve(&self, s_q: f64, s_p: f64, force: f64) -> Result<FemSolution<'_>, FemError> {
        if !(force.is_finite() && force > 0.0) {
            return Err(FemError::InvalidForce { value: force });
        }
        let (u_q, u_p, q, p) = self.locate_pair(s_q, s_p)?;
        let r = self.pair(u_q, u_p)?;
        let compliance = self.compliance_from_pair(s_q, s_p, q, p, &r);
        let load = force * compliance.direction();
        // Dimensionless load F L²/EI; dofs δ/L.
        let f = load * self.length * self.length / self.material.bending_stiffness();
        let dofs: Vec<f64> = r.columns[0]
            .iter()
            .zip(&r.columns[1])
            .map(|(a, b)| f.x * a + f.y * b)
            .collect();
        let energy = r.k.energy(&dofs) * self.material.bending_stiffness() / self.length;
        let (mut max_strain, mut max_rotation) = (0.0f64, 0.0f64);
        let m = r.disc.n_blocks();
        for qp in r.disc.points() {
            let local: [f64; 8] =
                std::array::from_fn(|i| dofs[2 * ((qp.first + i / 2) % m) + i % 2]);
            let (eps, phi, _) = strains(qp, &local, self.length);
            max_strain = max_strain.max(eps.abs());
            max_rotation = max_rotation.max(phi.abs());
        }
        Ok(FemSolution {
            engine: self,
            compliance,
            load,
            disc: r.disc,
            dofs,
            energy,
            couple_q: r.couple_q.dot(&load) * self.length,
            couple_p: r.couple_p.dot(&load) * self.length,
            max_strain,
            max_rotation,
            u_q,
            u_p,
        })
    }

    /// B at every node p ≠ q for q at node `node_q` of the uniform mesh, in O(N) total after
    /// one factorisation (the synthesis sweep). Entry k − 1 is p at node `(node_q + k) mod N`.
    ///
    /// # Errors
    /// [`FemError::NonFinite`] carrying `node_q` when it is not below N (the error enum has no
    /// index variant); [`FemError::Singular`] from the factorisation.
    ///
    /// ```
    /// use grasp_fem_linear::fem::FemEngine;
    /// use grasp_fem_linear::{ContactModel, LinearEngine, Material};
    /// use grasp_geom::{Contour, Ellipse, Vec2};
    /// let shape = Contour::new(Ellipse::new(Vec2::zeros(), 0.012, 0.007)?)?;
    /// let fem = FemEngine::new(shape, Material::new(1e6, 1e-4, 1e-4)?, ContactModel::Point, 40)?;
    /// let row = fem.sweep(0)?;
    /// assert_eq!(row.len(), 39);
    /// // p at node 20 is the far end of the major axis: a grasp by symmetry.
    /// assert!(row[19].g2_sine().abs() < 1e-9 && row[19].moves_toward_q());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn sweep(&self, node_q: usize) -> Result<Vec<Compliance>, FemError> {
        let n = self.mesh.n_elements();
        if node_q >= n {
            return Err(FemError::NonFinite {
                name: "node_q",
                value: node_q as f64,
            });
        }
        let nodes = self.uniform_nodes()?;
        let finger = self.uniform_finger(nodes[node_q].s)?;
        (1..n)
            .map(|k| {
                let node = (node_q + k) % n;
                finger.grid_compliance(node, n, nodes[node].s)
            })
            .collect()
    }

    /// The fixed finger on the uniform mesh (see [`LinearEngine::fixed_finger`]).
    ///
    /// # Errors
    /// [`FemError::NonFinite`], [`FemError::Singular`].
    pub fn uniform_finger(&self, s_q: f64) -> Result<UniformFinger<'_>, FemError> {
        if !s_q.is_finite() {
            return Err(FemError::NonFinite {
                name: "s_q",
                value: s_q,
            });
        }
        let u_q = self.mesh.param_at_user_arc_length(s_q)?;
        let (first, rows) = self.q_rows(&self.uniform, u_q);
        let system = self.shared_system()?.support(first, &rows)?;
        Ok(UniformFinger {
            engine: self,
            s_q,
            q: self.user.point(s_q),
            system,
        })
    }

    /// The uniform mesh's stiffness with the support at s = 0, factorised once; every fixed
    /// finger reads its own support's system from it (`docs/mechanics.md` §2.2).
    fn shared_system(&self) -> Result<&SharedSystem, FemError> {
        self.shared
            .get_or_init(|| {
                let (first, rows) = self.q_rows(&self.uniform, 0.0);
                SharedSystem::new(&self.uniform_band, first, &rows)
            })
            .as_ref()
            .map_err(Clone::clone)
    }

    /// The forms of every node's functionals with the shared factorisation, built once (in
    /// parallel; each node's is independent of the others).
    fn node_forms(&self) -> Result<&[NodeForm], FemError> {
        if let Some(forms) = self.forms.get() {
            return Ok(forms);
        }
        let shared = self.shared_system()?;
        let nodes = self.uniform_nodes()?;
        let forms = nodes
            .par_iter()
            .map(|node| {
                let (v, c) = (&node.vp.coeffs, &node.cp.coeffs);
                let e = std::array::from_fn(|i| {
                    let r = i / 2;
                    if i % 2 == 0 {
                        [v[r], 0.0, c[r].x]
                    } else {
                        [0.0, v[r], c[r].y]
                    }
                });
                shared.node_form(node.vp.first, e)
            })
            .collect();
        Ok(self.forms.get_or_init(|| forms))
    }

    /// Compliance of p on the uniform mesh from the near-diagonal window of G at p.
    pub(crate) fn window_compliance(
        &self,
        s_q: f64,
        s_p: f64,
        q: Vec2,
        window: impl FnOnce(usize) -> (SMatrix<f64, 8, 8>, nalgebra::DMatrix<f64>),
    ) -> Result<Compliance, FemError> {
        let u_p = self.mesh.param_at_user_arc_length(s_p)?;
        let p = self.user.point(s_p);
        self.check_separation(s_q, s_p)?;
        let vp = self.uniform.value_row(u_p);
        let cp = self.scaled_rotation_row(&self.uniform, u_p);
        Ok(self.rows_compliance(s_q, q, s_p, p, &vp, &cp, |first| {
            let (g, lam) = window(first);
            (g, SMatrix::<f64, 1, 8>::from_fn(|_, j| lam[(2, j)]))
        }))
    }

    /// Compliance of p on the uniform mesh from its rows and the window of G there.
    #[allow(clippy::too_many_arguments)]
    fn rows_compliance(
        &self,
        s_q: f64,
        q: Vec2,
        s_p: f64,
        p: Vec2,
        vp: &ValueRow,
        cp: &RotationRow,
        window: impl FnOnce(usize) -> (SMatrix<f64, 8, 8>, SMatrix<f64, 1, 8>),
    ) -> Compliance {
        let (g, lam_rot) = window(vp.first);
        let (b, cq, cpv) = window_formulas(&g, &lam_rot, vp, cp, self.model, self.orientation());
        Compliance {
            s_q,
            s_p,
            q,
            p,
            matrix: b * self.compliance_unit(),
            couple_q: cq * self.length,
            couple_p: cpv * self.length,
        }
    }

    fn orientation(&self) -> f64 {
        self.mesh.contour().orientation().sign()
    }

    /// q-rows on the uniform mesh (for the dense reference).
    pub(crate) fn uniform_q_rows(&self, u_q: f64) -> (usize, [BorderRow; 3]) {
        self.q_rows(&self.uniform, u_q)
    }
}

/// Unit-load responses of a pair solve (dimensionless).
#[derive(Debug)]
struct PairResponse {
    disc: Discretisation,
    k: PeriodicBandMatrix,
    /// Dofs under a unit force at p along x and along y (with p's tangent held in `Clamped`).
    columns: [Vec<f64>; 2],
    couple_q: Vec2,
    couple_p: Vec2,
    u_p: f64,
}

/// B, couple_q and couple_p (dimensionless, per unit force) from the window of G at p and the
/// multiplier row of q's rotation constraint there (the Schur complement of `docs/mechanics.md` §2.2 for p's
/// tangent in `Clamped`).
pub(crate) fn window_formulas(
    g: &SMatrix<f64, 8, 8>,
    lam_rot: &SMatrix<f64, 1, 8>,
    vp: &ValueRow,
    cp: &RotationRow,
    model: ContactModel,
    orientation: f64,
) -> (Matrix2<f64>, Vec2, Vec2) {
    // N_p has four non-zeros per row (value coefficients on alternate dofs): form N_p G, N_p G
    // N_pᵀ and N_p λᵀ from them, in the order of the dense products they replace.
    let v = &vp.coeffs;
    let c: [f64; 8] = std::array::from_fn(|j| {
        let r = cp.coeffs[j / 2];
        if j % 2 == 0 { r.x } else { r.y }
    });
    let ng: [[f64; 8]; 2] = std::array::from_fn(|a| {
        std::array::from_fn(|j| (0..4).fold(0.0, |acc, r| acc + v[r] * g[(2 * r + a, j)]))
    });
    let b0 = Matrix2::from_fn(|a, b| (0..4).fold(0.0, |acc, r| acc + ng[a][2 * r + b] * v[r]));
    let lq = nalgebra::Vector2::from_fn(|a, _| {
        (0..4).fold(0.0, |acc, r| acc + v[r] * lam_rot[(0, 2 * r + a)])
    });
    match model {
        ContactModel::Point => (
            b0,
            Vec2::new(-orientation * lq[0], -orientation * lq[1]),
            Vec2::zeros(),
        ),
        ContactModel::Clamped => {
            let gv =
                nalgebra::Vector2::from_fn(|a, _| (0..8).fold(0.0, |acc, j| acc + ng[a][j] * c[j]));
            let cg: [f64; 8] =
                std::array::from_fn(|j| (0..8).fold(0.0, |acc, k| acc + c[k] * g[(k, j)]));
            let gamma = (0..8).fold(0.0, |acc, j| acc + cg[j] * c[j]);
            let b = b0 - gv * gv.transpose() / gamma;
            let mu = -gv / gamma;
            let lc = (0..8).fold(0.0, |acc, k| acc + c[k] * lam_rot[(0, k)]);
            let cq = -orientation * (lq + mu * lc);
            (
                b,
                Vec2::new(cq[0], cq[1]),
                Vec2::new(orientation * mu[0], orientation * mu[1]),
            )
        }
    }
}

/// B, couple_q and couple_p (dimensionless, per unit force) from `Q = Eᵀ G E` and
/// `ℓ = Eᵀ λ_rot`, with `E = [n_x, n_y, c]` p's value rows and rotation row: the formulas of
/// [`window_formulas`] on the products they read.
fn form_formulas(
    q: &[[f64; 3]; 3],
    l: &[f64; 3],
    model: ContactModel,
    orientation: f64,
) -> (Matrix2<f64>, Vec2, Vec2) {
    let b0 = Matrix2::new(q[0][0], q[0][1], q[1][0], q[1][1]);
    let lq = Vec2::new(l[0], l[1]);
    match model {
        ContactModel::Point => (b0, -orientation * lq, Vec2::zeros()),
        ContactModel::Clamped => {
            let gv = Vec2::new(q[0][2], q[1][2]);
            let gamma = q[2][2];
            let b = b0 - gv * gv.transpose() / gamma;
            let mu = -gv / gamma;
            let cq = -orientation * (lq + mu * l[2]);
            (b, cq, orientation * mu)
        }
    }
}

impl LinearEngine for FemEngine {
    fn contour(&self) -> &Contour {
        &self.user
    }

    fn material(&self) -> &Material {
        &self.material
    }

    fn contact_model(&self) -> ContactModel {
        self.model
    }

    fn kind(&self) -> EngineKind {
        EngineKind::Fem
    }

    /// The bound of the fixed finger, from the convergence study of `docs/mechanics.md` §2:
    /// C (L max|κ| / N)⁴ in [`SweepSpace::Hermite`] (the elements per radius of curvature set
    /// the error); in [`SweepSpace::Spline`] 10/N in `Clamped` and the same fourth-order term
    /// in `Point`; plus the rounding
    /// floor of the solve, 16 ε times the condition estimate (EA L²/EI) N + N³ (membrane and
    /// bending stiffness of one element against the softest loop mode).
    fn g2_sine_error_bound(&self) -> f64 {
        let n = self.mesh.n_elements();
        (self.discretisation_bound(n) + self.rounding_bound(n)).min(1.0)
    }

    fn fixed_finger(&self, s_q: f64) -> Result<Box<dyn FixedFinger + '_>, FemError> {
        Ok(Box::new(self.uniform_finger(s_q)?))
    }

    /// One pair on the mesh refined with contact knots (fourth order in both models).
    fn compliance(&self, s_q: f64, s_p: f64) -> Result<Compliance, FemError> {
        let (u_q, u_p, q, p) = self.locate_pair(s_q, s_p)?;
        let r = self.pair(u_q, u_p)?;
        Ok(self.compliance_from_pair(s_q, s_p, q, p, &r))
    }
}

/// The uniform mesh factorised for one still contact q; any p in O(1).
#[derive(Debug)]
pub struct UniformFinger<'a> {
    engine: &'a FemEngine,
    s_q: f64,
    q: Vec2,
    system: MovedSupport<'a>,
}

impl UniformFinger<'_> {
    /// The space's own solution at p (any p; between nodes of [`SweepSpace::Hermite`] it lacks
    /// the moment jump at p).
    fn direct(&self, s_p: f64) -> Result<Compliance, FemError> {
        self.engine
            .window_compliance(self.s_q, s_p, self.q, |f| self.system.window(f))
    }

    /// Cubic Lagrange interpolation in s of the node compliances around p (nodes k − 1 … k + 2
    /// for p between nodes k and k + 1): fourth order like the node values themselves. Next to
    /// q, where a stencil node would be q, the direct solution answers.
    fn interpolated(&self, s_p: f64) -> Result<Compliance, FemError> {
        let n = self.engine.mesh.n_elements();
        let l = self.engine.user.perimeter();
        self.engine.check_separation(self.s_q, s_p)?;
        let h = l / n as f64;
        let x = s_p.rem_euclid(l) / h;
        let k0 = x.floor();
        let t = x - k0;
        let weights = [
            -t * (t - 1.0) * (t - 2.0) / 6.0,
            (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0,
            -(t + 1.0) * t * (t - 2.0) / 2.0,
            (t + 1.0) * t * (t - 1.0) / 6.0,
        ];
        let mut matrix = Matrix2::zeros();
        let mut couple_p = Vec2::zeros();
        for (j, w) in weights.iter().enumerate() {
            let k = (k0 as usize + n + j - 1) % n;
            let c = match self.grid_compliance(k, n, k as f64 * h) {
                Ok(c) => c,
                Err(FemError::CoincidentContacts { .. }) => return self.direct(s_p),
                Err(e) => return Err(e),
            };
            matrix += c.matrix * *w;
            couple_p += c.couple_p * *w;
        }
        // The couple at q from moment balance about q at p itself, (p − q) × F + M_q + M_p = 0,
        // which interpolating the node couples would break by the interpolation error of p.
        let p = self.engine.user.point(s_p);
        let d = p - self.q;
        let couple_q = Vec2::new(d.y, -d.x) - couple_p;
        Ok(Compliance {
            s_q: self.s_q,
            s_p,
            q: self.q,
            p,
            matrix,
            couple_q,
            couple_p,
        })
    }
}

impl FixedFinger for UniformFinger<'_> {
    fn s_q(&self) -> f64 {
        self.s_q
    }

    fn compliance(&self, s_p: f64) -> Result<Compliance, FemError> {
        if !s_p.is_finite() {
            return Err(FemError::NonFinite {
                name: "s_p",
                value: s_p,
            });
        }
        match self.engine.space {
            SweepSpace::Hermite => self.interpolated(s_p),
            SweepSpace::Spline => self.direct(s_p),
        }
    }

    /// From the node table when the grid is the uniform mesh's nodes (no arc-length inversion
    /// or basis evaluation per call); otherwise [`FixedFinger::compliance`].
    fn grid_compliance(&self, k: usize, m: usize, s_p: f64) -> Result<Compliance, FemError> {
        if m != self.engine.mesh.n_elements() || k >= m {
            return self.compliance(s_p);
        }
        let engine = self.engine;
        let node = &engine.uniform_nodes()?[k];
        engine.check_separation(self.s_q, node.s)?;
        let (q, l) = self.system.node_forms(&engine.node_forms()?[k]);
        let (b, cq, cp) = form_formulas(&q, &l, engine.model, engine.orientation());
        Ok(Compliance {
            s_q: self.s_q,
            s_p: node.s,
            q: self.q,
            p: node.p,
            matrix: b * engine.compliance_unit(),
            couple_q: cq * engine.length,
            couple_p: cp * engine.length,
        })
    }
}

/// One solved pair: displacement everywhere, p̃, energy, couples, strain and rotation bounds.
#[derive(Debug)]
pub struct FemSolution<'a> {
    engine: &'a FemEngine,
    compliance: Compliance,
    load: Vec2,
    disc: Discretisation,
    /// Dimensionless dofs δ_j / L.
    dofs: Vec<f64>,
    energy: f64,
    couple_q: f64,
    couple_p: f64,
    max_strain: f64,
    max_rotation: f64,
    u_q: f64,
    u_p: f64,
}

impl FemSolution<'_> {
    /// The compliance of the pair.
    pub fn compliance(&self) -> &Compliance {
        &self.compliance
    }

    /// The force applied at p (N), along u.
    pub fn load(&self) -> Vec2 {
        self.load
    }

    /// δ at arc length `s` of the user's curve.
    ///
    /// # Errors
    /// [`FemError::NonFinite`] for a bad `s`.
    pub fn displacement_at(&self, s: f64) -> Result<Vec2, FemError> {
        let u = self.engine.mesh.param_at_user_arc_length(s)?;
        Ok(self.disc.displacement(&self.dofs, u) * self.engine.length)
    }

    /// δ_p.
    pub fn displacement_p(&self) -> Vec2 {
        self.disc.displacement(&self.dofs, self.u_p) * self.engine.length
    }

    /// δ at q (zero to rounding: q is held).
    pub fn displacement_q(&self) -> Vec2 {
        self.disc.displacement(&self.dofs, self.u_q) * self.engine.length
    }

    /// The displaced point p̃ = p + δ_p.
    pub fn p_displaced(&self) -> Vec2 {
        self.compliance.p + self.displacement_p()
    }

    /// The deformed curve σ + δ at `n` points evenly spaced in the user's arc length.
    pub fn deformed_curve(&self, n: usize) -> Vec<Vec2> {
        self.deformed_curve_scaled(n, 1.0)
    }

    /// σ + `factor` δ at `n` points evenly spaced in the user's arc length from s = 0: the
    /// deformed curve under `factor` times this solution's load (the model is linear).
    pub fn deformed_curve_scaled(&self, n: usize, factor: f64) -> Vec<Vec2> {
        let l = self.engine.user.perimeter();
        (0..n)
            .map(|k| {
                let s = k as f64 * l / n as f64;
                let u = self.engine.mesh.param_at_user_arc_length(s).unwrap_or(0.0);
                self.engine.user.point(s)
                    + self.disc.displacement(&self.dofs, u) * self.engine.length * factor
            })
            .collect()
    }

    /// The factor on this solution's load at which it leaves linear theory's range (strain
    /// [`LINEAR_STRAIN_LIMIT`], rotation [`LINEAR_ROTATION_LIMIT`], |δ_p| equal to
    /// `displacement_ratio` |pq|, whichever comes first); see [`crate::linear_limit_factor`].
    pub fn linear_limit_factor(&self, displacement_ratio: f64) -> Option<f64> {
        crate::linear_limit_factor(
            (self.max_strain, LINEAR_STRAIN_LIMIT),
            (self.max_rotation, LINEAR_ROTATION_LIMIT),
            self.displacement_p(),
            (self.compliance.q - self.compliance.p).norm(),
            displacement_ratio,
        )
    }

    /// Tangent rotation φ = n·δ_s at arc length `s` (radians).
    ///
    /// # Errors
    /// [`FemError::NonFinite`] for a bad `s`.
    pub fn rotation_at(&self, s: f64) -> Result<f64, FemError> {
        let u = self.engine.mesh.param_at_user_arc_length(s)?;
        Ok(self
            .disc
            .rotation_row(&self.engine.mesh, u)
            .apply(&self.dofs)
            * self.engine.length)
    }

    /// Strain energy U (J).
    pub fn strain_energy(&self) -> f64 {
        self.energy
    }

    /// Reaction couples (M_q, M_p) that the fingers apply (N m, counter-clockwise positive;
    /// M_p = 0 in the `Point` model).
    pub fn couples(&self) -> (f64, f64) {
        (self.couple_q, self.couple_p)
    }

    /// Largest |ε| over the quadrature points.
    pub fn max_strain(&self) -> f64 {
        self.max_strain
    }

    /// Largest |φ| over the quadrature points (radians).
    pub fn max_rotation(&self) -> f64 {
        self.max_rotation
    }

    /// Whether the solution is inside linear theory's range: strains below
    /// [`LINEAR_STRAIN_LIMIT`], rotations below [`LINEAR_ROTATION_LIMIT`] and |δ_p| < |pq|.
    pub fn within_linear_range(&self) -> bool {
        self.max_strain <= LINEAR_STRAIN_LIMIT
            && self.max_rotation <= LINEAR_ROTATION_LIMIT
            && self.displacement_p().norm() < (self.compliance.q - self.compliance.p).norm()
    }

    /// Whether (G2) holds to within `sine_tolerance`: p̃ on segment pq, i.e. δ_p along u,
    /// pointing toward q and shorter than |pq|.
    pub fn satisfies_g2(&self, sine_tolerance: f64) -> bool {
        let u = self.compliance.direction();
        let d = self.displacement_p();
        let len = (self.compliance.q - self.compliance.p).norm();
        d.dot(&u) > 0.0 && d.norm() < len && (cross(&d, &u) / d.norm()).abs() <= sine_tolerance
    }

    /// The basis the solution lives in (the mesh refined with the contact knots).
    pub fn basis(&self) -> &PeriodicBasis {
        self.disc.basis()
    }
}
