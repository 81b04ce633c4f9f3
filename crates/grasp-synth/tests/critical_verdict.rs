//! A strength verdict names a critical point only where there is one. The end of a grasp of
//! the Fig. 4 shape (48 elements, `Clamped`, the `rank` defaults) where the load steps lose the
//! path: the critical mode there is nearly across the load (load alignment 0.020), the lowest
//! eigenvalue of the reduced stiffness dips close to zero, and the path turns sharply into a
//! sway, as an imperfect bifurcation does. Pseudo-arclength continuation of the dead-load path
//! (`Squeeze::trace_path`, which follows the path through any fold and counts the negative
//! eigenvalues at every point) shows that nothing is lost there: no fold, every point stable,
//! the force rising. So the strength may not call it `instability` or `bifurcation`; the
//! load path that gave up makes it a `solver_failure`, its F* a lower bound. (It was reported
//! as a fold, `instability`, until the solver checked a fold candidate by continuation.)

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
fn a_sharp_turn_into_a_sway_is_no_critical_point() {
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    let model = NonlinearModel::new(fig4(), material, 48, Support::Clamped).unwrap();
    let st = strength(&model, S_Q, S_P0, 1.0, &StrengthParams::default()).unwrap();
    assert_eq!(st.limited_by, StrengthLimit::SolverFailure, "{st:?}");
    assert!(st.critical.is_none(), "{:?}", st.critical);
    // The independent look at the placement where the range ended: the traced path.
    let sq = model.squeeze(S_Q, st.s_p_at_limit).unwrap();
    let end = 1.02 * st.fails_at;
    let traced = sq
        .trace_path(PathLimit::Force(end), &NewtonParams::default())
        .unwrap();
    assert!(traced.folds.is_empty(), "{:?}", traced.folds);
    let last = traced.points.last().unwrap();
    assert!(last.force >= end * (1.0 - 1e-9));
    for w in traced.points.windows(2) {
        assert!(w[1].force >= w[0].force, "{w:?}");
        assert_eq!(w[1].unstable_modes, 0, "{w:?}");
    }
    // ... and the path does turn into a sway: p, nearly on the line pq below F*, is more than
    // a hundred times farther off it at the end.
    let before = traced
        .points
        .iter()
        .rev()
        .find(|p| p.force <= 0.97 * st.force)
        .unwrap();
    assert!(
        last.sway.abs() > 100.0 * before.sway.abs(),
        "{} vs {}",
        last.sway,
        before.sway
    );
}
