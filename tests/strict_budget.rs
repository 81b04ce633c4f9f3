//! `NewtonParams::strict_iteration_budget`: a load path that finds no stable equilibrium gives
//! up within its `max_total_iterations`, the searches past critical points included, and a
//! load path that does find one is not changed by it.
//!
//! The placement is one the atlas at a force samples (the Fig. 4 shape at 5e-7 N, 200 still
//! fingers, 200 elements, `Clamped`): still finger 99 of 200, p at sample 49 of 96, 0.46 mm
//! from q. Its path passes critical points and reaches no stable equilibrium; without the
//! strict budget every search past a critical point starts a fresh budget, and the solve took
//! 1 124 iterations.

use std::path::Path;

use grasp::Shape;
use grasp::fem_linear::ContactModel;
use grasp::fem_nonlinear::{NewtonParams, NonlinearError, NonlinearModel};

const FORCE: f64 = 5e-7;

/// The atlas's load-path parameters, with the strict budget on or off.
fn params(strict: bool) -> NewtonParams {
    NewtonParams {
        fail_stalled_steps: true,
        strict_iteration_budget: strict,
        ..NewtonParams::default()
    }
}

/// Iterations of a failed solve that only says "no equilibrium reached".
fn failed_iterations(r: Result<grasp::fem_nonlinear::Solution, NonlinearError>) -> usize {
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
fn a_failing_load_path_keeps_its_budget_and_a_succeeding_one_is_unchanged() {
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
    let near = model.squeeze(s_q, 49.0 * l / 96.0).unwrap();

    let strict = params(true);
    let spent = failed_iterations(near.solve(FORCE, &strict));
    // One pseudo-arclength step (at most 12 corrections) may finish after the budget is spent.
    assert!(
        spent <= strict.max_total_iterations + 12,
        "strict budget of {} overrun: {spent} iterations",
        strict.max_total_iterations
    );
    // The case is one that overruns without the strict budget (else it tests nothing).
    let loose = failed_iterations(near.solve(FORCE, &params(false)));
    assert!(
        loose > strict.max_total_iterations + 12,
        "only {loose} iterations without the strict budget"
    );

    // A placement whose path reaches a stable equilibrium: the same solution, bit for bit.
    let far = model.squeeze(s_q, s_q + 0.5 * l).unwrap();
    let a = far.solve(FORCE, &strict).unwrap();
    let b = far.solve(FORCE, &params(false)).unwrap();
    assert!(a.info.converged);
    assert_eq!(a.dofs, b.dofs);
    assert_eq!(a.p_tilde, b.p_tilde);
    assert_eq!(a.info.iterations, b.info.iterations);
}
