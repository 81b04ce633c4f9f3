//! Pair solves at random placements on a thick section, against the exact curved-beam engine.
//!
//! A finger's force has a component along the tangent, so the axial force N = EA ε jumps at
//! both contacts and the membrane strain ε = t·δ' must jump there. A displacement space that is
//! C¹ at the contacts cannot carry that jump, and its error is O(1/N) times the membrane part
//! of the compliance: invisible on a thin section (EA L²/EI ≈ 10⁶), first order on a thick one
//! (h = 1 mm on a 30 mm loop, EA L²/EI ≈ 10⁴). The contact knots must carry it in both models.

use grasp_fem_linear::exact::ExactEngine;
use grasp_fem_linear::fem::FemEngine;
use grasp_fem_linear::{ContactModel, LinearEngine, Material};
use grasp_geom::{Contour, CubicBSpline, Vec2};

/// A 1 mm square section.
fn material() -> Material {
    Material::new(1e6, 1e-3, 1e-3).unwrap()
}

/// A non-convex bean of perimeter about 30 mm.
fn bean() -> Contour {
    let pts: Vec<Vec2> = (0..16)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 16.0;
            let r = 0.004 * (1.0 - 0.35 * a.cos().max(0.0).powi(8)) + 0.0008 * (3.0 * a).sin();
            Vec2::new(1.4 * r * a.cos(), r * a.sin())
        })
        .collect();
    Contour::new(CubicBSpline::interpolating(&pts).unwrap()).unwrap()
}

/// Placements as fractions of the perimeter from a fixed linear congruential sequence: no
/// relation to any mesh's nodes.
fn placements() -> Vec<(f64, f64)> {
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = || {
        x = x
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..6)
        .map(|_| {
            let a = next();
            // p at least a tenth of the loop away from q.
            (a, (a + 0.1 + 0.8 * next()).fract())
        })
        .collect()
}

/// Largest relative error of B, and largest error of the (G2) sine, over the placements.
fn errors(model: ContactModel, n: usize) -> (f64, f64) {
    let c = bean();
    let l = c.perimeter();
    let exact = ExactEngine::new(c.clone(), material(), model).unwrap();
    let fem = FemEngine::new(c, material(), model, n).unwrap();
    let (mut eb, mut es) = (0.0f64, 0.0f64);
    for (a, b) in placements() {
        let e = exact.compliance(a * l, b * l).unwrap();
        let f = fem.compliance(a * l, b * l).unwrap();
        eb = eb.max((f.matrix - e.matrix).norm() / e.matrix.norm());
        es = es.max((f.g2_sine() - e.g2_sine()).abs());
    }
    (eb, es)
}

#[test]
fn the_section_is_thick_enough_to_show_the_axial_term() {
    let l = bean().perimeter();
    assert!((0.025..0.035).contains(&l), "perimeter {l}");
    let m = material();
    let ratio = m.axial_stiffness() * l * l / m.bending_stiffness();
    assert!(ratio < 2e4, "EA L²/EI = {ratio}");
}

#[test]
fn pair_solves_at_random_placements_are_fourth_order_on_a_thick_section() {
    for model in [ContactModel::Clamped, ContactModel::Point] {
        let ns = [48, 96, 192, 384];
        let errs: Vec<(f64, f64)> = ns.iter().map(|&n| errors(model, n)).collect();
        eprintln!("thick {model:?}: (B, sine) errors {errs:?}");
        // Observed orders over the three doublings.
        let ob = (errs[0].0 / errs[3].0).log2() / 3.0;
        let os = (errs[0].1 / errs[3].1).log2() / 3.0;
        eprintln!("thick {model:?}: B order {ob:.2}, sine order {os:.2}");
        assert!(ob > 3.5, "{model:?}: B order {ob}, {errs:?}");
        assert!(os > 3.5, "{model:?}: sine order {os}, {errs:?}");
        assert!(
            errs[3].0 < 1e-6,
            "{model:?}: B error {} at N = 384",
            errs[3].0
        );
    }
}
