//! Gauss–Legendre quadrature on an interval.
//!
//! One fixed rule (8 points, exact for polynomials of degree 15) is used everywhere; accuracy on
//! non-polynomial integrands comes from adaptive subdivision of the curve into pieces
//! (see [`crate::Contour`]).

/// Nodes of the 8-point Gauss–Legendre rule on [-1, 1].
pub const GL8_NODES: [f64; 8] = [
    -0.960_289_856_497_536_2,
    -0.796_666_477_413_626_7,
    -0.525_532_409_916_329,
    -0.183_434_642_495_649_8,
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_2,
];

/// Weights of the 8-point Gauss–Legendre rule on [-1, 1].
pub const GL8_WEIGHTS: [f64; 8] = [
    0.101_228_536_290_376_26,
    0.222_381_034_453_374_47,
    0.313_706_645_877_887_3,
    0.362_683_783_378_362,
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_47,
    0.101_228_536_290_376_26,
];

/// The 8 Gauss–Legendre abscissae and weights mapped to `[a, b]`.
///
/// ```
/// let rule = grasp_geom::quadrature::gauss_legendre_on(0.0, 2.0);
/// let integral: f64 = rule.iter().map(|&(x, w)| w * x * x * x).sum();
/// assert!((integral - 4.0).abs() < 1e-14);
/// ```
pub fn gauss_legendre_on(a: f64, b: f64) -> [(f64, f64); 8] {
    let half = 0.5 * (b - a);
    let mid = 0.5 * (a + b);
    std::array::from_fn(|k| (mid + half * GL8_NODES[k], half * GL8_WEIGHTS[k]))
}

/// Integral of `f` over `[a, b]` with the 8-point rule.
pub fn integrate(a: f64, b: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
    gauss_legendre_on(a, b).iter().map(|&(x, w)| w * f(x)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rule_is_exact_to_degree_15() {
        for deg in 0..=15 {
            let got = integrate(-1.0, 1.0, |x| x.powi(deg));
            let want = if deg % 2 == 1 {
                0.0
            } else {
                2.0 / (deg as f64 + 1.0)
            };
            assert!((got - want).abs() < 1e-14, "degree {deg}: {got} vs {want}");
        }
    }

    #[test]
    fn weights_sum_to_two() {
        let s: f64 = GL8_WEIGHTS.iter().sum();
        assert!((s - 2.0).abs() < 1e-15);
    }
}
