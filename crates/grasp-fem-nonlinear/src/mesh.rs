//! The dimensionless FEM mesh of one squeeze: geometry spline, displacement basis, quadrature.
//!
//! Geometry: the periodic cubic B-spline with N control points through N points of the user's
//! curve evenly spaced in arc length (`docs/mechanics.md` §2.1), scaled by 1/L with the origin at σ(0); node k
//! sits at u = k, so arc length s maps to u ≈ s N / L. Displacements live in the periodic cubic
//! spline space of `grasp_fem_linear::fem::low_level::basis` with a double knot at every contact whose
//! tangent is held, so the bending moment may jump there (the holding couple).

use grasp_fem_linear::fem::low_level::basis::{BasisEval, PeriodicBasis};
use grasp_geom::quadrature::gauss_legendre_on;
use grasp_geom::{Contour, CubicBSpline, CurveJet, ParametricCurve, Vec2};

use crate::error::NonlinearError;
use crate::strain::PointGeometry;

/// Fewest elements a mesh may have.
pub const MIN_ELEMENTS: usize = 8;

/// One quadrature point: weight in u, reference geometry and the basis there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadPoint {
    /// Curve parameter u of the mesh.
    pub u: f64,
    /// Gauss weight times the interval length (integrates over u; multiply by the speed for s).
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
    elements: usize,
    perimeter: f64,
    origin: Vec2,
    geometry: CubicBSpline,
    basis: PeriodicBasis,
    points: Vec<QuadPoint>,
    orientation: f64,
}

impl Mesh {
    /// A mesh of `elements` spans for `contour`, with a double knot at every arc length in
    /// `held` (contacts whose tangent is held).
    ///
    /// # Errors
    /// [`NonlinearError::TooFewElements`]; [`NonlinearError::CoincidentContacts`] when two held
    /// contacts fall within two elements of each other; geometry errors from the resampling.
    pub fn new(contour: &Contour, elements: usize, held: &[f64]) -> Result<Self, NonlinearError> {
        if elements < MIN_ELEMENTS {
            return Err(NonlinearError::TooFewElements {
                got: elements,
                min: MIN_ELEMENTS,
            });
        }
        let perimeter = contour.perimeter();
        let origin = contour.point(0.0);
        let samples: Vec<Vec2> = contour
            .sample(elements)
            .iter()
            .map(|p| (p - origin) / perimeter)
            .collect();
        let geometry = CubicBSpline::interpolating(&samples)?;
        let n = elements as f64;

        // Displacement knots: the integers, with the one nearest each held contact replaced by
        // two copies of the contact's parameter.
        let mut knots: Vec<f64> = (0..elements).map(|k| k as f64).collect();
        let mut replaced: Vec<usize> = Vec::new();
        for &s in held {
            let u = (contour.wrap(s) / perimeter * n).rem_euclid(n);
            let nearest = (u.round() as usize) % elements;
            for &r in &replaced {
                let d = nearest.abs_diff(r);
                if d.min(elements - d) < 2 {
                    return Err(NonlinearError::CoincidentContacts {
                        s_q: held[0],
                        s_p: s,
                    });
                }
            }
            replaced.push(nearest);
            knots[nearest] = u;
            knots.push(u);
        }
        let basis = PeriodicBasis::from_knots(n, &knots).ok_or(NonlinearError::TooFewElements {
            got: elements,
            min: MIN_ELEMENTS,
        })?;

        // Quadrature on every interval between consecutive breakpoints of geometry and basis.
        let mut breaks: Vec<f64> = (0..elements).map(|k| k as f64).collect();
        breaks.extend(basis.breakpoints());
        breaks.sort_by(f64::total_cmp);
        breaks.dedup_by(|a, b| (*a - *b).abs() <= 1e-12);
        let orientation = contour.orientation().sign();
        let mut points = Vec::with_capacity(breaks.len() * 8);
        for (i, &a) in breaks.iter().enumerate() {
            let b = if i + 1 == breaks.len() {
                n
            } else {
                breaks[i + 1]
            };
            let (k, _) = basis.interval_at(0.5 * (a + b));
            for (u, w) in gauss_legendre_on(a, b) {
                let jet = geometry.jet(u);
                points.push(QuadPoint {
                    u,
                    weight: w,
                    geometry: PointGeometry {
                        d1: jet.d1,
                        d2: jet.d2,
                        orientation,
                    },
                    position: jet.position,
                    basis: basis.eval_on(k, u),
                });
            }
        }
        Ok(Self {
            elements,
            perimeter,
            origin,
            geometry,
            basis,
            points,
            orientation,
        })
    }

    /// Number of elements N.
    pub fn elements(&self) -> usize {
        self.elements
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
        self.basis.dim()
    }

    /// The displacement basis.
    pub fn basis(&self) -> &PeriodicBasis {
        &self.basis
    }

    /// Orientation sign of the curve (+1 counter-clockwise).
    pub fn orientation(&self) -> f64 {
        self.orientation
    }

    /// The quadrature points.
    pub fn points(&self) -> &[QuadPoint] {
        &self.points
    }

    /// Mesh parameter u of arc length `s` of the user's curve.
    pub fn param_of(&self, s: f64) -> f64 {
        (s / self.perimeter * self.elements as f64).rem_euclid(self.elements as f64)
    }

    /// Geometry jet (dimensionless) at mesh parameter `u`.
    pub fn jet(&self, u: f64) -> CurveJet {
        self.geometry.jet(u)
    }

    /// Basis at mesh parameter `u` (right-continuous).
    pub fn basis_at(&self, u: f64) -> BasisEval {
        self.basis.eval(u)
    }

    /// Dimensionless displacement δ and δ_u at `u` for the unknowns `x` (2 per basis function).
    pub fn displacement(&self, x: &[f64], u: f64) -> (Vec2, Vec2) {
        let b = self.basis.eval(u);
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
    use grasp_geom::Circle;

    #[test]
    fn quadrature_integrates_perimeter_and_area() {
        let c = Contour::new(Circle::new(Vec2::new(1.0, 2.0), 3.0).unwrap()).unwrap();
        let m = Mesh::new(&c, 64, &[0.0, c.perimeter() / 3.0]).unwrap();
        assert_eq!(m.dim(), 66);
        // The interpolating spline's length converges to L (= 1 in mesh units) like h⁴.
        let err = |n: usize| {
            let m = Mesh::new(&c, n, &[0.0, c.perimeter() / 3.0]).unwrap();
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
        for q in m.points().iter().step_by(37) {
            // Curvature of the interpolant is second-order accurate: error below h² (h = 2π/64).
            let h = std::f64::consts::TAU / 64.0;
            assert!((q.geometry.curvature() / kappa_l - 1.0).abs() < h * h);
        }
    }

    #[test]
    fn close_held_contacts_are_rejected() {
        let c = Contour::new(Circle::new(Vec2::zeros(), 1.0).unwrap()).unwrap();
        let h = c.perimeter() / 40.0;
        assert!(matches!(
            Mesh::new(&c, 40, &[0.0, 1.2 * h]),
            Err(NonlinearError::CoincidentContacts { .. })
        ));
        assert!(matches!(
            Mesh::new(&c, 4, &[]),
            Err(NonlinearError::TooFewElements { .. })
        ));
    }
}
