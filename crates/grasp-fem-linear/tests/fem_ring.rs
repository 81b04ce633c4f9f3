//! Thin ring squeezed across a diameter against the classical closed forms (Timoshenko; Roark),
//! including the stretching terms of the paper's energy (4).

use std::f64::consts::PI;

use grasp_fem_linear::fem::FemEngine;
use grasp_fem_linear::{ContactModel, LinearEngine, Material};
use grasp_geom::{Circle, Contour, Vec2};

const R: f64 = 4e-3;

fn ring_engine(model: ContactModel, n: usize) -> (FemEngine, Material) {
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    let ring = Contour::new(Circle::new(Vec2::new(0.002, -0.001), R).unwrap()).unwrap();
    (FemEngine::new(ring, material, model, n).unwrap(), material)
}

/// Unit-load method on the quarter ring with M(θ) = P R (1/π − sin θ / 2) and
/// N(θ) = −(P/2) sin θ (θ from the load point): the loaded diameter shortens by
/// (π/4 − 2/π) P R³/EI + (π/4) P R/EA and the perpendicular one lengthens by
/// (2/π − 1/2) P R³/EI − (1/2) P R/EA.
fn closed_forms(material: &Material, p: f64) -> (f64, f64) {
    let (ei, ea) = (material.bending_stiffness(), material.axial_stiffness());
    let loaded = (PI / 4.0 - 2.0 / PI) * p * R.powi(3) / ei + PI / 4.0 * p * R / ea;
    let side = (2.0 / PI - 0.5) * p * R.powi(3) / ei - 0.5 * p * R / ea;
    (loaded, side)
}

#[test]
fn ring_diameters_match_closed_forms_at_n_64_in_both_models() {
    let force = 1e-9;
    for model in [ContactModel::Clamped, ContactModel::Point] {
        let (fem, material) = ring_engine(model, 64);
        let l = fem.contour().perimeter();
        let (s_q, s_p) = (0.1 * l, 0.6 * l);
        let sol = fem.solve(s_q, s_p, force).unwrap();
        let (want_loaded, want_side) = closed_forms(&material, force);
        let u = sol.compliance().direction();
        let d_p = sol.displacement_p();
        let d_q = sol.displacement_q();
        let loaded = (d_p - d_q).dot(&u);
        // The perpendicular diameter: the points a quarter turn either side.
        let a = sol.displacement_at(s_q + 0.25 * l).unwrap();
        let b = sol.displacement_at(s_q - 0.25 * l).unwrap();
        let perp = Vec2::new(-u.y, u.x);
        let side = (a - b).dot(&perp).abs();
        let e_loaded = (loaded / want_loaded - 1.0).abs();
        let e_side = (side / want_side - 1.0).abs();
        eprintln!("{model:?}: loaded rel err {e_loaded:.2e}, side rel err {e_side:.2e}");
        assert!(
            e_loaded < 5e-4,
            "{model:?} loaded {loaded} vs {want_loaded}"
        );
        assert!(e_side < 5e-4, "{model:?} side {side} vs {want_side}");
        // The stretching terms are resolved: dropping them would miss by more than the tolerance.
        let bending_only = (PI / 4.0 - 2.0 / PI) * force * R.powi(3) / material.bending_stiffness();
        assert!((loaded / bending_only - 1.0).abs() > 2.0 * e_loaded);
        // q is held; by symmetry the tangents do not want to rotate: couples vanish (to the
        // rounding of a system with condition number ~ (12 L²/h²) N², i.e. ~1e-9 of P R).
        assert!(d_q.norm() < 1e-12 * d_p.norm());
        let (mq, mp) = sol.couples();
        assert!(
            mq.abs() < 1e-7 * force * R && mp.abs() < 1e-7 * force * R,
            "{mq} {mp}"
        );
        // Clapeyron: U = ½ f u·δ_p.
        let clapeyron = 0.5 * force * u.dot(&d_p);
        assert!((sol.strain_energy() / clapeyron - 1.0).abs() < 1e-10);
        assert!(sol.within_linear_range());
        // The antipode is a grasp in both models; off the mesh nodes the residual is the
        // discretisation error (O(N⁻⁴), a few 1e-6 at N = 64).
        let sine = sol.compliance().g2_sine();
        eprintln!("{model:?}: g2 sine {sine:.1e}");
        assert!(sol.satisfies_g2(1e-5), "{sine}");
    }
}

#[test]
fn uniform_sweep_on_the_ring_matches_the_closed_form_at_a_node() {
    // On the ring the contact couples vanish, so even the uniform mesh is accurate.
    let (fem, material) = ring_engine(ContactModel::Clamped, 64);
    let sweep = fem.sweep(0).unwrap();
    let c = &sweep[31]; // p = node 32, the antipode
    let u = c.direction();
    let (want, _) = closed_forms(&material, 1.0);
    assert!(((c.matrix * u).dot(&u) / want - 1.0).abs() < 5e-4);
    assert!(c.g2_sine().abs() < 1e-9);
}
