//! Bounded proptest strategies for closed curves (enabled by the `proptest` feature).
//!
//! Shapes are 10–40 mm across, in metres, like the paper's objects. Every strategy yields only
//! curves that [`Contour::new`] accepts (the parameters are chosen so that this holds by
//! construction; a filter is the safety net), so tests that use them never see an error from
//! construction.

use std::f64::consts::{PI, TAU};

use proptest::prelude::*;

use crate::{Contour, CubicBSpline, Ellipse, RigidMotion, Vec2};

/// A rigid motion: any rotation, translation up to 50 mm in each coordinate.
pub fn rigid_motion() -> impl Strategy<Value = RigidMotion> {
    (-PI..PI, -0.05..0.05f64, -0.05..0.05f64).prop_map(|(angle, x, y)| RigidMotion {
        angle,
        translation: Vec2::new(x, y),
    })
}

/// An exact ellipse: semi-major axis 5–20 mm, aspect ratio 0.4–1, any orientation and a
/// centre within 20 mm of the origin.
pub fn ellipse() -> impl Strategy<Value = Contour> {
    (
        0.005..0.02f64,
        0.4..1.0f64,
        -PI..PI,
        -0.02..0.02f64,
        -0.02..0.02f64,
    )
        .prop_filter_map("valid ellipse", |(a, ratio, angle, x, y)| {
            Contour::new(Ellipse::rotated(Vec2::new(x, y), a, ratio * a, angle).ok()?).ok()
        })
}

/// A perturbed ellipse as a B-spline: the interpolating B-spline through 12–32
/// points of an ellipse (semi-axes 6–20 mm, aspect 0.5–1) whose radii are perturbed by up to
/// ±3 %, at slightly jittered angles, then moved rigidly.
pub fn perturbed_ellipse_spline() -> impl Strategy<Value = CubicBSpline> {
    (12usize..=32)
        .prop_flat_map(|m| {
            (
                0.006..0.02f64,
                0.5..1.0f64,
                proptest::collection::vec((-0.03..0.03f64, -0.2..0.2f64), m),
                rigid_motion(),
            )
        })
        .prop_filter_map("valid perturbed ellipse", |(a, ratio, noise, motion)| {
            let m = noise.len();
            let pts: Vec<Vec2> = noise
                .iter()
                .enumerate()
                .map(|(i, &(dr, jitter))| {
                    let th = TAU * (i as f64 + jitter) / m as f64;
                    let p = Vec2::new(a * th.cos(), ratio * a * th.sin()) * (1.0 + dr);
                    motion.apply_point(&p)
                })
                .collect();
            let spline = CubicBSpline::interpolating(&pts).ok()?;
            Contour::new(spline.clone()).ok().map(|_| spline)
        })
}

/// [`perturbed_ellipse_spline`] as a validated contour.
pub fn perturbed_ellipse() -> impl Strategy<Value = Contour> {
    perturbed_ellipse_spline().prop_filter_map("valid contour", |s| Contour::new(s).ok())
}

/// A smooth non-convex star-shaped loop, as the interpolating B-spline through 48–72 samples
/// of r(θ) = r₀ (1 + a cos(kθ + φ) + b cos(2θ + ψ)), with r₀ 6–18 mm, k ∈ {3, 4, 5},
/// a ∈ [2/(1 + k²), 0.3] and b ≤ 0.04, centred within 20 mm of the origin.
///
/// Why it is simple and non-convex: r > 0.66 r₀ > 0, so the polar curve is star-shaped about
/// its centre; and at a minimum of the k-mode, r² + 2r'² − r r'' (the sign of the curvature of
/// a polar curve) is at most r₀² (1 − a(1 + k²) + 0.2) r/r₀ + 0.02 r₀² < 0, so the loop has
/// inflections. The sample density (≥ 9 samples per lobe) keeps the spline close to the polar
/// curve; a filter on [`Contour::new`] guards the rest.
pub fn random_blob_spline() -> impl Strategy<Value = CubicBSpline> {
    (3usize..=5)
        .prop_flat_map(|k| {
            let a_min = 2.0 / (1.0 + (k * k) as f64);
            (
                Just(k),
                a_min..0.3f64,
                0.0..TAU,
                0.0..0.04f64,
                0.0..TAU,
                0.006..0.018f64,
                48usize..=72,
                (-0.02..0.02f64, -0.02..0.02f64),
            )
        })
        .prop_filter_map("valid blob", |(k, a, phi, b, psi, r0, m, (cx, cy))| {
            let pts: Vec<Vec2> = (0..m)
                .map(|i| {
                    let th = TAU * i as f64 / m as f64;
                    let r =
                        r0 * (1.0 + a * (k as f64 * th + phi).cos() + b * (2.0 * th + psi).cos());
                    Vec2::new(cx + r * th.cos(), cy + r * th.sin())
                })
                .collect();
            let spline = CubicBSpline::interpolating(&pts).ok()?;
            Contour::new(spline.clone()).ok().map(|_| spline)
        })
}

/// [`random_blob_spline`] as a validated contour.
pub fn random_blob() -> impl Strategy<Value = Contour> {
    random_blob_spline().prop_filter_map("valid contour", |s| Contour::new(s).ok())
}
