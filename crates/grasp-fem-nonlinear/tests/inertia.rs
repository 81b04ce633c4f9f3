//! The inertia of the KKT factorisation against a dense symmetric eigen-decomposition of the
//! reduced Hessian, computed here from the public Hessian and constraint rows with nalgebra.

use grasp_fem_linear::Material;
use grasp_fem_nonlinear::{NewtonParams, NonlinearModel, Squeeze, Support};
use grasp_geom::{Circle, Contour, CubicBSpline, Vec2};
use nalgebra::DMatrix;

const R: f64 = 4e-3;

fn material() -> Material {
    Material::new(1e6, 1e-4, 1e-4).unwrap()
}

fn ring() -> Contour {
    Contour::new(Circle::new(Vec2::zeros(), R).unwrap()).unwrap()
}

fn blob() -> Contour {
    let pts = [
        (0.0, 0.0),
        (6.0, -1.0),
        (11.0, 1.5),
        (10.0, 6.0),
        (5.0, 8.5),
        (0.5, 6.5),
        (-1.5, 3.0),
    ];
    let pts: Vec<Vec2> = pts.iter().map(|&(x, y)| 1e-3 * Vec2::new(x, y)).collect();
    Contour::new(CubicBSpline::interpolating(&pts).unwrap()).unwrap()
}

/// Eigenvalues (ascending) of Zᵀ H Z with Z an orthonormal basis of the null space of C.
fn reduced_spectrum(sq: &Squeeze, x: &[f64]) -> Vec<f64> {
    let n = sq.dof_count();
    let mut h = DMatrix::<f64>::zeros(n, n);
    for (i, j, v) in sq.hessian_triplets(x) {
        h[(i, j)] += v;
    }
    let rows = sq.constraint_rows();
    let mut c = DMatrix::<f64>::zeros(rows.len(), n);
    for (k, r) in rows.iter().enumerate() {
        for &(i, v) in r {
            c[(k, i)] += v;
        }
    }
    // Null space of C: eigenvectors of CᵀC with eigenvalue zero (C has full row rank).
    let ctc = c.transpose() * &c;
    let eig = ctc.symmetric_eigen();
    let top = eig.eigenvalues.amax();
    let null: Vec<usize> = (0..n)
        .filter(|&i| eig.eigenvalues[i] <= 1e-12 * top)
        .collect();
    assert_eq!(null.len(), n - rows.len(), "C must have full row rank");
    let z = DMatrix::from_fn(n, null.len(), |i, k| eig.eigenvectors[(i, null[k])]);
    let reduced = z.transpose() * h * &z;
    let reduced = 0.5 * (&reduced + reduced.transpose());
    let mut ev: Vec<f64> = reduced
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .copied()
        .collect();
    ev.sort_by(f64::total_cmp);
    ev
}

/// Checks the factorisation's count against the dense spectrum, with shifts placed halfway
/// between consecutive eigenvalues so that the expected count is exactly 0, 1, 2, 3.
fn check(sq: &Squeeze, x: &[f64]) {
    let ev = reduced_spectrum(sq, x);
    let here = ev.iter().filter(|v| **v < 0.0).count();
    assert_eq!(sq.negative_eigenvalues(x, 0.0).unwrap(), here, "{ev:?}");
    // Shifting H by σ I shifts the spectrum of Zᵀ(H + σI)Z by σ (Z orthonormal).
    let scale = ev.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut tried = 0;
    for want in 0..4usize {
        let (below, above) = if want == 0 {
            (ev[0] - (ev[1] - ev[0]), ev[0])
        } else {
            (ev[want - 1], ev[want])
        };
        if above - below < 1e-9 * scale {
            continue; // a (near-)double eigenvalue: no shift separates it
        }
        let sigma = -0.5 * (below + above);
        let got = sq.negative_eigenvalues(x, sigma).unwrap();
        assert_eq!(got, want, "shift {sigma:e}, spectrum {:?}", &ev[..6]);
        tried += 1;
    }
    assert!(tried >= 3, "{:?}", &ev[..6]);
}

#[test]
fn inertia_matches_dense_eigenvalues_at_rest_and_under_load() {
    let ei = material().bending_stiffness();
    for support in [Support::Clamped, Support::Point, Support::MeanRotation] {
        for (contour, s_q, s_p) in [(ring(), 0.75, 0.25), (blob(), 0.05, 0.52)] {
            let l = contour.perimeter();
            let sq = NonlinearModel::new(contour, material(), 16, support)
                .unwrap()
                .squeeze(s_q * l, s_p * l)
                .unwrap();
            check(&sq, &vec![0.0; sq.dof_count()]);
            let f = 0.5 * ei / (R * R);
            let sol = sq.solve(f, &NewtonParams::default()).unwrap();
            check(&sq, &sol.dofs);
        }
    }
}

#[test]
fn inertia_counts_the_unstable_modes_of_the_symmetric_ring_branch() {
    // Without stability checks or branch switching, Newton keeps the ring's mirror symmetry
    // (the gradient is symmetric and so is every step), so it follows the symmetric branch
    // past its bifurcations: stable at P R²/EI = 1, one sway mode unstable at 4, two at 16.
    let ei = material().bending_stiffness();
    let l = ring().perimeter();
    let sq = NonlinearModel::new(ring(), material(), 24, Support::Clamped)
        .unwrap()
        .squeeze(0.75 * l, 0.25 * l)
        .unwrap();
    let params = NewtonParams {
        check_stability: false,
        switch_branches: false,
        ..Default::default()
    };
    for (load, want) in [(1.0, 0usize), (4.0, 1), (16.0, 2)] {
        let sol = sq.solve(load * ei / (R * R), &params).unwrap();
        let ev = reduced_spectrum(&sq, &sol.dofs);
        assert_eq!(
            ev.iter().filter(|v| **v < 0.0).count(),
            want,
            "{:?}",
            &ev[..4]
        );
        assert_eq!(sq.negative_eigenvalues(&sol.dofs, 0.0).unwrap(), want);
        check(&sq, &sol.dofs);
    }
}
