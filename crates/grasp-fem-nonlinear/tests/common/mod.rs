//! Test helpers shared by the integration tests: the planar elastica of a ring squeezed across a
//! diameter, solved by shooting independently of any FEM.

#![allow(dead_code)]

/// Diameter changes (loaded shortening, perpendicular lengthening) of an inextensible ring of
/// radius `r` and bending stiffness `ei`, squeezed across a diameter by two forces `p`.
///
/// Quarter ring from the load point A (tangent horizontal) to the side point B (tangent
/// vertical), arc length s ∈ [0, πR/2], tangent angle θ(s) with θ(0) = 0. The internal force is
/// P/2 along the loaded diameter everywhere on the quarter, so the moment is M(s) = M_A −
/// (P/2) x(s) and EI (θ' + 1/R) = M. Shooting on M_A makes θ(πR/2) = −π/2.
pub fn ring_elastica(r: f64, ei: f64, p: f64) -> (f64, f64) {
    let end = |m_a: f64| integrate(r, ei, p, m_a);
    // Secant iteration on the end angle, from the linear-theory moment at the load point.
    let target = -std::f64::consts::FRAC_PI_2;
    let mut a = p * r * (0.5 - 1.0 / std::f64::consts::PI);
    let mut b = 1.1 * a + 1e-3 * p * r;
    let mut fa = end(a).0 - target;
    let mut fb = end(b).0 - target;
    for _ in 0..60 {
        if fb == 0.0 || (b - a).abs() <= 1e-15 * b.abs().max(1e-300) {
            break;
        }
        let c = b - fb * (b - a) / (fb - fa);
        a = b;
        fa = fb;
        b = c;
        fb = end(b).0 - target;
    }
    assert!(fb.abs() < 1e-12, "shooting did not converge: {fb}");
    let (_, x_b, y_b) = end(b);
    // A starts at (0, R) relative to the centre; B is on the horizontal mirror line.
    let loaded = 2.0 * (r + y_b); // 2R − 2 |y_B|, y_B < 0
    let perpendicular = 2.0 * x_b - 2.0 * r;
    (loaded, perpendicular)
}

/// RK4 over the quarter; returns (θ(end), x(end), y(end)) with A at the origin.
fn integrate(r: f64, ei: f64, p: f64, m_a: f64) -> (f64, f64, f64) {
    let steps = 4000;
    let len = 0.5 * std::f64::consts::PI * r;
    let h = len / steps as f64;
    let rhs = |st: [f64; 3]| -> [f64; 3] {
        let [th, x, _y] = st;
        let m = m_a - 0.5 * p * x;
        [m / ei - 1.0 / r, th.cos(), th.sin()]
    };
    let mut s = [0.0, 0.0, 0.0];
    for _ in 0..steps {
        let k1 = rhs(s);
        let k2 = rhs(std::array::from_fn(|i| s[i] + 0.5 * h * k1[i]));
        let k3 = rhs(std::array::from_fn(|i| s[i] + 0.5 * h * k2[i]));
        let k4 = rhs(std::array::from_fn(|i| s[i] + h * k3[i]));
        for i in 0..3 {
            s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    (s[0], s[1], s[2])
}

/// Loaded shortening of an *extensible* elastic ring (axial stiffness `ea`), by the same
/// shooting on a quarter: the internal force is P/2 along the loaded diameter, so the axial
/// force is N = (P/2) sin θ and the centre line stretches by 1 + N/EA.
pub fn ring_elastica_extensible(r: f64, ei: f64, ea: f64, p: f64) -> f64 {
    let end = |m_a: f64| {
        let steps = 4000;
        let h = 0.5 * std::f64::consts::PI * r / steps as f64;
        let rhs = |st: [f64; 3]| -> [f64; 3] {
            let [th, x, _y] = st;
            let stretch = 1.0 + 0.5 * p * th.sin() / ea;
            [
                (m_a - 0.5 * p * x) / ei - 1.0 / r,
                stretch * th.cos(),
                stretch * th.sin(),
            ]
        };
        let mut s = [0.0, 0.0, 0.0];
        for _ in 0..steps {
            let k1 = rhs(s);
            let k2 = rhs(std::array::from_fn(|i| s[i] + 0.5 * h * k1[i]));
            let k3 = rhs(std::array::from_fn(|i| s[i] + 0.5 * h * k2[i]));
            let k4 = rhs(std::array::from_fn(|i| s[i] + h * k3[i]));
            for i in 0..3 {
                s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        s
    };
    let target = -std::f64::consts::FRAC_PI_2;
    let mut a = p * r * (0.5 - 1.0 / std::f64::consts::PI);
    let mut b = 1.1 * a + 1e-3 * p * r;
    let mut fa = end(a)[0] - target;
    let mut fb = end(b)[0] - target;
    for _ in 0..60 {
        if fb == 0.0 || (b - a).abs() <= 1e-15 * b.abs().max(1e-300) {
            break;
        }
        let c = b - fb * (b - a) / (fb - fa);
        a = b;
        fa = fb;
        b = c;
        fb = end(b)[0] - target;
    }
    assert!(fb.abs() < 1e-12, "shooting did not converge: {fb}");
    2.0 * (r + end(b)[2])
}

/// Dense matrix from triplets.
pub fn dense(n: usize, t: &[(usize, usize, f64)]) -> Vec<Vec<f64>> {
    let mut a = vec![vec![0.0; n]; n];
    for &(i, j, v) in t {
        a[i][j] += v;
    }
    a
}
