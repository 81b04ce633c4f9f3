//! The dimensionless view of one squeeze's FEM mesh: geometry, displacement basis, quadrature.
//!
//! The discretisation is the linear layer's (`grasp_fem_linear::fem::low_level::mesh`): the
//! periodic cubic B-spline with N control points through N points of the user's curve evenly
//! spaced in arc length, its displacement space with a double knot at every contact whose
//! tangent is held (the nearest integer knot moves onto the contact, so the bending moment may
//! jump there), and its element quadrature, one Gauss rule per interval between knots
//! (`QuadratureCuts::Spans`) (`docs/mechanics.md` §2.1, §4.2). This module only rescales it:
//! lengths over the perimeter L with the origin at σ(0) (the geometry is the same interpolation
//! of the same points, done in that frame: `Mesh::spline_in_frame`), derivatives in the mesh
//! parameter u, as the energy of §4 is written.

use std::sync::Arc;

use grasp_fem_linear::fem::low_level::basis::{BasisEval, PeriodicBasis};
use grasp_fem_linear::fem::low_level::mesh::{
    ContactKnot, Discretisation, Mesh as FemMesh, QuadratureCuts,
};
use grasp_geom::{CubicBSpline, CurveJet, ParametricCurve, Vec2};

use crate::error::NonlinearError;
use crate::strain::{PointGeometry, RestPoint};

/// Fewest elements a mesh may have (the linear layer's).
pub const MIN_ELEMENTS: usize = grasp_fem_linear::fem::low_level::mesh::MIN_ELEMENTS;

/// A held contact moves its nearest integer knot whatever its distance to it (in elements), so
/// the number of unknowns is the same for every placement and no knot interval is new.
const CONTACT_MERGE_DISTANCE: f64 = 0.5;

/// One quadrature point: weight in u, reference geometry and the basis there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadPoint {
    /// Curve parameter u of the mesh.
    pub u: f64,
    /// Gauss weight in u (integrates over u; multiply by the speed for s).
    pub weight: f64,
    /// Reference geometry (dimensionless).
    pub geometry: PointGeometry,
    /// Dimensionless position σ(u).
    pub position: Vec2,
    /// The four non-zero displacement basis functions and their u-derivatives.
    pub basis: BasisEval,
}

/// The mesh of one squeeze, in dimensionless units (lengths over the perimeter L).
#[derive(Debug, Clone)]
pub struct Mesh {
    fem: Arc<FemMesh>,
    /// The mesh curve in units of L with the origin at σ(0).
    geometry: Arc<CubicBSpline>,
    perimeter: f64,
    origin: Vec2,
    disc: Discretisation,
    points: Vec<QuadPoint>,
    /// What the strains need of each point's rest geometry, computed once.
    rest: Vec<RestPoint>,
    orientation: f64,
}

impl Mesh {
    /// The view of `fem` (the mesh of a curve of perimeter `fem.user_perimeter()` whose point
    /// at s = 0 is `origin`) with a double knot at every mesh parameter in `held` (contacts
    /// whose tangent is held).
    ///
    /// With `previous` (a view of the same mesh), only the elements near knots that moved are
    /// evaluated again; the result is the same bit for bit.
    ///
    /// # Errors
    /// [`NonlinearError::Fem`] when two held contacts would share a knot or a parameter is
    /// not finite.
    pub(crate) fn new(
        fem: Arc<FemMesh>,
        geometry: Arc<CubicBSpline>,
        origin: Vec2,
        held: &[f64],
        previous: Option<&Mesh>,
    ) -> Result<Self, NonlinearError> {
        let knots: Vec<ContactKnot> = held
            .iter()
            .map(|&u| ContactKnot { u, multiplicity: 2 })
            .collect();
        let basis = fem.basis_with_contacts_merging(&knots, CONTACT_MERGE_DISTANCE)?;
        let perimeter = fem.user_perimeter();
        let orientation = fem.contour().orientation().sign();
        let disc = match previous {
            Some(old) if Arc::ptr_eq(&old.fem, &fem) => old.disc.with_basis(&fem, basis),
            _ => fem.discretise_with(basis, QuadratureCuts::Spans),
        };
        // A point at the same parameter as one of `previous` (on the same curve) has its
        // geometry: both lists run in increasing u, so one forward pass finds them.
        let reusable = previous
            .filter(|old| Arc::ptr_eq(&old.geometry, &geometry))
            .map_or(&[][..], |old| &old.points[..]);
        let mut next_old = 0usize;
        let points = disc
            .points()
            .iter()
            .map(|q| {
                while next_old < reusable.len() && reusable[next_old].u < q.u {
                    next_old += 1;
                }
                let (position, d1, d2) = match reusable.get(next_old) {
                    Some(old) if old.u.to_bits() == q.u.to_bits() => {
                        (old.position, old.geometry.d1, old.geometry.d2)
                    }
                    _ => {
                        let jet = geometry.jet(q.u);
                        (jet.position, jet.d1, jet.d2)
                    }
                };
                QuadPoint {
                    u: q.u,
                    weight: q.param_weight,
                    geometry: PointGeometry {
                        d1,
                        d2,
                        orientation,
                    },
                    position,
                    basis: BasisEval {
                        first: q.first,
                        ders: q.param_basis,
                    },
                }
            })
            .collect::<Vec<QuadPoint>>();
        let rest = points
            .iter()
            .map(|q| RestPoint::of(&q.geometry, q.weight))
            .collect();
        Ok(Self {
            disc,
            geometry,
            fem,
            perimeter,
            origin,
            points,
            rest,
            orientation,
        })
    }

    /// The linear layer's mesh this is a view of (physical units).
    pub fn fem(&self) -> &FemMesh {
        &self.fem
    }

    pub(crate) fn fem_arc(&self) -> &Arc<FemMesh> {
        &self.fem
    }

    pub(crate) fn geometry_arc(&self) -> &Arc<CubicBSpline> {
        &self.geometry
    }

    /// Number of elements N.
    pub fn elements(&self) -> usize {
        self.fem.n_elements()
    }

    /// Perimeter L of the user's curve (the length unit of the mesh).
    pub fn perimeter(&self) -> f64 {
        self.perimeter
    }

    /// σ(0) of the user's curve (the origin of the mesh).
    pub fn origin(&self) -> Vec2 {
        self.origin
    }

    /// Number of displacement basis functions (each carries two unknowns, x and y).
    pub fn dim(&self) -> usize {
        self.disc.basis().dim()
    }

    /// The displacement basis.
    pub fn basis(&self) -> &PeriodicBasis {
        self.disc.basis()
    }

    /// Orientation sign of the curve (+1 counter-clockwise).
    pub fn orientation(&self) -> f64 {
        self.orientation
    }

    /// The quadrature points.
    pub fn points(&self) -> &[QuadPoint] {
        &self.points
    }

    /// The rest geometry of every quadrature point as the strains use it.
    pub(crate) fn rest(&self) -> &[RestPoint] {
        &self.rest
    }

    /// Mesh parameter u of arc length `s` of the user's curve (nodes map to nodes; between
    /// them mesh arc length is proportional to the user's).
    ///
    /// # Errors
    /// [`NonlinearError::Fem`] for a non-finite `s`.
    pub fn param_of(&self, s: f64) -> Result<f64, NonlinearError> {
        Ok(self.fem.param_at_user_arc_length(s)?)
    }

    /// Geometry jet (dimensionless) at mesh parameter `u`.
    pub fn jet(&self, u: f64) -> CurveJet {
        self.geometry.jet(u)
    }

    /// Basis at mesh parameter `u` (right-continuous).
    pub fn basis_at(&self, u: f64) -> BasisEval {
        self.basis().eval(u)
    }

    /// Dimensionless displacement δ and δ_u at `u` for the unknowns `x` (2 per basis function).
    pub fn displacement(&self, x: &[f64], u: f64) -> (Vec2, Vec2) {
        let b = self.basis().eval(u);
        let m = self.dim();
        let mut d = Vec2::zeros();
        let mut du = Vec2::zeros();
        for r in 0..4 {
            let j = (b.first + r) % m;
            let dj = Vec2::new(x[2 * j], x[2 * j + 1]);
            d += b.ders[0][r] * dj;
            du += b.ders[1][r] * dj;
        }
        (d, du)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_geom::{Circle, Contour};

    fn view(c: &Contour, n: usize, held: &[f64]) -> Result<Mesh, NonlinearError> {
        let fem = Arc::new(FemMesh::new(c, n)?);
        let geometry = Arc::new(fem.spline_in_frame(c.point(0.0), c.perimeter())?);
        let held: Vec<f64> = held
            .iter()
            .map(|&s| fem.param_at_user_arc_length(s))
            .collect::<Result<_, _>>()?;
        Mesh::new(fem, geometry, c.point(0.0), &held, None)
    }

    #[test]
    fn quadrature_integrates_perimeter_and_curvature() {
        let c = Contour::new(Circle::new(Vec2::new(1.0, 2.0), 3.0).unwrap()).unwrap();
        let m = view(&c, 64, &[0.0, c.perimeter() / 3.0]).unwrap();
        // Two held contacts each move a knot and add one: 66 functions.
        assert_eq!(m.dim(), 66);
        // The interpolating spline's length converges to L (= 1 in mesh units) like h⁴.
        let err = |n: usize| {
            let m = view(&c, n, &[0.0, c.perimeter() / 3.0]).unwrap();
            let len: f64 = m
                .points()
                .iter()
                .map(|q| q.weight * q.geometry.speed())
                .sum();
            (len - 1.0).abs()
        };
        let (e1, e2) = (err(64), err(128));
        assert!(e1 < 1e-6 && (e1 / e2 - 16.0).abs() < 3.0, "{e1} {e2}");
        let kappa_l = 1.0 / (3.0 / c.perimeter());
        let h = std::f64::consts::TAU / 64.0;
        for q in m.points().iter().step_by(37) {
            // Curvature of the interpolant is second-order accurate: error below h².
            assert!((q.geometry.curvature() / kappa_l - 1.0).abs() < h * h);
            // The scaled position is the physical mesh point.
            let back = c.point(0.0) + c.perimeter() * q.position;
            assert!((back - Vec2::new(1.0, 2.0)).norm() - 3.0 < 1e-5);
        }
    }

    #[test]
    fn held_contacts_sharing_a_knot_are_rejected() {
        let c = Contour::new(Circle::new(Vec2::zeros(), 1.0).unwrap()).unwrap();
        let h = c.perimeter() / 40.0;
        assert!(matches!(
            view(&c, 40, &[0.1 * h, 0.3 * h]),
            Err(NonlinearError::Fem(_))
        ));
        assert!(matches!(
            view(&c, 40, &[f64::NAN]),
            Err(NonlinearError::Fem(_))
        ));
    }
}
