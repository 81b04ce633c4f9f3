//! Shapes shared by the unit tests of this crate.

use grasp_geom::{Contour, CubicBSpline, Ellipse, Vec2};

/// A non-convex bean: a closed cubic B-spline through these eight control points, scaled by
/// `scale` (1e-3 gives a loop about 11 mm wide in metres).
pub(crate) fn bean(scale: f64) -> Contour {
    let points = [
        (5.0, 0.0),
        (3.5, 3.0),
        (0.0, 2.2),
        (-3.5, 3.2),
        (-5.5, 0.0),
        (-3.5, -3.2),
        (0.0, -2.6),
        (3.5, -3.0),
    ];
    let control = points
        .iter()
        .map(|&(x, y)| Vec2::new(scale * x, scale * y))
        .collect();
    Contour::new(CubicBSpline::new(control).expect("valid spline")).expect("simple closed curve")
}

/// An ellipse centred at the origin with semi-axes `a` and `b`.
pub(crate) fn ellipse(a: f64, b: f64) -> Contour {
    Contour::new(Ellipse::new(Vec2::zeros(), a, b).expect("valid ellipse")).expect("closed curve")
}
