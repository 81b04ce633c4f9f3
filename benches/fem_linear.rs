//! Linear FEM, one fixed finger q: the O(N) sweep (banded factorisation of the q-system,
//! selected inversion, B at every node) against the paper's dense inverse per q (faer LU of
//! the bordered system, then B at every node).
//!
//! Run: `cargo bench --bench fem_linear -- --warm-up-time 1 --measurement-time 3`.
use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use grasp_fem_linear::fem::FemEngine;
use grasp_fem_linear::fem::dense::DenseReference;
use grasp_fem_linear::{ContactModel, Material};
use grasp_geom::{Contour, Ellipse, Vec2};

fn engine(n: usize) -> FemEngine {
    let contour = Contour::new(Ellipse::new(Vec2::zeros(), 0.012, 0.007).unwrap()).unwrap();
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    FemEngine::new(contour, material, ContactModel::Clamped, n).unwrap()
}

fn sweep(c: &mut Criterion) {
    let mut group = c.benchmark_group("fem_sweep_one_q");
    group.sample_size(10);
    for n in [250, 500, 1000, 2000] {
        let fem = engine(n);
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| black_box(fem.sweep(black_box(0)).unwrap()))
        });
    }
    group.finish();
}

fn dense(c: &mut Criterion) {
    let mut group = c.benchmark_group("fem_dense_one_q");
    group.sample_size(10);
    for n in [250, 500] {
        let fem = engine(n);
        let h = grasp_fem_linear::LinearEngine::contour(&fem).perimeter() / n as f64;
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                let reference = DenseReference::new(&fem, 0.0).unwrap();
                let all: Vec<_> = (1..n)
                    .map(|k| reference.compliance(k as f64 * h).unwrap())
                    .collect();
                black_box(all)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, sweep, dense);
criterion_main!(benches);
