//! Geometry costs that every other layer pays: building (validating) a contour, which
//! `Contour::new` does for every FEM mesh, and the (G1) arcs for one fixed finger.
//!
//! Sizes are control-point counts of a non-convex star-shaped spline (r = 1 + 0.2 cos 5θ).

use std::f64::consts::TAU;
use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use grasp_geom::{Contour, CubicBSpline, G1Solver, Vec2};

fn star(m: usize) -> CubicBSpline {
    let pts: Vec<Vec2> = (0..m)
        .map(|i| {
            let th = TAU * i as f64 / m as f64;
            let r = 0.02 * (1.0 + 0.2 * (5.0 * th).cos());
            Vec2::new(r * th.cos(), r * th.sin())
        })
        .collect();
    CubicBSpline::interpolating(&pts).expect("valid star")
}

fn contour_new(c: &mut Criterion) {
    let mut g = c.benchmark_group("contour_new");
    for m in [100usize, 500, 2000] {
        let spline = star(m);
        g.bench_with_input(BenchmarkId::from_parameter(m), &spline, |b, s| {
            b.iter(|| Contour::new(black_box(s.clone())).expect("valid"))
        });
    }
    g.finish();
}

fn g1_one_q(c: &mut Criterion) {
    let mut g = c.benchmark_group("g1_arcs_one_q");
    for m in [100usize, 500, 2000] {
        let contour = Contour::new(star(m)).expect("valid");
        let solver = G1Solver::new(&contour, 0.4).expect("valid mu");
        let l = contour.perimeter();
        g.bench_with_input(BenchmarkId::from_parameter(m), &solver, |b, s| {
            b.iter(|| s.arcs(black_box(0.137 * l)).expect("finite"))
        });
    }
    g.finish();
}

criterion_group!(benches, contour_new, g1_one_q);
criterion_main!(benches);
