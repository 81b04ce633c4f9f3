//! The finite-element mesh of a user's curve (`docs/mechanics.md`, section 2.1).
//!
//! N points evenly spaced in arc length of the original curve are interpolated by the
//! N-control-point uniform periodic cubic B-spline (the cyclic 1-4-1 system of
//! [`CubicBSpline::interpolating`]). The spline parameter of the mesh is then close to
//! N s / L, and its distance to the original falls like h⁴, h = L / N, for a smooth (C⁴)
//! original such as an exact ellipse. A user's cubic B-spline is only C² (σ''' jumps at its
//! knots), and then the error falls like h³ (measured: orders 3.1–3.3 for N = 64…512).

use crate::{Contour, CubicBSpline, GeomError, bspline::MIN_CONTROL_POINTS};

/// Sample points per mesh span used to measure the geometric error.
const ERROR_SAMPLES_PER_SPAN: usize = 4;

/// The FEM mesh of a curve and how far it is from the original.
#[derive(Debug, Clone)]
pub struct Resampled {
    /// The N-control-point periodic B-spline through the N resampled points.
    pub spline: CubicBSpline,
    /// The mesh curve with its own arc-length parametrisation (validated like any contour).
    pub contour: Contour,
    /// Largest distance from the mesh curve to the original, over
    /// `ERROR_SAMPLES_PER_SPAN` = 4 points inside every span (in the curve's length unit).
    pub geometric_error: f64,
}

/// Resamples `contour` into the `n`-element FEM mesh.
///
/// Mesh node i is the original curve's point at arc length i L / n, so the mesh's parameter
/// origin u = 0 is the original's arc-length origin.
///
/// # Errors
/// [`GeomError::TooFewNodes`] for `n < 4`; any error of [`Contour::new`] if the mesh curve is
/// degenerate or crosses itself (possible only when `n` is far too small for the shape).
///
/// ```
/// use grasp_geom::{Contour, Ellipse, Vec2, resample};
/// let e = Contour::new(Ellipse::new(Vec2::zeros(), 0.02, 0.01)?)?;
/// let mesh = resample(&e, 128)?;
/// assert_eq!(mesh.spline.control_points().len(), 128);
/// assert!(mesh.geometric_error < 2e-6 * e.perimeter());
/// assert!((mesh.contour.perimeter() / e.perimeter() - 1.0).abs() < 1e-6);
/// # Ok::<(), grasp_geom::GeomError>(())
/// ```
pub fn resample(contour: &Contour, n: usize) -> Result<Resampled, GeomError> {
    if n < MIN_CONTROL_POINTS {
        return Err(GeomError::TooFewNodes {
            got: n,
            min: MIN_CONTROL_POINTS,
        });
    }
    let points = contour.sample(n);
    let spline = CubicBSpline::interpolating(&points)?;
    let mesh = Contour::new(spline.clone())?;
    let l = contour.perimeter();
    let mut error: f64 = 0.0;
    for i in 0..n {
        for k in 1..=ERROR_SAMPLES_PER_SPAN {
            let t = k as f64 / (ERROR_SAMPLES_PER_SPAN + 1) as f64;
            let x = mesh.at_param(i as f64 + t).position;
            let guess = (i as f64 + t) * l / n as f64;
            error = error.max(distance_to_curve(contour, &x, guess));
        }
    }
    Ok(Resampled {
        spline,
        contour: mesh,
        geometric_error: error,
    })
}

/// Distance from `x` to `contour`, by Newton on (σ(s) − x) · t(s) = 0 from arc length `guess`
/// (the mesh is within O(h⁴) of the curve and its parameter within O(h) of N s / L, so the
/// guess is in the basin of the foot point).
fn distance_to_curve(contour: &Contour, x: &crate::Vec2, guess: f64) -> f64 {
    let l = contour.perimeter();
    let mut s = guess;
    for _ in 0..30 {
        let p = contour.at(s);
        let r = p.position - x;
        let f = r.dot(&p.tangent);
        // d/ds [(σ − x)·t] = 1 + κ (σ − x)·n.
        let df = 1.0 + p.curvature * r.dot(&p.normal);
        let step = if df > 0.1 { f / df } else { f };
        let step = step.clamp(-0.01 * l, 0.01 * l);
        s -= step;
        if step.abs() <= 1e-15 * l {
            break;
        }
    }
    (contour.at(s).position - x).norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Circle, CubicBSpline, Ellipse, Vec2};
    use std::f64::consts::TAU;

    #[test]
    fn too_few_nodes_is_a_typed_error() {
        let c = Contour::new(Circle::new(Vec2::zeros(), 1.0).unwrap()).unwrap();
        assert!(matches!(
            resample(&c, 3),
            Err(GeomError::TooFewNodes { got: 3, min: 4 })
        ));
        assert!(resample(&c, 4).is_ok());
    }

    #[test]
    fn nodes_are_on_the_curve_and_evenly_spaced() {
        let e = Contour::new(Ellipse::new(Vec2::new(0.1, 0.0), 0.03, 0.012).unwrap()).unwrap();
        let n = 40;
        let mesh = resample(&e, n).unwrap();
        for i in 0..n {
            let node = mesh.contour.at_param(i as f64).position;
            let want = e.point(i as f64 * e.perimeter() / n as f64);
            assert!((node - want).norm() < 1e-14 * e.perimeter());
        }
    }

    fn orders(c: &Contour) -> Vec<f64> {
        let errors: Vec<f64> = [64, 128, 256, 512]
            .iter()
            .map(|&n| resample(c, n).unwrap().geometric_error)
            .collect();
        errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
    }

    #[test]
    fn geometric_error_falls_like_h4_on_a_smooth_curve() {
        let ellipse = Contour::new(Ellipse::new(Vec2::zeros(), 0.02, 0.008).unwrap()).unwrap();
        for order in orders(&ellipse) {
            assert!((3.7..4.5).contains(&order), "order {order}");
        }
    }

    #[test]
    fn geometric_error_falls_like_h3_on_a_cubic_spline_input() {
        // A cubic B-spline is only C² (σ''' jumps at its knots), so the interpolation error of
        // the mesh falls like h³ until the mesh resolves every original span.
        let pts: Vec<Vec2> = (0..24)
            .map(|i| {
                let th = TAU * i as f64 / 24.0;
                let r = 0.02 * (1.0 + 0.2 * (3.0 * th).cos());
                Vec2::new(r * th.cos(), r * th.sin())
            })
            .collect();
        let blob = Contour::new(CubicBSpline::interpolating(&pts).unwrap()).unwrap();
        for order in orders(&blob) {
            assert!((2.9..4.5).contains(&order), "order {order}");
        }
    }
}
