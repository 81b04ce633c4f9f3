//! Pseudo-arclength continuation of the dead-load path (`Squeeze::trace_path`), against the
//! load-stepping solve on a regular stretch of the path and against displacement control,
//! which passes the near-singular stretch of an imperfect ring as a continuous curve.

use grasp_fem_linear::Material;
use grasp_fem_nonlinear::{
    NewtonParams, NonlinearModel, PathEventKind, PathLimit, Squeeze, Support,
};
use grasp_geom::{Circle, Contour, Vec2};

const R: f64 = 4e-3;

fn material() -> Material {
    Material::new(1e6, 1e-4, 1e-4).unwrap()
}

fn ring_squeeze(support: Support, s_p: f64) -> Squeeze {
    let c = Contour::new(Circle::new(Vec2::zeros(), R).unwrap()).unwrap();
    let l = c.perimeter();
    NonlinearModel::new(c, material(), 128, support)
        .unwrap()
        .squeeze(0.75 * l, s_p * l)
        .unwrap()
}

#[test]
fn traced_path_ends_on_the_load_stepping_equilibrium() {
    let unit = material().bending_stiffness() / (R * R);
    let sq = ring_squeeze(Support::Clamped, 0.25);
    let params = NewtonParams::default();
    let force = 2.0 * unit;
    let traced = sq.trace_path(PathLimit::Force(force), &params).unwrap();
    let solved = sq.solve(force, &params).unwrap();
    assert!((traced.end.force / force - 1.0).abs() < 1e-14);
    assert!(traced.end.info.relative_residual <= params.tolerance);
    let dx = traced
        .end
        .dofs
        .iter()
        .zip(&solved.dofs)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f64, f64::max);
    assert!(dx < 1e-8, "{dx}");
    assert!(traced.folds.is_empty());
    // Below the sway bifurcation the symmetric path is stable, with force and approach rising.
    assert!(traced.points.len() > 2);
    for w in traced.points.windows(2) {
        assert_eq!(w[1].unstable_modes, 0);
        assert!(w[1].force > w[0].force && w[1].approach > w[0].approach);
        assert!(w[1].arc_length > w[0].arc_length);
    }
}

#[test]
fn traced_path_of_an_imperfect_ring_matches_displacement_control() {
    // p a little off the diameter through q: the sway bifurcation of the symmetric ring
    // becomes a stretch where the force nearly stalls (P R²/EI ≈ 2.79) while p swings sideways.
    // The traced dead-load path must pass it as the displacement-controlled path does: at the
    // approach of every traced point, the finger's force is the traced load.
    let unit = material().bending_stiffness() / (R * R);
    let sq = ring_squeeze(Support::Clamped, 0.27);
    let params = NewtonParams::default();
    let traced = sq
        .trace_path(PathLimit::Approach(1.2 * R), &params)
        .unwrap();
    let last = traced.points.last().unwrap();
    assert!(last.approach >= 1.2 * R);
    assert!(last.force / unit > 3.0, "{}", last.force / unit);
    let mut checked = 0;
    for pt in traced.points.iter().skip(1).step_by(4) {
        let ctl = sq.solve_squeeze(pt.approach, &params).unwrap();
        assert!(
            (ctl.solution.force / pt.force - 1.0).abs() < 1e-6,
            "at D = {:e}: {} vs {}",
            pt.approach,
            ctl.solution.force / unit,
            pt.force / unit
        );
        let sway = grasp_geom::cross(
            &ctl.solution.direction,
            &(ctl.solution.p_tilde - ctl.solution.p),
        );
        assert!((sway - pt.sway).abs() < 1e-6 * R, "{sway} vs {}", pt.sway);
        checked += 1;
    }
    assert!(checked >= 3, "{checked}");
    // No fold on this path: the force never turns back, and every point is stable.
    assert!(traced.folds.is_empty());
    for w in traced.points.windows(2) {
        assert!(w[1].force >= w[0].force, "{:?}", w);
        assert_eq!(w[1].unstable_modes, 0);
    }
}

#[test]
fn bad_limits_are_typed_errors() {
    let sq = ring_squeeze(Support::Point, 0.25);
    let params = NewtonParams::default();
    for limit in [
        PathLimit::Force(-1.0),
        PathLimit::Force(f64::NAN),
        PathLimit::Approach(-1e-4),
        PathLimit::Approach(3.0 * R),
        PathLimit::Approach(f64::INFINITY),
    ] {
        assert!(sq.trace_path(limit, &params).is_err(), "{limit:?}");
    }
}

#[test]
fn load_stepping_passes_the_imperfect_rings_stall_without_a_fold() {
    // The same imperfect ring under a dead load past its stall, by `Squeeze::solve` (load
    // steps, critical-point search, branch switching). The eigenvalue nearest zero dips close
    // to zero at the stall, but the traced path above shows no fold and no unstable point:
    // the solve must report no fold (at most the sway, as a bifurcation the path passes
    // continuously) and reach the traced equilibrium.
    let unit = material().bending_stiffness() / (R * R);
    let sq = ring_squeeze(Support::Clamped, 0.27);
    let params = NewtonParams::default();
    for load in [2.9, 3.2] {
        let force = load * unit;
        let solved = sq.solve(force, &params).unwrap();
        for e in &solved.info.events {
            assert_eq!(
                e.kind,
                PathEventKind::Bifurcation,
                "P R²/EI = {load}: {e:?}"
            );
            assert_eq!(e.jump, 0.0, "P R²/EI = {load}: {e:?}");
            assert!(e.force <= force, "P R²/EI = {load}: {e:?}");
        }
        let traced = sq.trace_path(PathLimit::Force(force), &params).unwrap();
        let end = traced.points.last().unwrap();
        assert!(end.force >= force * (1.0 - 1e-12));
        let sway = grasp_geom::cross(&solved.direction, &(solved.p_tilde - solved.p));
        assert!(
            (sway - end.sway).abs() < 1e-6 * R,
            "P R²/EI = {load}: sway {sway} vs traced {}",
            end.sway
        );
    }
}
