//! One nonlinear squeeze solve for a Fig. 6-like case (an asymmetric blob, footnote-5 contact
//! model, a force that deforms it visibly), at N = 250, 500, 1000 elements: Newton on the exact
//! banded Hessian with load stepping, against the paper's nonlinear conjugate gradient
//! (preconditioned by the linear stiffness). Both to a relative residual of 1e-10.
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use grasp_fem_linear::Material;
use grasp_fem_nonlinear::{CgParams, NewtonParams, NonlinearModel, Squeeze, Support};
use grasp_geom::{Contour, CubicBSpline, Vec2};

/// The blob (mm-sized, in metres) and the squeeze used in `docs/performance.md`.
fn squeeze(n: usize) -> (Squeeze, f64) {
    let pts = [
        (0.0, 0.0),
        (6.0, -1.0),
        (11.0, 1.5),
        (10.0, 6.0),
        (5.0, 8.5),
        (0.5, 6.5),
        (-1.5, 3.0),
    ];
    let pts: Vec<Vec2> = pts.iter().map(|&(x, y)| 1e-3 * Vec2::new(x, y)).collect();
    let contour = Contour::new(CubicBSpline::interpolating(&pts).unwrap()).unwrap();
    let l = contour.perimeter();
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    let model = NonlinearModel::new(contour, material, n, Support::MeanRotation).unwrap();
    let sq = model.squeeze(0.05 * l, 0.52 * l).unwrap();
    // f L²/EI = 20: p moves by about a tenth of |pq|.
    let f = 20.0 * sq.force_unit();
    (sq, f)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("nonlinear_solve");
    g.sample_size(10);
    for n in [250usize, 500, 1000] {
        let (sq, f) = squeeze(n);
        let newton = NewtonParams::default();
        let cg = CgParams::default();
        // Report the work once, outside the timing.
        let a = sq.solve(f, &newton).unwrap();
        let b = sq.solve_cg(f, &cg);
        eprintln!(
            "N = {n}: Newton {} iterations, {} load steps, residual {:.1e}, |p̃ − p|/|pq| = {:.3}; CG {}",
            a.info.iterations,
            a.info.load_steps,
            a.info.relative_residual,
            (a.p_tilde - a.p).norm() / (a.q - a.p).norm(),
            match &b {
                Ok(s) => format!("{} iterations", s.info.iterations),
                Err(e) => format!("failed: {e}"),
            }
        );
        g.bench_with_input(BenchmarkId::new("newton", n), &n, |bch, _| {
            bch.iter(|| sq.solve(f, &newton).unwrap())
        });
        if b.is_ok() {
            g.bench_with_input(BenchmarkId::new("cg", n), &n, |bch, _| {
                bch.iter(|| sq.solve_cg(f, &cg).unwrap())
            });
        }
    }
    g.finish();
}

/// The ring of R = 4 mm (E = 1 MPa, w = h = 0.1 mm) squeezed across a diameter with both
/// tangents held: one stable solve at P R²/EI = 1 (N = 200), the whole dead-load path to
/// P R²/EI = 4 through the sway bifurcation with the branch switch (N = 200), and a stable
/// solve at N = 4096.
fn ring(c: &mut Criterion) {
    let r = 4e-3;
    let contour = Contour::new(grasp_geom::Circle::new(Vec2::zeros(), r).unwrap()).unwrap();
    let l = contour.perimeter();
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    let unit = material.bending_stiffness() / (r * r);
    let newton = NewtonParams::default();
    let mut g = c.benchmark_group("nonlinear_ring");
    g.sample_size(10);
    for (name, n, load) in [
        ("stable_pr2_ei_1", 200usize, 1.0),
        ("path_to_pr2_ei_4_with_switch", 200, 4.0),
        ("stable_pr2_ei_1", 4096, 1.0),
    ] {
        let sq = NonlinearModel::new(contour.clone(), material, n, Support::Clamped)
            .unwrap()
            .squeeze(0.75 * l, 0.25 * l)
            .unwrap();
        let sol = sq.solve(load * unit, &newton).unwrap();
        eprintln!(
            "{name} N = {n}: {} iterations, {} load steps, events {:?}",
            sol.info.iterations,
            sol.info.load_steps,
            sol.info
                .events
                .iter()
                .map(|e| e.force / unit)
                .collect::<Vec<_>>()
        );
        g.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
            b.iter(|| sq.solve(load * unit, &newton).unwrap())
        });
    }
    g.finish();
}

/// Building the squeezes of one still finger's sweep over p, as the atlas at a force does: the
/// bean-like blob above, `Clamped`, N = 200 and 1000 elements, 16 placements of p; every one
/// built afresh by `NonlinearModel::squeeze` against one squeeze moved by `Squeeze::move_p`.
fn build(c: &mut Criterion) {
    let pts = [
        (0.0, 0.0),
        (6.0, -1.0),
        (11.0, 1.5),
        (10.0, 6.0),
        (5.0, 8.5),
        (0.5, 6.5),
        (-1.5, 3.0),
    ];
    let pts: Vec<Vec2> = pts.iter().map(|&(x, y)| 1e-3 * Vec2::new(x, y)).collect();
    let contour = Contour::new(CubicBSpline::interpolating(&pts).unwrap()).unwrap();
    let l = contour.perimeter();
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    let s_p: Vec<f64> = (0..16).map(|k| (0.35 + 0.02 * k as f64) * l).collect();
    let mut g = c.benchmark_group("nonlinear_squeeze_build_16p");
    g.sample_size(20);
    for n in [200usize, 1000] {
        let model = NonlinearModel::new(contour.clone(), material, n, Support::Clamped).unwrap();
        g.bench_with_input(BenchmarkId::new("fresh", n), &n, |b, _| {
            b.iter(|| {
                for &s in &s_p {
                    std::hint::black_box(model.squeeze(0.05 * l, s).unwrap());
                }
            })
        });
        let mut sq = model.squeeze(0.05 * l, s_p[0]).unwrap();
        g.bench_with_input(BenchmarkId::new("move_p", n), &n, |b, _| {
            b.iter(|| {
                for &s in &s_p {
                    sq.move_p(s).unwrap();
                    std::hint::black_box(&sq);
                }
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench, ring, build);
criterion_main!(benches);
