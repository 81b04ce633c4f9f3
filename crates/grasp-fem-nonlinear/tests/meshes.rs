//! Any mesh, any force: fine meshes solve from a tiny force up to the critical one and agree
//! with coarse ones; absurd forces are typed errors.

use grasp_fem_linear::Material;
use grasp_fem_nonlinear::{NewtonParams, NonlinearError, NonlinearModel, Support};
use grasp_geom::{Circle, Contour, Ellipse, Vec2};
use std::f64::consts::PI;

const R: f64 = 4e-3;

fn material() -> Material {
    Material::new(1e6, 1e-4, 1e-4).unwrap()
}

fn ring() -> Contour {
    Contour::new(Circle::new(Vec2::zeros(), R).unwrap()).unwrap()
}

fn ellipse() -> Contour {
    Contour::new(Ellipse::new(Vec2::zeros(), 6e-3, 3.5e-3).unwrap()).unwrap()
}

/// δp at `n` elements.
fn delta_p(c: &Contour, support: Support, n: usize, s_q: f64, s_p: f64, force: f64) -> Vec2 {
    let sq = NonlinearModel::new(c.clone(), material(), n, support)
        .unwrap()
        .squeeze(s_q, s_p)
        .unwrap();
    let sol = sq.solve(force, &NewtonParams::default()).unwrap();
    assert!(sol.info.converged);
    assert!(sol.dofs.iter().all(|v| v.is_finite()));
    sol.p_tilde - sol.p
}

#[test]
fn coarse_and_fine_meshes_agree() {
    let ei = material().bending_stiffness();
    let r = ring();
    let l = r.perimeter();
    let e = ellipse();
    // An off-symmetry ellipse placement, both contact models, at a moderate force.
    let (eq, ep) = (e.arc_length_at(1.4 * PI), e.arc_length_at(0.45 * PI));
    for support in [Support::Point, Support::Clamped] {
        for (c, s_q, s_p, f) in [
            (&r, 0.75 * l, 0.25 * l, 1.5 * ei / (R * R)),
            (&e, eq, ep, 1.0 * ei / (R * R)),
        ] {
            let coarse = delta_p(c, support, 256, s_q, s_p, f);
            let fine = delta_p(c, support, 4096, s_q, s_p, f);
            let rel = (coarse - fine).norm() / fine.norm();
            assert!(rel < 1e-5, "{support:?}: 256 vs 4096 differ by {rel:e}");
        }
    }
}

#[test]
fn a_fine_mesh_solves_from_a_tiny_force_to_the_critical_one() {
    let ei = material().bending_stiffness();
    let l = ring().perimeter();
    let sq = NonlinearModel::new(ring(), material(), 4096, Support::Point)
        .unwrap()
        .squeeze(0.75 * l, 0.25 * l)
        .unwrap();
    // 1e-10 N: the linear regime; the shortening is (π/4 − 2/π) P R³/EI to first order.
    let tiny = 1e-10;
    let sol = sq.solve(tiny, &NewtonParams::default()).unwrap();
    let want = (PI / 4.0 - 2.0 / PI) * tiny * R.powi(3) / ei;
    let got = (sol.p_tilde - sol.p).norm();
    assert!((got / want - 1.0).abs() < 1e-3, "{got} vs {want}");
    // Just below the sway bifurcation (P R²/EI ≈ 1.946) the path is still stable and regular.
    let near = 1.9 * ei / (R * R);
    let sol = sq.solve(near, &NewtonParams::default()).unwrap();
    assert!(sol.info.events.is_empty());
    assert_eq!(sq.negative_eigenvalues(&sol.dofs, 0.0).unwrap(), 0);
}

#[test]
fn an_absurd_force_is_a_typed_error() {
    let l = ring().perimeter();
    let sq = NonlinearModel::new(ring(), material(), 4096, Support::Clamped)
        .unwrap()
        .squeeze(0.75 * l, 0.25 * l)
        .unwrap();
    match sq.solve(1e300, &NewtonParams::default()) {
        Err(NonlinearError::ForceBeyondModel { force, limit }) => {
            assert_eq!(force, 1e300);
            assert!((limit / material().axial_stiffness() - 1.0).abs() < 1e-12);
        }
        other => panic!("expected ForceBeyondModel, got {other:?}"),
    }
}

#[test]
fn the_nearest_grasp_at_a_force_is_the_mirror_chord() {
    // q at the bottom of the ellipse, p started off the top: by mirror symmetry the only
    // nearby root of the (G2) offset is p at the top, at any force.
    let e = ellipse();
    let ei = material().bending_stiffness();
    let model = NonlinearModel::new(e.clone(), material(), 96, Support::Point).unwrap();
    let (s_q, s_top) = (e.arc_length_at(1.5 * PI), e.arc_length_at(0.5 * PI));
    let params = grasp_fem_nonlinear::GraspParams::new(1.0);
    let start = s_top + 0.3e-3;
    let root = model
        .nearest_grasp(s_q, start, 1.0 * ei / (R * R), &params, 2e-3)
        .unwrap()
        .expect("a root near the start");
    let l = e.perimeter();
    assert!((root.s_p - s_top).abs() < 1e-9 * l, "{root:?} vs {s_top}");
    assert!((root.shift + 0.3e-3).abs() < 1e-9 * l);
    assert!(root.offset.abs() < 1e-9);
}

#[test]
fn moving_p_gives_the_fresh_squeeze_bit_for_bit() {
    // One squeeze per still finger, p moved along the curve (as a sweep over p does), must be
    // exactly the squeeze built from scratch for each placement, in every contact model.
    let ei = material().bending_stiffness();
    let e = ellipse();
    let l = e.perimeter();
    let force = 0.5 * ei / (R * R);
    for support in [Support::Clamped, Support::Point, Support::MeanRotation] {
        let model = NonlinearModel::new(e.clone(), material(), 48, support).unwrap();
        let s_q = 0.07 * l;
        let mut moved = model.squeeze(s_q, 0.45 * l).unwrap();
        let mut checked = 0;
        // Placements on and off the nodes, on both sides of the far node, and a rejected one.
        for frac in [0.5, 0.61, 0.3173, 0.55 + 0.5 / 48.0, 0.9] {
            let s_p = frac * l;
            let fresh = model.squeeze(s_q, s_p).unwrap();
            moved.move_p(s_p).unwrap();
            assert_eq!(moved.arc_lengths(), fresh.arc_lengths());
            assert_eq!(moved.contacts(), fresh.contacts());
            assert_eq!(moved.dof_count(), fresh.dof_count());
            assert_eq!(
                moved.mesh().points(),
                fresh.mesh().points(),
                "{support:?} at {frac}"
            );
            let a = moved.solve(force, &NewtonParams::default()).unwrap();
            let b = fresh.solve(force, &NewtonParams::default()).unwrap();
            assert_eq!(a.dofs, b.dofs, "{support:?} at {frac}");
            assert_eq!(a.p_tilde, b.p_tilde);
            assert_eq!(a.couple_q, b.couple_q);
            assert_eq!(moved.max_strain(&a).unwrap(), fresh.max_strain(&b).unwrap());
            checked += 1;
        }
        assert_eq!(checked, 5);
        // p onto q is refused and leaves the squeeze as it was.
        let before = moved.arc_lengths();
        assert!(matches!(
            moved.move_p(s_q + 0.5 * l / 48.0),
            Err(NonlinearError::CoincidentContacts { .. })
        ));
        assert_eq!(moved.arc_lengths(), before);
        assert!(moved.move_p(f64::NAN).is_err());
    }
}
