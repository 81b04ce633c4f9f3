//! The enum of supported curve types, built on the curve types of `bspline` and `conic`.

use crate::Vec2;
use crate::bspline::CubicBSpline;
use crate::conic::{Circle, Ellipse};
use crate::parametric::{CurveJet, ParametricCurve, RigidMotion};

/// Every curve type the library can represent exactly.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(tag = "type", rename_all = "snake_case"))]
pub enum Curve {
    /// Uniform periodic cubic B-spline.
    BSpline(CubicBSpline),
    /// Exact circle.
    Circle(Circle),
    /// Exact ellipse.
    Ellipse(Ellipse),
}

impl ParametricCurve for Curve {
    fn period(&self) -> f64 {
        match self {
            Curve::BSpline(c) => c.period(),
            Curve::Circle(c) => c.period(),
            Curve::Ellipse(c) => c.period(),
        }
    }

    fn span_count(&self) -> usize {
        match self {
            Curve::BSpline(c) => c.span_count(),
            Curve::Circle(c) => c.span_count(),
            Curve::Ellipse(c) => c.span_count(),
        }
    }

    // Inlined, also across crates: arc length to parameter and the exact engine's arc
    // integrals evaluate the curve in their innermost loops (the B-spline arm is inlined whole,
    // the conics' arms stay calls).
    #[inline]
    fn jet(&self, u: f64) -> CurveJet {
        match self {
            Curve::BSpline(c) => c.jet(u),
            Curve::Circle(c) => c.jet(u),
            Curve::Ellipse(c) => c.jet(u),
        }
    }

    #[inline(always)]
    fn velocity(&self, u: f64) -> Vec2 {
        match self {
            Curve::BSpline(c) => c.velocity(u),
            Curve::Circle(c) => c.velocity(u),
            Curve::Ellipse(c) => c.velocity(u),
        }
    }

    #[inline(always)]
    fn position_velocity(&self, u: f64) -> (Vec2, Vec2) {
        match self {
            Curve::BSpline(c) => c.position_velocity(u),
            Curve::Circle(c) => c.position_velocity(u),
            Curve::Ellipse(c) => c.position_velocity(u),
        }
    }
}

impl From<CubicBSpline> for Curve {
    fn from(c: CubicBSpline) -> Self {
        Curve::BSpline(c)
    }
}

impl From<Circle> for Curve {
    fn from(c: Circle) -> Self {
        Curve::Circle(c)
    }
}

impl From<Ellipse> for Curve {
    fn from(c: Ellipse) -> Self {
        Curve::Ellipse(c)
    }
}

impl Curve {
    /// The curve moved rigidly. Arc-length origin and direction move with it.
    pub fn transformed(&self, motion: &RigidMotion) -> Curve {
        match self {
            Curve::BSpline(c) => Curve::BSpline(c.transformed(motion)),
            Curve::Circle(c) => Curve::Circle(c.transformed(motion)),
            Curve::Ellipse(c) => Curve::Ellipse(c.transformed(motion)),
        }
    }

    /// The same point set traversed the other way, σ(−u): the arc-length origin stays, and
    /// arc length s of `self` becomes (L − s) mod L.
    pub fn reversed(&self) -> Curve {
        match self {
            Curve::BSpline(c) => Curve::BSpline(c.reversed()),
            Curve::Circle(c) => Curve::Circle(c.reversed()),
            Curve::Ellipse(c) => Curve::Ellipse(c.reversed()),
        }
    }
}
