//! Theorem 2: under linear elasticity the grasps do not depend on the squeezing force.

mod common;

use common::*;
use grasp_fem_linear::exact::ExactEngine;
use grasp_fem_linear::fem::FemEngine;
use grasp_fem_linear::{ContactModel, LinearEngine};
use grasp_geom::strategies::{perturbed_ellipse, random_blob};
use grasp_geom::{Contour, cross};
use grasp_synth::{AtlasParams, EngineKind, GraspAtlas};
use proptest::prelude::*;

const N: usize = 96;

fn shape() -> impl Strategy<Value = Contour> {
    prop_oneof![perturbed_ellipse(), random_blob()]
}

fn engine_kinds() -> [(EngineKind, ContactModel); 4] {
    let fem = EngineKind::Fem;
    [
        (EngineKind::Exact, ContactModel::Clamped),
        (EngineKind::Exact, ContactModel::Point),
        (fem, ContactModel::Clamped),
        (fem, ContactModel::Point),
    ]
}

fn key(a: &GraspAtlas) -> Vec<(usize, f64)> {
    a.grasps.iter().map(|g| (g.finger, g.s_p)).collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    /// The same grasps at two forces in the linear range; p̃ − p scales by f2/f1 and lies on pq.
    #[test]
    fn the_atlas_does_not_depend_on_the_force(
        c in shape(), f1 in 1e-4..1e-2f64, f2 in 1e-4..1e-2f64,
    ) {
        for (engine, model) in engine_kinds() {
            let p1 = AtlasParams { load: f1, ..params(N, engine) };
            let p2 = AtlasParams { load: f2, ..p1 };
            let (a1, a2) = (atlas(&c, model, &p1), atlas(&c, model, &p2));
            // Equal empty atlases would prove nothing: every closed loop has grasps, isolated
            // or (near a circle, in `Clamped`) in a region.
            prop_assert!(
                !(a1.grasps.is_empty() && a1.regions.is_empty()),
                "{:?} {:?}: no grasp", engine, model
            );
            prop_assert_eq!(key(&a1), key(&a2), "{:?} {:?}", engine, model);
            prop_assert_eq!(a1.regions.len(), a2.regions.len());
            prop_assert_eq!(a1.segments.len(), a2.segments.len());
            prop_assert!((a2.force / a1.force - f2 / f1).abs() <= 1e-12 * f2 / f1);
            for (g1, g2) in a1.grasps.iter().zip(&a2.grasps) {
                let scaled = g1.displacement * (f2 / f1);
                prop_assert!((g2.displacement - scaled).norm() <= 1e-12 * scaled.norm());
                // p̃ on segment pq: along u, short of q. The root is refined in arc length to
                // `root_tolerance` L, so the (G2) sine left at it may reach the residual's
                // slope times that: on a steep root (|slope| > 50) more than the 1e-7 that
                // bounds it elsewhere.
                let pq = g1.q - g1.p;
                let d = g1.displacement;
                let sine = cross(&d, &pq) / (d.norm() * pq.norm());
                let bound = (2.0 * g1.residual_slope.abs() * p1.root_tolerance).max(1e-7);
                prop_assert!(sine.abs() <= bound, "sine {:e} > {:e}: {:?}", sine, bound, g1);
                prop_assert!(d.dot(&pq) > 0.0 && d.norm() < pq.norm());
            }
        }
    }

    /// Independently of the atlas: the full linear solution at random placements displaces p
    /// proportionally to f, so its direction (and with it (G2) being met or not) is the same
    /// at both forces — a placement that is not a grasp at f1 is not one at f2.
    #[test]
    fn solutions_scale_with_the_force(
        c in shape(), f1 in 1e-4..1e-2f64, f2 in 1e-4..1e-2f64,
        t in proptest::collection::vec((0.0..1.0f64, 0.1..0.9f64), 6),
    ) {
        let l = c.perimeter();
        let ei = material().bending_stiffness();
        let (force1, force2) = (f1 * ei / (l * l), f2 * ei / (l * l));
        for model in [ContactModel::Clamped, ContactModel::Point] {
            let exact = ExactEngine::new(c.clone(), material(), model).unwrap();
            let fem = FemEngine::new(c.clone(), material(), model, N).unwrap();
            for &(a, gap) in &t {
                let (s_q, s_p) = (a * l, (a + gap) * l);
                let e1 = exact.solve(s_q, s_p, force1).unwrap().displacement_p();
                let e2 = exact.solve(s_q, s_p, force2).unwrap().displacement_p();
                prop_assert!((e2 - e1 * (force2 / force1)).norm() <= 1e-12 * e2.norm());
                let m1 = fem.solve(s_q, s_p, force1).unwrap().displacement_p();
                let m2 = fem.solve(s_q, s_p, force2).unwrap().displacement_p();
                prop_assert!((m2 - m1 * (force2 / force1)).norm() <= 1e-10 * m2.norm());
                // The residual the atlas roots is a property of B alone.
                let c1 = exact.compliance(s_q, s_p).unwrap();
                let u = c1.direction();
                let sine1 = cross(&e1, &u) / e1.norm();
                let sine2 = cross(&e2, &u) / e2.norm();
                prop_assert!((sine1 - c1.g2_sine()).abs() <= 1e-9);
                prop_assert!((sine1 - sine2).abs() <= 1e-12);
            }
        }
    }
}

/// The displacement an atlas reports is the exact solution's at the atlas force.
#[test]
fn grasp_displacements_are_the_exact_solutions() {
    let c = peanut();
    for model in [ContactModel::Clamped, ContactModel::Point] {
        let a = atlas(&c, model, &params(120, EngineKind::Exact));
        let engine = ExactEngine::new(c.clone(), material(), model).unwrap();
        assert!(a.grasps.len() > 10);
        for g in &a.grasps {
            let d = engine
                .solve(g.s_q, g.s_p, a.force)
                .unwrap()
                .displacement_p();
            assert!((d - g.displacement).norm() <= 1e-10 * d.norm(), "{g:?}");
        }
    }
}
