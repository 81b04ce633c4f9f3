//! Convergence of the FEM to the exact curved-beam solution (an independent engine), both
//! contact models, on an ellipse and a non-convex shape; and the uniform-mesh sweep's error.

use grasp_fem_linear::exact::ExactEngine;
use grasp_fem_linear::fem::{FemEngine, SweepSpace};
use grasp_fem_linear::{Compliance, ContactModel, LinearEngine, Material};
use grasp_geom::{Contour, CubicBSpline, Ellipse, Vec2};

fn material() -> Material {
    Material::new(1e6, 1e-4, 1e-4).unwrap()
}

fn ellipse() -> Contour {
    Contour::new(Ellipse::new(Vec2::new(0.001, -0.002), 0.012, 0.007).unwrap()).unwrap()
}

/// A non-convex "kidney": a closed spline through points with a dent.
fn kidney() -> Contour {
    let pts: Vec<Vec2> = (0..16)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 16.0;
            let r = 0.01 * (1.0 - 0.35 * (a.cos()).powi(8) * if a.cos() > 0.0 { 1.0 } else { 0.0 })
                + 0.002 * (3.0 * a).sin();
            Vec2::new(1.4 * r * a.cos(), r * a.sin())
        })
        .collect();
    Contour::new(CubicBSpline::interpolating(&pts).unwrap()).unwrap()
}

fn relative_error(a: &Compliance, b: &Compliance) -> f64 {
    (a.matrix - b.matrix).norm() / b.matrix.norm()
}

/// Pairs as fractions of the perimeter (deterministic, not aligned with the mesh nodes).
const PAIRS: [(f64, f64); 4] = [
    (0.0123, 0.5371),
    (0.2017, 0.6629),
    (0.4441, 0.8893),
    (0.731, 0.2243),
];

fn errors(contour: &Contour, model: ContactModel, n: usize) -> f64 {
    let exact = ExactEngine::new(contour.clone(), material(), model).unwrap();
    let fem = FemEngine::new(contour.clone(), material(), model, n).unwrap();
    let l = contour.perimeter();
    PAIRS
        .iter()
        .map(|&(a, b)| {
            let e = exact.compliance(a * l, b * l).unwrap();
            let f = fem.compliance(a * l, b * l).unwrap();
            relative_error(&f, &e)
        })
        .fold(0.0, f64::max)
}

fn assert_order(name: &str, contour: &Contour, model: ContactModel, min_order: f64) {
    let ns = [32, 64, 128, 256];
    let errs: Vec<f64> = ns.iter().map(|&n| errors(contour, model, n)).collect();
    eprintln!("{name} {model:?}: errors {errs:?}");
    // Observed order between the two finest meshes that are above rounding.
    let order = (errs[1] / errs[3]).log2() / 2.0;
    eprintln!("{name} {model:?}: order {order:.2}");
    assert!(
        order >= min_order,
        "{name} {model:?}: order {order} < {min_order}, {errs:?}"
    );
    assert!(
        errs[3] < 2e-4,
        "{name} {model:?}: error {} at N = 256",
        errs[3]
    );
}

#[test]
fn pair_solves_converge_at_fourth_order_on_an_ellipse() {
    for model in [ContactModel::Clamped, ContactModel::Point] {
        assert_order("ellipse", &ellipse(), model, 3.5);
    }
}

#[test]
fn pair_solves_converge_at_fourth_order_on_a_non_convex_shape() {
    for model in [ContactModel::Clamped, ContactModel::Point] {
        assert_order("kidney", &kidney(), model, 3.5);
    }
}

#[test]
fn couples_converge_to_the_exact_engine() {
    let c = ellipse();
    let l = c.perimeter();
    for model in [ContactModel::Clamped, ContactModel::Point] {
        let exact = ExactEngine::new(c.clone(), material(), model).unwrap();
        let fem = FemEngine::new(c.clone(), material(), model, 96).unwrap();
        let (sq, sp) = (0.11 * l, 0.63 * l);
        let e = exact.compliance(sq, sp).unwrap();
        let f = fem.compliance(sq, sp).unwrap();
        let scale = e.couple_q.norm().max(e.couple_p.norm());
        eprintln!(
            "{model:?}: couples fem {:?} {:?} exact {:?} {:?}",
            f.couple_q, f.couple_p, e.couple_q, e.couple_p
        );
        assert!((f.couple_q - e.couple_q).norm() < 1e-5 * scale);
        assert!((f.couple_p - e.couple_p).norm() < 1e-5 * scale);
    }
}

/// Largest B error and (G2) sine error of the fixed finger at q = node 3 against the exact
/// engine, at four node p and at four p between nodes, for N = 50, 100, 200, 400.
fn sweep_errors(model: ContactModel, space: SweepSpace) -> (Vec<f64>, Vec<f64>) {
    let c = ellipse();
    let l = c.perimeter();
    let exact = ExactEngine::new(c.clone(), material(), model).unwrap();
    let (mut errs, mut sines) = (Vec::new(), Vec::new());
    for n in [50, 100, 200, 400] {
        let fem = FemEngine::with_space(c.clone(), material(), model, n, space).unwrap();
        let h = l / n as f64;
        let finger = fem.fixed_finger(3.0 * h).unwrap();
        let (mut e_max, mut s_max) = (0.0f64, 0.0f64);
        for k in [n / 5, n / 3, n / 2 + 1, 3 * n / 4] {
            // On a node, and 0.37 of a cell past it.
            for s_p in [k as f64 * h, (k as f64 + 0.37) * h] {
                let f = finger.compliance(s_p).unwrap();
                let e = exact.compliance(3.0 * h, s_p).unwrap();
                e_max = e_max.max(relative_error(&f, &e));
                s_max = s_max.max((f.g2_sine() - e.g2_sine()).abs());
            }
        }
        // The engine's stated bound on the (G2) sine error holds at every size measured.
        assert!(
            s_max <= fem.g2_sine_error_bound(),
            "{model:?} {space:?} N {n}: {s_max}"
        );
        errs.push(e_max);
        sines.push(s_max);
    }
    eprintln!("sweep {model:?} {space:?}: B errors {errs:?}, g2 sine errors {sines:?}");
    (errs, sines)
}

/// Observed order over N = 50 → 400 (three doublings).
fn order(e: &[f64]) -> f64 {
    (e[0] / e[3]).log2() / 3.0
}

/// The default fixed-finger space (C¹ cubics, a double knot at every node) carries the moment
/// jump of a held tangent at any node, and between nodes the finger interpolates node values
/// at the same order: B and the (G2) sine converge at fourth order in both models.
#[test]
fn hermite_sweep_is_fourth_order_in_both_models() {
    for model in [ContactModel::Clamped, ContactModel::Point] {
        let (errs, sines) = sweep_errors(model, SweepSpace::Hermite);
        let (b, s) = (order(&errs), order(&sines));
        eprintln!("hermite {model:?}: B order {b:.2}, sine order {s:.2}");
        assert!(b > 3.5 && s > 3.5, "{model:?}: B order {b}, sine order {s}");
    }
}

/// The paper's space (C² cubics on the nodes) cannot carry the moment jump at a held
/// tangent: in `Clamped` B and the sine converge like 1/N; in `Point` B is first order too
/// (the couple at q under a load across u) but the sine is fast, since along u that couple
/// vanishes by moment balance. Measured and recorded in docs/mechanics.md.
#[test]
fn spline_sweep_is_first_order_in_clamped_and_fast_along_u_in_point() {
    for model in [ContactModel::Clamped, ContactModel::Point] {
        let (errs, sines) = sweep_errors(model, SweepSpace::Spline);
        let (b, s) = (order(&errs), order(&sines));
        eprintln!("spline {model:?}: B order {b:.2}, sine order {s:.2}");
        assert!((0.7..1.6).contains(&b), "B order {b}");
        match model {
            ContactModel::Clamped => assert!((0.7..1.6).contains(&s), "{s}"),
            ContactModel::Point => assert!(s > 3.0, "sine order {s}"),
        }
    }
}
