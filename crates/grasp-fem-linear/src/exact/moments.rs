//! Arc integrals of a curve about a reference point, their flexibility matrix, and the
//! closed-form combination of the two arcs of the loop (`docs/mechanics.md`, sections 3.2–3.4).

use grasp_geom::Vec2;

use super::dd::Dd;
use crate::ContactModel;

/// Symmetric 3×3 matrix in the generalised coordinates (C, F_x, F_y) at p, stored as
/// `[00, 01, 02, 11, 12, 22]`.
pub(crate) type Sym3 = [f64; 6];

/// Arc integrals over one arc, with positions measured from a reference point a:
/// ∫ds, ∫ρ ds, ∫ρρᵀ ds (ρ = σ − a) and ∫ttᵀ ds.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Moments {
    pub(crate) len: f64,
    pub(crate) mx: f64,
    pub(crate) my: f64,
    pub(crate) qxx: f64,
    pub(crate) qxy: f64,
    pub(crate) qyy: f64,
    pub(crate) txx: f64,
    pub(crate) txy: f64,
    pub(crate) tyy: f64,
}

impl Moments {
    /// Adds one quadrature node: weight `ds`, offset `rho` from the reference, unit tangent `t`.
    #[inline]
    pub(crate) fn accumulate(&mut self, ds: f64, rho: Vec2, t: Vec2) {
        self.len += ds;
        self.mx += ds * rho.x;
        self.my += ds * rho.y;
        self.qxx += ds * rho.x * rho.x;
        self.qxy += ds * rho.x * rho.y;
        self.qyy += ds * rho.y * rho.y;
        self.txx += ds * t.x * t.x;
        self.txy += ds * t.x * t.y;
        self.tyy += ds * t.y * t.y;
    }

    /// The same integrals about a new reference b, given `d = a − b` (old minus new reference):
    /// ρ_b = ρ_a + d. Only benign when |d| is not large against the arc (used for nearby
    /// references only; see [`DdMoments::about`] otherwise).
    #[inline(always)]
    pub(crate) fn shifted(&self, dx: f64, dy: f64) -> Self {
        let mx = self.mx + self.len * dx;
        let my = self.my + self.len * dy;
        // Q_b = Q_a + d m_aᵀ + m_a dᵀ + len d dᵀ = Q_a + d m_bᵀ + m_a dᵀ.
        Self {
            len: self.len,
            mx,
            my,
            qxx: self.qxx + dx * (mx + self.mx),
            qxy: self.qxy + dx * my + self.mx * dy,
            qyy: self.qyy + dy * (my + self.my),
            txx: self.txx,
            txy: self.txy,
            tyy: self.tyy,
        }
    }

    /// Component-wise sum.
    #[inline(always)]
    pub(crate) fn add(&mut self, o: &Self) {
        self.len += o.len;
        self.mx += o.mx;
        self.my += o.my;
        self.qxx += o.qxx;
        self.qxy += o.qxy;
        self.qyy += o.qyy;
        self.txx += o.txx;
        self.txy += o.txy;
        self.tyy += o.tyy;
    }

    /// EI times the flexibility matrix of this arc as a cantilever clamped at its far end and
    /// loaded at the reference point (the moments must be about that point):
    /// D = ∫ φφᵀ + λ χχᵀ with φ = (1, ρ_y, −ρ_x), χ = (0, t_x, t_y), λ = EI/EA.
    #[inline(always)]
    pub(crate) fn flexibility(&self, lambda: f64) -> Sym3 {
        [
            self.len,
            self.my,
            -self.mx,
            self.qyy + lambda * self.txx,
            -self.qxy + lambda * self.txy,
            self.qxx + lambda * self.tyy,
        ]
    }
}

/// [`Moments`] about the coordinate origin in double-double, for prefix sums that can be
/// differenced and re-centred without cancellation.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct DdMoments {
    len: Dd,
    mx: Dd,
    my: Dd,
    qxx: Dd,
    qxy: Dd,
    qyy: Dd,
    txx: Dd,
    txy: Dd,
    tyy: Dd,
}

impl DdMoments {
    /// Moments `m` taken about the point `c`, moved to the origin (exactly up to ~2⁻¹⁰⁶).
    pub(crate) fn from_about(m: &Moments, c: Vec2) -> Self {
        let len = Dd::from_f64(m.len);
        let mx = Dd::from_f64(m.mx).add(Dd::product(m.len, c.x));
        let my = Dd::from_f64(m.my).add(Dd::product(m.len, c.y));
        // Q_O = Q_c + c m_cᵀ + m_c cᵀ + len c cᵀ.
        let qxx = Dd::from_f64(m.qxx)
            .add(Dd::product(2.0 * c.x, m.mx))
            .add(Dd::product(c.x, c.x).mul_f64(m.len));
        let qxy = Dd::from_f64(m.qxy)
            .add(Dd::product(c.x, m.my))
            .add(Dd::product(m.mx, c.y))
            .add(Dd::product(c.x, c.y).mul_f64(m.len));
        let qyy = Dd::from_f64(m.qyy)
            .add(Dd::product(2.0 * c.y, m.my))
            .add(Dd::product(c.y, c.y).mul_f64(m.len));
        Self {
            len,
            mx,
            my,
            qxx,
            qxy,
            qyy,
            txx: Dd::from_f64(m.txx),
            txy: Dd::from_f64(m.txy),
            tyy: Dd::from_f64(m.tyy),
        }
    }

    /// Sum.
    pub(crate) fn add(&self, o: &Self) -> Self {
        self.zip(o, Dd::add)
    }

    /// Difference.
    pub(crate) fn sub(&self, o: &Self) -> Self {
        self.zip(o, Dd::sub)
    }

    fn zip(&self, o: &Self, f: impl Fn(Dd, Dd) -> Dd) -> Self {
        Self {
            len: f(self.len, o.len),
            mx: f(self.mx, o.mx),
            my: f(self.my, o.my),
            qxx: f(self.qxx, o.qxx),
            qxy: f(self.qxy, o.qxy),
            qyy: f(self.qyy, o.qyy),
            txx: f(self.txx, o.txx),
            txy: f(self.txy, o.txy),
            tyy: f(self.tyy, o.tyy),
        }
    }

    /// Arc length.
    pub(crate) fn length(&self) -> f64 {
        self.len.to_f64()
    }

    /// First moment ∫σ ds about the origin.
    pub(crate) fn first_moment(&self) -> Vec2 {
        Vec2::new(self.mx.to_f64(), self.my.to_f64())
    }

    /// The moments about the point `p`, re-centred in double-double and then rounded: this is
    /// where a short arc far from the origin would otherwise lose everything.
    pub(crate) fn about(&self, p: Vec2) -> Moments {
        let mpx = self.mx.sub(self.len.mul_f64(p.x));
        let mpy = self.my.sub(self.len.mul_f64(p.y));
        // Q_p = Q − m pᵀ − p m_pᵀ.
        let qxx = self.qxx.sub(self.mx.add(mpx).mul_f64(p.x));
        let qyy = self.qyy.sub(self.my.add(mpy).mul_f64(p.y));
        let qxy = self.qxy.sub(self.mx.mul_f64(p.y)).sub(mpy.mul_f64(p.x));
        Moments {
            len: self.len.to_f64(),
            mx: mpx.to_f64(),
            my: mpy.to_f64(),
            qxx: qxx.to_f64(),
            qxy: qxy.to_f64(),
            qyy: qyy.to_f64(),
            txx: self.txx.to_f64(),
            txy: self.txy.to_f64(),
            tyy: self.tyy.to_f64(),
        }
    }
}

/// Expands a [`Sym3`] to a row-major 3×3 array.
#[inline(always)]
pub(crate) fn full(s: &Sym3) -> [[f64; 3]; 3] {
    [[s[0], s[1], s[2]], [s[1], s[3], s[4]], [s[2], s[4], s[5]]]
}

/// Product of two 3×3 matrices.
#[inline(always)]
pub(crate) fn mul3(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j])
    })
}

/// Matrix–vector product with a [`Sym3`].
#[inline(always)]
pub(crate) fn sym_mul_vec(s: &Sym3, v: [f64; 3]) -> [f64; 3] {
    [
        s[0] * v[0] + s[1] * v[1] + s[2] * v[2],
        s[1] * v[0] + s[3] * v[1] + s[4] * v[2],
        s[2] * v[0] + s[4] * v[1] + s[5] * v[2],
    ]
}

/// Compliance of the two arcs in parallel, S = (D_s⁻¹ + D_l⁻¹)⁻¹ = D_s − D_s Z D_s, where D_s is
/// the flexibility of the shorter arc and Z = (D_s + D_l)⁻¹ that of the whole loop about p.
/// With the shorter arc in front nothing cancels when p is close to q (mechanics.md, 3.4).
#[inline(always)]
pub(crate) fn parallel(d: &Sym3, z: &Sym3) -> Sym3 {
    let dm = full(d);
    let w = mul3(&full(z), &dm);
    // (D W)_ij, upper triangle only: the result is symmetric by construction.
    let dzd = |i: usize, j: usize| dm[i][0] * w[0][j] + dm[i][1] * w[1][j] + dm[i][2] * w[2][j];
    [
        d[0] - dzd(0, 0),
        d[1] - dzd(0, 1),
        d[2] - dzd(0, 2),
        d[3] - dzd(1, 1),
        d[4] - dzd(1, 2),
        d[5] - dzd(2, 2),
    ]
}

/// The 2×2 compliance `[xx, xy, yy]` of p and the couple at p per unit force, from the full
/// 3×3 compliance S: the force block in `Point`, its Schur complement on the couple (which
/// holds the tangent at p) in `Clamped`. `None` when the rotational compliance is not positive.
#[inline(always)]
pub(crate) fn reduce(s: &Sym3, model: ContactModel) -> Option<([f64; 3], [f64; 2])> {
    match model {
        ContactModel::Point => Some(([s[3], s[4], s[5]], [0.0, 0.0])),
        ContactModel::Clamped => {
            if !(s[0] > 0.0 && s[0].is_finite()) {
                return None;
            }
            let k = 1.0 / s[0];
            let cx = -s[1] * k;
            let cy = -s[2] * k;
            Some((
                [s[3] + s[1] * cx, s[4] + s[1] * cy, s[5] + s[2] * cy],
                [cx, cy],
            ))
        }
    }
}

/// The `Clamped` branch of [`reduce`] without the early return, for vectorised loops: the
/// same 2×2 compliance (same operations) and whether it is valid; garbage when it is not.
#[inline(always)]
pub(crate) fn reduce_clamped_unchecked(s: &Sym3) -> ([f64; 3], bool) {
    let ok = s[0] > 0.0 && s[0].is_finite();
    let k = 1.0 / s[0];
    let cx = -s[1] * k;
    let cy = -s[2] * k;
    ([s[3] + s[1] * cx, s[4] + s[1] * cy, s[5] + s[2] * cy], ok)
}

/// sin of the angle from u to B u, with u along ±ρ (the sign of u does not matter).
#[inline(always)]
pub(crate) fn sine(b: &[f64; 3], rx: f64, ry: f64) -> f64 {
    let vx = b[0] * rx + b[1] * ry;
    let vy = b[1] * rx + b[2] * ry;
    let den = ((vx * vx + vy * vy) * (rx * rx + ry * ry)).sqrt();
    let num = vx * ry - vy * rx;
    if den > 0.0 { num / den } else { 0.0 }
}

/// Inverse of a symmetric positive definite 3×3 matrix by Cholesky; `None` unless SPD.
pub(crate) fn spd_inverse(a: &Sym3) -> Option<Sym3> {
    let l00 = a[0].sqrt();
    if !(l00 > 0.0 && l00.is_finite()) {
        return None;
    }
    let l10 = a[1] / l00;
    let l20 = a[2] / l00;
    let d1 = a[3] - l10 * l10;
    if d1.is_nan() || d1 <= 0.0 {
        return None;
    }
    let l11 = d1.sqrt();
    let l21 = (a[4] - l20 * l10) / l11;
    let d2 = a[5] - l20 * l20 - l21 * l21;
    if d2.is_nan() || d2 <= 0.0 {
        return None;
    }
    let l22 = d2.sqrt();
    // Inverse of L (lower triangular), then A⁻¹ = L⁻ᵀ L⁻¹.
    let i00 = 1.0 / l00;
    let i11 = 1.0 / l11;
    let i22 = 1.0 / l22;
    let i10 = -l10 * i00 * i11;
    let i21 = -l21 * i11 * i22;
    let i20 = -(l20 * i00 + l21 * i10) * i22;
    let inv = [
        i00 * i00 + i10 * i10 + i20 * i20,
        i10 * i11 + i20 * i21,
        i20 * i22,
        i11 * i11 + i21 * i21,
        i21 * i22,
        i22 * i22,
    ];
    inv.iter().all(|v| v.is_finite()).then_some(inv)
}

/// Z(p) = D(p)⁻¹ from the inverse G of the loop's flexibility about its centroid g:
/// D(p) = A D(g) Aᵀ with A = [[1,0,0],[γ_y,1,0],[−γ_x,0,1]], γ = g − p, so
/// Z(p) = A⁻ᵀ G A⁻¹ (a well-conditioned inverse for every p).
#[inline]
pub(crate) fn loop_inverse_at(g_inv: &Sym3, gamma: Vec2) -> Sym3 {
    let ainv = [[1.0, 0.0, 0.0], [-gamma.y, 1.0, 0.0], [gamma.x, 0.0, 1.0]];
    let ainv_t = [[1.0, -gamma.y, gamma.x], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let z = mul3(&ainv_t, &mul3(&full(g_inv), &ainv));
    [z[0][0], z[0][1], z[0][2], z[1][1], z[1][2], z[2][2]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spd_inverse_inverts() {
        let a: Sym3 = [4.0, 1.0, -0.5, 3.0, 0.25, 2.0];
        let inv = spd_inverse(&a).unwrap();
        let p = mul3(&full(&a), &full(&inv));
        for (i, row) in p.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((v - want).abs() < 1e-15, "{i}{j}: {v}");
            }
        }
        assert!(spd_inverse(&[1.0, 2.0, 0.0, 1.0, 0.0, 1.0]).is_none());
    }

    #[test]
    fn parallel_equals_harmonic_sum() {
        let da: Sym3 = [2.0, 0.3, -0.1, 1.5, 0.2, 1.0];
        let db: Sym3 = [1.0, -0.2, 0.4, 2.5, -0.3, 3.0];
        let sum: Sym3 = std::array::from_fn(|k| da[k] + db[k]);
        let z = spd_inverse(&sum).unwrap();
        let s = parallel(&da, &z);
        let ka = spd_inverse(&da).unwrap();
        let kb = spd_inverse(&db).unwrap();
        let want = spd_inverse(&std::array::from_fn(|k| ka[k] + kb[k])).unwrap();
        for k in 0..6 {
            assert!(
                (s[k] - want[k]).abs() < 1e-14,
                "{k}: {} vs {}",
                s[k],
                want[k]
            );
        }
        // Symmetric in the two arcs.
        let zb = parallel(&db, &z);
        for k in 0..6 {
            assert!((s[k] - zb[k]).abs() < 1e-14);
        }
    }

    #[test]
    fn centring_in_double_double_matches_direct_centring() {
        // A short arc far from the origin. Dyadic coordinates make the direct reference exact.
        let c = Vec2::new(1024.0, -768.0);
        let e = 2f64.powi(-14);
        let nodes = [
            (0.125, 1.0, 0.25),
            (0.25, 2.0, -0.125),
            (0.1875, 3.0, 0.375),
        ];
        let p = c + Vec2::new(1.5 * e, 0.0625 * e);
        let mut about_c = Moments::default();
        let mut about_p = Moments::default();
        for &(w, x, y) in &nodes {
            let t = Vec2::new(0.6, 0.8);
            about_c.accumulate(w, Vec2::new(x * e, y * e), t);
            about_p.accumulate(w, c + Vec2::new(x * e, y * e) - p, t);
        }
        let via_origin = DdMoments::from_about(&about_c, c).about(p);
        let scale = about_p.qxx.abs() + about_p.qyy.abs();
        assert!((via_origin.qxx - about_p.qxx).abs() < 1e-14 * scale);
        assert!((via_origin.qxy - about_p.qxy).abs() < 1e-14 * scale);
        assert!((via_origin.qyy - about_p.qyy).abs() < 1e-14 * scale);
        let m_scale = about_p.mx.abs() + about_p.my.abs();
        assert!((via_origin.mx - about_p.mx).abs() < 1e-14 * m_scale);
        assert!((via_origin.my - about_p.my).abs() < 1e-14 * m_scale);
    }
}
