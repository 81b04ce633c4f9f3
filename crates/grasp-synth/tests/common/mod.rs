//! Shapes, materials and matching helpers shared by the property tests.
#![allow(dead_code)]

use std::f64::consts::TAU;

use grasp_fem_linear::{ContactModel, Material};
use grasp_geom::{Circle, Contour, CubicBSpline, Ellipse, Vec2};
use grasp_synth::{AtlasParams, EngineKind, Grasp, GraspAtlas};

/// The paper's material: E = 1 MPa, w = h = 0.1 mm.
pub fn material() -> Material {
    Material::new(1e6, 1e-4, 1e-4).unwrap()
}

pub fn circle(r: f64) -> Contour {
    Contour::new(Circle::new(Vec2::new(0.003, -0.001), r).unwrap()).unwrap()
}

pub fn ellipse(a: f64, b: f64) -> Contour {
    Contour::new(Ellipse::new(Vec2::zeros(), a, b).unwrap()).unwrap()
}

/// Points of the polar curve r(θ) = r0 (1 + a cos 2θ + c cos 3θ + d sin 3θ) at θ_k = 2πk/m.
/// With a = 0.3 it has a waist (non-convex); with d = 0 it is mirror-symmetric about the x axis
/// and so is its interpolating spline (point 0 lies on the axis, point m − k mirrors point k).
pub fn peanut_points(m: usize, r0: f64, a: f64, c: f64, d: f64) -> Vec<Vec2> {
    (0..m)
        .map(|k| {
            let th = TAU * k as f64 / m as f64;
            let r = r0 * (1.0 + a * (2.0 * th).cos() + c * (3.0 * th).cos() + d * (3.0 * th).sin());
            Vec2::new(r * th.cos(), r * th.sin())
        })
        .collect()
}

/// A mirror-symmetric non-convex loop (about the x axis; s = 0 on the axis).
pub fn symmetric_peanut() -> Contour {
    let pts = peanut_points(48, 0.01, 0.3, 0.08, 0.0);
    Contour::new(CubicBSpline::interpolating(&pts).unwrap()).unwrap()
}

/// An asymmetric non-convex loop.
pub fn peanut() -> Contour {
    let pts = peanut_points(48, 0.01, 0.3, 0.08, 0.05);
    Contour::new(CubicBSpline::interpolating(&pts).unwrap()).unwrap()
}

pub fn params(n: usize, engine: EngineKind) -> AtlasParams {
    AtlasParams {
        fingers: n,
        engine,
        ..AtlasParams::default()
    }
}

/// The paper's friction coefficient, μ = 1.
pub const MU: f64 = 1.0;

/// The atlas with the paper's μ.
pub fn atlas(c: &Contour, model: ContactModel, p: &AtlasParams) -> GraspAtlas {
    atlas_mu(c, MU, model, p)
}

/// The atlas with friction coefficient `mu`.
pub fn atlas_mu(c: &Contour, mu: f64, model: ContactModel, p: &AtlasParams) -> GraspAtlas {
    GraspAtlas::compute(c, &material(), mu, model, p).unwrap()
}

/// Cyclic distance between two arc lengths.
pub fn cyclic(a: f64, b: f64, l: f64) -> f64 {
    let d = (a - b).rem_euclid(l);
    d.min(l - d)
}

/// The grasp of `atlas` at still finger `finger` whose s_p is nearest `s_p`, with its distance.
pub fn nearest(atlas: &GraspAtlas, finger: usize, s_p: f64) -> Option<(&Grasp, f64)> {
    let l = atlas.perimeter;
    atlas
        .grasps
        .iter()
        .filter(|g| g.finger == finger)
        .map(|g| (g, cyclic(g.s_p, s_p, l)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// Grasps that cannot appear or vanish through rounding or grid alignment: both (G1) margins
/// above `margin` (radians), a residual slope well away from zero, and no other root at the
/// same finger within two grid cells (two roots inside one cell need not show a sign change at
/// the grid resolution, so such pairs are resolved or missed by chance).
pub fn robust(atlas: &GraspAtlas, margin: f64) -> impl Iterator<Item = &Grasp> {
    let l = atlas.perimeter;
    let h = l / atlas.params.fingers as f64;
    atlas.grasps.iter().filter(move |g| {
        let isolated = atlas
            .grasps
            .iter()
            .filter(|o| o.finger == g.finger && !std::ptr::eq(*o, *g))
            .all(|o| cyclic(o.s_p, g.s_p, l) > 2.0 * h);
        isolated && g.margin_p.min(g.margin_q) > margin && g.residual_slope.abs() > 1e-3
    })
}
