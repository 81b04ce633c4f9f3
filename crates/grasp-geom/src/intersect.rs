//! Self-intersection detection for closed curves.
//!
//! The curve is replaced by a polyline whose vertices lie on it, with every segment spanning a
//! sub-arc that turns by at most [`SEGMENT_TURN`] (measured by Gauss–Legendre quadrature of
//! |κ| ds on the contour pieces, which resolve every smooth arc integrand). Why that is enough:
//!
//! * An arc whose tangent turns by less than π/2 in total has all its tangents, and so all its
//!   chords, within an open half-plane of directions: it is monotone along a fixed direction and
//!   cannot meet itself, and neither can its inscribed polyline. Two adjacent segments turn by at
//!   most 2 × 0.2 rad, so adjacent pairs are skipped safely.
//! * Two branches that cross transversally make their inscribed polylines cross too once the
//!   segments are short compared with the distance to other branches; candidates are then
//!   confirmed by recursive halving of both sub-arcs, which removes false alarms of nearly
//!   touching branches (the polyline's sagitta falls by 4 at each halving).
//!
//! Candidate pairs come from a sort-and-sweep over segment bounding boxes along the longer axis
//! of the curve, so the cost is O(n log n) plus the pairs that overlap. A tangential touch
//! without crossing can go undetected; it has no interior and changes no arc-length quantity.

use crate::parametric::cross;
use crate::{Contour, ParametricCurve, Vec2};

/// Largest tangent turning (radians) of the sub-arc under one polyline segment.
const SEGMENT_TURN: f64 = 0.2;
/// Halvings used to confirm a candidate crossing.
const CONFIRM_DEPTH: u32 = 30;
/// Cap on confirmation calls per candidate; exhausting it reports the crossing (conservative).
const CONFIRM_BUDGET: usize = 4096;

/// Arc lengths of two branches that cross, if the curve intersects itself.
pub(crate) fn first_self_intersection(contour: &Contour) -> Option<(f64, f64)> {
    let curve = contour.curve();
    let mut params = Vec::new();
    for (p, &turn) in contour.pieces().iter().zip(contour.piece_turning()) {
        let n = ((turn / SEGMENT_TURN).ceil() as usize).max(1);
        params.extend((0..n).map(|k| p.u0 + (p.u1 - p.u0) * k as f64 / n as f64));
    }
    let period = curve.period();
    let verts: Vec<Vec2> = params.iter().map(|&u| curve.jet(u).position).collect();
    let n = verts.len();
    let end_param = |i: usize| if i + 1 == n { period } else { params[i + 1] };

    let (lo, hi) = bounds(&verts);
    let axis = usize::from(hi.y - lo.y > hi.x - lo.x);
    let boxes: Vec<(Vec2, Vec2)> = (0..n)
        .map(|i| {
            let (a, b) = (verts[i], verts[(i + 1) % n]);
            (a.inf(&b), a.sup(&b))
        })
        .collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| boxes[i].0[axis].total_cmp(&boxes[j].0[axis]));
    let mut active: Vec<usize> = Vec::new();
    for &i in &order {
        let (min_i, max_i) = boxes[i];
        active.retain(|&j| boxes[j].1[axis] >= min_i[axis]);
        for &j in &active {
            let adjacent = (i + 1) % n == j || (j + 1) % n == i || i == j;
            let other = 1 - axis;
            if adjacent || boxes[j].1[other] < min_i[other] || boxes[j].0[other] > max_i[other] {
                continue;
            }
            if !segments_meet(
                &verts[i],
                &verts[(i + 1) % n],
                &verts[j],
                &verts[(j + 1) % n],
            ) {
                continue;
            }
            let mut budget = CONFIRM_BUDGET;
            let a = (params[i], end_param(i));
            let b = (params[j], end_param(j));
            if let Some((ua, ub)) = confirm(curve, a, b, CONFIRM_DEPTH, &mut budget) {
                let (sa, sb) = (contour.arc_length_at(ua), contour.arc_length_at(ub));
                return Some((sa.min(sb), sa.max(sb)));
            }
        }
        active.push(i);
    }
    None
}

/// Whether the sub-arcs over parameter ranges `a` and `b` cross, by recursive halving; returns
/// parameters of the crossing.
fn confirm<C: ParametricCurve>(
    curve: &C,
    a: (f64, f64),
    b: (f64, f64),
    depth: u32,
    budget: &mut usize,
) -> Option<(f64, f64)> {
    let (am, bm) = (0.5 * (a.0 + a.1), 0.5 * (b.0 + b.1));
    if depth == 0 || *budget == 0 {
        return Some((am, bm));
    }
    *budget -= 1;
    let pa = [a.0, am, a.1].map(|u| curve.jet(u).position);
    let pb = [b.0, bm, b.1].map(|u| curve.jet(u).position);
    let ra = [(a.0, am), (am, a.1)];
    let rb = [(b.0, bm), (bm, b.1)];
    for ka in 0..2 {
        for kb in 0..2 {
            if segments_meet(&pa[ka], &pa[ka + 1], &pb[kb], &pb[kb + 1]) {
                if let Some(hit) = confirm(curve, ra[ka], rb[kb], depth - 1, budget) {
                    return Some(hit);
                }
            }
        }
    }
    None
}

fn bounds(v: &[Vec2]) -> (Vec2, Vec2) {
    v.iter()
        .fold((v[0], v[0]), |(lo, hi), p| (lo.inf(p), hi.sup(p)))
}

/// Closed segments ab and cd share a point (orientation tests; collinear overlap included).
fn segments_meet(a: &Vec2, b: &Vec2, c: &Vec2, d: &Vec2) -> bool {
    let o1 = cross(&(b - a), &(c - a));
    let o2 = cross(&(b - a), &(d - a));
    let o3 = cross(&(d - c), &(a - c));
    let o4 = cross(&(d - c), &(b - c));
    if o1 * o2 > 0.0 || o3 * o4 > 0.0 {
        return false;
    }
    // Collinear case: require overlapping boxes.
    let (lo1, hi1) = (a.inf(b), a.sup(b));
    let (lo2, hi2) = (c.inf(d), c.sup(d));
    lo1.x <= hi2.x && lo2.x <= hi1.x && lo1.y <= hi2.y && lo2.y <= hi1.y
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{CubicBSpline, GeomError};
    use std::f64::consts::TAU;

    fn polar(m: usize, r: impl Fn(f64) -> f64) -> Vec<Vec2> {
        (0..m)
            .map(|i| {
                let th = TAU * i as f64 / m as f64;
                Vec2::new(r(th) * th.cos(), r(th) * th.sin())
            })
            .collect()
    }

    #[test]
    fn segment_test_cases() {
        let v = |x: f64, y: f64| Vec2::new(x, y);
        assert!(segments_meet(
            &v(0., 0.),
            &v(1., 1.),
            &v(0., 1.),
            &v(1., 0.)
        ));
        assert!(!segments_meet(
            &v(0., 0.),
            &v(1., 0.),
            &v(0., 1.),
            &v(1., 1.)
        ));
        assert!(segments_meet(
            &v(0., 0.),
            &v(2., 0.),
            &v(1., 0.),
            &v(3., 0.)
        ));
        assert!(!segments_meet(
            &v(0., 0.),
            &v(1., 0.),
            &v(2., 0.),
            &v(3., 0.)
        ));
        assert!(segments_meet(
            &v(0., 0.),
            &v(1., 0.),
            &v(1., 0.),
            &v(1., 1.)
        ));
    }

    #[test]
    fn figure_eight_is_rejected_at_the_crossing() {
        // Lemniscate of Gerono x = cos t, y = sin t cos t crosses at the origin.
        let pts: Vec<Vec2> = (0..32)
            .map(|i| {
                let t = TAU * i as f64 / 32.0;
                Vec2::new(t.cos(), t.sin() * t.cos())
            })
            .collect();
        let spline = CubicBSpline::interpolating(&pts).unwrap();
        match Contour::new(spline.clone()) {
            Err(GeomError::SelfIntersecting { s_a, s_b }) => {
                // Both branches pass through the crossing: the same point at two arc lengths.
                let c = Contour::build(spline.into()).unwrap();
                let (pa, pb) = (c.point(s_a), c.point(s_b));
                assert!((pa - pb).norm() < 1e-9, "{pa} vs {pb}");
                assert!(pa.norm() < 1e-2);
                assert!((s_b - s_a) > 0.1 * c.perimeter());
            }
            other => panic!("expected a self-intersection, got {other:?}"),
        }
    }

    #[test]
    fn a_narrow_but_open_neck_is_accepted() {
        // Dumbbell whose neck is 2 % of the width: close branches that never meet.
        let pts = polar(200, |th| 0.02 + (2.0 * th).cos().powi(2));
        assert!(Contour::new(CubicBSpline::interpolating(&pts).unwrap()).is_ok());
    }

    #[test]
    fn a_loop_inside_the_curve_is_found() {
        // Limaçon r = 0.5 + cos θ has an inner loop.
        let pts = polar(64, |th| 0.5 + th.cos());
        assert!(matches!(
            Contour::new(CubicBSpline::interpolating(&pts).unwrap()),
            Err(GeomError::SelfIntersecting { .. })
        ));
    }
}
