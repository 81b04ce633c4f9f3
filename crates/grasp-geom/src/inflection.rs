//! Inflection points and the split of a closed curve into monotone pieces (paper, Section IV-A).
//!
//! On a uniform cubic B-spline span, σ' is quadratic and σ'' linear in the local parameter, so
//! the curvature numerator σ' × σ'' is a polynomial of degree at most two (the t³ terms cancel
//! because A × A = 0). Its roots in a span are therefore found in closed form, and no sign change
//! of κ can be missed: between consecutive roots the sign is constant. Each sign change is then
//! refined by bisection on σ' × σ'' (continuous across knots, since the spline is C²) to rounding.
//! Exact circles and ellipses have κ > 0 everywhere and no inflections.

use crate::arc::ArcInterval;
use crate::contour::Contour;
use crate::curve::Curve;
use crate::parametric::{ParametricCurve, cross};

/// Arc lengths in `[0, L)`, sorted, where the curvature κ changes sign.
///
/// Zeros of κ without a sign change (a tangency of κ to zero, or a straight stretch between
/// two arcs turning the same way) are not inflections. A closed curve has an even number.
///
/// ```
/// use grasp_geom::{Circle, Contour, Vec2, inflections};
/// let circle = Contour::new(Circle::new(Vec2::zeros(), 1.0)?)?;
/// assert!(inflections(&circle).is_empty());
/// # Ok::<(), grasp_geom::GeomError>(())
/// ```
pub fn inflections(contour: &Contour) -> Vec<f64> {
    let Curve::BSpline(spline) = contour.curve() else {
        return Vec::new();
    };
    let numerator = |u: f64| {
        let j = spline.jet(u);
        cross(&j.d1, &j.d2)
    };
    // Relative threshold under which the numerator is rounding noise.
    let scale = spline
        .control_points()
        .windows(2)
        .map(|w| (w[1] - w[0]).norm_squared())
        .fold(0.0, f64::max);
    let zero = 1e-13 * scale;
    let sign = |v: f64| {
        if v > zero {
            1
        } else if v < -zero {
            -1
        } else {
            0
        }
    };
    // One sample in every interval of constant sign: each span start, and the midpoints between
    // the closed-form roots of the quadratic numerator inside the span.
    let spans = spline.span_count();
    let mut samples: Vec<(f64, i32)> = Vec::with_capacity(3 * spans);
    for i in 0..spans {
        let u0 = i as f64;
        let (f0, fh, f1) = (numerator(u0), numerator(u0 + 0.5), numerator(u0 + 1.0));
        let c2 = 2.0 * (f1 - 2.0 * fh + f0);
        let c1 = f1 - f0 - c2;
        let mut cuts = vec![0.0];
        cuts.extend(quadratic_roots_in_unit(f0, c1, c2));
        cuts.push(1.0);
        samples.push((u0, sign(f0)));
        for w in cuts.windows(2) {
            let t = 0.5 * (w[0] + w[1]);
            samples.push((u0 + t, sign(numerator(u0 + t))));
        }
    }
    let signed: Vec<(f64, i32)> = samples.into_iter().filter(|&(_, s)| s != 0).collect();
    let n = signed.len();
    let period = spline.period();
    let mut out = Vec::new();
    for k in 0..n {
        let (ua, sa) = signed[k];
        let (mut ub, sb) = signed[(k + 1) % n];
        if sa == sb {
            continue;
        }
        if k + 1 == n {
            ub += period;
        }
        let (mut lo, mut hi) = (ua, ub);
        // Bisection to rounding of u (about 52 halvings of at most a few spans).
        while hi - lo > 4.0 * f64::EPSILON * hi.abs().max(1.0) {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if sign_of(numerator(mid)) == sa {
                lo = mid
            } else {
                hi = mid
            }
        }
        out.push(contour.arc_length_at(0.5 * (lo + hi)));
    }
    out.sort_by(f64::total_cmp);
    out
}

/// The curve split at its inflections into arcs on which the tangent turns one way only.
///
/// The arcs are sorted by start and tile the curve; without inflections (a convex curve) the
/// result is one arc starting at s = 0 and covering the whole perimeter.
///
/// ```
/// use grasp_geom::{Contour, Ellipse, Vec2, monotone_pieces};
/// let e = Contour::new(Ellipse::new(Vec2::zeros(), 2.0, 1.0)?)?;
/// let pieces = monotone_pieces(&e);
/// assert_eq!(pieces.len(), 1);
/// assert_eq!(pieces[0].length, e.perimeter());
/// # Ok::<(), grasp_geom::GeomError>(())
/// ```
pub fn monotone_pieces(contour: &Contour) -> Vec<ArcInterval> {
    let l = contour.perimeter();
    let inf = inflections(contour);
    if inf.is_empty() {
        return vec![ArcInterval {
            start: 0.0,
            length: l,
        }];
    }
    let n = inf.len();
    let mut pieces: Vec<ArcInterval> = (0..n)
        .map(|k| {
            let next = if k + 1 == n { inf[0] + l } else { inf[k + 1] };
            ArcInterval {
                start: inf[k],
                length: next - inf[k],
            }
        })
        .filter(|a| a.length > 0.0)
        .collect();
    pieces.sort_by(|a, b| a.start.total_cmp(&b.start));
    pieces
}

fn sign_of(v: f64) -> i32 {
    if v > 0.0 {
        1
    } else if v < 0.0 {
        -1
    } else {
        0
    }
}

/// Real roots in (0, 1) of c0 + c1 t + c2 t², sorted (stable formulas, no cancellation).
fn quadratic_roots_in_unit(c0: f64, c1: f64, c2: f64) -> Vec<f64> {
    let mut roots = Vec::with_capacity(2);
    let scale = c0.abs().max(c1.abs()).max(c2.abs());
    if scale == 0.0 {
        return roots;
    }
    if c2.abs() <= 1e-14 * scale {
        if c1 != 0.0 {
            roots.push(-c0 / c1);
        }
    } else {
        let disc = c1 * c1 - 4.0 * c2 * c0;
        if disc >= 0.0 {
            let q = -0.5 * (c1 + c1.signum() * disc.sqrt());
            if q != 0.0 {
                roots.push(q / c2);
                roots.push(c0 / q);
            } else {
                roots.push(0.0);
            }
        }
    }
    roots.retain(|t| t.is_finite() && *t > 0.0 && *t < 1.0);
    roots.sort_by(f64::total_cmp);
    roots
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{CubicBSpline, Vec2};
    use std::f64::consts::TAU;

    /// Interpolated polar curve r = 1 + a cos(kθ).
    fn flower(k: usize, a: f64, m: usize) -> Contour {
        let pts: Vec<Vec2> = (0..m)
            .map(|i| {
                let th = TAU * i as f64 / m as f64;
                let r = 1.0 + a * (k as f64 * th).cos();
                Vec2::new(r * th.cos(), r * th.sin())
            })
            .collect();
        Contour::new(CubicBSpline::interpolating(&pts).unwrap()).unwrap()
    }

    #[test]
    fn quadratic_roots() {
        let r = quadratic_roots_in_unit(0.06, -0.5, 1.0); // (t − 0.2)(t − 0.3)
        assert_eq!(r.len(), 2);
        assert!((r[0] - 0.2).abs() < 1e-15 && (r[1] - 0.3).abs() < 1e-15);
        assert!(quadratic_roots_in_unit(1.0, 0.0, 1.0).is_empty());
        assert_eq!(quadratic_roots_in_unit(-0.5, 1.0, 0.0), vec![0.5]);
    }

    #[test]
    fn flower_has_two_inflections_per_lobe_and_kappa_vanishes_there() {
        // r = 1 + a cos 4θ is non-convex for a (1 + 16) > 1: 8 inflections.
        let c = flower(4, 0.2, 96);
        let inf = inflections(&c);
        assert_eq!(inf.len(), 8, "{inf:?}");
        let l = c.perimeter();
        for &s in &inf {
            let p = c.at(s);
            // κ crosses zero: tiny at the root, of opposite signs a little to either side.
            assert!(p.curvature.abs() < 1e-9 / l, "κ = {}", p.curvature);
            let h = 1e-4 * l;
            assert!(c.at(s - h).curvature * c.at(s + h).curvature < 0.0);
        }
        // Four-fold symmetry: consecutive inflections of the same kind are L/4 apart.
        for k in 0..4 {
            let gap = inf[k + 2] - inf[k];
            assert!((gap - l / 4.0).abs() < 1e-6 * l, "gap {gap}");
        }
        let pieces = monotone_pieces(&c);
        assert_eq!(pieces.len(), 8);
        let total: f64 = pieces.iter().map(|p| p.length).sum();
        assert!((total - l).abs() < 1e-12 * l);
        for piece in &pieces {
            let signs: Vec<f64> = (1..20)
                .map(|i| {
                    c.at(piece.start + piece.length * i as f64 / 20.0)
                        .curvature
                        .signum()
                })
                .collect();
            assert!(signs.iter().all(|&s| s == signs[0]));
        }
    }

    #[test]
    fn convex_spline_is_one_piece() {
        let c = flower(3, 0.05, 40);
        assert!(inflections(&c).is_empty());
        let p = monotone_pieces(&c);
        assert_eq!(
            p,
            vec![ArcInterval {
                start: 0.0,
                length: c.perimeter()
            }]
        );
    }
}
