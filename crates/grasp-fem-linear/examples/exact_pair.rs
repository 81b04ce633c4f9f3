//! The exact engine used directly, with only `grasp-geom` and `grasp-fem-linear`.
//!
//! A ring of radius R squeezed across a diameter: the classical thin-ring result (the loaded
//! diameter shortens by (π/4 − 2/π) P R³/EI, plus π P R/(4 EA) from stretching) against the
//! engine, then the (G2) residual along a half turn of p, whose only roots on a ring in the
//! `Point` model are the antipode. Run with `cargo run -p grasp-fem-linear --example exact_pair`.

use std::f64::consts::PI;

use grasp_fem_linear::exact::ExactEngine;
use grasp_fem_linear::{ContactModel, FemError, LinearEngine, Material};
use grasp_geom::{Circle, Contour, GeomError, Vec2};

/// Any error of the two layers.
#[derive(Debug)]
enum Error {
    Geom(GeomError),
    Fem(FemError),
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Geom(e) => write!(f, "shape: {e}"),
            Self::Fem(e) => write!(f, "mechanics: {e}"),
        }
    }
}

impl std::error::Error for Error {}

impl From<GeomError> for Error {
    fn from(e: GeomError) -> Self {
        Self::Geom(e)
    }
}

impl From<FemError> for Error {
    fn from(e: FemError) -> Self {
        Self::Fem(e)
    }
}

/// Relative error of the engine's ring squeeze against the closed form, and the s_p (over L) of
/// every sign change of the (G2) sine for q at s = 0 in the `Point` model.
fn run() -> Result<(f64, Vec<f64>), Error> {
    let r = 0.004;
    let ring = Contour::new(Circle::new(Vec2::zeros(), r)?)?;
    let material = Material::new(1e6, 1e-4, 1e-4)?;
    let (ei, ea) = (material.bending_stiffness(), material.axial_stiffness());

    let clamped = ExactEngine::new(ring.clone(), material, ContactModel::Clamped)?;
    let c = clamped.compliance(0.0, PI * r)?;
    let u = c.direction();
    let closed_form = (PI / 4.0 - 2.0 / PI) * r.powi(3) / ei + PI / 4.0 * r / ea;
    let error = ((c.matrix * u).dot(&u) / closed_form - 1.0).abs();

    let point = ExactEngine::new(ring, material, ContactModel::Point)?;
    let l = 2.0 * PI * r;
    let n = 360;
    let sines: Vec<f64> = (1..n)
        .map(|k| Ok(point.compliance(0.0, l * k as f64 / n as f64)?.g2_sine()))
        .collect::<Result<_, Error>>()?;
    let roots = sines
        .windows(2)
        .enumerate()
        .filter(|(_, w)| w[0] == 0.0 || w[0].signum() != w[1].signum())
        .map(|(k, _)| (k + 1) as f64 / n as f64)
        .collect();
    Ok((error, roots))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (error, roots) = run()?;
    println!("ring squeeze: relative error {error:.1e} against the thin-ring closed form");
    println!("(G2) sign changes for q at s = 0, Point model, at s_p / L = {roots:?}");
    Ok(())
}

#[test]
fn the_ring_matches_its_closed_form_and_has_one_grasp() {
    let (error, roots) = run().unwrap();
    assert!(error < 1e-12, "{error}");
    assert_eq!(roots.len(), 1, "{roots:?}");
    assert!((roots[0] - 0.5).abs() <= 1.0 / 360.0, "{roots:?}");
}
