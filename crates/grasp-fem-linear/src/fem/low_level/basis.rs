//! Periodic cubic B-spline bases on arbitrary knot vectors, with derivatives.
//!
//! The displacement field of the FEM lives in a periodic cubic spline space on the parameter
//! interval `[0, period)` of the mesh curve. Without contacts the knots are the integers (the
//! geometry's own knots); a knot of multiplicity 2 lets the second derivative — the bending
//! moment — jump there, and one of multiplicity 3 lets the first derivative jump too, so that
//! the membrane strain can carry the jump of the axial force at a contact (the rotation's
//! continuity is then imposed as a constraint; see `docs/mechanics.md` §2).

/// Degree of the basis.
pub const DEGREE: usize = 3;

/// Largest multiplicity a knot may have: 3 makes the field only C⁰ there, so a user of such a
/// knot must impose the continuity of the rotation itself (or the knot is a hinge); 4 would
/// let the field itself jump.
pub const MAX_MULTIPLICITY: usize = 3;

/// Values and derivatives of the four basis functions that are non-zero on one knot interval.
///
/// `ders[k][r]` is the k-th derivative with respect to the curve parameter u of the function
/// whose degrees of freedom have index `(first + r) mod dim`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BasisEval {
    /// Index of the first of the four functions (degree-of-freedom block index).
    pub first: usize,
    /// Derivatives 0..=3 (rows) of the four functions (columns) with respect to u.
    pub ders: [[f64; 4]; 4],
}

/// A periodic cubic B-spline space: knots `t_0 ≤ … ≤ t_{m−1}` in `[0, period)`, extended
/// periodically by `t_{i+m} = t_i + period`; function `B_i` is supported on `[t_i, t_{i+4}]`.
///
/// Function `B_i` carries the degree-of-freedom block `(i + 2) mod m`, so that on the uniform
/// knot vector (the integers) block `j` sits with the geometry's control point `P_j` (span `k`
/// uses blocks `k−1 … k+2`, like the geometry).
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicBasis {
    period: f64,
    knots: Vec<f64>,
}

impl PeriodicBasis {
    /// The uniform basis with knots `0, 1, …, n−1` (the geometry's own space), `n ≥ 4`.
    pub fn uniform(n: usize) -> Self {
        Self {
            period: n as f64,
            knots: (0..n).map(|k| k as f64).collect(),
        }
    }

    /// A basis from explicit knots (sorted into `[0, period)` here). Returns `None` when there
    /// are fewer than 7 knots (so that the 7 blocks coupled by one function are distinct), a knot
    /// is not finite, or a multiplicity exceeds [`MAX_MULTIPLICITY`].
    pub fn from_knots(period: f64, knots: &[f64]) -> Option<Self> {
        if !(period.is_finite() && period > 0.0) || knots.len() < 7 {
            return None;
        }
        let mut k: Vec<f64> = knots.iter().map(|t| t.rem_euclid(period)).collect();
        if k.iter().any(|t| !t.is_finite()) {
            return None;
        }
        k.sort_by(f64::total_cmp);
        let m = k.len();
        // Multiplicity check, cyclically (a run may wrap past the period).
        for i in 0..m {
            let run = (1..=MAX_MULTIPLICITY).take_while(|&d| {
                let j = (i + d) % m;
                let gap = if i + d >= m {
                    k[j] + period - k[i]
                } else {
                    k[j] - k[i]
                };
                gap == 0.0
            });
            if run.count() >= MAX_MULTIPLICITY {
                return None;
            }
        }
        Some(Self { period, knots: k })
    }

    /// Number of basis functions (= number of knots counted with multiplicity).
    pub fn dim(&self) -> usize {
        self.knots.len()
    }

    /// Length of the parameter domain.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The knots in `[0, period)`, with repeats for multiplicity.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Extended knot `t_i` for any integer `i`.
    pub fn knot(&self, i: isize) -> f64 {
        let m = self.knots.len() as isize;
        let wraps = i.div_euclid(m);
        self.knots[i.rem_euclid(m) as usize] + wraps as f64 * self.period
    }

    /// Index `k` (extended, possibly `−1`) and parameter `u'` (equal to `u` modulo the period)
    /// with `t_k ≤ u' < t_{k+1}`: the right-continuous knot interval containing `u`.
    pub fn interval_at(&self, u: f64) -> (isize, f64) {
        let mut u = u.rem_euclid(self.period);
        if u >= self.period {
            u = 0.0;
        }
        if u < self.knots[0] {
            u += self.period;
        }
        let k = self.knots.partition_point(|&t| t <= u) as isize - 1;
        (k.max(0), u)
    }

    /// Values and first three u-derivatives of the four functions non-zero at `u`, evaluated
    /// on the interval to the right of `u` (right-continuous at knots).
    ///
    /// ```
    /// use grasp_fem_linear::fem::low_level::basis::PeriodicBasis;
    /// let b = PeriodicBasis::uniform(8).eval(3.0);
    /// assert_eq!(b.first, 2);
    /// assert!((b.ders[0][1] - 4.0 / 6.0).abs() < 1e-15);
    /// ```
    pub fn eval(&self, u: f64) -> BasisEval {
        let (k, u) = self.interval_at(u);
        self.eval_on(k, u)
    }

    /// As [`PeriodicBasis::eval`] on the given extended interval `k` (u need not lie inside it,
    /// which evaluates that interval's polynomial pieces; used for left limits).
    pub fn eval_on(&self, k: isize, u: f64) -> BasisEval {
        let m = self.knots.len() as isize;
        let p = DEGREE;
        // de Boor–Cox triangle with derivatives (Piegl & Tiller, "The NURBS Book", A2.3).
        let mut ndu = [[0.0f64; 4]; 4];
        let mut left = [0.0f64; 4];
        let mut right = [0.0f64; 4];
        ndu[0][0] = 1.0;
        for j in 1..=p {
            left[j] = u - self.knot(k + 1 - j as isize);
            right[j] = self.knot(k + j as isize) - u;
            let mut saved = 0.0;
            for r in 0..j {
                ndu[j][r] = right[r + 1] + left[j - r];
                let temp = ndu[r][j - 1] / ndu[j][r];
                ndu[r][j] = saved + right[r + 1] * temp;
                saved = left[j - r] * temp;
            }
            ndu[j][j] = saved;
        }
        let mut ders = [[0.0f64; 4]; 4];
        for j in 0..=p {
            ders[0][j] = ndu[j][p];
        }
        for r in 0..=p as isize {
            let mut a = [[0.0f64; 4]; 2];
            let (mut s1, mut s2) = (0usize, 1usize);
            a[0][0] = 1.0;
            for kk in 1..=p as isize {
                let mut d = 0.0;
                let rk = r - kk;
                let pk = p as isize - kk;
                if r >= kk {
                    a[s2][0] = a[s1][0] / ndu[(pk + 1) as usize][rk as usize];
                    d = a[s2][0] * ndu[rk as usize][pk as usize];
                }
                let j1 = if rk >= -1 { 1 } else { -rk };
                let j2 = if r - 1 <= pk { kk - 1 } else { p as isize - r };
                for j in j1..=j2 {
                    let (ju, rkj) = (j as usize, (rk + j) as usize);
                    a[s2][ju] = (a[s1][ju] - a[s1][ju - 1]) / ndu[(pk + 1) as usize][rkj];
                    d += a[s2][ju] * ndu[rkj][pk as usize];
                }
                if r <= pk {
                    a[s2][kk as usize] =
                        -a[s1][(kk - 1) as usize] / ndu[(pk + 1) as usize][r as usize];
                    d += a[s2][kk as usize] * ndu[r as usize][pk as usize];
                }
                ders[kk as usize][r as usize] = d;
                std::mem::swap(&mut s1, &mut s2);
            }
        }
        let mut factor = p as f64;
        for (kk, row) in ders.iter_mut().enumerate().skip(1) {
            for v in row.iter_mut() {
                *v *= factor;
            }
            factor *= (p - kk) as f64;
        }
        // Functions B_{k−3} … B_k carry blocks (k−1 … k+2) mod m.
        let first = (k - 1).rem_euclid(m) as usize;
        BasisEval { first, ders }
    }

    /// The distinct breakpoints in `[0, period)`, sorted.
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut b = self.knots.clone();
        b.dedup();
        b
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // index loops mirror the (derivative, function) tables
mod tests {
    use super::*;
    use grasp_geom::bspline::uniform_cubic_basis;

    fn nonuniform() -> PeriodicBasis {
        PeriodicBasis::from_knots(
            9.0,
            &[0.0, 1.0, 2.0, 2.4, 2.4, 3.0, 4.0, 5.5, 5.5, 7.0, 8.0],
        )
        .unwrap()
    }

    #[test]
    fn uniform_basis_matches_the_geometry_basis() {
        let b = PeriodicBasis::uniform(10);
        for k in 0..40 {
            let u = k as f64 * 0.2437;
            let e = b.eval(u);
            let (span, t) = (u.floor() as usize, u - u.floor());
            let g = uniform_cubic_basis(t);
            assert_eq!(e.first, (span + 9) % 10);
            for d in 0..4 {
                for j in 0..4 {
                    assert!((e.ders[d][j] - g[d][j]).abs() < 1e-13, "u {u} d {d} j {j}");
                }
            }
        }
    }

    #[test]
    fn partition_of_unity_and_derivatives_by_differences() {
        let b = nonuniform();
        for k in 0..97 {
            let u = 0.013 + k as f64 * 0.0927;
            let e = b.eval(u);
            assert!((e.ders[0].iter().sum::<f64>() - 1.0).abs() < 1e-14);
            let (span, uu) = b.interval_at(u);
            let h = 1e-6;
            let ep = b.eval_on(span, uu + h);
            let em = b.eval_on(span, uu - h);
            for d in 0..3 {
                for j in 0..4 {
                    let fd = (ep.ders[d][j] - em.ders[d][j]) / (2.0 * h);
                    assert!((fd - e.ders[d + 1][j]).abs() < 1e-6 * (1.0 + fd.abs()));
                }
            }
        }
    }

    #[test]
    fn continuity_is_c2_at_simple_and_c1_at_double_knots() {
        let b = nonuniform();
        let m = b.dim();
        // Dense function values on both sides of every knot.
        let side = |k: isize, u: f64| {
            let e = b.eval_on(k, u);
            let mut full = vec![[0.0; 4]; m];
            for r in 0..4 {
                for d in 0..4 {
                    full[(e.first + r) % m][d] = e.ders[d][r];
                }
            }
            full
        };
        for &t in &b.breakpoints() {
            let (k, u) = b.interval_at(t);
            let right = side(k, u);
            let left = side(k - 1 - if t == 2.4 || t == 5.5 { 1 } else { 0 }, u);
            let double = t == 2.4 || t == 5.5;
            for f in 0..m {
                for d in 0..=if double { 1 } else { 2 } {
                    assert!(
                        (right[f][d] - left[f][d]).abs() < 1e-12,
                        "t {t} f {f} d {d}"
                    );
                }
            }
            if double {
                assert!((0..m).any(|f| (right[f][2] - left[f][2]).abs() > 1e-3));
            }
        }
    }

    #[test]
    fn a_triple_knot_is_c0_with_a_jump_of_the_first_derivative() {
        let b =
            PeriodicBasis::from_knots(8.0, &[0.0, 1.0, 2.0, 3.5, 3.5, 3.5, 5.0, 6.0, 7.0]).unwrap();
        let m = b.dim();
        let side = |k: isize, u: f64| {
            let e = b.eval_on(k, u);
            let mut full = vec![[0.0; 2]; m];
            for r in 0..4 {
                for d in 0..2 {
                    full[(e.first + r) % m][d] = e.ders[d][r];
                }
            }
            full
        };
        let (k, u) = b.interval_at(3.5);
        let (right, left) = (side(k, u), side(k - 3, u));
        // Partition of unity on both sides; one function is 1 at the knot.
        assert!((right.iter().map(|f| f[0]).sum::<f64>() - 1.0).abs() < 1e-14);
        assert!(right.iter().any(|f| (f[0] - 1.0).abs() < 1e-14));
        for f in 0..m {
            assert!((right[f][0] - left[f][0]).abs() < 1e-14, "value of {f}");
        }
        assert!((0..m).any(|f| (right[f][1] - left[f][1]).abs() > 1e-3));
    }

    #[test]
    fn bad_knot_vectors_are_rejected() {
        assert!(PeriodicBasis::from_knots(8.0, &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0]).is_none());
        assert!(
            PeriodicBasis::from_knots(8.0, &[0.0, 1.0, 2.0, 2.0, 2.0, 2.0, 3.0, 4.0, 5.0])
                .is_none()
        );
        assert!(
            PeriodicBasis::from_knots(8.0, &[0.0, 1.0, 2.0, 3.0, 4.0, f64::NAN, 6.0]).is_none()
        );
    }
}
