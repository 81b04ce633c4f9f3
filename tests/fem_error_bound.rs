//! The FEM fixed finger's stated (G2) error bound holds on the Section VI fixtures.
//!
//! `LinearEngine::g2_sine_error_bound` is what the synthesis uses to tell a degenerate region
//! from a root, so it has to be a bound, not an estimate: here the uniform-mesh sweep is
//! compared with the exact engine (an independent, mesh-free solution of the same rod) at
//! force-closure pairs on the mesh's nodes, from a coarse mesh to one where rounding, not
//! discretisation, limits the FEM. The fixtures are user cubic B-splines in mm with the paper's
//! 0.1 mm × 0.1 mm section, so their axial-to-bending stiffness ratio (12 L²/h², up to 1.7e7)
//! and condition numbers are those of real inputs.

use std::path::PathBuf;

use grasp_fem_linear::exact::ExactEngine;
use grasp_fem_linear::fem::{FemEngine, SweepSpace};
use grasp_fem_linear::{ContactModel, LinearEngine, Material};
use grasp_geom::{Contour, CubicBSpline, Vec2};

fn fixture(name: &str) -> Contour {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(format!("{name}.json"));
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

/// Node pairs (i_q, i_p) of an n-node grid where (G1) holds, spread over the loop by a fixed
/// pseudo-random walk (the same pairs on every run).
fn closure_pairs(c: &Contour, n: usize, count: usize) -> Vec<(usize, usize)> {
    let l = c.perimeter();
    let h = l / n as f64;
    let mut pairs = Vec::new();
    let mut x = 0.123_456_7_f64;
    let mut tries = 0;
    while pairs.len() < count && tries < 100_000 {
        tries += 1;
        x = (x * 9301.0 + 0.492_97).fract();
        let iq = ((x * n as f64) as usize).min(n - 1);
        x = (x * 9301.0 + 0.492_97).fract();
        let ip = ((x * n as f64) as usize).min(n - 1);
        if iq == ip {
            continue;
        }
        let (sq, sp) = (iq as f64 * h, ip as f64 * h);
        if grasp_geom::force_closure(c, sp, sq, 1.0).is_ok_and(|r| r.holds) {
            pairs.push((iq, ip));
        }
    }
    assert_eq!(pairs.len(), count, "too few force-closure pairs");
    pairs
}

#[test]
fn the_sweeps_g2_error_stays_within_its_stated_bound_on_the_fixtures() {
    let material = Material::new(1e6, 1e-4, 1e-4).expect("paper's material");
    let mut worst = Vec::new();
    for name in ["fig4", "table1-a", "table1-b", "table1-c"] {
        let c = fixture(name);
        let l = c.perimeter();
        for model in [ContactModel::Clamped, ContactModel::Point] {
            let exact = ExactEngine::new(c.clone(), material, model).expect("exact engine");
            for (n, space) in [100usize, 400, 800, 1600]
                .into_iter()
                .flat_map(|n| [(n, SweepSpace::Hermite), (n, SweepSpace::Spline)])
            {
                let fem = FemEngine::with_space(c.clone(), material, model, n, space)
                    .expect("fem engine");
                let bound = fem.g2_sine_error_bound();
                let h = l / n as f64;
                let mut err = 0.0f64;
                for (iq, ip) in closure_pairs(&c, n, 10) {
                    let sq = iq as f64 * h;
                    let finger = fem.fixed_finger(sq).unwrap();
                    // On p's node (the sweep's samples) and 0.37 of a cell past it (root
                    // refinement between samples).
                    for (k, sp) in [(Some(ip), ip as f64 * h), (None, (ip as f64 + 0.37) * h)] {
                        let fast = match k {
                            Some(k) => finger.grid_compliance(k, n, sp),
                            None => finger.compliance(sp),
                        };
                        let want = exact.compliance(sq, sp).unwrap().g2_sine();
                        err = err.max((fast.unwrap().g2_sine() - want).abs());
                    }
                }
                assert!(
                    err <= bound,
                    "{name} {model:?} {space:?} N = {n}: sweep sine error {err:.3e} above its \
                     bound {bound:.3e}"
                );
                worst.push((err / bound, name, model, space, n));
            }
        }
    }
    worst.sort_by(|a, b| b.0.total_cmp(&a.0));
    eprintln!("largest error / bound: {:?}", &worst[..4]);
    let hermite: Vec<_> = worst
        .iter()
        .filter(|w| w.3 == SweepSpace::Hermite)
        .take(3)
        .collect();
    eprintln!("largest in the default space: {hermite:?}");
}
