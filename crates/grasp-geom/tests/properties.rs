//! Property tests on random shapes: invariance of frames and (G1) arcs under rigid motion and
//! reversal, arc-length round trips, and (G1) arcs against a dense brute-force check.

use grasp_geom::strategies::{perturbed_ellipse, random_blob, random_blob_spline, rigid_motion};
use grasp_geom::{ArcInterval, Contour, G1Solver, ParametricCurve, force_closure_at, inflections};
use proptest::prelude::*;

/// Arc-length agreement of (G1) end points between two computations of the same arcs: each is
/// refined to 1e-13 L; rounding of the moved geometry adds a few ulps of the coordinates.
const ARC_TOL: f64 = 1e-10;

fn same_arcs(a: &[ArcInterval], b: &[ArcInterval], l: f64) -> Result<(), TestCaseError> {
    prop_assert_eq!(a.len(), b.len(), "{:?} vs {:?}", a, b);
    for (x, y) in a.iter().zip(b) {
        let d = (x.start - y.start).rem_euclid(l);
        prop_assert!(
            d.min(l - d) < ARC_TOL * l,
            "start {} vs {}",
            x.start,
            y.start
        );
        prop_assert!(
            (x.length - y.length).abs() < ARC_TOL * l,
            "{} vs {}",
            x.length,
            y.length
        );
    }
    Ok(())
}

/// The arcs of a reversed curve, mapped back to the original arc length s ↦ (L − s) mod L.
fn unreverse(arcs: &[ArcInterval], l: f64) -> Vec<ArcInterval> {
    let mut out: Vec<ArcInterval> = arcs
        .iter()
        .map(|a| ArcInterval {
            start: (l - a.end()).rem_euclid(l),
            length: a.length,
        })
        .collect();
    out.sort_by(|a, b| a.start.total_cmp(&b.start));
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn frames_and_g1_arcs_are_invariant_under_rigid_motion(
        spline in random_blob_spline(),
        motion in rigid_motion(),
        mu in 0.1..1.5f64,
        fq in 0.0..1.0f64,
    ) {
        let c = Contour::new(spline.clone()).unwrap();
        let moved = Contour::new(spline.transformed(&motion)).unwrap();
        let l = c.perimeter();
        prop_assert!((moved.perimeter() / l - 1.0).abs() < 1e-12);
        for k in 0..16 {
            let s = l * (k as f64 + 0.3) / 16.0;
            let (p, m) = (c.at(s), moved.at(s));
            let scale = 1.0 / l;
            prop_assert!((m.curvature - p.curvature).abs() < 1e-9 * scale.max(p.curvature.abs()));
            prop_assert!((m.tangent - motion.apply_vector(&p.tangent)).norm() < 1e-10);
            prop_assert!((m.normal - motion.apply_vector(&p.normal)).norm() < 1e-10);
            prop_assert!((m.position - motion.apply_point(&p.position)).norm() < 1e-12 + 1e-10 * l);
        }
        let s_q = fq * l;
        let a = G1Solver::new(&c, mu).unwrap().arcs(s_q).unwrap();
        let b = G1Solver::new(&moved, mu).unwrap().arcs(s_q).unwrap();
        same_arcs(&a, &b, l)?;
    }

    #[test]
    fn frames_and_g1_arcs_are_invariant_under_reversal(
        spline in random_blob_spline(),
        mu in 0.1..1.5f64,
        fq in 0.0..1.0f64,
    ) {
        let c = Contour::new(spline.clone()).unwrap();
        let r = Contour::new(spline.reversed()).unwrap();
        let l = c.perimeter();
        prop_assert!((r.perimeter() / l - 1.0).abs() < 1e-12);
        prop_assert_ne!(c.orientation(), r.orientation());
        prop_assert!((c.point(0.0) - r.point(0.0)).norm() < 1e-14 * l.max(1.0));
        let scale = 1.0 / l;
        for k in 0..16 {
            let s = l * (k as f64 + 0.3) / 16.0;
            let (p, q) = (c.at(s), r.at(l - s));
            prop_assert!((p.position - q.position).norm() < 1e-10 * l);
            prop_assert!((p.curvature - q.curvature).abs() < 1e-8 * scale.max(p.curvature.abs()));
            prop_assert!((p.curvature_rate + q.curvature_rate).abs()
                < 1e-6 * scale * scale.max(p.curvature_rate.abs() * l));
            prop_assert!((p.tangent + q.tangent).norm() < 1e-9);
            prop_assert!((p.normal - q.normal).norm() < 1e-9);
        }
        let s_q = fq * l;
        let a = G1Solver::new(&c, mu).unwrap().arcs(s_q).unwrap();
        let b = G1Solver::new(&r, mu).unwrap().arcs((l - s_q).rem_euclid(l)).unwrap();
        same_arcs(&a, &unreverse(&b, l), l)?;
        // Contour::reversed agrees with reversing the control polygon.
        let rr = c.reversed().unwrap();
        prop_assert!((rr.point(0.3 * l) - r.point(0.3 * l)).norm() < 1e-12 * l);
    }

    #[test]
    fn arc_length_inverse_round_trips(c in random_blob(), f in 0.0..1.0f64) {
        let l = c.perimeter();
        let s = f * l;
        let u = c.param_at(s);
        prop_assert!((c.arc_length_at(u) - s).abs() <= 1e-12 * l);
        let back = c.param_at(c.arc_length_at(u));
        prop_assert!((back - u).abs() <= 1e-12 * c.curve().period());
    }

    #[test]
    fn g1_arcs_match_a_dense_brute_force_check(
        c in random_blob(),
        mu in 0.1..1.5f64,
        fq in 0.0..1.0f64,
    ) {
        prop_assert!(!inflections(&c).is_empty(), "blobs are non-convex");
        let l = c.perimeter();
        let s_q = fq * l;
        let arcs = G1Solver::new(&c, mu).unwrap().arcs(s_q).unwrap();
        for a in &arcs {
            prop_assert!(a.start >= 0.0 && a.start < l && a.length > 0.0 && a.length <= l);
            prop_assert!(!a.contains(s_q, l));
            for s in [a.start, a.end()] {
                let fc = force_closure_at(&c, s_q, s, mu).unwrap();
                prop_assert!(fc.margin().abs() < 1e-9, "end margin {}", fc.margin());
            }
        }
        for w in arcs.windows(2) {
            prop_assert!(w[0].start < w[1].start);
        }
        for i in 0..1500 {
            let s = l * (i as f64 + 0.5) / 1500.0;
            let near_end = arcs.iter().any(|a| {
                let d0 = (s - a.start).rem_euclid(l);
                let d1 = (s - a.end()).rem_euclid(l);
                d0.min(l - d0) < 1e-9 * l || d1.min(l - d1) < 1e-9 * l
            });
            if near_end {
                continue;
            }
            let holds = force_closure_at(&c, s_q, s, mu).unwrap().holds;
            let inside = arcs.iter().any(|a| a.contains(s, l));
            prop_assert_eq!(holds, inside, "s = {} (q at {}): {:?}", s, s_q, arcs);
        }
    }

    #[test]
    fn perturbed_ellipses_have_cone_edge_end_points(
        c in perturbed_ellipse(),
        mu in 0.1..1.0f64,
        fq in 0.0..1.0f64,
    ) {
        let l = c.perimeter();
        let s_q = fq * l;
        let arcs = G1Solver::new(&c, mu).unwrap().arcs(s_q).unwrap();
        for a in &arcs {
            for s in [a.start, a.end()] {
                prop_assert!(force_closure_at(&c, s_q, s, mu).unwrap().margin().abs() < 1e-9);
            }
            prop_assert!(force_closure_at(&c, s_q, a.midpoint(l), mu).unwrap().holds);
        }
    }
}
