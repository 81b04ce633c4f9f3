//! The atlas at a force (nonlinear model, `ForceAtlas::compute`) of the non-convex bean of
//! `tests/data/bean_mm.json`, `Clamped`, F L² / EI = 60 (p̃ moves up to about 16 % of |pq|),
//! for N = 50, 100, 200 still fingers on a 200-element mesh, with warm-started samples (the
//! default) and, at N = 50, with every sample solved along its whole load path (the baseline
//! the warm start replaces); and a small case (N = 16, 100 elements) that runs in seconds
//! (`cargo bench --bench at_force -- small`). Table: `docs/performance.md`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use grasp_fem_linear::{ContactModel, Material};
use grasp_geom::{Contour, CubicBSpline, Vec2};
use grasp_synth::{ForceAtlas, ForceParams};

fn bean() -> (Contour, Material) {
    let pts = [
        [4.0, 0.0],
        [3.6, 2.6],
        [1.2, 3.4],
        [-1.2, 2.2],
        [-3.4, 3.2],
        [-5.0, 1.0],
        [-4.2, -2.2],
        [-1.2, -3.0],
        [1.6, -3.2],
        [3.8, -2.4],
    ];
    let cps = pts
        .iter()
        .map(|p| Vec2::new(p[0] * 1e-3, p[1] * 1e-3))
        .collect();
    let contour = Contour::new(CubicBSpline::new(cps).expect("points")).expect("valid loop");
    (
        contour,
        Material::new(1e6, 1e-4, 1e-4).expect("valid material"),
    )
}

fn at_force(c: &mut Criterion) {
    let (contour, material) = bean();
    let l = contour.perimeter();
    let force = 60.0 * material.bending_stiffness() / (l * l);
    let mut group = c.benchmark_group("at_force_bean_clamped");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(10));
    for fingers in [50usize, 100, 200] {
        let mut params = ForceParams::new(force, fingers);
        params.elements = 200;
        group.bench_with_input(BenchmarkId::new("warm", fingers), &params, |b, p| {
            b.iter(|| {
                black_box(ForceAtlas::compute(
                    &contour,
                    &material,
                    1.0,
                    ContactModel::Clamped,
                    p,
                ))
                .expect("atlas")
            })
        });
    }
    let mut cold = ForceParams::new(force, 50);
    cold.elements = 200;
    cold.warm_start = false;
    group.bench_with_input(BenchmarkId::new("path", 50), &cold, |b, p| {
        b.iter(|| {
            black_box(ForceAtlas::compute(
                &contour,
                &material,
                1.0,
                ContactModel::Clamped,
                p,
            ))
            .expect("atlas")
        })
    });
    group.finish();
}

/// The small case, quick enough for every session (well under a minute): the same bean and
/// force, N = 16 still fingers (M = 16 p samples), 100 elements.
fn at_force_small(c: &mut Criterion) {
    let (contour, material) = bean();
    let l = contour.perimeter();
    let force = 60.0 * material.bending_stiffness() / (l * l);
    let mut group = c.benchmark_group("at_force_bean_clamped_small");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(5));
    let mut params = ForceParams::new(force, 16);
    params.elements = 100;
    group.bench_with_input(BenchmarkId::from_parameter(16), &params, |b, p| {
        b.iter(|| {
            black_box(ForceAtlas::compute(
                &contour,
                &material,
                1.0,
                ContactModel::Clamped,
                p,
            ))
            .expect("atlas")
        })
    });
    group.finish();
}

criterion_group!(benches, at_force_small, at_force);
criterion_main!(benches);
