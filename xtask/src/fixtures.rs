//! The shapes of Section VI, designed here and written to `fixtures/` as shape files.
//!
//! The paper prints no coordinates, only pictures and perimeters, so each fixture is a closed
//! uniform cubic B-spline whose control points lie on a smooth polar curve
//! r(θ) = 1 + Σ a_k cos(kθ + φ_k), scaled uniformly so that its perimeter is the paper's.
//! `cargo xtask design-fixtures` regenerates the files; `tests/reproduce_fixtures.rs` checks
//! them.

use std::f64::consts::{FRAC_PI_2, TAU};
use std::path::Path;

use grasp_geom::{Contour, CubicBSpline, GeomError, Vec2};

/// The recipe of one fixture.
#[derive(Debug, Clone)]
pub struct FixtureSpec {
    /// File stem under `fixtures/`.
    pub file: &'static str,
    /// The `name` key of the shape file.
    pub name: &'static str,
    /// Target perimeter in millimetres.
    pub perimeter_mm: f64,
    /// Number of control points.
    control_points: usize,
    /// Anisotropic stretch applied before scaling (x, y).
    stretch: (f64, f64),
    /// Polar harmonics (amplitude, frequency, phase).
    harmonics: &'static [(f64, f64, f64)],
}

/// Every fixture of the reproduction, in the order the report uses them.
pub fn specs() -> Vec<FixtureSpec> {
    vec![
        FixtureSpec {
            file: "fig4",
            name: "fig4-bean",
            perimeter_mm: 30.0,
            control_points: 16,
            stretch: (1.25, 1.0),
            harmonics: &[(0.30, 2.0, 0.0), (0.22, 1.0, FRAC_PI_2), (-0.06, 3.0, 0.5)],
        },
        FixtureSpec {
            file: "table1-a",
            name: "table1-a-kidney",
            perimeter_mm: 24.2,
            control_points: 12,
            stretch: (1.1, 1.0),
            harmonics: &[(0.26, 2.0, 0.2), (0.26, 1.0, -FRAC_PI_2), (0.07, 3.0, 0.9)],
        },
        FixtureSpec {
            file: "table1-b",
            name: "table1-b-trefoil",
            perimeter_mm: 35.6,
            control_points: 15,
            stretch: (1.0, 1.0),
            harmonics: &[(0.40, 3.0, 0.2), (0.08, 2.0, 1.1), (0.04, 1.0, 0.4)],
        },
        FixtureSpec {
            file: "table1-c",
            name: "table1-c-peanut",
            perimeter_mm: 117.5,
            control_points: 22,
            stretch: (1.0, 1.0),
            harmonics: &[
                (0.55, 2.0, 0.0),
                (0.12, 1.0, 1.2),
                (0.10, 3.0, 0.9),
                (0.07, 4.0, 0.3),
                (0.04, 5.0, 0.6),
            ],
        },
    ]
}

impl FixtureSpec {
    /// Control points of the unscaled design.
    fn raw_points(&self) -> Vec<Vec2> {
        (0..self.control_points)
            .map(|i| {
                let theta = TAU * i as f64 / self.control_points as f64;
                let r = 1.0
                    + self
                        .harmonics
                        .iter()
                        .map(|&(a, k, phase)| a * (k * theta + phase).cos())
                        .sum::<f64>();
                Vec2::new(
                    self.stretch.0 * r * theta.cos(),
                    self.stretch.1 * r * theta.sin(),
                )
            })
            .collect()
    }

    /// Control points in millimetres, scaled to the target perimeter and rounded to 0.1 µm.
    ///
    /// # Errors
    /// Any [`GeomError`] of the design curve (it would mean the recipe is broken).
    pub fn control_points_mm(&self) -> Result<Vec<Vec2>, GeomError> {
        let raw = self.raw_points();
        let length = Contour::new(CubicBSpline::new(raw.clone())?)?.perimeter();
        let scale = self.perimeter_mm / length;
        Ok(raw
            .iter()
            .map(|p| Vec2::new(round4(p.x * scale), round4(p.y * scale)))
            .collect())
    }
}

fn round4(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

/// Geometry summary of a designed fixture, printed by `design-fixtures`.
#[derive(Debug, Clone)]
pub struct FixtureSummary {
    /// File stem.
    pub file: &'static str,
    /// Perimeter of the written curve, mm.
    pub perimeter_mm: f64,
    /// Minimum and maximum curvature, 1/mm.
    pub curvature_range: (f64, f64),
    /// Number of curvature sign changes (inflection points) on a fine sample.
    pub inflections: usize,
}

/// Curvature extremes and sign changes of a contour on `samples` evenly spaced points.
pub fn curvature_summary(contour: &Contour, samples: usize) -> ((f64, f64), usize) {
    let l = contour.perimeter();
    let k: Vec<f64> = (0..samples)
        .map(|i| contour.at(l * i as f64 / samples as f64).curvature)
        .collect();
    let lo = k.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = k.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let changes = (0..samples)
        .filter(|&i| k[i] * k[(i + 1) % samples] < 0.0)
        .count();
    ((lo, hi), changes)
}

/// Shape-file JSON of one fixture (the format of issue 7).
pub fn shape_file_json(name: &str, control_points: &[Vec2]) -> serde_json::Value {
    let pts: Vec<[f64; 2]> = control_points.iter().map(|p| [p.x, p.y]).collect();
    serde_json::json!({
        "name": name,
        "units": "mm",
        "curve": { "type": "bspline", "control_points": pts },
        "material": { "youngs_modulus": 1e6, "width": 0.1, "height": 0.1 },
        "friction": 1.0
    })
}

/// Writes every fixture into `dir` and returns their summaries.
///
/// # Errors
/// A geometry error of a recipe, or an I/O error writing the files.
pub fn write_fixtures(dir: &Path) -> Result<Vec<FixtureSummary>, crate::XtaskError> {
    std::fs::create_dir_all(dir).map_err(|e| crate::XtaskError::io(dir, e))?;
    let mut out = Vec::new();
    for spec in specs() {
        let pts = spec.control_points_mm()?;
        let contour = Contour::new(CubicBSpline::new(pts.clone())?)?;
        let (curvature_range, inflections) = curvature_summary(&contour, 4000);
        let text = serde_json::to_string_pretty(&shape_file_json(spec.name, &pts))
            .map_err(crate::XtaskError::Json)?;
        let path = dir.join(format!("{}.json", spec.file));
        std::fs::write(&path, text + "\n").map_err(|e| crate::XtaskError::io(&path, e))?;
        out.push(FixtureSummary {
            file: spec.file,
            perimeter_mm: contour.perimeter(),
            curvature_range,
            inflections,
        });
    }
    Ok(out)
}
