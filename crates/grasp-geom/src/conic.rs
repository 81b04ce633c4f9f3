//! Exact circles and ellipses, so analytic shapes carry no representation error.

use std::f64::consts::TAU;

use crate::parametric::{CurveJet, ParametricCurve, RigidMotion};
use crate::{GeomError, Vec2};

/// A circle of radius `radius` about `center`; u ∈ [0, 2π) is the polar angle, so the
/// arc-length origin is `center + (radius, 0)` and the curve runs counter-clockwise.
///
/// ```
/// use grasp_geom::{Circle, Contour, Vec2};
/// let c = Contour::new(Circle::new(Vec2::new(1.0, 2.0), 0.5)?)?;
/// assert!((c.perimeter() - std::f64::consts::PI).abs() < 1e-14);
/// // s = 0 at centre + (r, 0); a quarter turn later the top of the circle, κ = 1/r there.
/// let top = c.at(c.perimeter() / 4.0);
/// assert!((top.position - Vec2::new(1.0, 2.5)).norm() < 1e-14);
/// assert!((top.curvature - 2.0).abs() < 1e-12);
/// assert!(Circle::new(Vec2::zeros(), -1.0).is_err());
/// # Ok::<(), grasp_geom::GeomError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Circle {
    center: Vec2,
    radius: f64,
    /// Polar angle of the arc-length origin (0 unless the circle was rotated).
    #[cfg_attr(feature = "serde", serde(default))]
    phase: f64,
    /// Traversed clockwise (u ↦ −u), after [`Circle::reversed`].
    #[cfg_attr(feature = "serde", serde(default))]
    clockwise: bool,
}

impl Circle {
    /// A circle.
    ///
    /// # Errors
    /// [`GeomError::InvalidParameter`] unless `radius` is finite and positive;
    /// [`GeomError::NonFinitePoint`] for a non-finite centre.
    ///
    /// ```
    /// use grasp_geom::{Circle, Contour, Vec2};
    /// let c = Contour::new(Circle::new(Vec2::new(1.0, 2.0), 0.5)?)?;
    /// assert!((c.perimeter() - std::f64::consts::PI).abs() < 1e-13);
    /// // A negative radius is an error, not a curve.
    /// assert!(Circle::new(Vec2::zeros(), -1.0).is_err());
    /// # Ok::<(), grasp_geom::GeomError>(())
    /// ```
    pub fn new(center: Vec2, radius: f64) -> Result<Self, GeomError> {
        check_positive("radius", radius)?;
        check_center(&center)?;
        Ok(Self {
            center,
            radius,
            phase: 0.0,
            clockwise: false,
        })
    }

    /// The centre.
    pub fn center(&self) -> Vec2 {
        self.center
    }

    /// The radius.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The circle moved rigidly (its arc-length origin moves with it).
    pub fn transformed(&self, motion: &RigidMotion) -> Self {
        Self {
            center: motion.apply_point(&self.center),
            radius: self.radius,
            phase: self.phase + motion.angle,
            clockwise: self.clockwise,
        }
    }

    /// The same circle traversed the other way, σ'(u) = σ(−u): same arc-length origin, and the
    /// point at arc length s of `self` is at (L − s) mod L of the result.
    pub fn reversed(&self) -> Self {
        Self {
            clockwise: !self.clockwise,
            ..self.clone()
        }
    }

    /// Whether the circle runs clockwise (only after [`Circle::reversed`]).
    pub fn is_clockwise(&self) -> bool {
        self.clockwise
    }
}

/// An ellipse with semi-axes `a` (along the rotated x axis) and `b`, centre `center`, rotated by
/// `angle`; u is the eccentric anomaly, s = 0 at `center + R(angle)(a, 0)`, counter-clockwise.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Ellipse {
    center: Vec2,
    a: f64,
    b: f64,
    #[cfg_attr(feature = "serde", serde(default))]
    angle: f64,
    /// Traversed clockwise (u ↦ −u), after [`Ellipse::reversed`].
    #[cfg_attr(feature = "serde", serde(default))]
    clockwise: bool,
}

impl Ellipse {
    /// An axis-aligned ellipse.
    ///
    /// # Errors
    /// [`GeomError::InvalidParameter`] unless both semi-axes are finite and positive.
    ///
    /// ```
    /// use grasp_geom::{Contour, Ellipse, Vec2};
    /// let (a, b) = (2.0, 1.0);
    /// let c = Contour::new(Ellipse::new(Vec2::zeros(), a, b)?)?;
    /// // s = 0 is at (a, 0), where the curvature is a / b² and the inward normal points to the centre.
    /// let p = c.at(0.0);
    /// assert!((p.position - Vec2::new(a, 0.0)).norm() < 1e-12);
    /// assert!((p.curvature - a / (b * b)).abs() < 1e-9);
    /// assert!((p.normal - Vec2::new(-1.0, 0.0)).norm() < 1e-12);
    /// // At the end of the minor axis the curvature is b / a².
    /// let q = c.at(c.perimeter() / 4.0);
    /// assert!((q.position - Vec2::new(0.0, b)).norm() < 1e-9);
    /// assert!((q.curvature - b / (a * a)).abs() < 1e-9);
    /// # Ok::<(), grasp_geom::GeomError>(())
    /// ```
    pub fn new(center: Vec2, a: f64, b: f64) -> Result<Self, GeomError> {
        Self::rotated(center, a, b, 0.0)
    }

    /// An ellipse whose `a` axis makes angle `angle` (radians) with the x axis.
    ///
    /// # Errors
    /// As [`Ellipse::new`], and [`GeomError::InvalidParameter`] for a non-finite angle.
    pub fn rotated(center: Vec2, a: f64, b: f64, angle: f64) -> Result<Self, GeomError> {
        check_positive("semi-axis a", a)?;
        check_positive("semi-axis b", b)?;
        check_center(&center)?;
        if !angle.is_finite() {
            return Err(GeomError::InvalidParameter {
                name: "angle",
                value: angle,
            });
        }
        Ok(Self {
            center,
            a,
            b,
            angle,
            clockwise: false,
        })
    }

    /// Semi-axes `(a, b)`.
    pub fn semi_axes(&self) -> (f64, f64) {
        (self.a, self.b)
    }

    /// The centre.
    pub fn center(&self) -> Vec2 {
        self.center
    }

    /// Rotation angle of the `a` axis.
    pub fn angle(&self) -> f64 {
        self.angle
    }

    /// The ellipse moved rigidly.
    pub fn transformed(&self, motion: &RigidMotion) -> Self {
        Self {
            center: motion.apply_point(&self.center),
            a: self.a,
            b: self.b,
            angle: self.angle + motion.angle,
            clockwise: self.clockwise,
        }
    }

    /// The same ellipse traversed the other way, σ'(u) = σ(−u): same arc-length origin, and the
    /// point at arc length s of `self` is at (L − s) mod L of the result.
    pub fn reversed(&self) -> Self {
        Self {
            clockwise: !self.clockwise,
            ..self.clone()
        }
    }

    /// Whether the ellipse runs clockwise (only after [`Ellipse::reversed`]).
    pub fn is_clockwise(&self) -> bool {
        self.clockwise
    }
}

fn check_positive(name: &'static str, value: f64) -> Result<(), GeomError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(GeomError::InvalidParameter { name, value })
    }
}

fn check_center(c: &Vec2) -> Result<(), GeomError> {
    if c.x.is_finite() && c.y.is_finite() {
        Ok(())
    } else {
        Err(GeomError::NonFinitePoint { index: 0 })
    }
}

/// Jet of `center + R(angle) (a cos u, b sin u)`, or of `u ↦ −u` of it when `clockwise`.
fn ellipse_jet(center: Vec2, a: f64, b: f64, angle: f64, u: f64, clockwise: bool) -> CurveJet {
    // With v = −u: d/du = −d/dv, so odd derivatives change sign.
    let (u, sense) = if clockwise { (-u, -1.0) } else { (u, 1.0) };
    let (s, c) = u.sin_cos();
    let (sr, cr) = angle.sin_cos();
    let rot = |x: f64, y: f64| Vec2::new(cr * x - sr * y, sr * x + cr * y);
    CurveJet {
        position: center + rot(a * c, b * s),
        d1: sense * rot(-a * s, b * c),
        d2: rot(-a * c, -b * s),
        d3: sense * rot(a * s, -b * c),
    }
}

impl ParametricCurve for Circle {
    fn period(&self) -> f64 {
        TAU
    }

    fn span_count(&self) -> usize {
        4
    }

    fn jet(&self, u: f64) -> CurveJet {
        ellipse_jet(
            self.center,
            self.radius,
            self.radius,
            self.phase,
            u,
            self.clockwise,
        )
    }
}

impl ParametricCurve for Ellipse {
    fn period(&self) -> f64 {
        TAU
    }

    fn span_count(&self) -> usize {
        8
    }

    fn jet(&self, u: f64) -> CurveJet {
        ellipse_jet(self.center, self.a, self.b, self.angle, u, self.clockwise)
    }
}
