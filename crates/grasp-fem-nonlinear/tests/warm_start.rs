//! `Squeeze::solve_near`: Newton at one force from a neighbouring placement's state lands on the
//! equilibrium that the full load path reaches; bad guesses are typed errors.

use grasp_fem_linear::Material;
use grasp_fem_nonlinear::{NewtonParams, NonlinearError, NonlinearModel, Support};
use grasp_geom::{Contour, Ellipse, Vec2};

#[test]
fn a_neighbours_state_converges_to_the_load_paths_equilibrium() {
    let contour = Contour::new(Ellipse::new(Vec2::zeros(), 6e-3, 4e-3).unwrap()).unwrap();
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    let l = contour.perimeter();
    // F L² / EI = 40: p moves by several per cent of |pq|.
    let force = 40.0 * material.bending_stiffness() / (l * l);
    let warm = NewtonParams {
        switch_branches: false,
        min_load_step: 1.0,
        max_iterations: 12,
        max_total_iterations: 12,
        ..NewtonParams::default()
    };
    for support in [Support::Clamped, Support::Point] {
        let model = NonlinearModel::new(contour.clone(), material, 96, support).unwrap();
        let (s_q, s_p) = (0.05 * l, 0.52 * l);
        let first = model
            .squeeze(s_q, s_p)
            .unwrap()
            .solve(force, &NewtonParams::default());
        let first = first.unwrap();
        let next = model.squeeze(s_q, s_p + 0.01 * l).unwrap();
        let path = next.solve(force, &NewtonParams::default()).unwrap();
        let near = next.solve_near(&first.dofs, force, &warm).unwrap();
        let gap = (near.p_tilde - path.p_tilde).norm() / l;
        assert!(gap <= 1e-9, "{support:?}: {gap:.2e} L");
        assert!((near.p_tilde - near.p).norm() > 1e-2 * (near.q - near.p).norm());
        assert!(near.info.converged);
        // The constraints hold: q did not move.
        let q_def = next.deformed_point(&near, s_q).unwrap();
        assert!((q_def - near.q).norm() <= 1e-12 * l, "{support:?}");
    }
}

#[test]
fn bad_guesses_are_typed_errors() {
    let contour = Contour::new(Ellipse::new(Vec2::zeros(), 6e-3, 4e-3).unwrap()).unwrap();
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    let model = NonlinearModel::new(contour, material, 32, Support::Point).unwrap();
    let sq = model.squeeze(0.0, 0.01).unwrap();
    let p = NewtonParams::default();
    let n = sq.dof_count();
    assert!(matches!(
        sq.solve_near(&vec![0.0; n + 1], 1e-3, &p),
        Err(NonlinearError::InvalidParameter { .. })
    ));
    let mut nan = vec![0.0; n];
    nan[3] = f64::NAN;
    assert!(matches!(
        sq.solve_near(&nan, 1e-3, &p),
        Err(NonlinearError::NonFinite { .. })
    ));
    assert!(matches!(
        sq.solve_near(&vec![0.0; n], f64::INFINITY, &p),
        Err(NonlinearError::InvalidForce { .. })
    ));
}
