//! Strains (2), (3) of the paper at a quadrature point and the element stiffness of energy (4).
//!
//! In Cartesian form (`docs/mechanics.md` §1): with δ_s = dδ/ds,
//! ε = t · δ_s (= α' − κβ), φ = n · δ_s (= β' + κα), ζ = −φ' = κ ε − n · δ_ss
//! (= −β'' − κ'α − κα'). The element integrates EA ε² + EI ζ² over the element.

use grasp_geom::Vec2;
use nalgebra::SMatrix;

use super::mesh::QuadraturePoint;

/// Row vectors (over the 8 local dofs `δ_{first+r}.x, .y`, r = 0..4) of ε, φ and ζ at a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrainRows {
    /// Extensional strain ε.
    pub stretch: [f64; 8],
    /// Tangent rotation φ.
    pub rotation: [f64; 8],
    /// Change of curvature ζ.
    pub bending: [f64; 8],
}

/// Strain rows at a quadrature point, with lengths measured in units of `length_scale`
/// (so derivatives are multiplied by it and curvature too).
pub fn strain_rows(q: &QuadraturePoint, length_scale: f64) -> StrainRows {
    let g = &q.geometry;
    let (t, n) = (g.tangent, g.normal);
    let kappa = g.curvature * length_scale;
    let mut rows = StrainRows {
        stretch: [0.0; 8],
        rotation: [0.0; 8],
        bending: [0.0; 8],
    };
    for r in 0..4 {
        let d1 = q.basis[1][r] * length_scale;
        let d2 = q.basis[2][r] * length_scale * length_scale;
        let put = |row: &mut [f64; 8], v: Vec2| {
            row[2 * r] = v.x;
            row[2 * r + 1] = v.y;
        };
        put(&mut rows.stretch, t * d1);
        put(&mut rows.rotation, n * d1);
        put(&mut rows.bending, t * (kappa * d1) - n * d2);
    }
    rows
}

/// Strains ε, φ, ζ at a quadrature point from the 8 local dof values.
pub fn strains(q: &QuadraturePoint, local: &[f64; 8], length_scale: f64) -> (f64, f64, f64) {
    let rows = strain_rows(q, length_scale);
    let dot = |row: &[f64; 8]| row.iter().zip(local).map(|(a, b)| a * b).sum::<f64>();
    (dot(&rows.stretch), dot(&rows.rotation), dot(&rows.bending))
}

/// Element stiffness (8 × 8) contribution of one quadrature point:
/// `w (EA ε_rowᵀ ε_row + EI ζ_rowᵀ ζ_row)`, in units where lengths are over `length_scale`.
pub fn point_stiffness(
    q: &QuadraturePoint,
    axial: f64,
    bending: f64,
    length_scale: f64,
) -> SMatrix<f64, 8, 8> {
    let rows = strain_rows(q, length_scale);
    let e = SMatrix::<f64, 1, 8>::from_row_slice(&rows.stretch);
    let z = SMatrix::<f64, 1, 8>::from_row_slice(&rows.bending);
    let w = q.weight / length_scale;
    (e.transpose() * e) * (w * axial) + (z.transpose() * z) * (w * bending)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::low_level::assembly::assemble_stiffness;
    use crate::fem::low_level::mesh::{ContactKnot, Mesh};
    use grasp_geom::{Contour, CubicBSpline};

    fn mesh() -> Mesh {
        let pts = [
            (0.0, 0.0),
            (3.0, 0.5),
            (4.0, 3.0),
            (1.0, 2.0),
            (-1.0, 2.5),
            (-1.5, 1.0),
        ];
        let pts: Vec<Vec2> = pts.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
        let user = Contour::new(CubicBSpline::new(pts).unwrap()).unwrap();
        Mesh::new(&user, 20).unwrap()
    }

    fn dofs(m: usize) -> Vec<f64> {
        (0..2 * m)
            .map(|i| 0.01 * ((i * 7 + 3) as f64).sin())
            .collect()
    }

    #[test]
    fn cartesian_strains_equal_the_papers_tangential_normal_forms() {
        // ε = α' − κβ, φ = β' + κα, ζ = −β'' − κ'α − κα' with α = t·δ, β = n·δ, by central
        // differences in arc length on the mesh curve.
        let mesh = mesh();
        let basis = mesh
            .basis_with_contacts(&[ContactKnot {
                u: 7.5,
                multiplicity: 2,
            }])
            .unwrap();
        let disc = mesh.discretise(basis);
        let x = dofs(disc.n_blocks());
        let c = mesh.contour();
        let m = disc.n_blocks();
        for q in disc.points().iter().step_by(37) {
            let s = c.arc_length_at(q.u);
            let ab = |s: f64| {
                let g = c.at(s);
                let d = disc.displacement(&x, g.u);
                (g.tangent.dot(&d), g.normal.dot(&d))
            };
            let h = 2e-4;
            let (a0, b0) = ab(s);
            let (ap, bp) = ab(s + h);
            let (am, bm) = ab(s - h);
            let (a1, b1) = ((ap - am) / (2.0 * h), (bp - bm) / (2.0 * h));
            let b2 = (bp - 2.0 * b0 + bm) / (h * h);
            let g = c.at(s);
            let local: [f64; 8] = std::array::from_fn(|i| x[2 * ((q.first + i / 2) % m) + i % 2]);
            let (eps, phi, zeta) = strains(q, &local, 1.0);
            // Central differences: O(h²) truncation, O(ε/h²) rounding in the second one.
            let scale = local.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let e1 = (eps - (a1 - g.curvature * b0)).abs();
            let e2 = (phi - (b1 + g.curvature * a0)).abs();
            let paper = -b2 - g.curvature_rate * a0 - g.curvature * a1;
            let e3 = (zeta - paper).abs();
            assert!(
                e1 < 1e-5 * scale && e2 < 1e-5 * scale && e3 < 1e-4 * scale,
                "{e1} {e2} {e3}"
            );
        }
    }

    #[test]
    fn stiffness_is_integrated_to_rounding() {
        let mesh = mesh();
        let basis = mesh
            .basis_with_contacts(&[ContactKnot {
                u: 3.3,
                multiplicity: 2,
            }])
            .unwrap();
        let l = mesh.contour().perimeter();
        let k1 = assemble_stiffness(&mesh.discretise(basis.clone()), 1e5, l);
        let k4 = assemble_stiffness(&mesh.discretise_refined(basis, 4), 1e5, l);
        let n = 2 * k1.n_blocks();
        let (mut diff, mut big) = (0.0f64, 0.0f64);
        for i in 0..n {
            for j in 0..n {
                diff = diff.max((k1.entry(i, j) - k4.entry(i, j)).abs());
                big = big.max(k4.entry(i, j).abs());
            }
        }
        assert!(diff < 1e-12 * big, "{diff} vs {big}");
    }
}
