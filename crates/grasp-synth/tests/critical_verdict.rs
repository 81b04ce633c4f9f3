//! A strength verdict names a critical point only when the solver located one. Here the end of
//! a grasp of the Fig. 4 shape (48 elements, `Clamped`, the `rank` defaults) whose range ends
//! where the path turns sharply into a sway, checked independently of the solver's regula
//! falsi, mode and continuation: the lowest eigenvalue of the reduced stiffness on the stable
//! path, by spectrum slicing (inertia counts of the shifted stiffness, bisected), vanishes
//! where the solver says, and linearly in the force, the law of a simple bifurcation (a fold's
//! is a square root); the placement pushed under displacement control (a method that passes a
//! limit point in force stably, the force turning down) goes through the critical force with
//! the force rising and the path stable; and the dead-load path traced from rest by
//! pseudo-arclength continuation has no fold, every point stable, while p swings off the line
//! pq. No limit point, so the verdict is `bifurcation` (an imperfect one), although the mode's
//! load alignment (0.020 > 1e-3, a criterion made for symmetric shapes) alone would call it a
//! fold; it was reported `instability` before the solver checked its fold candidates.

use std::path::PathBuf;

use grasp_fem_linear::Material;
use grasp_fem_nonlinear::{NewtonParams, NonlinearModel, PathLimit, Support};
use grasp_geom::{Contour, CubicBSpline, Vec2};
use grasp_synth::{StrengthLimit, StrengthParams, strength};

/// The grasp: q, and p at F = 0 (m), from `grasp rank fixtures/fig4.json`.
const S_Q: f64 = 2.999_999_078_612_684_2e-3;
const S_P0: f64 = 27.094_043_599_870_81e-3;

fn fig4() -> Contour {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/fig4.json");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("fixture readable"))
            .expect("fixture is JSON");
    assert_eq!(doc["units"], "mm");
    let pts: Vec<Vec2> = doc["curve"]["control_points"]
        .as_array()
        .expect("control points")
        .iter()
        .map(|p| Vec2::new(p[0].as_f64().expect("x"), p[1].as_f64().expect("y")) * 1e-3)
        .collect();
    Contour::new(CubicBSpline::new(pts).expect("valid spline")).expect("simple closed curve")
}

#[test]
fn a_fig4_range_that_ends_at_a_critical_point_ends_where_the_stiffness_turns_singular() {
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    let model = NonlinearModel::new(fig4(), material, 48, Support::Clamped).unwrap();
    let st = strength(&model, S_Q, S_P0, 1.0, &StrengthParams::default()).unwrap();
    assert_eq!(st.limited_by, StrengthLimit::Bifurcation);
    let c = st.critical.expect("a located critical point");
    assert!(c.force >= st.force * (1.0 - 1e-3) && c.force <= 1.02 * st.fails_at);
    let sq = model.squeeze(S_Q, st.s_p_at_limit).unwrap();
    let stop = NewtonParams {
        switch_branches: false,
        ..NewtonParams::default()
    };
    // The lowest eigenvalue μ of the reduced Hessian at the stable state at force f: the
    // largest t with no eigenvalue below t (Sylvester's inertia of H − t I on the constraints'
    // null space), bisected.
    let lowest = |f: f64| {
        let s = sq.solve(f, &stop).expect("stable below the critical point");
        let below = |t: f64| sq.negative_eigenvalues(&s.dofs, -t).unwrap() > 0;
        assert!(!below(0.0));
        let mut hi = 1e-12;
        while !below(hi) {
            hi *= 2.0;
        }
        let mut lo = 0.0;
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if below(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let (f1, f2) = (c.force * (1.0 - 1e-2), c.force * (1.0 - 1e-3));
    let (m1, m2) = (lowest(f1), lowest(f2));
    // Linear law: μ shrinks tenfold (√10 at a fold) ...
    let ratio = m1 / m2;
    assert!(
        (ratio / 10.0 - 1.0).abs() < 0.05,
        "eigenvalue ratio {ratio}"
    );
    // ... and its zero, extrapolated from the two, is the solver's critical force.
    let zero = f2 + (f2 - f1) * m2 / (m1 - m2);
    assert!((zero / c.force - 1.0).abs() < 1e-4, "{zero} vs {}", c.force);
    // Not a limit point in force: pushed by a prescribed approach from rest to 1.2 times the
    // approach at f1, the loop passes the critical force with the force rising at every step
    // and never loses stability (at a fold the force would peak at the critical force and
    // fall).
    let below = sq.solve(f1, &stop).unwrap();
    let a1 = (below.p_tilde - below.p).dot(&below.direction);
    let ctl = sq
        .solve_squeeze(1.2 * a1, &NewtonParams::default())
        .unwrap();
    assert!(ctl.critical.is_none(), "{:?}", ctl.critical);
    assert!(
        ctl.path
            .windows(2)
            .all(|w| w[1].0 > w[0].0 && w[1].1 > w[0].1),
        "{:?}",
        ctl.path
    );
    let end = ctl.solution.force / c.force;
    assert!(end > 1.005, "force at the end of the push {end} F_c");
    // The dead-load path itself, traced from rest past the end of the range: no fold, every
    // point stable with the force rising, and p, nearly on the line pq below F*, more than a
    // hundred times farther off it at the end (the sway).
    let target = 1.02 * st.fails_at;
    let traced = sq
        .trace_path(PathLimit::Force(target), &NewtonParams::default())
        .unwrap();
    assert!(traced.folds.is_empty(), "{:?}", traced.folds);
    let last = traced.points.last().unwrap();
    assert!(last.force >= target * (1.0 - 1e-9));
    for w in traced.points.windows(2) {
        assert!(w[1].force >= w[0].force, "{w:?}");
        assert_eq!(w[1].unstable_modes, 0, "{w:?}");
    }
    let early = traced
        .points
        .iter()
        .rev()
        .find(|p| p.force <= 0.97 * st.force)
        .unwrap();
    assert!(
        last.sway.abs() > 100.0 * early.sway.abs(),
        "{} vs {}",
        last.sway,
        early.sway
    );
}

/// The lowest eigenvalue μ of the reduced Hessian of `sq` at the stable state `dofs`: the
/// largest t with no eigenvalue below t (Sylvester's inertia of H − t I on the constraints'
/// null space), bisected.
fn lowest_by_slicing(sq: &grasp_fem_nonlinear::Squeeze, dofs: &[f64]) -> f64 {
    let below = |t: f64| sq.negative_eigenvalues(dofs, -t).unwrap() > 0;
    assert!(!below(0.0));
    let mut hi = 1e-12;
    while !below(hi) {
        hi *= 2.0;
    }
    let mut lo = 0.0;
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if below(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A Fig. 4 grasp (q at 16.5 mm) whose range used to end in `solver_failure` at 5.3241e-6 N:
/// the load steps from rest gave up where the placement's path turns sharply into a sway. The
/// root curve, continued with p̃ held on the line pq, loses stability at a critical point it
/// locates. Checked without the continuation: roots found by the search from rest
/// (`follow_grasp`) 1 % and 0.1 % below the located force, whose stable states' lowest
/// eigenvalue (spectrum slicing) shrinks tenfold, the linear law of a simple critical point,
/// and extrapolates to zero at the located force; and the dead-load path of the last root,
/// traced from rest past the end, has no fold, stays stable with the force rising and swings
/// p off the line pq: an imperfect bifurcation.
#[test]
fn a_fig4_range_that_ended_in_a_give_up_ends_where_its_root_curve_turns_unstable() {
    const S_Q: f64 = 16.499_994_932_369_76e-3;
    const S_P0: f64 = 12.052_304_272_652_894e-3;
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    let model = NonlinearModel::new(fig4(), material, 48, Support::Clamped).unwrap();
    let params = StrengthParams::default();
    let st = strength(&model, S_Q, S_P0, 1.0, &params).unwrap();
    assert_eq!(st.limited_by, StrengthLimit::Bifurcation, "{st:?}");
    let c = st.critical.expect("a located critical point");
    assert!(st.force < c.force && c.force < st.fails_at, "{st:?}");
    assert!(st.fails_at - st.force <= params.force_accuracy * st.force);
    let stop = NewtonParams {
        switch_branches: false,
        ..NewtonParams::default()
    };
    // The root at force f by the secant method on the offset of equilibria solved from rest
    // (load steps, no continuation), started next to the root at F*.
    let l = model.contour().perimeter();
    let lowest = |f: f64| {
        let offset = |s: f64| {
            let sq = model.squeeze(S_Q, s).unwrap();
            let sol = sq.solve(f, &stop).expect("stable below the critical point");
            let c = grasp_fem_nonlinear::g2_offset(sol.p, sol.q, sol.p_tilde);
            (c, sq, sol)
        };
        let (mut a, mut b) = (st.s_p_at_limit, st.s_p_at_limit + 1e-6 * l);
        let (mut oa, _, _) = offset(a);
        for _ in 0..30 {
            let (ob, sq, sol) = offset(b);
            if ob.abs() < 1e-10 {
                return lowest_by_slicing(&sq, &sol.dofs);
            }
            (a, b, oa) = (b, b - ob * (b - a) / (ob - oa), ob);
            assert!((b - st.s_p_at_limit).abs() < 0.02 * l, "root lost");
        }
        panic!("no root at {f}");
    };
    let (f1, f2) = (c.force * (1.0 - 1e-2), c.force * (1.0 - 1e-3));
    let (m1, m2) = (lowest(f1), lowest(f2));
    let ratio = m1 / m2;
    assert!(
        (ratio / 10.0 - 1.0).abs() < 0.05,
        "eigenvalue ratio {ratio}"
    );
    let zero = f2 + (f2 - f1) * m2 / (m1 - m2);
    assert!((zero / c.force - 1.0).abs() < 1e-4, "{zero} vs {}", c.force);
    let sq = model.squeeze(S_Q, st.s_p_at_limit).unwrap();
    let target = 1.02 * st.fails_at;
    let traced = sq
        .trace_path(PathLimit::Force(target), &NewtonParams::default())
        .unwrap();
    assert!(traced.folds.is_empty(), "{:?}", traced.folds);
    for w in traced.points.windows(2) {
        assert!(w[1].force >= w[0].force, "{w:?}");
        assert_eq!(w[1].unstable_modes, 0, "{w:?}");
    }
    let early = traced
        .points
        .iter()
        .rev()
        .find(|p| p.force <= 0.99 * st.force)
        .unwrap();
    let last = traced.points.last().unwrap();
    assert!(
        last.sway.abs() > 10.0 * early.sway.abs(),
        "{} vs {}",
        last.sway,
        early.sway
    );
}
