//! Symmetries and convergence of the atlas: mirror images, rigid motions, finer grids, and the
//! FEM against the exact engine.

mod common;

use common::*;
use grasp_fem_linear::ContactModel;
use grasp_geom::strategies::{random_blob, rigid_motion};
use grasp_synth::{EngineKind, GraspAtlas};
use proptest::prelude::*;

/// Every robust grasp of `a` has a grasp of `b` at finger `map_finger(i)` within `tol` of
/// `map_s(s_p)`.
fn assert_mapped(
    a: &GraspAtlas,
    b: &GraspAtlas,
    map_finger: impl Fn(usize) -> usize,
    map_s: impl Fn(f64) -> f64,
    tol: f64,
) -> Result<usize, String> {
    let mut n = 0;
    for g in robust(a, 1e-6) {
        match nearest(b, map_finger(g.finger), map_s(g.s_p)) {
            Some((_, d)) if d <= tol => n += 1,
            other => return Err(format!("{g:?} has no image: nearest {other:?}")),
        }
    }
    Ok(n)
}

#[test]
fn a_mirror_symmetric_shape_has_a_mirror_symmetric_chart() {
    let c = symmetric_peanut();
    let l = c.perimeter();
    let n = 160;
    // The mirror in the x axis maps s to L − s and placement i to N − i.
    for (engine, model) in [
        (EngineKind::Exact, ContactModel::Clamped),
        (EngineKind::Exact, ContactModel::Point),
        (EngineKind::Fem, ContactModel::Clamped),
        (EngineKind::Fem, ContactModel::Point),
    ] {
        let a = atlas(&c, model, &params(n, engine));
        let count = assert_mapped(&a, &a, |i| (n - i) % n, |s| l - s, 1e-8 * l).unwrap();
        assert!(count > 20, "{engine:?} {model:?}: {count}");
        // Mirror images of grasps are grasps of the mirrored positions too.
        for g in robust(&a, 1e-6) {
            let (img, _) = nearest(&a, (n - g.finger) % n, l - g.s_p).unwrap();
            assert!((img.p.x - g.p.x).abs() < 1e-8 * l && (img.p.y + g.p.y).abs() < 1e-8 * l);
        }
    }
}

#[test]
fn a_finer_grid_keeps_every_segment_pair() {
    let c = peanut();
    let l = c.perimeter();
    for model in [ContactModel::Clamped, ContactModel::Point] {
        let coarse = atlas(&c, model, &params(100, EngineKind::Exact));
        let fine = atlas(&c, model, &params(200, EngineKind::Exact));
        // Which fine segment holds each fine grasp.
        let mut owner = vec![usize::MAX; fine.grasps.len()];
        for (k, seg) in fine.segments.iter().enumerate() {
            for &g in &seg.grasps {
                owner[g] = k;
            }
        }
        let mut kept = 0;
        for seg in coarse.segments.iter().filter(|s| s.grasps.len() >= 3) {
            let mut owners = Vec::new();
            for &k in &seg.grasps {
                let g = &coarse.grasps[k];
                let (img, d) = nearest(&fine, 2 * g.finger, g.s_p).expect("a fine grasp");
                // Same q, same function: the same root to the tolerance.
                assert!(d <= 2e-9 * l, "{model:?}: {g:?} moved by {d}");
                let idx = fine
                    .grasps
                    .iter()
                    .position(|x| std::ptr::eq(x, img))
                    .unwrap();
                owners.push(owner[idx]);
            }
            owners.dedup();
            assert_eq!(
                owners.len(),
                1,
                "{model:?}: coarse segment split in the fine atlas"
            );
            kept += 1;
        }
        assert!(kept >= 2, "{model:?}: {kept}");
    }
}

/// A root of the exact residual moves by at most (FEM residual error) / |slope| in the FEM
/// atlas, and cannot vanish if no other exact root is nearer than that (nor a (G1) arc end).
///
/// Checks every robust, isolated exact root of `c` for a FEM root at the same finger within
/// the shift its error bound allows (or a FEM region there) and returns how many it checked.
fn fem_roots_match_exact(c: &grasp_geom::Contour, model: ContactModel, n: usize) -> usize {
    let l = c.perimeter();
    let h = l / n as f64;
    let exact = atlas(c, model, &params(n, EngineKind::Exact));
    let fem = atlas(c, model, &params(n, EngineKind::Fem));
    let bound = fem.zero_threshold / fem.params.region_factor;
    let mut checked = 0;
    for g in exact
        .grasps
        .iter()
        .filter(|g| g.margin_p.min(g.margin_q) > 1e-2)
    {
        let shift = 2.0 * bound / g.residual_slope.abs() * l + 1e-8 * l;
        let gap = exact
            .grasps
            .iter()
            .filter(|o| o.finger == g.finger && !std::ptr::eq(*o, g))
            .map(|o| cyclic(o.s_p, g.s_p, l))
            .fold(l, f64::min);
        if 2.0 * shift >= gap || shift > 4.0 * h {
            continue;
        }
        let in_region = fem
            .regions
            .iter()
            .flat_map(|r| &r.rows)
            .any(|r| r.finger == g.finger && r.p_arc.contains(g.s_p, l));
        let d = nearest(&fem, g.finger, g.s_p).map_or(l, |(_, d)| d);
        assert!(
            d <= shift || in_region,
            "{model:?}: {g:?}: FEM root {d} away, bound {shift}"
        );
        checked += 1;
    }
    checked
}

#[test]
fn fem_and_exact_atlases_agree_to_the_fem_error_bound() {
    // Both models are fourth order in the default FEM space, so most roots are checked.
    for (model, min_checked) in [(ContactModel::Point, 100), (ContactModel::Clamped, 200)] {
        let checked = fem_roots_match_exact(&peanut(), model, 200);
        eprintln!("{model:?}: {checked} roots checked");
        assert!(
            checked >= min_checked,
            "{model:?}: only {checked} roots checked"
        );
    }
}

/// The same on random non-convex loops, both models (the FEM's default space). Its bound
/// grows with L max|κ| / N, so on the roughest loops at this N every root may be too close to
/// another for the check; the cases are therefore run by hand and the roots checked over all
/// of them are counted, so that the property cannot pass on nothing.
#[test]
fn fem_and_exact_atlases_agree_on_random_loops() {
    use proptest::test_runner::{Config, TestRunner};
    let mut runner = TestRunner::new(Config {
        cases: 6,
        ..Config::default()
    });
    let checked = std::cell::Cell::new(0usize);
    runner
        .run(&random_blob(), |c| {
            for model in [ContactModel::Clamped, ContactModel::Point] {
                checked.set(checked.get() + fem_roots_match_exact(&c, model, 96));
            }
            Ok(())
        })
        .unwrap();
    eprintln!("{} roots checked on random loops", checked.get());
    assert!(checked.get() >= 12, "only {} roots checked", checked.get());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    /// A rigid motion changes no arc length, so the atlas is the same (positions moved).
    #[test]
    fn rigid_motions_leave_the_atlas_unchanged(c in random_blob(), m in rigid_motion()) {
        let moved = c.transformed(&m).unwrap();
        let l = c.perimeter();
        let n = 96;
        for model in [ContactModel::Clamped, ContactModel::Point] {
            let a = atlas(&c, model, &params(n, EngineKind::Exact));
            let b = atlas(&moved, model, &params(n, EngineKind::Exact));
            let there = assert_mapped(&a, &b, |i| i, |s| s, 1e-8 * l).map_err(TestCaseError::fail)?;
            let back = assert_mapped(&b, &a, |i| i, |s| s, 1e-8 * l).map_err(TestCaseError::fail)?;
            // Two empty atlases would map onto each other trivially.
            prop_assert!(there > 0 && back > 0, "{:?}: {} and {} robust grasps", model, there, back);
            for g in robust(&a, 1e-6) {
                let (h, _) = nearest(&b, g.finger, g.s_p).unwrap();
                prop_assert!((h.q - m.apply_point(&g.q)).norm() <= 1e-10 * l);
                prop_assert!((h.p - m.apply_point(&g.p)).norm() <= 1e-7 * l);
                let d = m.apply_vector(&g.displacement);
                prop_assert!((h.displacement - d).norm() <= 1e-6 * d.norm());
            }
        }
    }
}

/// Sampling p twice per grid cell finds every robust root of the default sampling again.
#[test]
fn finer_sampling_of_p_keeps_every_root() {
    let c = peanut();
    let l = c.perimeter();
    for model in [ContactModel::Clamped, ContactModel::Point] {
        let base = atlas(&c, model, &params(100, EngineKind::Exact));
        let fine_p = grasp_synth::AtlasParams {
            samples_per_cell: 2,
            ..params(100, EngineKind::Exact)
        };
        let fine = atlas(&c, model, &fine_p);
        let n = assert_mapped(&base, &fine, |i| i, |s| s, 2e-9 * l).unwrap();
        assert!(n > 20, "{model:?}: {n}");
        assert!(fine.grasps.len() >= base.grasps.len());
    }
}

/// Segment pairs are the connected zero curves: every grasp lies on exactly one, consecutive
/// points of a curve are one still finger apart or on the same finger (a fold), and `folds`
/// counts those turns.
#[test]
fn segments_partition_the_grasps_into_curves() {
    let c = peanut();
    let l = c.perimeter();
    for model in [ContactModel::Clamped, ContactModel::Point] {
        for n in [100, 250] {
            let a = atlas(&c, model, &params(n, EngineKind::Exact));
            let mut owner = vec![0usize; a.grasps.len()];
            for seg in &a.segments {
                assert_eq!(seg.grasps.len(), seg.omega.len());
                for &g in &seg.grasps {
                    owner[g] += 1;
                }
                let turns = seg
                    .grasps
                    .windows(2)
                    .filter(|w| {
                        let (f0, f1) = (a.grasps[w[0]].finger, a.grasps[w[1]].finger);
                        let step = (f1 + n - f0) % n;
                        assert!(step <= 1 || step == n - 1, "{model:?} {n}: {seg:?}");
                        step == 0
                    })
                    .count();
                // A closed curve may also turn on its closing link.
                assert!(
                    turns == seg.folds || (seg.closed && turns + 1 == seg.folds),
                    "{model:?} {n}: {turns} turns, {seg:?}"
                );
                // On the arcs, to rounding of their end points.
                let on = |arc: &grasp_synth::ArcInterval, s: f64| {
                    arc.contains(s, l)
                        || cyclic(s, arc.start, l).min(cyclic(s, arc.start + arc.length, l))
                            <= 1e-12 * l
                };
                for (w, &g) in seg.omega.iter().zip(&seg.grasps) {
                    assert!(on(&seg.q_arc, w.s_q) && on(&seg.p_arc, w.s_p), "{seg:?}");
                    assert_eq!((w.s_q, w.s_p), (a.grasps[g].s_q, a.grasps[g].s_p));
                }
            }
            assert!(owner.iter().all(|&k| k == 1), "{model:?} {n}");
        }
    }
}
