//! `rank` (grasp-synth `rank`: a strength per grasp, then the score's terms) of the non-convex
//! bean of `tests/data/bean_mm.json`, `Clamped`, on the first grasp of the exact linear
//! atlas of N = 8 still fingers, 48-element nonlinear mesh (as `grasp rank`): the same work per
//! grasp as the command (one grasp costs seconds here), run in about a minute. Table:
//! `docs/performance.md`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use grasp_fem_linear::{ContactModel, Material};
use grasp_fem_nonlinear::{NonlinearModel, Support};
use grasp_geom::{Contour, CubicBSpline, Vec2};
use grasp_synth::{AtlasParams, GraspAtlas, RankParams, rank};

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

fn bench_rank(c: &mut Criterion) {
    let (contour, material) = bean();
    let model = NonlinearModel::new(contour.clone(), material, 48, Support::Clamped)
        .expect("nonlinear model");
    let mut group = c.benchmark_group("rank_bean_clamped");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(5));
    let full = GraspAtlas::compute(
        &contour,
        &material,
        1.0,
        ContactModel::Clamped,
        &AtlasParams::with_fingers(8),
    )
    .expect("linear atlas");
    let grasps = 1usize;
    let mut atlas = full;
    atlas.grasps.truncate(grasps);
    group.bench_with_input(BenchmarkId::from_parameter(grasps), &atlas, |b, a| {
        b.iter(|| black_box(rank(&model, a, &RankParams::default(), &|| {})).expect("rank"))
    });
    group.finish();
}

criterion_group!(benches, bench_rank);
criterion_main!(benches);
