//! `NewtonParams::strict_iteration_budget`: a load path that reaches no stable equilibrium
//! within its `max_total_iterations` gives up there, the searches past critical points
//! included, and a load path that does reach one is not changed by it.
//!
//! The failing case is a ring under two antipodal point loads past its bifurcation
//! (P R²/EI = 2.5 > 1.946, `Point`, 64 elements) with a budget of 30 iterations: the path
//! crosses the bifurcation, and without the strict budget the search past it started a fresh
//! budget (123 iterations in all when this test was written). The succeeding case is a
//! placement of the Fig. 4 shape the atlas at a force samples (5e-7 N, 200 elements).

use std::path::Path;

use grasp::Shape;
use grasp::fem_linear::ContactModel;
use grasp::fem_nonlinear::{NewtonParams, NonlinearError, NonlinearModel, Solution};

/// The atlas's load-path parameters, with the strict budget on or off.
fn params(strict: bool, budget: usize) -> NewtonParams {
    NewtonParams {
        fail_stalled_steps: true,
        strict_iteration_budget: strict,
        max_total_iterations: budget,
        ..NewtonParams::default()
    }
}

/// Iterations of a failed solve that only says "no equilibrium reached".
fn failed_iterations(r: Result<Solution, NonlinearError>) -> usize {
    match r {
        Err(NonlinearError::NoConvergence {
            iterations, last, ..
        }) => {
            assert!(!last.info.converged);
            iterations
        }
        Err(NonlinearError::LimitPoint { last, .. }) => last.info.iterations,
        other => panic!("expected a failed load path, got {other:?}"),
    }
}

#[test]
fn a_failing_load_path_keeps_its_budget() {
    let shape = Shape::load(Path::new("tests/data/circle_mm.json")).unwrap();
    let radius = 5e-3;
    let force = 2.5 * shape.material.bending_stiffness() / (radius * radius);
    let model = NonlinearModel::new(
        shape.contour.clone(),
        shape.material,
        64,
        ContactModel::Point.into(),
    )
    .unwrap();
    let squeeze = model.squeeze(0.0, 0.5 * shape.contour.perimeter()).unwrap();
    let budget = 30;
    // One pseudo-arclength step (at most 12 corrections) may finish after the budget is spent.
    let cap = budget + 12;
    let strict = failed_iterations(squeeze.solve(force, &params(true, budget)));
    assert!(
        strict <= cap,
        "strict budget {budget} overrun: {strict} iterations"
    );
    // The case is one that overruns without the strict budget (else it tests nothing).
    let loose = failed_iterations(squeeze.solve(force, &params(false, budget)));
    assert!(
        loose > cap,
        "only {loose} iterations without the strict budget"
    );
}

#[test]
fn a_succeeding_load_path_is_unchanged_by_the_strict_budget() {
    let shape = Shape::load(Path::new("fixtures/fig4.json")).unwrap();
    let model = NonlinearModel::new(
        shape.contour.clone(),
        shape.material,
        200,
        ContactModel::Clamped.into(),
    )
    .unwrap();
    let l = shape.contour.perimeter();
    let s_q = 99.0 * l / 200.0;
    let far = model.squeeze(s_q, s_q + 0.5 * l).unwrap();
    let a = far.solve(5e-7, &params(true, 400)).unwrap();
    let b = far.solve(5e-7, &params(false, 400)).unwrap();
    assert!(a.info.converged);
    assert_eq!(a.dofs, b.dofs);
    assert_eq!(a.p_tilde, b.p_tilde);
    assert_eq!(a.info.iterations, b.info.iterations);
}
