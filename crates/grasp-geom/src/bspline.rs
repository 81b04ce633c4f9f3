//! Uniform periodic cubic B-splines and closed interpolating cubic splines.

use crate::parametric::{CurveJet, ParametricCurve, RigidMotion};
use crate::{GeomError, Vec2};

/// Minimum number of control points of a periodic cubic B-spline.
pub const MIN_CONTROL_POINTS: usize = 4;

/// Values and first three derivatives of the four uniform cubic B-spline basis functions on a
/// span, at local parameter `t ∈ [0, 1]`.
///
/// Row `k` holds the k-th derivative; column `j` multiplies control point `P_{i−1+j}` of span `i`.
///
/// ```
/// let b = grasp_geom::bspline::uniform_cubic_basis(0.0);
/// assert_eq!(b[0], [1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0, 0.0]);
/// ```
pub fn uniform_cubic_basis(t: f64) -> [[f64; 4]; 4] {
    let s = 1.0 - t;
    let t2 = t * t;
    let t3 = t2 * t;
    [
        [
            s * s * s / 6.0,
            (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0,
            (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0,
            t3 / 6.0,
        ],
        [
            -0.5 * s * s,
            0.5 * (3.0 * t2 - 4.0 * t),
            0.5 * (-3.0 * t2 + 2.0 * t + 1.0),
            0.5 * t2,
        ],
        [s, 3.0 * t - 2.0, 1.0 - 3.0 * t, t],
        [-1.0, 3.0, -3.0, 1.0],
    ]
}

/// A uniform periodic cubic B-spline with control points `P_0 … P_{M−1}`, `M ≥ 4`.
///
/// The parameter runs over `[0, M)`; span `i` (`u ∈ [i, i + 1)`) uses `P_{i−1}, P_i, P_{i+1},
/// P_{i+2}` (indices cyclic), so σ(0) = (P_{M−1} + 4 P_0 + P_1) / 6 is the arc-length origin.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CubicBSpline {
    control_points: Vec<Vec2>,
}

impl CubicBSpline {
    /// A B-spline from its control points.
    ///
    /// # Errors
    /// [`GeomError::TooFewPoints`] for fewer than 4 points, [`GeomError::NonFinitePoint`] for a
    /// NaN or infinite coordinate, [`GeomError::RepeatedPoint`] when two cyclically consecutive
    /// points coincide.
    ///
    /// ```
    /// use grasp_geom::{CubicBSpline, Vec2};
    /// let square = [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)];
    /// let pts: Vec<Vec2> = square.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
    /// let spline = CubicBSpline::new(pts)?;
    /// assert_eq!(spline.control_points().len(), 4);
    /// # Ok::<(), grasp_geom::GeomError>(())
    /// ```
    pub fn new(control_points: Vec<Vec2>) -> Result<Self, GeomError> {
        validate_points(&control_points)?;
        Ok(Self { control_points })
    }

    /// The closed cubic spline that passes through `points` at integer parameters
    /// (`σ(i) = points[i]`), as a uniform periodic B-spline (solves the cyclic 1-4-1 system).
    ///
    /// # Errors
    /// As for [`CubicBSpline::new`], applied to `points`.
    ///
    /// ```
    /// use grasp_geom::{CubicBSpline, ParametricCurve, Vec2};
    /// let pts: Vec<Vec2> = (0..6)
    ///     .map(|k| {
    ///         let a = k as f64 * std::f64::consts::TAU / 6.0;
    ///         Vec2::new(2.0 * a.cos(), a.sin())
    ///     })
    ///     .collect();
    /// let spline = CubicBSpline::interpolating(&pts)?;
    /// // The curve passes through every point at its integer parameter.
    /// for (i, p) in pts.iter().enumerate() {
    ///     assert!((spline.jet(i as f64).position - p).norm() < 1e-14);
    /// }
    /// # Ok::<(), grasp_geom::GeomError>(())
    /// ```
    pub fn interpolating(points: &[Vec2]) -> Result<Self, GeomError> {
        validate_points(points)?;
        let control_points = solve_cyclic_141(points);
        if let Some(index) = control_points
            .iter()
            .position(|p| !p.x.is_finite() || !p.y.is_finite())
        {
            return Err(GeomError::NonFinitePoint { index });
        }
        Ok(Self { control_points })
    }

    /// A B-spline from control points already known to be valid (a fit's own solution).
    pub(crate) fn from_points_unchecked(control_points: Vec<Vec2>) -> Self {
        Self { control_points }
    }

    /// The control points.
    pub fn control_points(&self) -> &[Vec2] {
        &self.control_points
    }

    /// The same curve with its control polygon moved rigidly.
    pub fn transformed(&self, motion: &RigidMotion) -> Self {
        Self {
            control_points: self
                .control_points
                .iter()
                .map(|p| motion.apply_point(p))
                .collect(),
        }
    }

    /// The same curve traversed the other way: control points `Q_j = P_{(M − j) mod M}`, so that
    /// σ_Q(u) = σ_P(−u) (the basis is symmetric about its knot). The arc-length origin
    /// σ(0) is unchanged, and the point at arc length s of `self` is at (L − s) mod L of the
    /// result.
    pub fn reversed(&self) -> Self {
        let m = self.control_points.len();
        Self {
            control_points: (0..m).map(|j| self.control_points[(m - j) % m]).collect(),
        }
    }

    /// Span index and local parameter of `u` (reduced modulo the period).
    #[inline]
    pub fn locate(&self, u: f64) -> (usize, f64) {
        let m = self.control_points.len();
        let period = m as f64;
        // A parameter already in [0, M) is its own remainder (fmod is exact), and for the
        // non-negative (or NaN) remainder the truncating cast is the floor: the same span and
        // local parameter bit for bit, without the two libm calls, which were a large part of
        // every curve evaluation (arc length to parameter evaluates σ' some 40 times).
        let uu = if (0.0..period).contains(&u) {
            u
        } else {
            u.rem_euclid(period)
        };
        // Through i64, whose conversions are shorter than usize's: the same integer for every
        // remainder (non-negative and at most M, or NaN, which gives 0 either way).
        let last = m as i64 - 1;
        let i = (uu as i64).min(last);
        (i as usize, uu - i as f64)
    }

    /// The control points of span `i < M`, P_{i−1}, P_i, P_{i+1}, P_{i+2} (cyclic), as
    /// indices: `(i + M − 1 + j) mod M`, stepped cyclically without an integer division.
    #[inline]
    fn span_indices(&self, i: usize) -> [usize; 4] {
        let m = self.control_points.len();
        let step = |k: usize| if k + 1 >= m { k + 1 - m } else { k + 1 };
        let prev = if i == 0 { m - 1 } else { i - 1 };
        let next = step(i);
        [prev, i, next, step(next)]
    }

    /// P_i and the differences P_{i−1+j} − P_i (j = 0 … 3) of span `i < M`.
    #[inline]
    fn span_offsets(&self, i: usize) -> (Vec2, [Vec2; 4]) {
        let p = &self.control_points;
        let base = p[i];
        let [a, b, c, d] = self.span_indices(i);
        (base, [p[a] - base, p[b] - base, p[c] - base, p[d] - base])
    }
}

/// Σ_j row[j] d[j], summed from zero in order of j: the same operations as the fold these
/// evaluations were first written with, so the same values bit for bit, but written out so
/// that it inlines.
#[inline(always)]
fn combine(row: &[f64; 4], d: &[Vec2; 4]) -> Vec2 {
    Vec2::zeros() + row[0] * d[0] + row[1] * d[1] + row[2] * d[2] + row[3] * d[3]
}

/// Checks a cyclic point list: length, finiteness, consecutive repeats.
pub(crate) fn validate_points(points: &[Vec2]) -> Result<(), GeomError> {
    if points.len() < MIN_CONTROL_POINTS {
        return Err(GeomError::TooFewPoints {
            got: points.len(),
            min: MIN_CONTROL_POINTS,
        });
    }
    if let Some(index) = points
        .iter()
        .position(|p| !p.x.is_finite() || !p.y.is_finite())
    {
        return Err(GeomError::NonFinitePoint { index });
    }
    let n = points.len();
    let scale = points
        .iter()
        .map(|p| p.x.abs().max(p.y.abs()))
        .fold(0.0, f64::max);
    for index in 0..n {
        let next = (index + 1) % n;
        if (points[next] - points[index]).norm() <= 1e-14 * scale.max(f64::MIN_POSITIVE) {
            return Err(GeomError::RepeatedPoint { index, next });
        }
    }
    Ok(())
}

/// Solves (P_{i−1} + 4 P_i + P_{i+1}) / 6 = Q_i cyclically (Sherman–Morrison on the Thomas
/// algorithm; the matrix is strictly diagonally dominant).
fn solve_cyclic_141(q: &[Vec2]) -> Vec<Vec2> {
    let n = q.len();
    // A = tridiag(1, 4, 1)/6 plus corners 1/6. Write A = T + w vᵀ with w = (γ,0..,0,1/6)ᵀ,
    // v = (1, 0.., 0, 1/(6γ))ᵀ, T the tridiagonal part with modified first and last diagonal.
    let a = 1.0 / 6.0;
    let b = 4.0 / 6.0;
    let gamma = -b;
    let mut diag = vec![b; n];
    diag[0] = b - gamma;
    diag[n - 1] = b - a * a / gamma;
    let rhs_u: Vec<Vec2> = q.to_vec();
    let mut rhs_w = vec![Vec2::zeros(); n];
    rhs_w[0].x = gamma;
    rhs_w[n - 1].x = a;
    let y = thomas(&diag, a, &rhs_u);
    let zw: Vec<f64> = thomas(&diag, a, &rhs_w).iter().map(|v| v.x).collect();
    let vy = y[0] + y[n - 1] * (a / gamma);
    let vz = zw[0] + zw[n - 1] * (a / gamma);
    let factor = vy / (1.0 + vz);
    (0..n).map(|i| y[i] - factor * zw[i]).collect()
}

/// Thomas algorithm for a symmetric tridiagonal matrix with constant off-diagonal `off`.
fn thomas(diag: &[f64], off: f64, rhs: &[Vec2]) -> Vec<Vec2> {
    let n = diag.len();
    let mut c = vec![0.0; n];
    let mut d = vec![Vec2::zeros(); n];
    c[0] = off / diag[0];
    d[0] = rhs[0] / diag[0];
    for i in 1..n {
        let m = diag[i] - off * c[i - 1];
        c[i] = off / m;
        d[i] = (rhs[i] - off * d[i - 1]) / m;
    }
    let mut x = vec![Vec2::zeros(); n];
    x[n - 1] = d[n - 1];
    for i in (0..n - 1).rev() {
        x[i] = d[i] - c[i] * x[i + 1];
    }
    x
}

impl ParametricCurve for CubicBSpline {
    fn period(&self) -> f64 {
        self.control_points.len() as f64
    }

    fn span_count(&self) -> usize {
        self.control_points.len()
    }

    #[inline]
    fn jet(&self, u: f64) -> CurveJet {
        let (i, t) = self.locate(u);
        let b = uniform_cubic_basis(t);
        // Combine differences from the span's own control point P_i: the derivative rows sum
        // to zero and the value row to one, so this is the same sum, but it never forms
        // products of the absolute coordinates. Far from the origin those would cancel and
        // leave noise of the order of ε·|P| in the derivatives.
        let (base, d) = self.span_offsets(i);
        CurveJet {
            position: base + combine(&b[0], &d),
            d1: combine(&b[1], &d),
            d2: combine(&b[2], &d),
            d3: combine(&b[3], &d),
        }
    }

    /// The same sum as `jet(u).d1`, term for term, without the other rows.
    #[inline(always)]
    fn velocity(&self, u: f64) -> Vec2 {
        let (i, t) = self.locate(u);
        let s = 1.0 - t;
        let t2 = t * t;
        let row = [
            -0.5 * s * s,
            0.5 * (3.0 * t2 - 4.0 * t),
            0.5 * (-3.0 * t2 + 2.0 * t + 1.0),
            0.5 * t2,
        ];
        combine(&row, &self.span_offsets(i).1)
    }

    /// The same sums as `jet(u).position` and `jet(u).d1`, term for term, without the other
    /// rows (the exact engine's arc integrals evaluate only these).
    #[inline(always)]
    fn position_velocity(&self, u: f64) -> (Vec2, Vec2) {
        let (i, t) = self.locate(u);
        let s = 1.0 - t;
        let t2 = t * t;
        let t3 = t2 * t;
        let value = [
            s * s * s / 6.0,
            (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0,
            (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0,
            t3 / 6.0,
        ];
        let slope = [
            -0.5 * s * s,
            0.5 * (3.0 * t2 - 4.0 * t),
            0.5 * (-3.0 * t2 + 2.0 * t + 1.0),
            0.5 * t2,
        ];
        let (base, d) = self.span_offsets(i);
        (base + combine(&value, &d), combine(&slope, &d))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(v: &[(f64, f64)]) -> Vec<Vec2> {
        v.iter().map(|&(x, y)| Vec2::new(x, y)).collect()
    }

    /// The span, local parameter and control-point indices by the general formulas (the
    /// remainder, its floor and an integer remainder per point), the reference for the fast
    /// paths of [`CubicBSpline::locate`] and [`CubicBSpline::span_indices`].
    fn span_by_remainders(c: &CubicBSpline, u: f64) -> (usize, f64, [usize; 4]) {
        let m = c.control_points.len();
        let uu = u.rem_euclid(m as f64);
        let i = (uu.floor() as usize).min(m - 1);
        (
            i,
            uu - i as f64,
            std::array::from_fn(|j| (i + m - 1 + j) % m),
        )
    }

    #[test]
    fn locate_and_span_indices_equal_the_remainder_formulas_bit_for_bit() {
        for m in [4usize, 5, 8, 13] {
            let c = CubicBSpline::new(
                (0..m)
                    .map(|k| {
                        let a = std::f64::consts::TAU * k as f64 / m as f64;
                        Vec2::new(a.cos(), 0.7 * a.sin())
                    })
                    .collect(),
            )
            .unwrap();
            let period = m as f64;
            let mut us: Vec<f64> = (0..=400)
                .map(|k| -2.0 * period + k as f64 * 0.01 * period)
                .collect();
            // Span ends, the period's neighbours, signed zeros, tiny negatives and non-finite
            // values (whose remainder is NaN: span 0 either way).
            us.extend([0.0, -0.0, period, -1e-300, 1e-300, f64::NAN, f64::INFINITY]);
            // Each span end and its two neighbouring floats (positive, so the bits are ordered).
            us.extend((1..=m).flat_map(|k| {
                let bits = (k as f64).to_bits();
                [bits - 1, bits, bits + 1].map(f64::from_bits)
            }));
            for u in us {
                let (i, t, at) = span_by_remainders(&c, u);
                let (i2, t2) = c.locate(u);
                assert_eq!((i2, t2.to_bits()), (i, t.to_bits()), "m = {m}, u = {u}");
                assert_eq!(c.span_indices(i2), at, "m = {m}, u = {u}");
            }
        }
    }

    #[test]
    fn velocity_is_the_jets_first_derivative_bit_for_bit() {
        let c = CubicBSpline::new(pts(&[
            (1.0, 0.0),
            (0.3, 0.9),
            (-0.8, 0.7),
            (-1.1, -0.2),
            (-0.2, -1.0),
            (0.9, -0.6),
        ]))
        .unwrap();
        for k in 0..97 {
            let u = -3.0 + k as f64 * 0.137;
            assert_eq!(c.velocity(u), c.jet(u).d1, "u = {u}");
            let j = c.jet(u);
            assert_eq!(c.position_velocity(u), (j.position, j.d1), "u = {u}");
        }
    }

    #[test]
    fn basis_partition_of_unity_and_derivatives() {
        for k in 0..=10 {
            let t = k as f64 / 10.0;
            let b = uniform_cubic_basis(t);
            assert!((b[0].iter().sum::<f64>() - 1.0).abs() < 1e-15);
            for row in &b[1..] {
                assert!(row.iter().sum::<f64>().abs() < 1e-14);
            }
            // Derivatives against central differences.
            let h = 1e-6;
            let bp = uniform_cubic_basis(t + h);
            let bm = uniform_cubic_basis(t - h);
            for d in 0..3 {
                for j in 0..4 {
                    let fd = (bp[d][j] - bm[d][j]) / (2.0 * h);
                    assert!((fd - b[d + 1][j]).abs() < 1e-8, "d{d} j{j} t{t}");
                }
            }
        }
    }

    #[test]
    fn continuity_across_knots_is_c2() {
        let s = CubicBSpline::new(pts(&[
            (0.0, 0.0),
            (3.0, 0.5),
            (4.0, 3.0),
            (1.0, 4.0),
            (-1.0, 2.0),
        ]))
        .unwrap();
        for i in 0..5 {
            let u = i as f64;
            let a = s.jet(u - 1e-12);
            let b = s.jet(u);
            assert!((a.position - b.position).norm() < 1e-10);
            assert!((a.d1 - b.d1).norm() < 1e-10);
            assert!((a.d2 - b.d2).norm() < 1e-9);
        }
    }

    #[test]
    fn interpolation_passes_through_points() {
        let q = pts(&[
            (0.0, 0.0),
            (3.0, 0.5),
            (4.0, 3.0),
            (1.0, 4.0),
            (-1.0, 2.0),
            (-0.5, 1.0),
        ]);
        let s = CubicBSpline::interpolating(&q).unwrap();
        for (i, qi) in q.iter().enumerate() {
            assert!((s.jet(i as f64).position - qi).norm() < 1e-13);
        }
    }

    /// Caught: far from the origin the derivatives were sums of products of the absolute
    /// coordinates, whose rounding noise (ε |P|) kept the arc-length subdivision from ever
    /// meeting its relative tolerance: a 10 mm shape at 30 m split every span 2^24 times.
    #[test]
    fn a_far_shape_has_the_same_arc_length_table_as_at_the_origin() {
        let bean = pts(&[
            (4.0, 0.0),
            (3.6, 2.6),
            (1.2, 3.4),
            (-1.2, 2.2),
            (-3.4, 3.2),
            (-5.0, 1.0),
            (-4.2, -2.2),
            (-1.2, -3.0),
            (1.6, -3.2),
            (3.8, -2.4),
        ]);
        let mm: Vec<Vec2> = bean.iter().map(|p| p * 1e-3).collect();
        let here = crate::Contour::new(CubicBSpline::new(mm.clone()).unwrap()).unwrap();
        for d in [1.0, 30.0, 1e6] {
            let far: Vec<Vec2> = mm.iter().map(|p| p + Vec2::new(d, -d)).collect();
            let there = crate::Contour::new(CubicBSpline::new(far).unwrap()).unwrap();
            assert!(there.pieces().len() <= 2 * here.pieces().len(), "{d}");
            // The rounding of the input itself is ε·d; the perimeter keeps it, no more.
            let l = here.perimeter();
            assert!((there.perimeter() - l).abs() <= 1e-9 * l + 64.0 * f64::EPSILON * d);
        }
    }

    #[test]
    fn bad_point_lists_are_typed_errors() {
        assert_eq!(
            CubicBSpline::new(pts(&[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)])),
            Err(GeomError::TooFewPoints { got: 3, min: 4 })
        );
        assert_eq!(
            CubicBSpline::new(pts(&[(0.0, 0.0), (1.0, f64::NAN), (1.0, 1.0), (0.0, 1.0)])),
            Err(GeomError::NonFinitePoint { index: 1 })
        );
        assert_eq!(
            CubicBSpline::new(pts(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 0.0)])),
            Err(GeomError::RepeatedPoint { index: 3, next: 0 })
        );
    }
}
