//! The FEM fixed finger's stated (G2) error bound holds on the Section VI fixtures.
//!
//! `LinearEngine::g2_sine_error_bound` is what the synthesis uses to tell a degenerate region
//! from a root, so it has to be a bound, not an estimate: here the uniform-mesh sweep is
//! compared with the exact engine (an independent, mesh-free solution of the same rod) at
//! force-closure pairs on the mesh's nodes, from a coarse mesh to one where rounding, not
//! discretisation, limits the FEM. The fixtures are user cubic B-splines in mm with the paper's
//! 0.1 mm × 0.1 mm section, so their axial-to-bending stiffness ratio (12 L²/h², up to 1.7e7)
//! and condition numbers are those of real inputs.

use std::path::PathBuf;

use grasp_fem_linear::exact::ExactEngine;
use grasp_fem_linear::fem::{FemEngine, SweepSpace};
use grasp_fem_linear::{ContactModel, LinearEngine, Material};
use grasp_geom::Contour;

/// The paper's friction coefficient, μ = 1.
const MU: f64 = 1.0;

fn fixture(name: &str) -> Contour {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(format!("{name}.json"));
    grasp::Shape::load(&path).expect("fixture loads").contour
}

/// Node pairs (i_q, i_p) of an n-node grid where (G1) holds, spread over the loop by a fixed
/// pseudo-random walk (the same pairs on every run).
fn closure_pairs(c: &Contour, n: usize, count: usize) -> Vec<(usize, usize)> {
    let l = c.perimeter();
    let h = l / n as f64;
    let mut pairs = Vec::new();
    let mut x = 0.123_456_7_f64;
    let mut tries = 0;
    while pairs.len() < count && tries < 100_000 {
        tries += 1;
        x = (x * 9301.0 + 0.492_97).fract();
        let iq = ((x * n as f64) as usize).min(n - 1);
        x = (x * 9301.0 + 0.492_97).fract();
        let ip = ((x * n as f64) as usize).min(n - 1);
        if iq == ip {
            continue;
        }
        let (sq, sp) = (iq as f64 * h, ip as f64 * h);
        if grasp_geom::force_closure_at(c, sq, sp, 1.0).is_ok_and(|r| r.holds) {
            pairs.push((iq, ip));
        }
    }
    assert_eq!(pairs.len(), count, "too few force-closure pairs");
    pairs
}

#[test]
fn the_sweeps_g2_error_stays_within_its_stated_bound_on_the_fixtures() {
    let material = Material::new(1e6, 1e-4, 1e-4).expect("paper's material");
    let mut worst = Vec::new();
    for name in ["fig4", "table1-a", "table1-b", "table1-c"] {
        let c = fixture(name);
        let l = c.perimeter();
        for model in [ContactModel::Clamped, ContactModel::Point] {
            let exact = ExactEngine::new(c.clone(), material, model).expect("exact engine");
            for (n, space) in [100usize, 400, 800, 1600]
                .into_iter()
                .flat_map(|n| [(n, SweepSpace::Hermite), (n, SweepSpace::Spline)])
            {
                let fem = FemEngine::with_space(c.clone(), material, model, n, space)
                    .expect("fem engine");
                let bound = fem.g2_sine_error_bound();
                let h = l / n as f64;
                let mut err = 0.0f64;
                for (iq, ip) in closure_pairs(&c, n, 10) {
                    let sq = iq as f64 * h;
                    let finger = fem.fixed_finger(sq).unwrap();
                    // On p's node (the sweep's samples) and 0.37 of a cell past it (root
                    // refinement between samples).
                    for (k, sp) in [(Some(ip), ip as f64 * h), (None, (ip as f64 + 0.37) * h)] {
                        let fast = match k {
                            Some(k) => finger.grid_compliance(k, n, sp),
                            None => finger.compliance(sp),
                        };
                        let want = exact.compliance(sq, sp).unwrap().g2_sine();
                        err = err.max((fast.unwrap().g2_sine() - want).abs());
                    }
                }
                assert!(
                    err <= bound,
                    "{name} {model:?} {space:?} N = {n}: sweep sine error {err:.3e} above its \
                     bound {bound:.3e}"
                );
                worst.push((err / bound, name, model, space, n));
            }
        }
    }
    worst.sort_by(|a, b| b.0.total_cmp(&a.0));
    eprintln!("largest error / bound: {:?}", &worst[..4]);
    let hermite: Vec<_> = worst
        .iter()
        .filter(|w| w.3 == SweepSpace::Hermite)
        .take(3)
        .collect();
    eprintln!("largest in the default space: {hermite:?}");
}

/// Cyclic distance between two arc lengths on a loop of perimeter `l`.
fn cyclic(a: f64, b: f64, l: f64) -> f64 {
    let d = (a - b).rem_euclid(l);
    d.min(l - d)
}

/// The FEM atlas against the exact one at N fingers: the FEM declares no region (the exact
/// residual vanishes identically nowhere on these shapes), and every exact root whose position
/// the FEM's error bound determines (its shift, twice the bound over the residual's slope, is
/// below a quarter of the gap to the next root and four cells) has a FEM root within that
/// shift. Returns how many roots were checked.
fn fem_atlas_has_every_exact_root(
    c: &Contour,
    material: &Material,
    model: ContactModel,
    n: usize,
) -> usize {
    use grasp_synth::{AtlasParams, EngineKind, GraspAtlas};
    let l = c.perimeter();
    let h = l / n as f64;
    let exact = GraspAtlas::compute(c, material, MU, model, &AtlasParams::with_fingers(n))
        .expect("exact atlas");
    let fem_params = AtlasParams {
        engine: EngineKind::Fem,
        ..AtlasParams::with_fingers(n)
    };
    let fem = GraspAtlas::compute(c, material, MU, model, &fem_params).expect("fem atlas");
    assert!(exact.regions.is_empty(), "{model:?} N = {n}: exact regions");
    assert!(
        fem.regions.is_empty(),
        "{model:?} N = {n}: {} false FEM regions, first {:?}",
        fem.regions.len(),
        fem.regions[0].rows.first()
    );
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
        if 4.0 * shift >= gap || shift > 4.0 * h {
            continue;
        }
        let d = fem
            .grasps
            .iter()
            .filter(|o| o.finger == g.finger)
            .map(|o| cyclic(o.s_p, g.s_p, l))
            .fold(l, f64::min);
        assert!(
            d <= shift,
            "{model:?} N = {n}: exact root s_q = {}, s_p = {} has no FEM root within {shift:.3e} \
             (nearest {d:.3e})",
            g.s_q,
            g.s_p
        );
        checked += 1;
    }
    checked
}

fn data_shape(name: &str) -> grasp::Shape {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("data")
        .join(format!("{name}.json"));
    grasp::Shape::load(&path).expect("test shape loads")
}

#[test]
fn the_fem_atlas_finds_every_exact_root_and_no_false_region() {
    let material = Material::new(1e6, 1e-4, 1e-4).expect("paper's material");
    let mut cases: Vec<(String, Contour, Material, usize)> = Vec::new();
    for name in ["fig4", "table1-a", "table1-b", "table1-c"] {
        cases.push((name.to_string(), fixture(name), material, 200));
    }
    for name in ["bean_mm", "blob_interp_mm", "drop_svg_mm"] {
        let s = data_shape(name);
        cases.push((name.to_string(), s.contour, s.material, 200));
    }
    // Larger N where the old test declared regions (the bean at 480, a fixture at 1000).
    cases.push((
        "bean_mm".into(),
        data_shape("bean_mm").contour,
        material,
        480,
    ));
    cases.push(("table1-c".into(), fixture("table1-c"), material, 1000));
    for (name, c, m, n) in &cases {
        for model in [ContactModel::Clamped, ContactModel::Point] {
            let checked = fem_atlas_has_every_exact_root(c, m, model, *n);
            eprintln!("{name} {model:?} N = {n}: {checked} roots checked");
            assert!(
                checked >= 10,
                "{name} {model:?} N = {n}: only {checked} checked"
            );
        }
    }
}

#[test]
fn the_fem_atlas_of_a_clamped_circle_is_still_a_region() {
    use grasp_synth::{AtlasParams, EngineKind, GraspAtlas};
    let s = data_shape("circle_mm");
    let params = AtlasParams {
        engine: EngineKind::Fem,
        ..AtlasParams::with_fingers(200)
    };
    let atlas = GraspAtlas::compute(
        &s.contour,
        &s.material,
        s.friction,
        ContactModel::Clamped,
        &params,
    )
    .expect("fem atlas");
    assert_eq!(atlas.regions.len(), 1, "{:?}", atlas.regions.len());
    assert!(atlas.grasps.is_empty(), "{} grasps", atlas.grasps.len());
    // Every finger has its row.
    assert_eq!(atlas.regions[0].rows.len(), 200);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 4, ..Default::default() })]

    /// The same on random non-convex loops (both models): no FEM region, every exact root the
    /// FEM's bound resolves is there.
    #[test]
    fn random_loops_have_no_false_fem_region(c in grasp_geom::strategies::random_blob()) {
        let material = Material::new(1e6, 1e-4, 1e-4).expect("paper's material");
        for model in [ContactModel::Clamped, ContactModel::Point] {
            fem_atlas_has_every_exact_root(&c, &material, model, 200);
        }
    }
}

/// A mesh past its accurate range is stated in the atlas: with a section so thin that the
/// membrane term of the rounding estimate dominates, N = 200 is too fine and says so; the
/// paper's section at the same N is not.
#[test]
fn a_fem_atlas_past_its_accurate_range_says_so() {
    use grasp_fem_linear::fem::FemEngine;
    use grasp_synth::{AtlasParams, AtlasWarning, EngineKind, GraspAtlas};
    let c = fixture("fig4");
    let params = AtlasParams {
        engine: EngineKind::Fem,
        ..AtlasParams::with_fingers(200)
    };
    let paper = Material::new(1e6, 1e-4, 1e-4).expect("paper's material");
    let atlas = GraspAtlas::compute(&c, &paper, MU, ContactModel::Point, &params).expect("atlas");
    assert!(atlas.warnings.is_empty(), "{:?}", atlas.warnings);
    let thin = Material::new(1e6, 1e-4, 1e-7).expect("thin section");
    let atlas = GraspAtlas::compute(&c, &thin, MU, ContactModel::Point, &params).expect("atlas");
    let fem = FemEngine::new(c.clone(), thin, ContactModel::Point, 200).expect("engine");
    let accurate = fem.accurate_elements();
    assert!(accurate < 200, "{accurate}");
    // The crossing: rounding at most discretisation there, above it one element further.
    assert!(fem.rounding_bound(accurate) <= fem.discretisation_bound(accurate));
    assert!(fem.rounding_bound(accurate + 1) > fem.discretisation_bound(accurate + 1));
    match atlas.warnings.as_slice() {
        [
            AtlasWarning::FemRoundingDominates {
                elements: 200,
                accurate_elements,
                rounding,
                discretisation,
            },
        ] => {
            assert_eq!(*accurate_elements, accurate);
            assert!(rounding > discretisation);
        }
        other => panic!("{other:?}"),
    }
}
