//! Shapes whose grasps are known in closed form (`docs/mechanics.md`, section 6: symmetries).

mod common;

use common::*;
use grasp_fem_linear::ContactModel;
use grasp_geom::{Contour, Curve, force_closure_at, strategies};
use grasp_synth::{EngineKind, GraspAtlas};
use proptest::prelude::*;

#[test]
fn circle_clamped_is_one_region_bounded_by_the_friction_cones() {
    let r = 0.008;
    let c = circle(r);
    let l = c.perimeter();
    let p = params(96, EngineKind::Exact);
    let a = atlas(&c, ContactModel::Clamped, &p);
    assert!(
        a.grasps.is_empty(),
        "{} isolated roots on a circle",
        a.grasps.len()
    );
    assert_eq!(
        a.regions.len(),
        1,
        "{:?}",
        a.regions.iter().map(|r| r.q_arc).collect::<Vec<_>>()
    );
    let region = &a.regions[0];
    assert_eq!(region.rows.len(), 96);
    assert!((region.q_arc.length - l).abs() < 1e-12 * l);
    // Each row is the whole (G1) arc: central angle within 2 atan μ of the antipode.
    let half = 2.0 * r * MU.atan();
    for row in &region.rows {
        let start = row.s_q + 0.5 * l - half;
        assert!(cyclic(row.p_arc.start, start, l) < 1e-12 * l, "{row:?}");
        assert!((row.p_arc.length - 2.0 * half).abs() < 1e-12 * l, "{row:?}");
    }
}

#[test]
fn circle_point_grasps_exactly_the_antipodes() {
    let c = circle(0.008);
    let l = c.perimeter();
    for engine in [EngineKind::Exact, EngineKind::Fem] {
        let a = atlas(&c, ContactModel::Point, &params(64, engine));
        assert!(a.regions.is_empty(), "{engine:?}: {:?}", a.regions.len());
        assert_eq!(a.grasps.len(), 64, "{engine:?}");
        for g in &a.grasps {
            let tol = if engine == EngineKind::Exact {
                1e-9
            } else {
                1e-6
            };
            assert!(
                cyclic(g.s_p, g.s_q + 0.5 * l, l) <= tol * l,
                "{engine:?} {g:?}"
            );
        }
        assert_eq!(a.segments.len(), 1, "{engine:?}");
        assert!(a.segments[0].closed && a.segments[0].omega.len() == 64);
    }
}

/// On an ellipse (Clamped) the grasps are exactly the chords perpendicular to an axis where
/// (G1) holds: the mirror images of q in the two axes, s ↦ L − s and s ↦ L/2 − s (s = 0 is
/// the end of the first axis, whatever the ellipse's position and orientation).
fn check_ellipse(c: &Contour, n: usize) -> Result<(), TestCaseError> {
    let Curve::Ellipse(e) = c.curve() else {
        panic!("an ellipse")
    };
    let l = c.perimeter();
    let a = atlas(c, ContactModel::Clamped, &params(n, EngineKind::Exact));
    prop_assert!(a.regions.is_empty());
    let tol = 1e-8 * l;
    // Chord direction in the ellipse's own frame.
    let (sin, cos) = e.angle().sin_cos();
    for g in &a.grasps {
        let d = g.p - g.q;
        let (along_a, along_b) = (cos * d.x + sin * d.y, -sin * d.x + cos * d.y);
        prop_assert!(
            along_a.abs().min(along_b.abs()) < tol,
            "not perpendicular to an axis: {:?}",
            g
        );
    }
    // Every such chord that passes (G1) with a margin is found.
    let mut expected = 0;
    for i in 0..n {
        let s_q = i as f64 * l / n as f64;
        for partner in [l - s_q, 0.5 * l - s_q] {
            if cyclic(partner, s_q, l) < 1e-6 * l {
                continue;
            }
            let fc = force_closure_at(c, s_q, partner, 1.0).unwrap();
            if fc.margin() > 1e-6 {
                expected += 1;
                let found = nearest(&a, i, partner);
                prop_assert!(
                    found.is_some_and(|(_, d)| d < tol),
                    "finger {}: partner {} missing, nearest {:?}",
                    i,
                    partner,
                    found
                );
            }
        }
    }
    prop_assert!(expected > n / 4, "{}", expected);
    Ok(())
}

#[test]
fn ellipse_clamped_grasps_are_the_chords_perpendicular_to_an_axis() {
    check_ellipse(&ellipse(0.02, 0.012), 120).unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    #[test]
    fn any_ellipse_clamped_grasps_are_the_axis_perpendicular_chords(c in strategies::ellipse()) {
        check_ellipse(&c, 90)?;
    }
}

/// Clamped swap symmetry on a non-convex loop: if G(p, q) is a grasp so is G(q, p), i.e. with
/// p as the still finger the residual changes sign at q.
#[test]
fn clamped_grasps_are_swap_symmetric() {
    let c = peanut();
    let l = c.perimeter();
    let p = params(150, EngineKind::Exact);
    let a = atlas(&c, ContactModel::Clamped, &p);
    assert!(a.grasps.len() > 20, "{}", a.grasps.len());
    let engine =
        grasp_fem_linear::exact::ExactEngine::new(c.clone(), material(), ContactModel::Clamped)
            .unwrap();
    use grasp_fem_linear::LinearEngine;
    let eps = 1e-7 * l;
    let mut checked = 0;
    for g in robust(&a, 1e-4) {
        let lo = engine.compliance(g.s_p, g.s_q - eps).unwrap().g2_sine();
        let hi = engine.compliance(g.s_p, g.s_q + eps).unwrap().g2_sine();
        assert!(lo * hi <= 0.0, "swap of {g:?}: residuals {lo}, {hi}");
        checked += 1;
    }
    assert!(checked > 20, "{checked}");
}

/// The atlas does not depend on the number of threads.
#[test]
fn one_and_four_threads_give_identical_atlases() {
    let c = peanut();
    let run = |threads: usize, engine| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| atlas(&c, ContactModel::Clamped, &params(100, engine)))
    };
    for engine in [EngineKind::Exact, EngineKind::Fem] {
        let (one, four) = (run(1, engine), run(4, engine));
        assert!(!one.grasps.is_empty());
        assert_eq!(one, four, "{engine:?}");
    }
}

#[test]
fn bad_parameters_are_typed_errors() {
    let c = circle(0.01);
    let p = params(100, EngineKind::Exact);
    for mu in [f64::NAN, -0.5, f64::INFINITY] {
        match GraspAtlas::compute(&c, &material(), mu, ContactModel::Point, &p) {
            Err(grasp_synth::SynthError::Geom(grasp_geom::GeomError::InvalidFriction {
                mu: got,
            })) => assert!(got.to_bits() == mu.to_bits(), "{got} for {mu}"),
            other => panic!("μ = {mu}: {other:?}"),
        }
    }
    let mut bad = p;
    bad.load = f64::NAN;
    assert!(matches!(
        GraspAtlas::compute(&c, &material(), 1.0, ContactModel::Point, &bad),
        Err(grasp_synth::SynthError::InvalidParameter { name: "load", .. })
    ));
}

/// The atlas, its parameters and every grasp survive a JSON round trip.
#[cfg(feature = "serde")]
#[test]
fn atlas_round_trips_through_json() {
    let c = peanut();
    let a = atlas(&c, ContactModel::Point, &params(64, EngineKind::Exact));
    let text = serde_json::to_string(&a).unwrap();
    let b: GraspAtlas = serde_json::from_str(&text).unwrap();
    assert_eq!(a.params.fingers, b.params.fingers);
    assert_eq!(a.params.engine, b.params.engine);
    assert_eq!((a.engine, a.friction), (b.engine, b.friction));
    assert_eq!(
        (a.grasps.len(), a.segments.len()),
        (b.grasps.len(), b.segments.len())
    );
    for (x, y) in a.grasps.iter().zip(&b.grasps) {
        assert_eq!((x.finger, x.model), (y.finger, y.model));
        assert!((x.s_p - y.s_p).abs() <= 4.0 * f64::EPSILON * a.perimeter);
    }
}

/// A (G1) arc shorter than one cell, between two samples, still yields its grasp. On an ellipse
/// with little friction, q at the vertex s = 0 has one arc around the opposite vertex s = L/2,
/// about 2.3e-4 m long (a quarter of a cell at N = 101), and the major axis is a grasp (it is
/// perpendicular to the mirror line). With N odd, L/2 lies halfway between two samples, so no
/// sample satisfies (G1) there: a run taken from the grid samples alone misses the grasp.
#[test]
fn a_g1_arc_shorter_than_a_cell_keeps_its_grasp() {
    let c = ellipse(0.02, 0.01);
    let l = c.perimeter();
    let (n, mu) = (101, 0.02);
    let h = l / n as f64;
    let arcs = grasp_geom::g1_arcs(&c, 0.0, mu).unwrap();
    let arc = arcs
        .iter()
        .find(|a| a.contains(0.5 * l, l))
        .expect("an arc around the opposite vertex");
    assert!(arc.length < 0.5 * h, "{arc:?} against a cell of {h}");
    assert!(
        (0..n).all(|k| !arc.contains(k as f64 * h, l)),
        "a sample lies in {arc:?}"
    );
    for model in [ContactModel::Clamped, ContactModel::Point] {
        let p = params(n, EngineKind::Exact);
        let a = atlas_mu(&c, mu, model, &p);
        let (g, d) = nearest(&a, 0, 0.5 * l).expect("a grasp of finger 0");
        assert!(d <= 2e-9 * l, "{model:?}: nearest grasp {g:?} is {d} away");
        assert!(g.margin_p >= 0.0 && g.margin_q >= 0.0, "{g:?}");
    }
}
