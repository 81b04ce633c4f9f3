//! One squeeze, linear and nonlinear.
//!
//! A ring of radius 4 mm is squeezed across a diameter: p at s = L/2 is pushed toward the
//! still finger q at s = 0. Linear theory (the exact curved-beam engine of `grasp-fem-linear`)
//! gives a displacement proportional to the force; the nonlinear model of
//! `grasp-fem-nonlinear` (Newton with load stepping on the finite-element rod) follows the
//! large deflection, which grows faster than linear theory says as the ring flattens. Both use the point-contact
//! model, and both say whether the placement is a grasp. Run with
//! `cargo run --release --example one_squeeze`.

use grasp::fem_linear::exact::ExactEngine;
use grasp::fem_linear::{ContactModel, Material};
use grasp::fem_nonlinear::{GraspParams, NonlinearModel, Support};
use grasp::geom::{Circle, Contour, Vec2};

/// Radius of the ring (m).
const RADIUS: f64 = 4e-3;

/// One row of the comparison: P R² / EI, then the shortening of the loaded diameter over R
/// from linear theory and from the nonlinear model, and whether each calls it a grasp.
#[derive(Debug, Clone, Copy)]
struct Row {
    load: f64,
    linear: f64,
    nonlinear: f64,
    linear_grasp: bool,
    nonlinear_grasp: bool,
}

fn run() -> Result<Vec<Row>, Box<dyn std::error::Error>> {
    let ring = Contour::new(Circle::new(Vec2::zeros(), RADIUS)?)?;
    let material = Material::new(1e6, 1e-4, 1e-4)?;
    let l = ring.perimeter();
    let (s_q, s_p) = (0.0, 0.5 * l);
    let ei = material.bending_stiffness();

    let linear = ExactEngine::new(ring.clone(), material, ContactModel::Point)?;
    let nonlinear = NonlinearModel::new(ring, material, 64, Support::Point)?;
    let squeeze = nonlinear.squeeze(s_q, s_p)?;
    // μ is the object's: say it.
    let params = GraspParams::new(0.8);

    let mut rows = Vec::new();
    for load in [0.1, 0.5, 1.0] {
        let force = load * ei / (RADIUS * RADIUS);
        let lin = linear.solve(s_q, s_p, force)?;
        let c = lin.compliance();
        let check = squeeze.check_grasp(force, &params)?;
        let sol = &check.solution;
        rows.push(Row {
            load,
            linear: lin.displacement_p().norm() / RADIUS,
            nonlinear: (sol.p_tilde - sol.p).norm() / RADIUS,
            linear_grasp: c.g2_sine().abs() < 1e-9 && c.moves_toward_q(),
            nonlinear_grasp: check.is_grasp,
        });
    }
    Ok(rows)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("P R²/EI   shortening/R linear   nonlinear   grasp (linear, nonlinear)");
    for r in run()? {
        println!(
            "{:7.2}   {:19.5}   {:9.5}   {}, {}",
            r.load, r.linear, r.nonlinear, r.linear_grasp, r.nonlinear_grasp
        );
    }
    Ok(())
}

#[test]
fn linear_and_nonlinear_agree_when_small_and_part_when_large() {
    let rows = run().unwrap();
    // Thin ring, point contacts: linear theory shortens the loaded diameter by
    // (π/4 − 2/π) P R³ / EI (Timoshenko), a closed form independent of both solvers here.
    let k = std::f64::consts::FRAC_PI_4 - 2.0 / std::f64::consts::PI;
    for r in &rows {
        assert!((r.linear / (k * r.load) - 1.0).abs() < 1e-3, "{r:?}");
        // A diametral squeeze of a ring is a grasp in both models (symmetry).
        assert!(r.linear_grasp && r.nonlinear_grasp, "{r:?}");
    }
    // At P R²/EI = 0.1 the two models agree to about a tenth of the load (the first
    // nonlinear term); at 1 the ring is softer than linear theory says: the planar elastica
    // (solved by shooting, independently of this code) shortens it by 0.1669 R, linear
    // theory by 0.1488 R.
    assert!(
        (rows[0].nonlinear / rows[0].linear - 1.0).abs() < 0.03,
        "{:?}",
        rows[0]
    );
    assert!(
        (rows[2].nonlinear / 0.1669 - 1.0).abs() < 5e-3,
        "{:?}",
        rows[2]
    );
    assert!(rows[2].nonlinear > 1.1 * rows[2].linear, "{:?}", rows[2]);
}
