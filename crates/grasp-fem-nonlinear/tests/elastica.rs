//! The reference itself: the shooting elastica agrees with the small-load closed form.

mod common;

#[test]
fn shooting_elastica_matches_small_load_closed_form() {
    use std::f64::consts::PI;
    let (r, ei) = (4e-3, 8.3e-12);
    // At P R²/EI = 1e-4 the nonlinear correction is ~1e-4 relative.
    let p = 1e-4 * ei / (r * r);
    let (dl, dp) = common::ring_elastica(r, ei, p);
    let unit = p * r.powi(3) / ei;
    let want_l = (PI / 4.0 - 2.0 / PI) * unit;
    let want_p = (2.0 / PI - 0.5) * unit;
    assert!((dl / want_l - 1.0).abs() < 1e-3, "{} vs {want_l}", dl);
    assert!((dp / want_p - 1.0).abs() < 1e-3, "{} vs {want_p}", dp);
    // And the correction is of first order in the load: halving the load halves it.
    let p2 = 2e-4 * ei / (r * r);
    let (dl2, _) = common::ring_elastica(r, ei, p2);
    let c1 = dl / (want_l) - 1.0;
    let c2 = dl2 / (2.0 * want_l) - 1.0;
    assert!((c2 / c1 - 2.0).abs() < 0.05, "{c1} {c2}");
}

#[test]
fn shooting_elastica_is_converged_in_its_step() {
    // Independent of the radius in the dimensionless load, as the elastica must be.
    let (a, b) = common::ring_elastica(1.0, 1.0, 5.0);
    let (a2, b2) = common::ring_elastica(3.0, 2.0, 5.0 * 2.0 / 9.0);
    assert!((a2 / 3.0 - a).abs() < 1e-10 && (b2 / 3.0 - b).abs() < 1e-10);
}
