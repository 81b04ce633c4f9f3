//! The whole grasp atlas (Section IV: every still finger, (G1) arcs, (G2) roots, regions,
//! graspable segments) of a non-convex loop for N = 250 … 2000, with the exact engine (the
//! default) and the FEM engine's O(N)-per-finger sweep, both contact models in parallel with
//! rayon. The paper's method — a dense inverse of the bordered q-system per still finger,
//! O(N³) per finger — sits in the same group at N = 250 and 500, bounded: it is timed on
//! `DENSE_FINGERS` evenly spaced fingers (in parallel threads) and scaled by N / `DENSE_FINGERS` (the fingers are
//! independent and equally expensive), since the full chart would take minutes.
//! Table and ratios: `docs/performance.md`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use grasp_fem_linear::fem::low_level::dense::DenseReference;
use grasp_fem_linear::fem::{FemEngine, SweepSpace};
use grasp_fem_linear::{ContactModel, LinearEngine, Material};
use grasp_geom::{Contour, CubicBSpline, G1Solver, Vec2};
use grasp_synth::{AtlasParams, EngineKind, GraspAtlas};

/// Still fingers timed for the dense baseline.
const DENSE_FINGERS: usize = 4;

/// r(θ) = r0 (1 + 0.3 cos 2θ + 0.08 cos 3θ + 0.05 sin 3θ), r0 = 10 mm: a waisted, asymmetric
/// (non-convex) loop through 48 points.
fn peanut() -> Contour {
    let pts: Vec<Vec2> = (0..48)
        .map(|k| {
            let th = std::f64::consts::TAU * k as f64 / 48.0;
            let r = 0.01
                * (1.0
                    + 0.3 * (2.0 * th).cos()
                    + 0.08 * (3.0 * th).cos()
                    + 0.05 * (3.0 * th).sin());
            Vec2::new(r * th.cos(), r * th.sin())
        })
        .collect();
    Contour::new(CubicBSpline::interpolating(&pts).expect("points")).expect("valid loop")
}

fn material() -> Material {
    Material::new(1e6, 1e-4, 1e-4).expect("valid material")
}

/// The dense method for one still finger: invert the bordered system, then read B at every
/// grid p on the (G1) arcs (what the sweep reads from its O(N) window instead).
fn dense_finger(engine: &FemEngine, g1: &G1Solver<'_>, n: usize, i: usize) -> f64 {
    let l = engine.contour().perimeter();
    let s_q = i as f64 * l / n as f64;
    let dense = DenseReference::new(engine, s_q).expect("dense inverse");
    let mut acc = 0.0;
    for arc in g1.arcs(s_q).expect("arcs") {
        let k0 = (arc.start / (l / n as f64)).ceil() as usize;
        let k1 = (arc.end() / (l / n as f64)).floor() as usize;
        for k in k0..=k1 {
            acc += dense
                .compliance((k % n) as f64 * l / n as f64)
                .expect("B")
                .g2_sine();
        }
    }
    acc
}

fn bench(c: &mut Criterion) {
    let contour = peanut();
    for model in [ContactModel::Clamped, ContactModel::Point] {
        let mut group = c.benchmark_group(format!("synth_atlas_{}", model.name()));
        group.sample_size(10);
        for n in [250usize, 500, 1000, 2000] {
            let exact = AtlasParams {
                fingers: n,
                ..AtlasParams::default()
            };
            group.bench_with_input(BenchmarkId::new("exact", n), &exact, |b, p| {
                b.iter(|| {
                    black_box(GraspAtlas::compute(&contour, &material(), 1.0, model, p).unwrap())
                })
            });
        }
        for n in [250usize, 500, 1000, 2000] {
            let fem = AtlasParams {
                fingers: n,
                engine: EngineKind::Fem,
                ..AtlasParams::default()
            };
            group.bench_with_input(BenchmarkId::new("fem", n), &fem, |b, p| {
                b.iter(|| {
                    black_box(GraspAtlas::compute(&contour, &material(), 1.0, model, p).unwrap())
                })
            });
        }
        // The same atlas on the paper's C² space (half the dofs, O(1/N) in `Clamped`).
        for n in [250usize, 500, 1000, 2000] {
            let params = AtlasParams::with_fingers(n);
            let engine =
                FemEngine::with_space(contour.clone(), material(), model, n, SweepSpace::Spline)
                    .expect("fem");
            group.bench_with_input(BenchmarkId::new("fem_spline", n), &params, |b, p| {
                b.iter(|| black_box(GraspAtlas::from_engine(&engine, 1.0, p).unwrap()))
            });
        }
        for n in [250usize, 500] {
            let engine =
                FemEngine::with_space(contour.clone(), material(), model, n, SweepSpace::Spline)
                    .expect("fem");
            let g1 = G1Solver::new(engine.contour(), 1.0).expect("g1");
            group.bench_function(BenchmarkId::new("dense_paper", n), |b| {
                b.iter_custom(|iters| {
                    let mut total = Duration::ZERO;
                    for _ in 0..iters {
                        // The fingers run in parallel, like the sweeps (on every core).
                        let t = Instant::now();
                        std::thread::scope(|scope| {
                            for j in 0..DENSE_FINGERS {
                                let (engine, g1) = (&engine, &g1);
                                scope.spawn(move || {
                                    black_box(dense_finger(engine, g1, n, j * n / DENSE_FINGERS))
                                });
                            }
                        });
                        total += t.elapsed().mul_f64(n as f64 / DENSE_FINGERS as f64);
                    }
                    total
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
