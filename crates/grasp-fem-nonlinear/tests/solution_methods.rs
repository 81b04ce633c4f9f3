//! The deformed curve and the max strain of a nonlinear solution, against the exact linear
//! curved-beam solution at a small force (where the two models agree to first order in f).

use grasp_fem_linear::exact::ExactEngine;
use grasp_fem_linear::{ContactModel, Material};
use grasp_fem_nonlinear::{NewtonParams, NonlinearModel, Support};
use grasp_geom::{Circle, Contour, Vec2};

const R: f64 = 4e-3;

#[test]
fn deformed_curve_and_max_strain_match_the_exact_linear_solution_at_small_force() {
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    let ring = Contour::new(Circle::new(Vec2::zeros(), R).unwrap()).unwrap();
    let l = ring.perimeter();
    let (s_q, s_p) = (0.75 * l, 0.3 * l);
    let force = 1e-3 * material.bending_stiffness() / (R * R);
    let sq = NonlinearModel::new(ring.clone(), material, 256, Support::Clamped)
        .unwrap()
        .squeeze(s_q, s_p)
        .unwrap();
    let sol = sq.solve(force, &NewtonParams::default()).unwrap();
    let engine = ExactEngine::new(ring.clone(), material, ContactModel::Clamped).unwrap();
    let lin = engine.solve(s_q, s_p, force).unwrap();

    let samples = 200;
    let curve = sq.deformed_curve(&sol, samples).unwrap();
    assert_eq!(curve.len(), samples);
    let mut worst = 0.0f64;
    let mut scale = 0.0f64;
    for (k, c) in curve.iter().enumerate() {
        let s = k as f64 * l / samples as f64;
        let d = lin.displacement_at(s).unwrap();
        scale = scale.max(d.norm());
        worst = worst.max((c - (ring.point(s) + d)).norm());
    }
    assert!(scale > 0.0);
    assert!(worst < 1e-3 * scale, "{worst} {scale}");

    let e = sq.max_strain(&sol).unwrap();
    let e_lin = lin.max_strain();
    assert!((e / e_lin - 1.0).abs() < 3e-3, "{e} {e_lin}");

    // A solution of another squeeze is refused.
    let other = NonlinearModel::new(ring, material, 64, Support::Clamped)
        .unwrap()
        .squeeze(s_q, s_p)
        .unwrap()
        .rest_solution();
    assert!(sq.max_strain(&other).is_err());
    assert!(sq.deformed_curve(&other, 4).is_err());
}
