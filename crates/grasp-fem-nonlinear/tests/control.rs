//! Displacement control: the prescribed approach of p along u, its force, its stability past
//! the dead-load bifurcation, and its agreement with the dead load and with linear theory.

use grasp_fem_linear::exact::ExactEngine;
use grasp_fem_linear::{ContactModel, Material};
use grasp_fem_nonlinear::{NewtonParams, NonlinearModel, Squeeze, Support};
use grasp_geom::{Circle, Contour, Vec2, cross};

const R: f64 = 4e-3;

fn material() -> Material {
    Material::new(1e6, 1e-4, 1e-4).unwrap()
}

fn ring() -> Contour {
    Contour::new(Circle::new(Vec2::zeros(), R).unwrap()).unwrap()
}

/// q at the bottom of the ring, p at the top.
fn ring_squeeze(support: Support, n: usize) -> Squeeze {
    let c = ring();
    let l = c.perimeter();
    NonlinearModel::new(c, material(), n, support)
        .unwrap()
        .squeeze(0.75 * l, 0.25 * l)
        .unwrap()
}

fn lambda_of(force: f64) -> f64 {
    force * R * R / material().bending_stiffness()
}

#[test]
fn small_approach_force_matches_the_exact_linear_stiffness_to_first_order() {
    let sq = ring_squeeze(Support::Clamped, 256);
    let l = ring().perimeter();
    let engine = ExactEngine::new(ring(), material(), ContactModel::Clamped).unwrap();
    let lin = engine.solve(0.75 * l, 0.25 * l, 1.0).unwrap();
    let u = Vec2::new(0.0, -1.0);
    let compliance = lin.displacement_p().dot(&u); // uᵀ B u (m/N)
    let params = NewtonParams::default();
    let err = |d: f64| {
        let c = sq.solve_squeeze(d, &params).unwrap();
        c.solution.force / (d / compliance) - 1.0
    };
    let (e1, e2) = (err(1e-3 * R), err(2e-3 * R));
    // The nonlinear correction is first order in D: it doubles with D.
    assert!(e1.abs() < 2e-3, "{e1}");
    assert!((e2 / e1 - 2.0).abs() < 0.1, "{e1} {e2}");
}

#[test]
fn displacement_and_dead_load_solutions_agree() {
    let sq = ring_squeeze(Support::Point, 128);
    let ei = material().bending_stiffness();
    let dead = sq
        .solve(1.2 * ei / (R * R), &NewtonParams::default())
        .unwrap();
    let d = (dead.p_tilde - dead.p).dot(&dead.direction);
    let ctl = sq.solve_squeeze(d, &NewtonParams::default()).unwrap();
    assert!(
        (ctl.solution.force / dead.force - 1.0).abs() < 1e-8,
        "{} {}",
        ctl.solution.force,
        dead.force
    );
    assert!((ctl.solution.p_tilde - dead.p_tilde).norm() < 1e-9 * R);
    let dx = ctl
        .solution
        .dofs
        .iter()
        .zip(&dead.dofs)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f64, f64::max);
    assert!(dx < 1e-8, "{dx}");
}

#[test]
fn clamped_ring_past_the_bifurcation_under_displacement_control() {
    let sq = ring_squeeze(Support::Clamped, 128);
    let params = NewtonParams::default();
    let ctl = sq.solve_squeeze(0.9 * R, &params).unwrap();
    let s = &ctl.solution;
    // The sway mode does not move p along u, so the prescribed approach does not hold it: the
    // symmetric state loses stability where the dead load bifurcates (P R²/EI ≈ 2.786, located
    // independently in tests/path.rs), within the last step of the approach.
    let (_, f_c) = ctl.critical.expect("a critical point on the way");
    assert!(
        (lambda_of(f_c) / 2.786 - 1.0).abs() < 2e-3,
        "{}",
        lambda_of(f_c)
    );
    assert!(lambda_of(s.force) > 3.0, "{}", lambda_of(s.force));
    // The path went on swayed: p̃ left the line pq by a sizeable fraction of R.
    let sway = cross(&s.direction, &(s.p_tilde - s.p));
    assert!(sway.abs() > 0.2 * R, "{sway}");
    // The prescribed approach holds exactly.
    assert!(((s.p_tilde - s.p).dot(&s.direction) - 0.9 * R).abs() < 1e-12 * R);
    // The dead load at the force it needs reaches the same equilibrium (up to the mirror
    // image), by its own path with its own branch switch.
    let dead = sq.solve(s.force, &params).unwrap();
    assert_eq!(dead.info.events.len(), 1);
    let mirror = Vec2::new(-dead.p_tilde.x, dead.p_tilde.y);
    let gap = (dead.p_tilde - s.p_tilde)
        .norm()
        .min((mirror - s.p_tilde).norm());
    assert!(gap < 1e-9 * R, "{gap}");
    // Force and approach rise together along the whole path, through the switch.
    assert!(ctl.path.len() > 3);
    for w in ctl.path.windows(2) {
        assert!(w[1].0 > w[0].0 && w[1].1 > w[0].1, "{:?}", w);
    }
    // Both tangents are held, so both reactions stay normal to the deformed tangents: they
    // stick for any friction.
    for r in ctl.reactions {
        assert!(r.tangential_force().abs() < 1e-9 * r.normal_force());
        assert!((r.normal_force() - s.force).abs() < 1e-9 * s.force);
        assert!(r.sticks(1e-6));
    }
}

#[test]
fn off_axis_reactions_against_the_friction_cones() {
    // Point contact, p off the diameter through q: the pushing direction u is oblique to the
    // ring's normal at p (the inward normal of a circle is −σ/R), by an angle known in closed
    // form on the undeformed ring; at a small approach the deformed frame is close to it.
    let c = ring();
    let l = c.perimeter();
    let sq = NonlinearModel::new(c.clone(), material(), 128, Support::Point)
        .unwrap()
        .squeeze(0.75 * l, 0.3 * l)
        .unwrap();
    let ctl = sq
        .solve_squeeze(1e-4 * R, &NewtonParams::default())
        .unwrap();
    let (q, p) = (c.point(0.75 * l), c.point(0.3 * l));
    let u = (q - p).normalize();
    for (r, at, dir) in [(ctl.reactions[0], q, -u), (ctl.reactions[1], p, u)] {
        let n = -at / R;
        let ratio = cross(&n, &dir).abs() / n.dot(&dir);
        let got = r.tangential_force().abs() / r.normal_force();
        assert!(r.normal_force() > 0.0);
        assert!((got / ratio - 1.0).abs() < 1e-2, "{got} {ratio}");
        // Sticks exactly when μ exceeds the ratio.
        assert!(r.sticks(1.01 * got) && !r.sticks(0.99 * got));
    }
}

#[test]
fn bad_approach_is_a_typed_error() {
    let sq = ring_squeeze(Support::Point, 64);
    for d in [-1e-4, f64::NAN, 2.0 * R, f64::INFINITY] {
        assert!(
            sq.solve_squeeze(d, &NewtonParams::default()).is_err(),
            "{d}"
        );
    }
}
