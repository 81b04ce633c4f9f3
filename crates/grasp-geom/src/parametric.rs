//! The closed parametric curve abstraction: the jet of a curve at a parameter, the trait every
//! curve type implements, rigid motions of the plane and the planar cross product.
//!
//! It depends on no other module of the crate, so the curve types (`bspline`, `conic`) and the
//! enum over them (`curve`) all build on it without a cycle.

use crate::Vec2;

/// Position and the first three derivatives of a curve with respect to its own parameter `u`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveJet {
    /// σ(u).
    pub position: Vec2,
    /// dσ/du.
    pub d1: Vec2,
    /// d²σ/du².
    pub d2: Vec2,
    /// d³σ/du³.
    pub d3: Vec2,
}

impl CurveJet {
    /// Parametric speed |dσ/du|.
    pub fn speed(&self) -> f64 {
        self.d1.norm()
    }

    /// Signed curvature with respect to the left normal (positive when turning counter-clockwise).
    ///
    /// ```
    /// use grasp_geom::{Circle, ParametricCurve, Vec2};
    /// // Counter-clockwise circle of radius 2: curvature +1/2 about the left normal.
    /// let jet = Circle::new(Vec2::zeros(), 2.0)?.jet(0.3);
    /// assert!((jet.speed() - 2.0).abs() < 1e-15);
    /// assert!((jet.signed_curvature() - 0.5).abs() < 1e-15);
    /// assert!(jet.signed_curvature_rate().abs() < 1e-15);
    /// # Ok::<(), grasp_geom::GeomError>(())
    /// ```
    pub fn signed_curvature(&self) -> f64 {
        let v = self.speed();
        cross(&self.d1, &self.d2) / (v * v * v)
    }

    /// Derivative of [`Self::signed_curvature`] with respect to arc length.
    pub fn signed_curvature_rate(&self) -> f64 {
        let v = self.speed();
        let c = cross(&self.d1, &self.d2);
        let dc = cross(&self.d1, &self.d3);
        let dv = self.d1.dot(&self.d2) / v;
        // d/du (c / v³) = c'/v³ − 3 c v'/v⁴, then divide by ds/du = v.
        (dc / v.powi(3) - 3.0 * c * dv / v.powi(4)) / v
    }
}

/// z-component of the planar cross product a × b.
///
/// ```
/// use grasp_geom::{Vec2, cross};
/// assert_eq!(cross(&Vec2::x(), &Vec2::y()), 1.0);
/// assert_eq!(cross(&Vec2::y(), &Vec2::x()), -1.0);
/// ```
#[inline]
pub fn cross(a: &Vec2, b: &Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// A closed, periodic, smooth planar curve σ(u), u ∈ [0, period).
///
/// Implementations must be C² (piecewise C³ between the breakpoints given by
/// [`ParametricCurve::span_count`]), so that curvature is continuous and its derivative is
/// defined inside every span.
pub trait ParametricCurve {
    /// Length of the parameter domain; `jet(u + period()) == jet(u)`.
    fn period(&self) -> f64;
    /// Number of equal parameter spans inside which the curve is C^∞ (a B-spline's knot spans).
    /// Quadrature and root finding never straddle a span boundary.
    fn span_count(&self) -> usize;
    /// Position and derivatives at parameter `u` (any real; reduced modulo the period).
    fn jet(&self, u: f64) -> CurveJet;
    /// The first derivative alone, equal to `jet(u).d1` (arc-length quadrature needs only
    /// it; a curve may compute it for less than the whole jet).
    fn velocity(&self, u: f64) -> Vec2 {
        self.jet(u).d1
    }
    /// Position and first derivative, equal to `jet(u).position` and `jet(u).d1` (arc
    /// integrals of the position need only these; a curve may compute them for less).
    fn position_velocity(&self, u: f64) -> (Vec2, Vec2) {
        let j = self.jet(u);
        (j.position, j.d1)
    }
}

/// A rigid motion of the plane: rotation by `angle` (radians, counter-clockwise) about the
/// origin, then translation.
///
/// ```
/// use grasp_geom::{RigidMotion, Vec2};
/// let m = RigidMotion { angle: std::f64::consts::FRAC_PI_2, translation: Vec2::new(1.0, 0.0) };
/// assert!((m.apply_point(&Vec2::new(1.0, 0.0)) - Vec2::new(1.0, 1.0)).norm() < 1e-15);
/// // Vectors only turn.
/// assert!((m.apply_vector(&Vec2::new(1.0, 0.0)) - Vec2::new(0.0, 1.0)).norm() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidMotion {
    /// Rotation angle in radians.
    pub angle: f64,
    /// Translation applied after the rotation.
    pub translation: Vec2,
}

impl RigidMotion {
    /// Applies the motion to a point.
    pub fn apply_point(&self, p: &Vec2) -> Vec2 {
        self.apply_vector(p) + self.translation
    }

    /// Applies the rotation part to a vector.
    pub fn apply_vector(&self, v: &Vec2) -> Vec2 {
        let (s, c) = self.angle.sin_cos();
        Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
    }
}
