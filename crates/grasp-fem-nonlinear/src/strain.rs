//! Section V-D strains at one quadrature point, with exact first and second derivatives.
//!
//! Everything is written in terms of the local displacement jet y = (δ_u, δ_uu) ∈ R⁴ (derivatives
//! with respect to the curve parameter u of the mesh). With R_u = σ_u + δ_u, R_uu = σ_uu + δ_uu
//! and the parametric speed v = |σ_u|:
//! - ε11 = (|R_u|² − v²) / (2 v²) = ε + (ε² + φ²)/2, the Green strain of the middle curve;
//! - ζ11 = −(o (R_u × R_uu) / v³ − κ g), with o the orientation sign and g the stretch factor of
//!   [`Bending`].
//!
//! Both strains are quadratic in y, so the energy density is a quartic: its gradient and Hessian
//! are exact and cheap (see `docs/mechanics.md`, section 4).

// Index loops follow the 4 × 4 formulas.
#![allow(clippy::needless_range_loop)]

use grasp_geom::{Vec2, cross};

/// Which stretch factor multiplies the reference curvature in the bending strain ζ11.
///
/// Both choices are quadratic in the displacement (so the energy stays a quartic). They differ at
/// first order by κε (relative size h²κ²/12): the paper's form linearises to −φ' − κε.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Bending {
    /// The paper's ζ11 as printed, with φ = −(β' + κα): g = 1 + ε, the linear strain. It equals
    /// −(r' × r'' − κ(1 + ε)) exactly, but it is not invariant under a finite rigid rotation
    /// (a rotation by θ gives ζ11 = −κ(1 − cos θ)).
    Paper,
    /// g = |r'|² = 1 + 2 ε11, so ζ11 = −(r' × r'' − κ |r'|²) = −|r'|² (θ' − κ) with θ the angle
    /// of r': invariant under rigid motions, exactly the elastica's curvature change κ̃ − κ when
    /// the curve does not stretch, and linearising exactly to the paper's linear ζ = −φ' of (3).
    /// The default.
    #[default]
    Objective,
}

/// Reference geometry of the mesh at one quadrature point (dimensionless units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointGeometry {
    /// dσ/du.
    pub d1: Vec2,
    /// d²σ/du².
    pub d2: Vec2,
    /// Orientation sign o = t × n (+1 counter-clockwise, −1 clockwise).
    pub orientation: f64,
}

impl PointGeometry {
    /// Parametric speed v = |σ_u|.
    pub fn speed(&self) -> f64 {
        self.d1.norm()
    }

    /// Reference curvature κ = o (σ_u × σ_uu) / v³.
    pub fn curvature(&self) -> f64 {
        let v = self.speed();
        self.orientation * cross(&self.d1, &self.d2) / (v * v * v)
    }
}

/// A scalar that is quadratic in y: value, gradient and (constant) Hessian at the current y.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quadratic {
    /// Value.
    pub value: f64,
    /// Gradient with respect to y = (δ_u.x, δ_u.y, δ_uu.x, δ_uu.y).
    pub gradient: [f64; 4],
    /// Hessian with respect to y (independent of y).
    pub hessian: [[f64; 4]; 4],
}

impl Quadratic {
    /// Value at y + α d, as the coefficients (c0, c1, c2) of c0 + c1 α + c2 α².
    pub fn along(&self, d: &[f64; 4]) -> [f64; 3] {
        let c1 = dot4(&self.gradient, d);
        let mut c2 = 0.0;
        for a in 0..4 {
            c2 += d[a] * dot4(&self.hessian[a], d);
        }
        [self.value, c1, 0.5 * c2]
    }
}

fn dot4(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}

/// The two strains at one point for the displacement jet (δ_u, δ_uu).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Strains {
    /// ε11, the Green strain of the middle curve.
    pub membrane: Quadratic,
    /// ζ11, the change of curvature (1 / length).
    pub bending: Quadratic,
}

/// ε11 and ζ11 with their derivatives at the displacement jet `du` = δ_u, `duu` = δ_uu.
pub fn strains(geom: &PointGeometry, bending: Bending, du: Vec2, duu: Vec2) -> Strains {
    let v = geom.speed();
    let v2 = v * v;
    let v3 = v2 * v;
    let o = geom.orientation;
    let kappa = geom.curvature();
    let ru = geom.d1 + du;
    let ruu = geom.d2 + duu;

    // ε11 = (2 σ_u·δ_u + |δ_u|²) / (2 v²); computed from δ (not |R_u|² − v²) to keep precision.
    let eps = (geom.d1.dot(&du) + 0.5 * du.norm_squared()) / v2;
    let eps_grad = [ru.x / v2, ru.y / v2, 0.0, 0.0];
    let mut eps_hess = [[0.0; 4]; 4];
    eps_hess[0][0] = 1.0 / v2;
    eps_hess[1][1] = 1.0 / v2;
    let membrane = Quadratic {
        value: eps,
        gradient: eps_grad,
        hessian: eps_hess,
    };

    // Cross term C(y) − C(0) with C = R_u × R_uu, again written to avoid cancellation.
    let dc = cross(&geom.d1, &duu) + cross(&du, &geom.d2) + cross(&du, &duu);
    let c_grad = [ruu.y, -ruu.x, -ru.y, ru.x];
    let mut c_hess = [[0.0; 4]; 4];
    // ∂²(a × b)/∂a∂b = [[0, 1], [−1, 0]].
    c_hess[0][3] = 1.0;
    c_hess[1][2] = -1.0;
    c_hess[3][0] = 1.0;
    c_hess[2][1] = -1.0;

    // Stretch factor g − 1 and its derivatives.
    let (g1, g_grad, g_hess) = match bending {
        Bending::Paper => (
            geom.d1.dot(&du) / v2,
            [geom.d1.x / v2, geom.d1.y / v2, 0.0, 0.0],
            [[0.0; 4]; 4],
        ),
        Bending::Objective => {
            let mut h = eps_hess;
            h.iter_mut().flatten().for_each(|v| *v *= 2.0);
            (2.0 * eps, eps_grad.map(|v| 2.0 * v), h)
        }
    };

    // ζ11 = −o C / v³ + κ g, and at δ = 0 the two terms cancel: ζ11 = −o ΔC / v³ + κ (g − 1).
    let s = -o / v3;
    let zeta = s * dc + kappa * g1;
    let mut z_grad = [0.0; 4];
    let mut z_hess = [[0.0; 4]; 4];
    for a in 0..4 {
        z_grad[a] = s * c_grad[a] + kappa * g_grad[a];
        for b in 0..4 {
            z_hess[a][b] = s * c_hess[a][b] + kappa * g_hess[a][b];
        }
    }
    let bending = Quadratic {
        value: zeta,
        gradient: z_grad,
        hessian: z_hess,
    };
    Strains { membrane, bending }
}

/// Energy density per unit reference arc length, ½ ea ε11² + ½ ζ11² (bending stiffness 1), with
/// its gradient and Hessian with respect to y.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Density {
    /// Value.
    pub value: f64,
    /// Gradient with respect to y.
    pub gradient: [f64; 4],
    /// Hessian with respect to y.
    pub hessian: [[f64; 4]; 4],
}

/// Energy density of `strains` for the dimensionless axial stiffness `ea` = EA L² / EI.
pub fn density(strains: &Strains, ea: f64) -> Density {
    let e = &strains.membrane;
    let z = &strains.bending;
    let value = 0.5 * ea * e.value * e.value + 0.5 * z.value * z.value;
    let mut gradient = [0.0; 4];
    let mut hessian = [[0.0; 4]; 4];
    for a in 0..4 {
        gradient[a] = ea * e.value * e.gradient[a] + z.value * z.gradient[a];
        // The strains' Hessians are symmetric to the bit and products commute, so entry (b, a)
        // has the bits of entry (a, b): one triangle is formed and mirrored.
        for b in a..4 {
            let v = ea * (e.gradient[a] * e.gradient[b] + e.value * e.hessian[a][b])
                + z.gradient[a] * z.gradient[b]
                + z.value * z.hessian[a][b];
            hessian[a][b] = v;
            hessian[b][a] = v;
        }
    }
    Density {
        value,
        gradient,
        hessian,
    }
}

/// Increment of the energy density along y + α d as the coefficients of α¹ … α⁴.
pub fn density_increment_along(strains: &Strains, ea: f64, d: &[f64; 4]) -> [f64; 4] {
    increment_of_squares(strains.membrane.along(d), strains.bending.along(d), ea)
}

/// What the strains at one quadrature point need of the rest geometry there, computed once
/// per mesh (each as [`strains`] computes it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RestPoint {
    /// v² with v = |σ_u|.
    v2: f64,
    /// 1 / v².
    inv_v2: f64,
    /// Reference curvature κ.
    kappa: f64,
    /// −o / v³.
    s: f64,
    /// The point's quadrature weight in reference arc length, `weight` · v.
    pub ds: f64,
}

impl RestPoint {
    /// The rest geometry at a point of Gauss weight `weight` in the curve parameter.
    pub(crate) fn of(geom: &PointGeometry, weight: f64) -> Self {
        let v = geom.speed();
        let v2 = v * v;
        let v3 = v2 * v;
        Self {
            ds: weight * geom.speed(),
            v2,
            inv_v2: 1.0 / v2,
            kappa: geom.curvature(),
            s: -geom.orientation / v3,
        }
    }
}

/// The strains at one quadrature point in compact form: their values and gradients, and the
/// few distinct entries of their Hessians (which depend on the rest geometry only). The
/// Hessians' structure is that of [`strains`]: ε11's is diag(h, h, 0, 0) (so its gradient's
/// last two entries are 0 too); ζ11's has h_d on (0, 0) and (1, 1), h_c on (0, 3) and (3, 0),
/// −h_c on (1, 2) and (2, 1), zeros elsewhere.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct PointStrains {
    e: f64,
    e_grad: [f64; 2],
    e_hess: f64,
    z: f64,
    z_grad: [f64; 4],
    z_diag: f64,
    z_cross: f64,
}

/// [`strains`] in compact form, from the rest geometry computed once: every stored number
/// by the operations `strains` does on it, so the same bits.
#[inline]
pub(crate) fn point_strains(
    geom: &PointGeometry,
    rest: &RestPoint,
    bending: Bending,
    du: Vec2,
    duu: Vec2,
) -> PointStrains {
    let RestPoint {
        v2,
        inv_v2,
        kappa,
        s,
        ..
    } = *rest;
    let ru = geom.d1 + du;
    let ruu = geom.d2 + duu;
    let eps = (geom.d1.dot(&du) + 0.5 * du.norm_squared()) / v2;
    let e_grad = [ru.x / v2, ru.y / v2];
    let dc = cross(&geom.d1, &duu) + cross(&du, &geom.d2) + cross(&du, &duu);
    let c_grad = [ruu.y, -ruu.x, -ru.y, ru.x];
    let (g1, g_grad, g_diag) = match bending {
        Bending::Paper => (
            geom.d1.dot(&du) / v2,
            [geom.d1.x / v2, geom.d1.y / v2, 0.0, 0.0],
            0.0,
        ),
        Bending::Objective => (
            2.0 * eps,
            [2.0 * e_grad[0], 2.0 * e_grad[1], 2.0 * 0.0, 2.0 * 0.0],
            inv_v2 * 2.0,
        ),
    };
    let z = s * dc + kappa * g1;
    let z_grad: [f64; 4] = std::array::from_fn(|a| s * c_grad[a] + kappa * g_grad[a]);
    PointStrains {
        e: eps,
        e_grad,
        e_hess: inv_v2,
        z,
        z_grad,
        z_diag: s * 0.0 + kappa * g_diag,
        z_cross: s * 1.0 + kappa * 0.0,
    }
}

impl PointStrains {
    /// The compact form of the general strains (for tests).
    #[cfg(test)]
    pub(crate) fn from_strains(st: &Strains) -> Self {
        let (e, z) = (&st.membrane, &st.bending);
        Self {
            e: e.value,
            e_grad: [e.gradient[0], e.gradient[1]],
            e_hess: e.hessian[0][0],
            z: z.value,
            z_grad: z.gradient,
            z_diag: z.hessian[0][0],
            z_cross: z.hessian[0][3],
        }
    }

    /// [`density`] of these strains: the same sums with the Hessians' structural zeros left
    /// out, so the same values (a term that is a product with a zero changes nothing but the
    /// sign of a zero sum).
    #[inline]
    pub(crate) fn density(&self, ea: f64) -> Density {
        let (e, z) = (self.e, self.z);
        let eg = [self.e_grad[0], self.e_grad[1], 0.0, 0.0];
        let zg = &self.z_grad;
        let (eh, hd, hc) = (self.e_hess, self.z_diag, self.z_cross);
        let value = 0.5 * ea * e * e + 0.5 * z * z;
        let gradient = [
            ea * e * eg[0] + z * zg[0],
            ea * e * eg[1] + z * zg[1],
            z * zg[2],
            z * zg[3],
        ];
        let h00 = ea * (eg[0] * eg[0] + e * eh) + zg[0] * zg[0] + z * hd;
        let h01 = ea * (eg[0] * eg[1]) + zg[0] * zg[1];
        let h02 = zg[0] * zg[2];
        let h03 = zg[0] * zg[3] + z * hc;
        let h11 = ea * (eg[1] * eg[1] + e * eh) + zg[1] * zg[1] + z * hd;
        let h12 = zg[1] * zg[2] + z * (-hc);
        let h13 = zg[1] * zg[3];
        let h22 = zg[2] * zg[2];
        let h23 = zg[2] * zg[3];
        let h33 = zg[3] * zg[3];
        Density {
            value,
            gradient,
            hessian: [
                [h00, h01, h02, h03],
                [h01, h11, h12, h13],
                [h02, h12, h22, h23],
                [h03, h13, h23, h33],
            ],
        }
    }
}

/// What the exact line search needs of one quadrature point: its weight and its strains at
/// the current unknowns.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct LinePoint {
    /// Quadrature weight in reference arc length.
    pub ds: f64,
    pub strains: PointStrains,
}

impl LinePoint {
    /// [`density_increment_along`] from the stored strains: the same sums with the Hessians'
    /// structural zeros left out, so the same values (a zero term added to a sum changes
    /// nothing but the sign of a zero).
    pub(crate) fn density_increment_along(&self, ea: f64, d: &[f64; 4]) -> [f64; 4] {
        let p = &self.strains;
        let e_c1 = p.e_grad[0] * d[0] + p.e_grad[1] * d[1];
        let e_c2 = d[0] * (p.e_hess * d[0]) + d[1] * (p.e_hess * d[1]);
        let (hd, hc) = (p.z_diag, p.z_cross);
        let row = [
            hd * d[0] + hc * d[3],
            hd * d[1] - hc * d[2],
            -(hc * d[1]),
            hc * d[0],
        ];
        let z_c2 = d[0] * row[0] + d[1] * row[1] + d[2] * row[2] + d[3] * row[3];
        increment_of_squares(
            [p.e, e_c1, 0.5 * e_c2],
            [p.z, dot4(&p.z_grad, d), 0.5 * z_c2],
            ea,
        )
    }
}

/// ½ ea e(α)² + ½ z(α)² − (the same at α = 0) for the quadratics e, z given as (c0, c1, c2).
fn increment_of_squares(e: [f64; 3], z: [f64; 3], ea: f64) -> [f64; 4] {
    let sq = |c: [f64; 3]| {
        // c(α)² − c0² = 2c0c1 α + (c1² + 2c0c2) α² + 2c1c2 α³ + c2² α⁴.
        [
            2.0 * c[0] * c[1],
            c[1] * c[1] + 2.0 * c[0] * c[2],
            2.0 * c[1] * c[2],
            c[2] * c[2],
        ]
    };
    let se = sq(e);
    let sz = sq(z);
    std::array::from_fn(|k| 0.5 * ea * se[k] + 0.5 * sz[k])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geom() -> PointGeometry {
        PointGeometry {
            d1: Vec2::new(0.7, 0.3),
            d2: Vec2::new(-0.4, 0.9),
            orientation: 1.0,
        }
    }

    /// φ = −(β' + κα) makes the paper's printed ζ11 equal −(r' × r'' − κ(1 + ε)): checked here on
    /// an arc-length parametrised circle with a polynomial displacement field, written out with
    /// α, β exactly as in Section V-D.
    #[test]
    fn paper_zeta_matches_printed_formula_with_negative_phi() {
        let r: f64 = 1.7;
        let kappa = 1.0 / r;
        let s: f64 = 0.4;
        // α(s), β(s) and derivatives.
        let (a0, a1, a2) = (0.3 * s * s + 0.1, 0.6 * s, 0.6);
        let (b0, b1, b2) = (-0.2 * s * s * s + 0.05 * s, -0.6 * s * s + 0.05, -1.2 * s);
        let eps = a1 - kappa * b0;
        let phi = -(b1 + kappa * a0);
        let printed = (1.0 + eps) * (-b2 - 2.0 * kappa * a1 + kappa * kappa * b0)
            - phi * (a2 - 2.0 * kappa * b1 - kappa * kappa * a0);
        // The same field in Cartesian form on σ(s) = r (cos(s/r), sin(s/r)).
        let th = s / r;
        let t = Vec2::new(-th.sin(), th.cos());
        let n = Vec2::new(-th.cos(), -th.sin());
        // δ' = ε t + (β' + κα) n, δ'' = (ε' − κ(β' + κα)) t + ((β' + κα)' + κ ε) n.
        let a = 1.0 + eps;
        let b = b1 + kappa * a0;
        let eps_p = a2 - kappa * b1;
        let b_p = b2 + kappa * a1;
        let du = eps * t + b * n;
        let duu = (eps_p - kappa * b) * t + (b_p + kappa * eps) * n;
        let g = PointGeometry {
            d1: t,
            d2: kappa * n,
            orientation: 1.0,
        };
        let st = strains(&g, Bending::Paper, du, duu);
        assert!(
            (st.bending.value - printed).abs() < 1e-14,
            "{} vs {printed}",
            st.bending.value
        );
        assert!((st.membrane.value - (eps + 0.5 * (eps * eps + phi * phi))).abs() < 1e-15);
        // The other sign of φ is wrong at second order.
        let phi_plus = -phi;
        let wrong = (1.0 + eps) * (-b2 - 2.0 * kappa * a1 + kappa * kappa * b0)
            - phi_plus * (a2 - 2.0 * kappa * b1 - kappa * kappa * a0);
        assert!((wrong - printed).abs() > 1e-3);
        let _ = a;
    }

    /// The objective form linearises exactly to the paper's linear ζ = −β'' − κ'α − κα' of (3);
    /// the printed ζ11 linearises to that minus κε.
    #[test]
    fn linearisations_of_the_bending_strains() {
        let r = 1.3;
        let kappa = 1.0 / r;
        let g = PointGeometry {
            d1: Vec2::new(1.0, 0.0),
            d2: Vec2::new(0.0, kappa),
            orientation: 1.0,
        };
        let (t, n) = (Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0));
        // Jet of δ = α t + β n at one point: α, α', α'', β, β', β''.
        let (a0, a1, a2, b0, b1, b2) = (0.2, -0.3, 0.5, 0.1, 0.4, -0.7);
        let eps = a1 - kappa * b0;
        let b = b1 + kappa * a0;
        let du = eps * t + b * n;
        let duu = (a2 - kappa * b1 - kappa * b) * t + (b2 + kappa * a1 + kappa * eps) * n;
        let linear = -b2 - kappa * a1;
        let s = 1e-7;
        let obj = strains(&g, Bending::Objective, s * du, s * duu)
            .bending
            .value
            / s;
        let paper = strains(&g, Bending::Paper, s * du, s * duu).bending.value / s;
        assert!((obj - linear).abs() < 1e-6, "{obj} vs {linear}");
        assert!((paper - (linear - kappa * eps)).abs() < 1e-6, "{paper}");
    }

    #[test]
    fn rigid_rotation_strains() {
        // σ_u, σ_uu of a unit-speed circle of radius 2 at one point; rotate by θ.
        let kappa = 0.5;
        let t = Vec2::new(1.0, 0.0);
        let n = Vec2::new(0.0, 1.0);
        let g = PointGeometry {
            d1: t,
            d2: kappa * n,
            orientation: 1.0,
        };
        let th: f64 = 0.6;
        let rot = |v: Vec2| {
            Vec2::new(
                th.cos() * v.x - th.sin() * v.y,
                th.sin() * v.x + th.cos() * v.y,
            )
        };
        let du = rot(t) - t;
        let duu = rot(kappa * n) - kappa * n;
        let obj = strains(&g, Bending::Objective, du, duu);
        assert!(obj.membrane.value.abs() < 1e-15);
        assert!(obj.bending.value.abs() < 1e-15);
        let paper = strains(&g, Bending::Paper, du, duu);
        assert!((paper.bending.value + kappa * (1.0 - th.cos())).abs() < 1e-15);
    }

    /// The shortcuts of the assembly and the line search rest on the structure of the strains'
    /// Hessians: both symmetric to the bit (so the density Hessian may be formed as one
    /// triangle), with the sparsity [`LinePoint`] assumes. And the line search's increment from
    /// the stored strains equals the general one to the bit, for both bendings, on points of
    /// both orientations and on jets with zero components.
    #[test]
    fn stored_strains_give_the_general_increment_to_the_bit() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % 20_001) as f64 / 10_000.0 - 1.0
        };
        for case in 0..400 {
            let g = PointGeometry {
                d1: Vec2::new(1.0 + 0.5 * next(), 0.5 * next()),
                d2: Vec2::new(3.0 * next(), 3.0 * next()),
                orientation: if case % 2 == 0 { 1.0 } else { -1.0 },
            };
            let zero_some = |v: f64, k: usize| if case % 5 == k { 0.0 } else { v };
            let du = Vec2::new(zero_some(0.1 * next(), 1), 0.1 * next());
            let duu = Vec2::new(0.3 * next(), zero_some(0.3 * next(), 2));
            let d = [next(), zero_some(next(), 3), next(), zero_some(next(), 4)];
            for b in [Bending::Paper, Bending::Objective] {
                let st = strains(&g, b, du, duu);
                for q in [&st.membrane, &st.bending] {
                    for i in 0..4 {
                        for j in 0..4 {
                            assert_eq!(q.hessian[i][j].to_bits(), q.hessian[j][i].to_bits());
                        }
                    }
                }
                let (e, z) = (&st.membrane.hessian, &st.bending.hessian);
                for i in 0..4 {
                    for j in 0..4 {
                        let want_e = if i == j && i < 2 { e[0][0] } else { 0.0 };
                        assert_eq!(e[i][j], want_e, "{b:?} e {i}{j}");
                        let want_z = match (i, j) {
                            (0, 0) | (1, 1) => z[0][0],
                            (0, 3) | (3, 0) => z[0][3],
                            (1, 2) | (2, 1) => -z[0][3],
                            _ => 0.0,
                        };
                        assert_eq!(z[i][j], want_z, "{b:?} z {i}{j}");
                    }
                }
                assert_eq!(st.membrane.gradient[2..], [0.0, 0.0]);
                let want = density_increment_along(&st, 50.0, &d);
                let compact = PointStrains::from_strains(&st);
                let line = LinePoint {
                    ds: 0.3,
                    strains: compact,
                };
                assert_eq!(line.density_increment_along(50.0, &d), want, "{b:?} {case}");
                // The compact strains from the rest geometry computed once are the general
                // ones, and so is their density.
                assert_eq!(
                    point_strains(&g, &RestPoint::of(&g, 1.0), b, du, duu),
                    compact
                );
                assert_eq!(compact.density(50.0), density(&st, 50.0), "{b:?} {case}");
            }
        }
    }

    #[test]
    fn density_derivatives_match_central_differences() {
        let g = geom();
        let y0 = [0.05, -0.02, 0.13, 0.07];
        let eval = |y: &[f64; 4], b: Bending| {
            density(
                &strains(&g, b, Vec2::new(y[0], y[1]), Vec2::new(y[2], y[3])),
                50.0,
            )
        };
        for b in [Bending::Paper, Bending::Objective] {
            let d0 = eval(&y0, b);
            let h = 1e-5;
            for a in 0..4 {
                let mut yp = y0;
                let mut ym = y0;
                yp[a] += h;
                ym[a] -= h;
                let (dp, dm) = (eval(&yp, b), eval(&ym, b));
                let fd = (dp.value - dm.value) / (2.0 * h);
                assert!(
                    (fd - d0.gradient[a]).abs() < 1e-8 * (1.0 + fd.abs()),
                    "{b:?} g{a}"
                );
                for c in 0..4 {
                    let fd = (dp.gradient[c] - dm.gradient[c]) / (2.0 * h);
                    let want = d0.hessian[a][c];
                    assert!(
                        (fd - want).abs() < 1e-7 * (1.0 + want.abs()),
                        "{b:?} h{a}{c}"
                    );
                }
            }
            // The quartic along a direction is exact.
            let st = strains(&g, b, Vec2::new(y0[0], y0[1]), Vec2::new(y0[2], y0[3]));
            let d = [0.3, -0.1, 0.2, 0.4];
            let c = density_increment_along(&st, 50.0, &d);
            for alpha in [0.5, -1.3, 2.0] {
                let y: [f64; 4] = std::array::from_fn(|k| y0[k] + alpha * d[k]);
                let want = eval(&y, b).value - d0.value;
                let got = c[0] * alpha
                    + c[1] * alpha.powi(2)
                    + c[2] * alpha.powi(3)
                    + c[3] * alpha.powi(4);
                assert!((got - want).abs() < 1e-13 * (1.0 + want.abs()));
            }
        }
    }
}
