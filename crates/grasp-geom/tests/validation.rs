//! Every bad input named in issue 2 gets its typed error, never a panic or a NaN.

use std::f64::consts::{PI, TAU};

use grasp_geom::{
    Circle, Contour, CubicBSpline, Ellipse, FrictionCone, GeomError, Vec2, force_closure_at,
    g1_arcs,
};

fn pts(v: &[(f64, f64)]) -> Vec<Vec2> {
    v.iter().map(|&(x, y)| Vec2::new(x, y)).collect()
}

fn square() -> Vec<Vec2> {
    pts(&[(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)])
}

#[test]
fn fewer_than_four_points() {
    for n in 0..4 {
        let p: Vec<Vec2> = square().into_iter().take(n).collect();
        let want = GeomError::TooFewPoints { got: n, min: 4 };
        assert_eq!(CubicBSpline::new(p.clone()), Err(want.clone()));
        assert_eq!(CubicBSpline::interpolating(&p), Err(want));
    }
}

#[test]
fn nan_or_infinite_coordinates() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut p = square();
        p[2].y = bad;
        assert_eq!(
            CubicBSpline::new(p.clone()),
            Err(GeomError::NonFinitePoint { index: 2 })
        );
        assert_eq!(
            CubicBSpline::interpolating(&p),
            Err(GeomError::NonFinitePoint { index: 2 })
        );
        assert!(matches!(
            Circle::new(Vec2::new(bad, 0.0), 1.0),
            Err(GeomError::NonFinitePoint { .. })
        ));
        assert!(matches!(
            Circle::new(Vec2::zeros(), bad),
            Err(GeomError::InvalidParameter { .. })
        ));
        assert!(matches!(
            Ellipse::new(Vec2::zeros(), 1.0, bad),
            Err(GeomError::InvalidParameter { .. })
        ));
    }
    // Finite coordinates whose interpolating system overflows are caught too.
    let huge = square().iter().map(|p| p * 1e308).collect::<Vec<_>>();
    let r = CubicBSpline::interpolating(&huge).and_then(Contour::new);
    assert!(r.is_err(), "{r:?}");
}

#[test]
fn repeated_consecutive_points() {
    let mut p = square();
    p.insert(2, p[1]);
    assert_eq!(
        CubicBSpline::new(p.clone()),
        Err(GeomError::RepeatedPoint { index: 1, next: 2 })
    );
    assert_eq!(
        CubicBSpline::interpolating(&p),
        Err(GeomError::RepeatedPoint { index: 1, next: 2 })
    );
    // The pair that wraps around.
    let mut p = square();
    p.push(p[0]);
    assert_eq!(
        CubicBSpline::new(p),
        Err(GeomError::RepeatedPoint { index: 4, next: 0 })
    );
}

#[test]
fn zero_length() {
    assert!(matches!(
        Circle::new(Vec2::zeros(), 0.0),
        Err(GeomError::InvalidParameter { .. })
    ));
    assert!(matches!(
        Ellipse::new(Vec2::zeros(), 1.0, 0.0),
        Err(GeomError::InvalidParameter { .. })
    ));
    // Distinct points so small that every length underflows.
    let tiny: Vec<Vec2> = square().iter().map(|p| p * 1e-320).collect();
    let r = CubicBSpline::new(tiny).and_then(Contour::new);
    assert!(
        matches!(
            r,
            Err(GeomError::ZeroLength { .. }) | Err(GeomError::RepeatedPoint { .. })
        ),
        "{r:?}"
    );
    // A polygon that doubles back on itself collapses onto a segment: zero speed.
    let back = pts(&[(0.0, 0.0), (1.0, 0.0), (0.0, 0.0), (1.0, 0.0)]);
    let r = CubicBSpline::new(back).and_then(Contour::new);
    assert!(matches!(r, Err(GeomError::Degenerate { .. })), "{r:?}");
}

#[test]
fn self_intersecting_curves() {
    // A figure eight through its control polygon.
    let eight: Vec<Vec2> = (0..24)
        .map(|i| {
            let t = TAU * i as f64 / 24.0;
            Vec2::new(t.sin(), (2.0 * t).sin() * 0.5)
        })
        .collect();
    let r = Contour::new(CubicBSpline::interpolating(&eight).unwrap());
    assert!(
        matches!(r, Err(GeomError::SelfIntersecting { .. })),
        "{r:?}"
    );
    // A bow-tie control polygon.
    let bow = pts(&[(0.0, 0.0), (2.0, 1.0), (2.0, 0.0), (0.0, 1.0)]);
    let r = Contour::new(CubicBSpline::new(bow).unwrap());
    assert!(matches!(
        r,
        Err(GeomError::SelfIntersecting { .. }) | Err(GeomError::Degenerate { .. })
    ));
    // A curve traversed twice (control polygon repeated).
    let mut twice = square();
    twice.extend(square());
    let r = Contour::new(CubicBSpline::new(twice).unwrap());
    assert!(
        matches!(r, Err(GeomError::SelfIntersecting { .. })),
        "{r:?}"
    );
}

#[test]
fn bad_friction_coefficients() {
    let c = Contour::new(Circle::new(Vec2::zeros(), 1.0).unwrap()).unwrap();
    for mu in [-1e-12, -3.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let want = |e: &GeomError| matches!(e, GeomError::InvalidFriction { mu: m } if m.to_bits() == mu.to_bits());
        assert!(want(
            &FrictionCone::new(Vec2::zeros(), Vec2::new(0.0, 1.0), mu).unwrap_err()
        ));
        assert!(want(&force_closure_at(&c, PI, 0.0, mu).unwrap_err()));
        assert!(want(&g1_arcs(&c, 0.0, mu).unwrap_err()));
    }
}

#[test]
fn bad_arguments_and_sizes() {
    let c = Contour::new(Ellipse::new(Vec2::zeros(), 2.0, 1.0).unwrap()).unwrap();
    assert!(matches!(
        c.try_at(f64::NAN),
        Err(GeomError::NonFiniteArgument { .. })
    ));
    assert!(matches!(
        c.try_param_at(f64::INFINITY),
        Err(GeomError::NonFiniteArgument { .. })
    ));
    assert!(matches!(
        g1_arcs(&c, f64::NAN, 0.3),
        Err(GeomError::NonFiniteArgument { .. })
    ));
}
