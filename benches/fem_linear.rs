//! Linear FEM, one fixed finger q: the O(N) sweep (banded factorisation of the q-system,
//! selected inversion, B at every node) in both fixed-finger spaces (the default C¹
//! `hermite`, 2N dof blocks, and the paper's C² `spline`, N blocks) against the paper's dense
//! inverse per q on the paper's space (faer LU of the bordered system, then B at every node).
//! `fem_dense_lu_one_q`: the dense inverse alone (what Table I of `cargo xtask reproduce-paper`
//! times), by each LU this build has (`DenseLu`: the built-in blocked one on nalgebra, and
//! faer's with the `faer` feature).
//!
//! Run: `cargo bench --bench fem_linear -- --warm-up-time 1 --measurement-time 3`.
use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use grasp_fem_linear::fem::low_level::dense::{DenseLu, DenseReference};
use grasp_fem_linear::fem::{FemEngine, SweepSpace};
use grasp_fem_linear::{ContactModel, Material};
use grasp_geom::{Contour, Ellipse, Vec2};

fn engine(n: usize, space: SweepSpace) -> FemEngine {
    let contour = Contour::new(Ellipse::new(Vec2::zeros(), 0.012, 0.007).unwrap()).unwrap();
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    FemEngine::with_space(contour, material, ContactModel::Clamped, n, space).unwrap()
}

fn sweep(c: &mut Criterion) {
    let mut group = c.benchmark_group("fem_sweep_one_q");
    group.sample_size(10);
    for (name, space) in [
        ("hermite", SweepSpace::Hermite),
        ("spline", SweepSpace::Spline),
    ] {
        for n in [250, 500, 1000, 2000] {
            let fem = engine(n, space);
            group.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
                b.iter(|| black_box(fem.sweep(black_box(0)).unwrap()))
            });
        }
    }
    group.finish();
}

fn dense(c: &mut Criterion) {
    let mut group = c.benchmark_group("fem_dense_one_q");
    group.sample_size(10);
    for n in [250, 500] {
        let fem = engine(n, SweepSpace::Spline);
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

fn dense_lu(c: &mut Criterion) {
    let mut group = c.benchmark_group("fem_dense_lu_one_q");
    group.sample_size(10);
    for &lu in DenseLu::available() {
        for n in [500, 1000] {
            let fem = engine(n, SweepSpace::Spline);
            group.bench_with_input(BenchmarkId::new(lu.name(), n), &n, |b, _| {
                b.iter(|| black_box(DenseReference::with_lu(&fem, 0.0, lu).unwrap()))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, sweep, dense, dense_lu);
criterion_main!(benches);
