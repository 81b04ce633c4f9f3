//! Your own shape → every grasp → a picture.
//!
//! A loop given by a handful of points (here a bean traced by hand, in millimetres) is read as
//! a shape file, its grasp atlas is computed with the exact linear engine, and the atlas is
//! drawn as the `grasp synth` command draws it. Run with
//! `cargo run --release --example atlas_of_my_shape [OUT.svg]`.

use std::path::Path;

use grasp::commands::synth::{SynthRequest, atlas, atlas_scene};
use grasp::fem_linear::{ContactModel, EngineKind};
use grasp::{Shape, ShapeFile};

/// A non-convex bean through eight points, 0.1 mm × 0.1 mm rubber, μ = 0.8.
const BEAN: &str = r#"{
  "name": "bean", "units": "mm",
  "curve": {"type": "interpolating", "points": [
    [10, 0], [7, 6], [0, 5], [-7, 7], [-10, 0], [-7, -7], [0, -4], [7, -6]]},
  "material": {"youngs_modulus": 1e6, "width": 0.1, "height": 0.1},
  "friction": 0.8
}"#;

/// Computes the atlas and returns (grasps, segment pairs, SVG text).
fn run() -> Result<(usize, usize, String), grasp::Error> {
    let path = Path::new("bean.json");
    let shape = Shape::from_file(ShapeFile::from_json(BEAN, path)?, path)?;
    let request = SynthRequest {
        fingers: 400,
        elements: None,
        contact: ContactModel::Clamped,
        engine: EngineKind::Exact,
    };
    let (_, report) = atlas(&shape, &request)?;
    let svg = grasp::plot::atlas_figure(&atlas_scene(&shape, &report)).to_svg();
    Ok((report.grasps.len(), report.segments.len(), svg))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (grasps, segments, svg) = run()?;
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "bean-atlas.svg".into());
    std::fs::write(&out, svg)?;
    println!("{grasps} grasps on {segments} graspable segment pairs; picture in {out}");
    Ok(())
}

#[test]
fn the_bean_has_grasps_on_traced_segments() {
    let (grasps, segments, svg) = run().unwrap();
    assert!(grasps > 100, "{grasps} grasps");
    assert!(segments > 0 && segments < grasps);
    assert!(svg.starts_with("<svg") || svg.starts_with("<?xml"));
}
