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

criterion_group!(benches, bench);
criterion_main!(benches);
