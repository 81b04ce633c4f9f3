//! Mechanics checks of the nonlinear squeeze against references nobody here wrote: the planar
//! elastica (shooting, in `common`), the exact linear curved-beam engine, equilibrium identities
//! and symmetry.

mod common;

use grasp_fem_linear::exact::ExactEngine;
use grasp_fem_linear::{ContactModel, LinearEngine, Material};
use grasp_fem_nonlinear::{
    Bending, CgParams, GraspLimit, GraspParams, NewtonParams, NonlinearError, NonlinearModel,
    PathEventKind, Squeeze, Support,
};
use grasp_geom::{Circle, Contour, CubicBSpline, Ellipse, Vec2, cross};
use std::f64::consts::PI;

const R: f64 = 4e-3;

fn ring_material() -> Material {
    Material::new(1e6, 1e-4, 1e-4).unwrap()
}

fn ring() -> Contour {
    Contour::new(Circle::new(Vec2::zeros(), R).unwrap()).unwrap()
}

/// An asymmetric blob (mm-sized), the Fig. 6-like shape.
fn blob(scale: f64) -> Contour {
    let pts = [
        (0.0, 0.0),
        (6.0, -1.0),
        (11.0, 1.5),
        (10.0, 6.0),
        (5.0, 8.5),
        (0.5, 6.5),
        (-1.5, 3.0),
    ];
    let pts: Vec<Vec2> = pts.iter().map(|&(x, y)| scale * Vec2::new(x, y)).collect();
    Contour::new(CubicBSpline::interpolating(&pts).unwrap()).unwrap()
}

/// Squeeze of the ring across the vertical diameter: q at the bottom, p at the top.
fn ring_squeeze(support: Support, n: usize) -> Squeeze {
    let c = ring();
    let l = c.perimeter();
    NonlinearModel::new(c, ring_material(), n, support)
        .unwrap()
        .squeeze(0.75 * l, 0.25 * l)
        .unwrap()
}

fn ring_changes(sq: &Squeeze, sol: &grasp_fem_nonlinear::Solution) -> (f64, f64) {
    let l = 2.0 * std::f64::consts::PI * R;
    let loaded = 2.0 * R - (sol.p_tilde - sol.q).norm();
    let a = sq.deformed_point(sol, 0.0).unwrap();
    let b = sq.deformed_point(sol, 0.5 * l).unwrap();
    (loaded, (a - b).norm() - 2.0 * R)
}

#[test]
fn ring_large_deflection_matches_the_elastica() {
    let ei = ring_material().bending_stiffness();
    for support in [Support::Point, Support::Clamped] {
        let sq = ring_squeeze(support, 96);
        for load in [1.0, 5.0] {
            let p = load * ei / (R * R);
            let (el, ep) = common::ring_elastica(R, ei, p);
            // P R²/EI = 5 lies past the sway bifurcation of the dead-load problem (see
            // `dead_load_ring_sways_past_a_limit_point`); follow the symmetric branch there.
            let params = NewtonParams {
                check_stability: load < 2.0,
                ..Default::default()
            };
            let sol = sq.solve(p, &params).unwrap();
            let (dl, dp) = ring_changes(&sq, &sol);
            assert!(
                (dl / el - 1.0).abs() < 5e-3,
                "{support:?} {load}: loaded {dl} vs {el}"
            );
            assert!(
                (dp / ep - 1.0).abs() < 5e-3,
                "{support:?} {load}: perp {dp} vs {ep}"
            );
            assert!(sol.info.converged && sol.info.relative_residual <= params.tolerance);
            // Symmetry: p̃ stays on the diameter and the couples vanish.
            assert!(cross(&(sol.p_tilde - sol.q), &sol.direction).abs() < 1e-9 * R);
            let couple_scale = p * 2.0 * R;
            assert!(sol.couple_q.unwrap().abs() < 1e-8 * couple_scale);
        }
    }
}

#[test]
fn dead_load_ring_sways_past_its_bifurcation() {
    // The symmetric ring loses stability by a sway bifurcation at P R²/EI ≈ 1.946 (p's tangent
    // free); the path locates it, switches onto the stable swayed branch and returns it.
    let ei = ring_material().bending_stiffness();
    let sq = ring_squeeze(Support::Point, 64);
    let sol = sq
        .solve(2.5 * ei / (R * R), &NewtonParams::default())
        .unwrap();
    assert_eq!(sol.info.events.len(), 1, "{:?}", sol.info.events);
    let ev = sol.info.events[0];
    assert_eq!(ev.kind, PathEventKind::Bifurcation);
    let critical = ev.force * R * R / ei;
    assert!((critical / 1.946 - 1.0).abs() < 2e-3, "{critical}");
    assert_eq!(sq.negative_eigenvalues(&sol.dofs, 0.0).unwrap(), 0);
    // p sways sideways by about R and stays on the near side of q.
    let sideways = cross(&sol.direction, &(sol.p_tilde - sol.p)).abs();
    assert!(sideways > 0.3 * R && sideways < 2.0 * R, "{}", sideways / R);
    assert!((sol.p_tilde - sol.p).dot(&sol.direction) < 2.0 * R);
    // Without branch switching the same path stops at the critical force, keeping the last
    // stable equilibrium.
    let stop = NewtonParams {
        switch_branches: false,
        ..Default::default()
    };
    match sq.solve(2.5 * ei / (R * R), &stop) {
        Err(NonlinearError::LimitPoint { force, last }) => {
            let load = force * R * R / ei;
            assert!(load > 1.0 && load <= 1.946 * 1.002, "{load}");
            assert!(last.info.converged);
            assert!((last.force - force).abs() <= 1e-12 * force);
        }
        other => panic!("expected a limit point, got {other:?}"),
    }
}

#[test]
fn paper_bending_is_less_accurate_than_the_objective_form_at_large_deflection() {
    let ei = ring_material().bending_stiffness();
    let c = ring();
    let l = c.perimeter();
    let p = 2.0 * ei / (R * R);
    let (el, _) = common::ring_elastica(R, ei, p);
    let err = |b: Bending| {
        let m = NonlinearModel::new(c.clone(), ring_material(), 64, Support::Point).unwrap();
        let sq = m.with_bending(b).squeeze(0.75 * l, 0.25 * l).unwrap();
        // Just past the sway bifurcation (near 1.95): follow the symmetric branch.
        let params = NewtonParams {
            check_stability: false,
            ..Default::default()
        };
        let sol = sq.solve(p, &params).unwrap();
        (ring_changes(&sq, &sol).0 / el - 1.0).abs()
    };
    let (objective, paper) = (err(Bending::Objective), err(Bending::Paper));
    assert!(objective < 1e-3, "{objective}");
    assert!(
        paper > 3.0 * objective,
        "paper {paper} objective {objective}"
    );
}

#[test]
fn small_force_agrees_with_the_exact_linear_engine() {
    let c = Contour::new(Ellipse::new(Vec2::new(1e-3, 2e-3), 6e-3, 4e-3).unwrap()).unwrap();
    let l = c.perimeter();
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    let n = 240;
    // Contacts on knots (s = k L / N), not on a symmetry line.
    let (s_q, s_p) = (17.0 * l / n as f64, 131.0 * l / n as f64);
    for (model, support) in [
        (ContactModel::Point, Support::Point),
        (ContactModel::Clamped, Support::Clamped),
    ] {
        let exact = ExactEngine::new(c.clone(), material, model).unwrap();
        let b = exact.compliance(s_q, s_p).unwrap();
        let sq = NonlinearModel::new(c.clone(), material, n, support)
            .unwrap()
            .squeeze(s_q, s_p)
            .unwrap();
        // f L²/EI = 1e-6: the nonlinear correction is ~1e-8 relative.
        let f = 1e-6 * sq.force_unit();
        let sol = sq.solve(f, &NewtonParams::default()).unwrap();
        let linear = b.displacement(f);
        let got = sol.p_tilde - sol.p;
        let rel = (got - linear).norm() / linear.norm();
        assert!(rel < 1e-6, "{support:?}: relative difference {rel:e}");
        let got_c = sol.couple_q.unwrap();
        let want_c = match support {
            // Linear theory balances moments on the undeformed shape, so its couple at q
            // vanishes; the nonlinear one is −(p̃ − q) × f = −f² (B u) × u: the exact engine's
            // (G2) residual.
            Support::Point => -f * f * b.g2_residual(),
            _ => b.couple_q.dot(&(f * b.direction())),
        };
        // In the Point model the couple is second order in f, a difference of O(f |pq|) terms:
        // it keeps fewer digits than the displacement (1e-4 relative here, 3e-5 measured).
        let tol = if support == Support::Point {
            1e-4
        } else {
            1e-6
        };
        assert!(
            (got_c - want_c).abs() < tol * want_c.abs(),
            "{support:?}: {got_c:e} vs {want_c:e}"
        );
    }
}

#[test]
fn point_couple_is_the_moment_of_the_load_about_q() {
    // Objective energy ⇒ internal forces carry no net moment, so the couple holding q's tangent
    // balances the moment of f at p̃ about q exactly: a G2 residual with a physical meaning.
    let c = blob(1e-3);
    let l = c.perimeter();
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    let sq = NonlinearModel::new(c, material, 80, Support::Point)
        .unwrap()
        .squeeze(0.05 * l, 0.52 * l)
        .unwrap();
    let f = 40.0 * sq.force_unit();
    let sol = sq.solve(f, &NewtonParams::default()).unwrap();
    let moment = cross(&(sol.p_tilde - sol.q), &(f * sol.direction));
    let scale = f * (sol.p - sol.q).norm();
    assert!(
        moment.abs() > 1e-3 * scale,
        "placement should not be a grasp"
    );
    assert!((sol.couple_q.unwrap() + moment).abs() < 1e-8 * scale);
}

#[test]
fn holding_couple_vanishes_at_a_grasp_on_a_mirror_line() {
    // p and q at the ends of the ellipse's minor axis: the mirror x → −x fixes both contacts,
    // so the placement is a grasp in every contact model and at every force.
    let c = Contour::new(Ellipse::new(Vec2::zeros(), 6e-3, 3.5e-3).unwrap()).unwrap();
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    let (s_p, s_q) = (c.arc_length_at(0.5 * PI), c.arc_length_at(1.5 * PI));
    for support in [Support::Point, Support::MeanRotation, Support::Clamped] {
        let sq = NonlinearModel::new(c.clone(), material, 120, support)
            .unwrap()
            .squeeze(s_q, s_p)
            .unwrap();
        let f = 30.0 * sq.force_unit();
        let check = sq.check_grasp(f, &GraspParams::new(1.0)).unwrap();
        let sol = &check.solution;
        assert!(
            (sol.p_tilde - sol.p).norm() > 0.05 * (sol.q - sol.p).norm(),
            "large deformation"
        );
        assert!(
            check.g2_offset.abs() < 1e-9,
            "{support:?} {}",
            check.g2_offset
        );
        if let Some(cq) = sol.couple_q {
            assert!(
                cq.abs() < 1e-9 * f * (sol.q - sol.p).norm(),
                "{support:?} {cq:e}"
            );
        }
        assert!(check.is_grasp, "{check:?}");
    }
}

#[test]
fn clamped_chord_perpendicular_to_a_mirror_line_is_a_grasp() {
    // In the Clamped model the swap p ↔ q is a symmetry too: a chord perpendicular to the major
    // axis (not a diameter) keeps p̃ on it, and the two contact couples are equal and opposite.
    let c = Contour::new(Ellipse::new(Vec2::zeros(), 6e-3, 3.5e-3).unwrap()).unwrap();
    let l = c.perimeter();
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    let s_top = c.arc_length_at((2.5f64 / 6.0).acos());
    let sq = NonlinearModel::new(c, material, 120, Support::Clamped)
        .unwrap()
        .squeeze(l - s_top, s_top)
        .unwrap();
    let f = 30.0 * sq.force_unit();
    let check = sq.check_grasp(f, &GraspParams::new(1.0)).unwrap();
    let sol = &check.solution;
    let scale = f * (sol.q - sol.p).norm();
    assert!(check.g2_offset.abs() < 1e-9, "{}", check.g2_offset);
    let (cq, cp) = (sol.couple_q.unwrap(), sol.couple_p.unwrap());
    assert!(cq.abs() > 1e-3 * scale, "couples should not vanish: {cq:e}");
    assert!((cq + cp).abs() < 1e-8 * scale, "{cq:e} {cp:e}");
}

#[test]
fn mean_rotation_model_differs_from_point_off_symmetry() {
    let c = blob(1e-3);
    let l = c.perimeter();
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    let solve = |s: Support| {
        let sq = NonlinearModel::new(c.clone(), material, 64, s)
            .unwrap()
            .squeeze(0.05 * l, 0.52 * l)
            .unwrap();
        sq.solve(20.0 * sq.force_unit(), &NewtonParams::default())
            .unwrap()
    };
    let (a, b) = (solve(Support::Point), solve(Support::MeanRotation));
    assert!((a.p_tilde - b.p_tilde).norm() > 1e-3 * (a.p_tilde - a.p).norm());
    // q stays put in both.
    assert!((a.q - b.q).norm() < 1e-15);
}

#[test]
fn conjugate_gradient_agrees_with_newton() {
    let c = blob(1e-3);
    let l = c.perimeter();
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    let sq = NonlinearModel::new(c, material, 48, Support::Point)
        .unwrap()
        .squeeze(0.05 * l, 0.52 * l)
        .unwrap();
    let f = 10.0 * sq.force_unit();
    let newton = sq.solve(f, &NewtonParams::default()).unwrap();
    let cg = sq
        .solve_cg(
            f,
            &CgParams {
                tolerance: 1e-9,
                ..Default::default()
            },
        )
        .unwrap();
    let d = (newton.p_tilde - newton.p).norm();
    assert!((newton.p_tilde - cg.p_tilde).norm() < 1e-7 * d);
    assert!(cg.info.iterations > newton.info.iterations);
}

#[test]
fn energy_never_increases_and_residual_meets_the_tolerance() {
    let c = blob(1e-3);
    let l = c.perimeter();
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    for support in [Support::Clamped, Support::Point, Support::MeanRotation] {
        let sq = NonlinearModel::new(c.clone(), material, 64, support)
            .unwrap()
            .squeeze(0.05 * l, 0.52 * l)
            .unwrap();
        let params = NewtonParams::default();
        let sol = sq.solve(30.0 * sq.force_unit(), &params).unwrap();
        let e = &sol.info.energy_history;
        let mut starts = sol.info.energy_step_starts.clone();
        starts.push(e.len());
        for w in starts.windows(2) {
            for k in w[0] + 1..w[1] {
                assert!(
                    e[k] <= e[k - 1],
                    "{support:?}: energy rose at {k}: {} -> {}",
                    e[k - 1],
                    e[k]
                );
            }
        }
        assert!(sol.info.relative_residual <= params.tolerance);
        assert_eq!(
            sol.info.residual_history.last(),
            Some(&sol.info.relative_residual)
        );
        // The tracked energy (sums of exact increments) matches a fresh evaluation.
        let last = *e.last().unwrap();
        assert!(
            (last - sol.info.energy).abs() <= 1e-9 * sol.info.energy.abs(),
            "{support:?}"
        );
    }
}

#[test]
fn millimetres_and_metres_give_the_same_answer() {
    let solve = |scale: f64, e: f64| {
        let material = Material::new(e, 1e-4 * scale, 1e-4 * scale).unwrap();
        let c = blob(1e-3 * scale);
        let l = c.perimeter();
        let sq = NonlinearModel::new(c, material, 48, Support::Point)
            .unwrap()
            .squeeze(0.1 * l, 0.6 * l)
            .unwrap();
        sq.solve(1.5e-7, &NewtonParams::default()).unwrap()
    };
    let m = solve(1.0, 1e6); // metres, pascals
    let mm = solve(1e3, 1.0); // millimetres, N/mm²
    let d = (m.p_tilde - m.p).norm();
    assert!(d > 1e-4, "deformation should be large: {d}");
    assert!((mm.p_tilde / 1e3 - m.p_tilde).norm() <= 1e-12 * m.p_tilde.norm().max(d));
    assert!((mm.info.energy / 1e3 - m.info.energy).abs() <= 1e-11 * m.info.energy.abs());
}

#[test]
fn failures_are_typed_and_keep_the_last_iterate() {
    let sq = ring_squeeze(Support::Point, 32);
    let ei = ring_material().bending_stiffness();
    let p = 1.5 * ei / (R * R);
    let params = NewtonParams {
        max_iterations: 2,
        initial_load_step: 1.0,
        min_load_step: 1.0,
        ..Default::default()
    };
    match sq.solve(p, &params) {
        Err(
            NonlinearError::LimitPoint { last, .. } | NonlinearError::NoConvergence { last, .. },
        ) => {
            assert!(last.dofs.iter().all(|v| v.is_finite()));
            assert!(!last.info.residual_history.is_empty());
        }
        other => panic!("expected a failure, got {other:?}"),
    }
    assert!(matches!(
        sq.solve(f64::NAN, &NewtonParams::default()),
        Err(NonlinearError::InvalidForce { .. })
    ));
    assert!(matches!(
        sq.solve(-1.0, &NewtonParams::default()),
        Err(NonlinearError::InvalidForce { .. })
    ));
    let bad = NewtonParams {
        tolerance: 0.0,
        ..Default::default()
    };
    assert!(matches!(
        sq.solve(p, &bad),
        Err(NonlinearError::InvalidParameter { .. })
    ));
    let model = NonlinearModel::new(ring(), ring_material(), 32, Support::Point).unwrap();
    assert!(matches!(
        model.squeeze(f64::NAN, 0.0),
        Err(NonlinearError::NonFinite { .. })
    ));
    assert!(matches!(
        model.squeeze(0.0, 1e-9),
        Err(NonlinearError::CoincidentContacts { .. })
    ));
    assert!(matches!(
        NonlinearModel::new(ring(), ring_material(), 3, Support::Point),
        Err(NonlinearError::TooFewElements { .. })
    ));
}

#[test]
fn grasp_force_limit_by_continuation() {
    let c = Contour::new(Ellipse::new(Vec2::zeros(), 6e-3, 3.5e-3).unwrap()).unwrap();
    let l = c.perimeter();
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    let (s_p, s_q) = (c.arc_length_at(0.5 * PI), c.arc_length_at(1.5 * PI));
    let sq = NonlinearModel::new(c.clone(), material, 64, Support::Point)
        .unwrap()
        .squeeze(s_q, s_p)
        .unwrap();
    let params = GraspParams::new(1.0);
    let f_max = 400.0 * sq.force_unit();
    let lim = sq.max_grasp_force(f_max, 8, 4, &params).unwrap();
    // Symmetric: p̃ stays on the chord, so the range ends by p̃ passing q or a limit point
    // (sway), never by leaving the segment.
    assert_ne!(lim.limited_by, GraspLimit::OffSegment);
    assert!(lim.force > 0.0);
    if lim.limited_by != GraspLimit::None {
        let ok = sq
            .check_grasp(lim.force, &params)
            .map(|c| c.is_grasp)
            .unwrap_or(false);
        assert!(ok, "{lim:?}");
    }
    // A placement that is not force closure on the undeformed shape is no grasp at any force.
    let sq2 = NonlinearModel::new(c, material, 64, Support::Point)
        .unwrap()
        .squeeze(0.0, 0.1 * l)
        .unwrap();
    let lim2 = sq2.max_grasp_force(f_max, 4, 2, &params).unwrap();
    assert_eq!(lim2.limited_by, GraspLimit::ForceClosure);
}
