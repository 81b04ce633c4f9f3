//! The exact curved-beam engine on a non-convex blob: the (G2) residual of all N² finger pairs
//! of an N-point grid (rows in parallel with rayon), and building the grid table, for
//! N = 250 … 2000. Compare with the FEM sweep in `benches/fem_linear.rs`.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use grasp_fem_linear::exact::ExactEngine;
use grasp_fem_linear::{ContactModel, Material};
use grasp_geom::{Contour, CubicBSpline, Vec2};

fn blob() -> Contour {
    let xy = [
        (0.030, 0.000),
        (0.028, 0.016),
        (0.012, 0.022),
        (0.000, 0.010),
        (-0.012, 0.022),
        (-0.028, 0.016),
        (-0.030, 0.000),
        (-0.020, -0.018),
        (0.000, -0.024),
        (0.020, -0.018),
    ];
    let pts = xy.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
    Contour::new(CubicBSpline::new(pts).expect("valid control points")).expect("valid blob")
}

fn bench(c: &mut Criterion) {
    let material = Material::new(1e6, 1e-3, 1e-4).expect("valid material");
    for model in [ContactModel::Clamped, ContactModel::Point] {
        let engine = ExactEngine::new(blob(), material, model).expect("engine");
        let mut chart = c.benchmark_group(format!("exact_chart_{}", model.name()));
        for n in [250usize, 500, 1000, 2000] {
            let grid = engine.grid(n).expect("grid");
            chart.bench_with_input(BenchmarkId::from_parameter(n), &grid, |b, g| {
                b.iter(|| black_box(g.g2_sine_chart()))
            });
        }
        chart.finish();
    }
    let engine = ExactEngine::new(blob(), material, ContactModel::Clamped).expect("engine");
    let mut build = c.benchmark_group("exact_grid_build");
    for n in [250usize, 500, 1000, 2000] {
        build.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, &n| {
            b.iter(|| black_box(engine.grid(n).expect("grid")))
        });
    }
    build.finish();
    c.bench_function("exact_continuous_pair", |b| {
        let l = engine.contour().perimeter();
        let finger = grasp_fem_linear::LinearEngine::fixed_finger(&engine, 0.1 * l).expect("q");
        let mut k = 0u32;
        b.iter(|| {
            k = k.wrapping_add(1);
            let s_p = l * (0.2 + 0.6 * f64::from(k % 1000) / 1000.0);
            black_box(finger.compliance(s_p).expect("pair"))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
