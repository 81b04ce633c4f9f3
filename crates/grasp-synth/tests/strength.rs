//! Strength of grasps against independent reasoning: the ring's sway bifurcation, the linear
//! growth of the offset of a placement off its root, and the rank terms by finite differences
//! and symmetry.

use grasp_fem_linear::exact::ExactEngine;
use grasp_fem_linear::{ContactModel, LinearEngine, Material};
use grasp_fem_nonlinear::{NewtonParams, NonlinearError, NonlinearModel, PathEventKind, Support};
use grasp_geom::{Circle, Contour, Vec2};
use grasp_synth::{StrengthLimit, StrengthParams, fixed_tolerance, strength};

const R: f64 = 4e-3;

fn material() -> Material {
    Material::new(1e6, 1e-4, 1e-4).unwrap()
}

fn ring() -> Contour {
    Contour::new(Circle::new(Vec2::zeros(), R).unwrap()).unwrap()
}

fn ring_strength(support: Support, elements: usize) -> (f64, grasp_synth::Strength) {
    let model = NonlinearModel::new(ring(), material(), elements, support).unwrap();
    let l = model.contour().perimeter();
    let params = StrengthParams {
        steps: 4,
        ..StrengthParams::default()
    };
    let st = strength(&model, 0.0, 0.5 * l, 1.0, &params).unwrap();
    (st.force * R * R / material().bending_stiffness(), st)
}

/// By symmetry a diametral grasp of a ring stays a grasp (p̃ on the diameter, the root fixed
/// at the antipode) until the symmetric path loses stability by a sideways sway, at
/// P R² / EI = 2.785 with both tangents held and 1.946 with p's free (two independent discrete
/// rods agree on these to 0.06 %).
#[test]
fn diametral_ring_holds_until_the_sway_bifurcation() {
    for (support, expected) in [(Support::Clamped, 2.785), (Support::Point, 1.946)] {
        let (load, st) = ring_strength(support, 48);
        // Bisection to 1e-3, the references to 6e-4, the mesh (48 elements) to about 1e-4.
        assert!(
            (load / expected - 1.0).abs() < 2e-3,
            "{support:?}: {load} vs {expected}"
        );
        assert_eq!(st.limited_by, StrengthLimit::Bifurcation, "{support:?}");
        // The verdict rests on a critical point the solver located, at the sway load, with a
        // mode across the load, within the bracket the root following ended in.
        let c = st.critical.expect("a located critical point");
        assert_eq!(c.kind, PathEventKind::Bifurcation);
        assert!(c.load_alignment.expect("classified") < 1e-3, "{c:?}");
        let critical = c.force * R * R / material().bending_stiffness();
        assert!(
            (critical / expected - 1.0).abs() < 2e-3,
            "{support:?}: {critical} vs {expected}"
        );
        assert!(c.force >= st.force * (1.0 - 1e-3) && c.force <= 1.02 * st.fails_at);
        assert!(st.fails_at > st.force);
        assert!(st.fails_at - st.force <= 1e-3 * st.force * (1.0 + 1e-12));
        // The root never leaves the antipode.
        let l = 2.0 * std::f64::consts::PI * R;
        assert!(st.path.iter().all(|p| (p.s_p - 0.5 * l).abs() < 1e-9 * l));
        assert!(st.shift_at_limit.abs() < 1e-9 * l);
    }
}

/// A solver that gives up is not a critical point. With two Newton iterations allowed per load
/// step the diametral ring's load path is cut to its smallest step and abandoned far below the
/// sway bifurcation (P R² / EI = 1.946, the only critical point of the symmetric path, see the
/// test above), where the default solver goes on stably: the strength must say
/// `solver_failure` (F* a lower bound), not `instability` as it did when every abandoned path
/// counted as a limit point.
#[test]
fn a_solver_that_gives_up_yields_solver_failure_not_instability() {
    let model = NonlinearModel::new(ring(), material(), 48, Support::Point).unwrap();
    let l = model.contour().perimeter();
    let ei = material().bending_stiffness();
    let starved = NewtonParams {
        max_iterations: STARVED_ITERATIONS,
        max_total_iterations: 100_000,
        ..NewtonParams::default()
    };
    let params = StrengthParams {
        steps: 4,
        newton: starved,
        ..StrengthParams::default()
    };
    let st = strength(&model, 0.0, 0.5 * l, 1.0, &params).unwrap();
    assert_eq!(st.limited_by, StrengthLimit::SolverFailure, "{st:?}");
    assert!(st.critical.is_none());
    let load = st.fails_at * R * R / ei;
    assert!(load < 0.9 * 1.946, "{load}");
    // The path solver did report a limit point there (what used to become `instability`) ...
    let sq = model.squeeze(0.0, 0.5 * l).unwrap();
    let coarse = NewtonParams {
        switch_branches: false,
        min_load_step: 2e-2,
        ..starved
    };
    assert!(
        matches!(
            sq.solve(st.fails_at, &coarse),
            Err(NonlinearError::LimitPoint { .. })
        ),
        "the starved path solve should stop with a limit point"
    );
    // ... yet the default solver passes that force and beyond on a stable, regular path.
    let sol = sq
        .solve(1.1 * st.fails_at, &NewtonParams::default())
        .unwrap();
    assert!(sol.info.converged && sol.info.events.is_empty());
    assert_eq!(sq.negative_eigenvalues(&sol.dofs, 0.0).unwrap(), 0);
}

/// Newton iterations per load step of the starved solver above.
const STARVED_ITERATIONS: usize = 2;

/// A placement off its root by δs has, in linear theory, the offset cross(u, f B u) / |pq|,
/// growing linearly in f: the fixed placement reaches a small tolerance at f = tol |pq| /
/// |cross(u, B u)|, with B from the exact curved-beam engine (no mesh, not the nonlinear FEM).
#[test]
fn fixed_placement_tolerance_force_follows_the_linear_offset_growth() {
    let model = NonlinearModel::new(ring(), material(), 64, Support::Point).unwrap();
    let l = model.contour().perimeter();
    let (s_q, s_p) = (0.0, 0.5 * l + 0.01 * l);
    let engine = ExactEngine::new(ring(), material(), ContactModel::Point).unwrap();
    let b = engine.compliance(s_q, s_p).unwrap();
    let u = b.direction();
    let pq = (b.q - b.p).norm();
    let rate = grasp_geom::cross(&u, &(b.matrix * u)).abs() / pq; // offset per newton
    let mut gaps = Vec::new();
    let tols = [1e-5, 1e-4];
    for tol in tols {
        let params = StrengthParams {
            offset_tolerance: tol,
            force_accuracy: 1e-5,
            ..StrengthParams::default()
        };
        let mut solves = 0;
        let fixed =
            fixed_tolerance(&model, s_q, s_p, 3.0 * tol / rate, &params, &mut solves).unwrap();
        let f = fixed.force.expect("the offset reaches the tolerance");
        gaps.push(f / (tol / rate) - 1.0);
    }
    // The nonlinear offset departs from the linear one at relative order |δ_p| / |pq|, so the
    // gap grows linearly with the tolerance (measured: 9.3e-4 and 9.4e-3); extrapolated to
    // tol → 0 it must vanish, to the bisection accuracy and the mesh error (O(h⁴)).
    let slope = (gaps[1] - gaps[0]) / (tols[1] - tols[0]);
    let intercept = gaps[0] - slope * tols[0];
    assert!(intercept.abs() < 2e-4, "{gaps:?}: intercept {intercept:e}");
    assert!(
        gaps[1].abs() > 5.0 * gaps[0].abs() * 0.5,
        "{gaps:?}: not growing with the force"
    );
}

fn ellipse_atlas(model: ContactModel) -> (Contour, grasp_synth::GraspAtlas) {
    let c = Contour::new(grasp_geom::Ellipse::new(Vec2::zeros(), 0.03, 0.02).unwrap()).unwrap();
    let atlas = grasp_synth::GraspAtlas::compute(
        &c,
        &material(),
        1.0,
        model,
        &grasp_synth::AtlasParams::with_fingers(32),
    )
    .unwrap();
    (c, atlas)
}

/// The placement tolerance Δs of the rank is where the linear offset at the ranking force
/// reaches the tolerance: checked by moving p by ±Δs and evaluating the exact engine there.
#[test]
fn placement_tolerance_is_where_the_offset_reaches_the_tolerance() {
    let (c, atlas) = ellipse_atlas(ContactModel::Point);
    let engine = ExactEngine::new(c.clone(), material(), ContactModel::Point).unwrap();
    let l = c.perimeter();
    let tol = 1e-3;
    let mut checked = 0;
    for g in atlas.grasps.iter().step_by(3) {
        // A force at which Δs is 1e-3 L (Δs ∝ 1/f).
        let ds0 = grasp_synth::placement_tolerance(&engine, g, 1.0, tol).unwrap();
        if ds0 >= 0.5 * l {
            continue;
        }
        let f = ds0 / (1e-3 * l);
        let ds = grasp_synth::placement_tolerance(&engine, g, f, tol).unwrap();
        for side in [-1.0, 1.0] {
            let b = engine.compliance(g.s_q, g.s_p + side * ds).unwrap();
            let u = b.direction();
            let offset = grasp_geom::cross(&u, &(f * (b.matrix * u))) / (b.q - b.p).norm();
            // First order in Δs: the offset's curvature over 1e-3 L is well below 2 %.
            assert!(
                (offset.abs() / tol - 1.0).abs() < 2e-2,
                "grasp at s_q = {}: offset {offset:e} at Δs = {ds:e}",
                g.s_q
            );
        }
        checked += 1;
    }
    assert!(checked >= 4, "{checked}");
}

/// The held grasp's compliance C(r) = G(r,r) − G(r,p) G(p,p)⁻¹ G(p,r) against the same
/// superposition done the other way round: a force F at r, the reaction R at p that keeps p
/// still (from the displacement *at p* of a load at r), and the displacement at r of both.
#[test]
fn held_grasp_compliance_matches_direct_superposition_and_vanishes_at_p() {
    let (c, atlas) = ellipse_atlas(ContactModel::Point);
    let engine = ExactEngine::new(c.clone(), material(), ContactModel::Point).unwrap();
    let l = c.perimeter();
    let g = &atlas.grasps[atlas.grasps.len() / 3];
    let held = grasp_synth::HeldGrasp::new(&engine, g.s_q, g.s_p).unwrap();
    let g_pp = engine.compliance(g.s_q, g.s_p).unwrap().matrix;
    for k in 1..8 {
        let s_r = g.s_q + k as f64 * l / 8.0 + 0.01 * l;
        if (s_r - g.s_p).abs() < 0.05 * l {
            continue;
        }
        let cm = held.compliance(s_r).unwrap();
        let f = Vec2::new(0.3, -0.7);
        let at_p = engine.solve_with_load(g.s_q, s_r, f).unwrap();
        let d_p = at_p.displacement_at(g.s_p).unwrap();
        let reaction = -(g_pp.try_inverse().unwrap() * d_p);
        let from_f = at_p.displacement_at(s_r).unwrap();
        let from_r = engine
            .solve_with_load(g.s_q, g.s_p, reaction)
            .unwrap()
            .displacement_at(s_r)
            .unwrap();
        let direct = from_f + from_r;
        let ours = cm * f;
        assert!(
            (direct - ours).norm() <= 1e-9 * direct.norm(),
            "{direct} vs {ours}"
        );
        // Holding p too can only stiffen the loop (Rayleigh): nᵀCn ≤ nᵀG(r,r)n.
        let n = c.at(s_r).normal;
        let free = engine.compliance(g.s_q, s_r).unwrap().matrix;
        assert!(n.dot(&(cm * n)) < n.dot(&(free * n)));
        assert!(n.dot(&(cm * n)) > 0.0);
    }
    // At p itself nothing moves.
    let near = held.compliance(g.s_p + 1e-6 * l).unwrap();
    assert!(near.norm() < 1e-6 * g_pp.norm(), "{near}");
    // The resistance is the worst push over the boundary.
    let res = grasp_synth::resistance(&engine, g.s_q, g.s_p, 1e-3 * l, 64).unwrap();
    let n = c.at(res.s).normal;
    let cn = n.dot(&(held.compliance(res.s).unwrap() * n));
    assert!((res.compliance / cn - 1.0).abs() < 1e-12);
    assert!((res.work - (1e-3 * l).powi(2) / (2.0 * cn)).abs() <= 1e-12 * res.work);
}
