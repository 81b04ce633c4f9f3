//! Exact gradient and Hessian of the quartic energy against central finite differences, on
//! random shapes and random displacements.

#![allow(clippy::needless_range_loop)]

mod common;

use grasp_fem_linear::Material;
use grasp_fem_nonlinear::{Bending, NonlinearModel, Support};
use grasp_geom::{Contour, CubicBSpline, Vec2};
use proptest::prelude::*;

fn blob(radii: &[f64]) -> Contour {
    let n = radii.len();
    let pts: Vec<Vec2> = radii
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let a = k as f64 * std::f64::consts::TAU / n as f64;
            Vec2::new(r * a.cos(), 0.8 * r * a.sin())
        })
        .collect();
    Contour::new(CubicBSpline::interpolating(&pts).unwrap()).unwrap()
}

fn check(radii: Vec<f64>, seed: u64, bending: Bending, support: Support) {
    let contour = blob(&radii);
    let l = contour.perimeter();
    let material = Material::new(1e6, 1e-4, 2e-4).unwrap();
    let model = NonlinearModel::new(contour, material, 16, support)
        .unwrap()
        .with_bending(bending);
    let sq = model.squeeze(0.1 * l, 0.55 * l).unwrap();
    let n = sq.dof_count();
    // Pseudo-random displacement of a few per cent of L (large enough for the quartic terms).
    let mut state = seed | 1;
    let mut rnd = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let x: Vec<f64> = (0..n).map(|_| 0.04 * rnd()).collect();
    let f = 3.0;
    let g = sq.gradient(&x, f);
    let h = common::dense(n, &sq.hessian_triplets(&x));
    let gmax = g.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let hmax = h.iter().flatten().fold(0.0f64, |a, b| a.max(b.abs()));
    let step = 1e-6;
    for i in (0..n).step_by(3) {
        let mut xp = x.clone();
        let mut xm = x.clone();
        xp[i] += step;
        xm[i] -= step;
        let fd = (sq.energy(&xp, f) - sq.energy(&xm, f)) / (2.0 * step);
        // Central differences: truncation O(step²) times the fourth-order terms, rounding
        // ε |Π| / step.
        assert!(
            (fd - g[i]).abs() <= 1e-6 * gmax,
            "gradient {i}: fd {fd} vs {}",
            g[i]
        );
        let (gp, gm) = (sq.gradient(&xp, f), sq.gradient(&xm, f));
        for j in 0..n {
            let fd = (gp[j] - gm[j]) / (2.0 * step);
            assert!(
                (fd - h[j][i]).abs() <= 1e-6 * hmax,
                "hessian ({j},{i}): {fd} vs {}",
                h[j][i]
            );
        }
    }
    // Symmetry of the assembled Hessian.
    for i in 0..n {
        for j in 0..i {
            assert!((h[i][j] - h[j][i]).abs() <= 1e-12 * hmax);
        }
    }
    // The quartic line increment is the energy difference, with no finite-difference error.
    let d: Vec<f64> = (0..n).map(|_| 0.02 * rnd()).collect();
    let c = sq.energy_increment_along(&x, &d, f);
    for alpha in [0.3, 1.0, -0.7] {
        let xa: Vec<f64> = x.iter().zip(&d).map(|(a, b)| a + alpha * b).collect();
        let want = sq.energy(&xa, f) - sq.energy(&x, f);
        let got = alpha * (c[0] + alpha * (c[1] + alpha * (c[2] + alpha * c[3])));
        let scale = sq.energy(&x, f).abs().max(1.0);
        assert!(
            (got - want).abs() <= 1e-11 * scale,
            "line {alpha}: {got} vs {want}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]
    #[test]
    fn gradient_and_hessian_match_central_differences(
        radii in proptest::collection::vec(0.8f64..1.2, 7..10),
        seed in any::<u64>(),
        paper in any::<bool>(),
    ) {
        let bending = if paper { Bending::Paper } else { Bending::Objective };
        check(radii, seed, bending, Support::Point);
    }
}

#[test]
fn derivatives_hold_with_double_knots_of_the_clamped_mesh() {
    check(
        vec![1.0, 1.1, 0.9, 1.05, 0.95, 1.0, 1.15],
        7,
        Bending::Objective,
        Support::Clamped,
    );
}
