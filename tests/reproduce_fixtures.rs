//! The fixtures of Section VI (`fixtures/*.json`) have the paper's perimeters.
//!
//! Table I gives perimeters of 24.2 mm, 35.6 mm and 117.5 mm; every object of Section VI is
//! longer than 20 mm with a 0.1 mm × 0.1 mm cross-section, E = 1e6 Pa and μ = 1. The files are
//! read here with plain `serde_json` and `grasp_geom` so that this check does not depend on the
//! facade's parser; `reproduce_quick.rs` reads them through the facade.

use std::path::PathBuf;

use grasp_geom::{Contour, CubicBSpline, Vec2};

/// Paper's rounding of the perimeters (one decimal in mm) is the tolerance.
const PERIMETER_TOLERANCE_MM: f64 = 0.05;

fn fixture(name: &str) -> serde_json::Value {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(name);
    let text = std::fs::read_to_string(&path).expect("fixture readable");
    serde_json::from_str(&text).expect("fixture is JSON")
}

fn contour_of(doc: &serde_json::Value) -> Contour {
    assert_eq!(doc["curve"]["type"], "bspline");
    let pts: Vec<Vec2> = doc["curve"]["control_points"]
        .as_array()
        .expect("control points")
        .iter()
        .map(|p| Vec2::new(p[0].as_f64().expect("x"), p[1].as_f64().expect("y")))
        .collect();
    Contour::new(CubicBSpline::new(pts).expect("valid spline")).expect("simple closed curve")
}

fn check_common(doc: &serde_json::Value) {
    assert_eq!(doc["units"], "mm");
    assert_eq!(doc["material"]["youngs_modulus"].as_f64(), Some(1e6));
    assert_eq!(doc["material"]["width"].as_f64(), Some(0.1));
    assert_eq!(doc["material"]["height"].as_f64(), Some(0.1));
    assert_eq!(doc["friction"].as_f64(), Some(1.0));
}

/// Number of sign changes of the curvature on a fine sample.
fn inflections(c: &Contour) -> usize {
    let n = 4000;
    let k: Vec<f64> = (0..n)
        .map(|i| c.at(c.perimeter() * i as f64 / n as f64).curvature)
        .collect();
    (0..n).filter(|&i| k[i] * k[(i + 1) % n] < 0.0).count()
}

#[test]
fn table1_fixtures_have_the_papers_perimeters() {
    for (file, paper_mm) in [
        ("table1-a.json", 24.2),
        ("table1-b.json", 35.6),
        ("table1-c.json", 117.5),
    ] {
        let doc = fixture(file);
        check_common(&doc);
        let c = contour_of(&doc);
        let err = (c.perimeter() - paper_mm).abs();
        assert!(
            err <= PERIMETER_TOLERANCE_MM,
            "{file}: perimeter {} vs {paper_mm}",
            c.perimeter()
        );
        // Non-convex: the charts need concavities to be interesting.
        assert!(inflections(&c) >= 2, "{file} should be non-convex");
    }
}

#[test]
fn fig4_fixture_is_a_bean_longer_than_20_mm() {
    let doc = fixture("fig4.json");
    check_common(&doc);
    let c = contour_of(&doc);
    assert!(c.perimeter() > 20.0, "perimeter {}", c.perimeter());
    assert_eq!(inflections(&c), 2, "a bean has one concavity");
}

#[test]
fn fixture_files_are_what_their_recipes_generate() {
    // `cargo xtask design-fixtures` rewrites the files from `xtask::fixtures::specs()`; the
    // committed files must be exactly its output, so the shapes can be regenerated.
    for spec in xtask::fixtures::specs() {
        let doc = fixture(&format!("{}.json", spec.file));
        let points = spec.control_points_mm().expect("recipe is valid");
        let want = xtask::fixtures::shape_file_json(spec.name, &points);
        assert_eq!(doc, want, "{} differs from its recipe", spec.file);
    }
}
