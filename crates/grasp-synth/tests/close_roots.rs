//! Roots closer than a grid cell: a still finger placed just past a fold of the zero curve
//! sees a pair of roots 0.002 L apart between two consecutive samples of p, with no sign change
//! on the grid; the sweep's search inside cells must still find both.

mod common;

use common::*;
use grasp_fem_linear::exact::ExactEngine;
use grasp_fem_linear::{ContactModel, LinearEngine};
use grasp_geom::{Contour, CubicBSpline};
use grasp_synth::{EngineKind, GraspAtlas};

/// The two roots of the exact residual of the finger at `s_q` inside [centre − w, centre + w],
/// by dense sampling and bisection (independent of the sweep); `None` unless there are two.
fn pair(e: &ExactEngine, s_q: f64, centre: f64, w: f64) -> Option<(f64, f64)> {
    let l = e.contour().perimeter();
    let r = |s: f64| e.compliance(s_q, s.rem_euclid(l)).unwrap().g2_sine();
    let k = 4000;
    let xs: Vec<f64> = (0..=k)
        .map(|j| centre - w + 2.0 * w * j as f64 / k as f64)
        .collect();
    let rs: Vec<f64> = xs.iter().map(|&x| r(x)).collect();
    let mut roots = Vec::new();
    for j in 0..k {
        if (rs[j] >= 0.0) != (rs[j + 1] >= 0.0) {
            let (mut a, mut b, fa) = (xs[j], xs[j + 1], rs[j]);
            for _ in 0..60 {
                let m = 0.5 * (a + b);
                if (r(m) >= 0.0) == (fa >= 0.0) {
                    a = m;
                } else {
                    b = m;
                }
            }
            roots.push(0.5 * (a + b));
        }
    }
    (roots.len() == 2).then(|| (roots[0], roots[1]))
}

fn separation(e: &ExactEngine, s_q: f64, centre: f64, w: f64) -> f64 {
    pair(e, s_q, centre, w).map_or(0.0, |(a, b)| b - a)
}

/// Folds of the exact chart on a fine grid: (finger arc length, the finger one step outside
/// the fold, the pair's centre) for fingers that hold two close roots their neighbour lacks.
fn folds(c: &Contour, model: ContactModel, n: usize) -> Vec<(f64, f64, f64)> {
    let a = atlas(c, model, &params(n, EngineKind::Exact));
    let l = c.perimeter();
    let h = l / n as f64;
    let near = |finger: usize, s: f64, d: f64| {
        a.grasps
            .iter()
            .any(|g| g.finger == finger && cyclic(g.s_p, s, l) < d)
    };
    let mut out = Vec::new();
    for w in a.grasps.windows(2) {
        let (g, k) = (&w[0], &w[1]);
        let sep = k.s_p - g.s_p;
        if g.finger != k.finger || !(0.0..0.02 * l).contains(&sep) {
            continue;
        }
        let mid = 0.5 * (g.s_p + k.s_p);
        for step in [n - 1, 1] {
            let other = (g.finger + step) % n;
            if !near(other, mid, 0.01 * l) {
                let outside = g.s_q + if step == 1 { h } else { -h };
                out.push((g.s_q, outside, mid));
            }
        }
    }
    out
}

#[test]
fn a_pair_of_roots_0_002_l_apart_inside_one_cell_is_found_at_n_240() {
    let base = peanut();
    let n = 240;
    let target = 0.002;
    let mut tried = 0;
    for model in [ContactModel::Clamped, ContactModel::Point] {
        let e = ExactEngine::new(base.clone(), material(), model).unwrap();
        let l = base.perimeter();
        let found = folds(&base, model, 960);
        eprintln!("{model:?}: {} fold candidates", found.len());
        for (inside, outside, centre) in found {
            let w = 0.02 * l;
            // Walk inward until the pair is wider than the target, then bisect in s_q.
            let dir = inside - outside;
            let mut hi = inside;
            let mut steps = 0;
            while separation(&e, hi, centre, w) < 1.2 * target * l && steps < 8 {
                hi += dir;
                steps += 1;
            }
            let mut lo = outside;
            if separation(&e, hi, centre, w) < target * l || separation(&e, lo, centre, w) > 0.0 {
                continue;
            }
            for _ in 0..50 {
                let m = 0.5 * (lo + hi);
                if separation(&e, m, centre, w) < target * l {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            // A new origin puts finger j of the N-grid on that still finger.
            let cell = l / n as f64;
            let j = (hi / cell).round();
            let shift = hi - j * cell;
            let pts: Vec<_> = (0..960)
                .map(|k| base.point((shift + k as f64 * l / 960.0).rem_euclid(l)))
                .collect();
            let c = Contour::new(CubicBSpline::interpolating(&pts).unwrap()).unwrap();
            let lc = c.perimeter();
            let ec = ExactEngine::new(c.clone(), material(), model).unwrap();
            let finger = (j as usize) % n;
            let s_q = finger as f64 * lc / n as f64;
            let Some((a, b)) = pair(&ec, s_q, centre - shift, w) else {
                continue;
            };
            // The shape has it: two roots 0.002 L apart (to the re-interpolation), both
            // between two consecutive samples of p, so the samples show no sign change.
            assert!(((b - a) / lc - target).abs() < 2e-4, "{}", (b - a) / lc);
            let cell = lc / n as f64;
            if (a / cell).floor() != (b / cell).floor() {
                continue;
            }
            let margins_hold = [a, b].iter().all(|&s| {
                grasp_geom::force_closure_at(&c, s_q, s.rem_euclid(lc), 1.0)
                    .is_ok_and(|f| f.holds && f.margin_p.min(f.margin_q) > 1e-3)
            });
            if !margins_hold {
                continue;
            }
            tried += 1;
            let found = atlas(&c, model, &params(n, EngineKind::Exact));
            for root in [a, b] {
                let d = nearest(&found, finger, root.rem_euclid(lc)).map_or(lc, |(_, d)| d);
                assert!(
                    d < 1e-8 * lc,
                    "{model:?}: root {root} of finger {finger} missed (nearest {d:e})"
                );
            }
            let fem = GraspAtlas::compute(&c, &material(), 1.0, model, &params(n, EngineKind::Fem))
                .unwrap();
            eprintln!(
                "{model:?}: pair at finger {finger}, s_p {a:.6} / {b:.6}; FEM finds {} of 2",
                [a, b]
                    .iter()
                    .filter(|&&r| nearest(&fem, finger, r.rem_euclid(lc))
                        .is_some_and(|(_, d)| d < 2e-4 * lc))
                    .count()
            );
            break;
        }
    }
    assert!(tried > 0, "no fold gave a pair inside one cell");
}
