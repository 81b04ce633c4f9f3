//! Structural properties of the linear FEM: null space of K, linearity, Clapeyron, symmetry of
//! B, rigid-motion, mirror and scale invariance, swap symmetry in `Clamped`, moment balance of
//! the reaction couples, the O(N) sweep against the paper's dense inverse, and typed errors.

use grasp_fem_linear::fem::low_level::dense::DenseReference;
use grasp_fem_linear::fem::{FemEngine, SweepSpace};
use grasp_fem_linear::{Compliance, ContactModel, FemError, LinearEngine, Material};
use grasp_geom::{Contour, CubicBSpline, Curve, Ellipse, RigidMotion, Vec2, cross};
use nalgebra::{DMatrix, Matrix2};
use proptest::prelude::*;

fn material() -> Material {
    Material::new(1e6, 1e-4, 1e-4).unwrap()
}

fn ellipse() -> Contour {
    Contour::new(Ellipse::new(Vec2::zeros(), 0.012, 0.007).unwrap()).unwrap()
}

fn blob() -> Contour {
    let pts = [
        (0.0, 0.0),
        (3.0, 0.5),
        (4.0, 3.0),
        (1.0, 2.0),
        (-1.0, 2.5),
        (-1.5, 1.0),
    ];
    let pts: Vec<Vec2> = pts.iter().map(|&(x, y)| Vec2::new(x, y) * 4e-3).collect();
    Contour::new(CubicBSpline::new(pts).unwrap()).unwrap()
}

fn close(a: &Matrix2<f64>, b: &Matrix2<f64>, rel: f64) -> bool {
    (a - b).norm() <= rel * b.norm()
}

#[test]
fn stiffness_null_space_is_exactly_the_rigid_motions() {
    // The default C¹ space holds the C² one, so it has the same three rigid motions.
    let fem = FemEngine::new(blob(), material(), ContactModel::Clamped, 16).unwrap();
    let k = fem.uniform_stiffness();
    assert_eq!(k.n_blocks(), 32);
    let dense = DMatrix::from_fn(64, 64, |i, j| k.entry(i, j));
    let mut ev: Vec<f64> = dense
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .copied()
        .collect();
    ev.sort_by(f64::total_cmp);
    let top = ev[ev.len() - 1];
    assert!(
        ev[..3].iter().all(|v| v.abs() < 1e-11 * top),
        "{:?}",
        &ev[..4]
    );
    assert!(ev[3] > 1e-8 * top, "fourth eigenvalue {} vs {top}", ev[3]);
    let fem = FemEngine::with_space(
        blob(),
        material(),
        ContactModel::Clamped,
        16,
        SweepSpace::Spline,
    )
    .unwrap();
    let k = fem.uniform_stiffness();
    let m = k.n_blocks();
    let dense = DMatrix::from_fn(2 * m, 2 * m, |i, j| k.entry(i, j));
    assert!((&dense - dense.transpose()).norm() <= 1e-14 * dense.norm());
    let eig = dense.symmetric_eigen();
    let mut ev: Vec<f64> = eig.eigenvalues.iter().copied().collect();
    ev.sort_by(f64::total_cmp);
    let top = ev[ev.len() - 1];
    assert!(
        ev[..3].iter().all(|v| v.abs() < 1e-11 * top),
        "{:?}",
        &ev[..4]
    );
    assert!(ev[3] > 1e-8 * top, "fourth eigenvalue {} vs {top}", ev[3]);
    // The rigid motions themselves: translations, and the rotation J P_j of the geometry's
    // control points (the uniform space is the geometry's space).
    let Curve::BSpline(spline) = fem.mesh().contour().curve() else {
        unreachable!()
    };
    let l = fem.length_scale();
    let rot: Vec<f64> = spline
        .control_points()
        .iter()
        .flat_map(|p| [-p.y / l, p.x / l])
        .collect();
    let tx: Vec<f64> = (0..m).flat_map(|_| [1.0, 0.0]).collect();
    for v in [rot, tx] {
        let kv = k.mul_vec(&v);
        let norm = kv.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!(norm < 1e-10 * top, "{norm}");
    }
}

#[test]
fn solution_is_linear_in_the_force_and_obeys_clapeyron() {
    for model in [ContactModel::Clamped, ContactModel::Point] {
        let c = blob();
        let l = c.perimeter();
        let fem = FemEngine::new(c, material(), model, 48).unwrap();
        let a = fem.solve(0.13 * l, 0.58 * l, 1e-4).unwrap();
        let b = fem.solve(0.13 * l, 0.58 * l, 3.7e-4).unwrap();
        let (da, db) = (a.displacement_p(), b.displacement_p());
        assert!((db - 3.7 * da).norm() < 1e-12 * db.norm());
        let s = 0.81 * l;
        let (ea, eb) = (a.displacement_at(s).unwrap(), b.displacement_at(s).unwrap());
        assert!((eb - 3.7 * ea).norm() < 1e-12 * eb.norm());
        for sol in [&a, &b] {
            let clapeyron = 0.5 * sol.load().dot(&sol.displacement_p());
            assert!((sol.strain_energy() / clapeyron - 1.0).abs() < 1e-9);
            // The compliance predicts the solve's δ_p.
            let pred = sol.compliance().matrix * sol.load();
            assert!((pred - sol.displacement_p()).norm() < 1e-10 * pred.norm());
            assert!(sol.displacement_q().norm() < 1e-10 * pred.norm());
        }
    }
}

#[test]
fn compliance_is_symmetric_positive_definite_and_couples_balance_moments() {
    for model in [ContactModel::Clamped, ContactModel::Point] {
        let c = blob();
        let l = c.perimeter();
        let fem = FemEngine::new(c, material(), model, 40).unwrap();
        for (a, b) in [(0.05, 0.5), (0.3, 0.91), (0.7, 0.2)] {
            let comp = fem.compliance(a * l, b * l).unwrap();
            let m = comp.matrix;
            assert!((m[(0, 1)] - m[(1, 0)]).abs() < 1e-10 * m.norm(), "{m}");
            assert!(m[(0, 0)] > 0.0 && m.determinant() > 0.0);
            // Moment balance about q of the loads F at p and the couples: (p − q) × F +
            // M_q + M_p = 0 for every F, on the mesh's own geometry (O(h⁴) from the user's).
            let fin = fem.fixed_finger(a * l).unwrap().compliance(b * l).unwrap();
            for cc in [&comp, &fin] {
                let d = cc.p - cc.q;
                for f in [Vec2::x(), Vec2::y()] {
                    let residual = cross(&d, &f) + cc.couple_q.dot(&f) + cc.couple_p.dot(&f);
                    assert!(residual.abs() < 1e-6 * d.norm(), "{model:?} {residual}");
                }
            }
            assert!(comp.moves_toward_q());
        }
    }
}

#[test]
fn clamped_relation_is_swap_symmetric() {
    // With both tangents held, swapping the roles of p and q changes the field by a rigid
    // translation only, so B(p; q) = B(q; p), in the pair solve and in the uniform sweep.
    let c = blob();
    let l = c.perimeter();
    let fem = FemEngine::new(c, material(), ContactModel::Clamped, 40).unwrap();
    let (a, b) = (0.17 * l, 0.64 * l);
    let pq = fem.compliance(a, b).unwrap();
    let qp = fem.compliance(b, a).unwrap();
    assert!(
        close(&pq.matrix, &qp.matrix, 1e-9),
        "{} vs {}",
        pq.matrix,
        qp.matrix
    );
    let h = l / 40.0;
    let s1 = fem
        .fixed_finger(5.0 * h)
        .unwrap()
        .compliance(23.0 * h)
        .unwrap();
    let s2 = fem
        .fixed_finger(23.0 * h)
        .unwrap()
        .compliance(5.0 * h)
        .unwrap();
    assert!(close(&s1.matrix, &s2.matrix, 1e-9));
    // The couples swap too.
    assert!(
        (pq.couple_q + qp.couple_p).norm() < 1e-8 * pq.couple_q.norm().max(1e-30) || {
            (pq.couple_q - qp.couple_p).norm() < 1e-8 * pq.couple_q.norm()
        }
    );
}

#[test]
fn rigid_motion_and_scale_leave_the_mechanics_unchanged() {
    let motion = RigidMotion {
        angle: 0.7,
        translation: Vec2::new(0.3, -1.2),
    };
    for model in [ContactModel::Clamped, ContactModel::Point] {
        let c = blob();
        let moved = c.transformed(&motion).unwrap();
        let l = c.perimeter();
        let fem = FemEngine::new(c.clone(), material(), model, 32).unwrap();
        let fem2 = FemEngine::new(moved, material(), model, 32).unwrap();
        let (a, b) = (0.21 * l, 0.77 * l);
        let x = fem.compliance(a, b).unwrap();
        let y = fem2.compliance(a, b).unwrap();
        let (s, co) = motion.angle.sin_cos();
        let r = Matrix2::new(co, -s, s, co);
        assert!(close(&y.matrix, &(r * x.matrix * r.transpose()), 1e-9));
        assert!((y.couple_q - r * x.couple_q).norm() < 1e-9 * x.couple_q.norm());
        // Same shape with every length scaled (material too): B scales as 1/λ. A power of two
        // is exact in binary, so the dimensionless systems coincide to rounding; λ = 1000 (m to
        // mm) perturbs the input by rounding, amplified by the condition number (~1e7 here).
        for (lambda, tol) in [(1024.0, 1e-13), (1e3, 1e-8)] {
            let pts: Vec<Vec2> = match c.curve() {
                Curve::BSpline(sp) => sp.control_points().iter().map(|p| p * lambda).collect(),
                _ => unreachable!(),
            };
            let big = Contour::new(CubicBSpline::new(pts).unwrap()).unwrap();
            let mat = Material::new(1e6, 1e-4 * lambda, 1e-4 * lambda).unwrap();
            let fem3 = FemEngine::new(big, mat, model, 32).unwrap();
            let z = fem3.compliance(a * lambda, b * lambda).unwrap();
            let rel = (z.matrix * lambda - x.matrix).norm() / x.matrix.norm();
            assert!(rel < tol, "{model:?}: scale {lambda} changes B by {rel:e}");
        }
    }
}

#[test]
fn mirror_symmetric_shape_gives_mirror_symmetric_compliance_and_grasps() {
    // The ellipse is symmetric about the x-axis, s ↦ L − s; the mesh samples are too.
    let c = ellipse();
    let l = c.perimeter();
    let mirror = Matrix2::new(1.0, 0.0, 0.0, -1.0);
    for model in [ContactModel::Clamped, ContactModel::Point] {
        let fem = FemEngine::new(c.clone(), material(), model, 40).unwrap();
        let (a, b) = (0.07 * l, 0.38 * l);
        let x = fem.compliance(a, b).unwrap();
        let y = fem.compliance(l - a, l - b).unwrap();
        assert!(close(&y.matrix, &(mirror * x.matrix * mirror), 1e-9));
        // Grasps by symmetry (u an eigenvector of B, the Section V-C test; δ_p toward q and p̃
        // on the segment): in both models the chords along the mirror line (mirror fixes both
        // contacts); in `Clamped` also every chord perpendicular to it (mirror swaps p and q,
        // and the `Clamped` relation is swap-symmetric).
        let mut grasps = vec![(0.0, 0.5 * l), (0.25 * l, 0.75 * l)];
        if model == ContactModel::Clamped {
            grasps.push((a, l - a));
            grasps.push((0.31 * l, 0.69 * l));
        }
        for (sq, sp) in grasps {
            let comp = fem.compliance(sq, sp).unwrap();
            assert!(
                comp.g2_sine().abs() < 1e-9,
                "{model:?} {sq} {sp}: {}",
                comp.g2_sine()
            );
            let eig = comp.matrix.symmetric_eigen();
            let u = comp.direction();
            let best = (0..2)
                .map(|i| cross(&eig.eigenvectors.column(i).into(), &u).abs())
                .fold(1.0, f64::min);
            assert!(best < 1e-9);
            // With the paper's E, w, h a micronewton already rotates the tangents by ~1 rad:
            // linear theory is out of range and the solution says so (without refusing).
            let big = fem.solve(sq, sp, 1e-6).unwrap();
            assert!(!big.within_linear_range(), "{}", big.max_rotation());
            let sol = fem.solve(sq, sp, 1e-12).unwrap();
            assert!(sol.within_linear_range());
            assert!(sol.satisfies_g2(1e-9));
            assert!(sol.displacement_p().dot(&u) > 0.0);
            assert!(sol.displacement_p().norm() < (comp.q - comp.p).norm());
        }
        // And a chord that is not a grasp fails (G2).
        let off = fem.solve(a, 0.42 * l, 1e-12).unwrap();
        assert!(!off.satisfies_g2(1e-6));
    }
}

#[test]
fn bad_input_gives_typed_errors() {
    let c = ellipse();
    let l = c.perimeter();
    let bad = Material {
        youngs_modulus: -1.0,
        width: 1e-4,
        height: 1e-4,
    };
    assert!(matches!(
        FemEngine::new(c.clone(), bad, ContactModel::Clamped, 32),
        Err(FemError::InvalidMaterial {
            name: "youngs_modulus",
            ..
        })
    ));
    let nan_h = Material {
        youngs_modulus: 1e6,
        width: 1e-4,
        height: f64::NAN,
    };
    assert!(matches!(
        FemEngine::new(c.clone(), nan_h, ContactModel::Point, 32),
        Err(FemError::InvalidMaterial { name: "height", .. })
    ));
    assert!(matches!(
        FemEngine::new(c.clone(), material(), ContactModel::Clamped, 5),
        Err(FemError::TooFewElements { got: 5, .. })
    ));
    let fem = FemEngine::new(c, material(), ContactModel::Clamped, 32).unwrap();
    for f in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            fem.solve(0.0, 0.5 * l, f),
            Err(FemError::InvalidForce { .. })
        ));
    }
    assert!(matches!(
        fem.compliance(0.3 * l, 0.3 * l),
        Err(FemError::CoincidentContacts { .. })
    ));
    assert!(matches!(
        fem.compliance(0.3 * l, 1.3 * l),
        Err(FemError::CoincidentContacts { .. })
    ));
    assert!(matches!(
        fem.compliance(f64::NAN, 0.3),
        Err(FemError::NonFinite { .. })
    ));
    assert!(fem.fixed_finger(f64::INFINITY).is_err());
    let finger = fem.fixed_finger(0.1 * l).unwrap();
    assert!(matches!(
        finger.compliance(0.1 * l),
        Err(FemError::CoincidentContacts { .. })
    ));
    assert!(matches!(
        finger.compliance(f64::NAN),
        Err(FemError::NonFinite { .. })
    ));
    assert!(fem.sweep(32).is_err());
}

fn random_shape() -> impl Strategy<Value = Contour> {
    // Star-shaped closed splines: radii in [0.6, 1.4] cm at 8–12 evenly spread angles.
    (8usize..=12)
        .prop_flat_map(|n| proptest::collection::vec(0.6f64..1.4, n))
        .prop_filter_map("valid contour", |radii| {
            let n = radii.len();
            let pts: Vec<Vec2> = radii
                .iter()
                .enumerate()
                .map(|(k, r)| {
                    let a = k as f64 * std::f64::consts::TAU / n as f64;
                    Vec2::new(a.cos(), a.sin()) * (r * 1e-2)
                })
                .collect();
            Contour::new(CubicBSpline::interpolating(&pts).ok()?).ok()
        })
}

fn sweep_matches_dense(c: Contour, model: ContactModel, n: usize, node_q: usize) {
    let fem = FemEngine::new(c, material(), model, n).unwrap();
    let l = fem.contour().perimeter();
    let h = l / n as f64;
    // Both are direct solves of the same system, so they agree to its rounding: unit roundoff
    // times the condition estimate (EA L²/EI) N + N³ of the bordered stiffness (the axial
    // stiffness dominates on thin sections: about 1e8 for these shapes, so a fixed 1e-9 would
    // sit below the rounding of either method).
    let m = material();
    let cond = m.axial_stiffness() * l * l / m.bending_stiffness() * n as f64 + (n as f64).powi(3);
    let rel = f64::EPSILON * cond;
    let sweep = fem.sweep(node_q).unwrap();
    let dense = DenseReference::refined(&fem, node_q as f64 * h).unwrap();
    for (k, fast) in sweep.iter().enumerate() {
        let s_p = ((node_q + k + 1) % n) as f64 * h;
        let slow: Compliance = dense.compliance(s_p).unwrap();
        assert!(
            close(&fast.matrix, &slow.matrix, rel),
            "k {k}: {} vs {} (tolerance {rel:.1e})",
            fast.matrix,
            slow.matrix
        );
        let scale = slow.couple_q.norm().max(slow.couple_p.norm()).max(1e-300);
        assert!((fast.couple_q - slow.couple_q).norm() <= rel * scale);
        assert!((fast.couple_p - slow.couple_p).norm() <= rel * scale);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn o_n_sweep_equals_the_dense_inverse(
        c in random_shape(),
        n in 16usize..48,
        q_frac in 0.0f64..1.0,
        clamped in any::<bool>(),
    ) {
        let model = if clamped { ContactModel::Clamped } else { ContactModel::Point };
        let node_q = ((q_frac * n as f64) as usize).min(n - 1);
        sweep_matches_dense(c, model, n, node_q);
    }
}

/// The node table behind `grid_compliance` answers what the continuous path does at a node
/// (the same rows and window in the paper's space; the interpolant's node value in the
/// default space, whose couple at q comes from moment balance on the user's curve instead of
/// the mesh's), and any other grid falls back to the continuous path.
#[test]
fn grid_compliance_at_nodes_equals_the_continuous_path() {
    let c = Contour::new(Ellipse::new(Vec2::zeros(), 0.012, 0.007).unwrap()).unwrap();
    let l = c.perimeter();
    let n = 40;
    for (model, space) in [ContactModel::Clamped, ContactModel::Point]
        .into_iter()
        .flat_map(|m| [(m, SweepSpace::Hermite), (m, SweepSpace::Spline)])
    {
        let fem = FemEngine::with_space(c.clone(), material(), model, n, space).unwrap();
        let node_q = 7;
        let finger = fem.fixed_finger(node_q as f64 * l / n as f64).unwrap();
        for k in (0..n).filter(|&k| k != node_q) {
            let s = k as f64 * l / n as f64;
            let table = finger.grid_compliance(k, n, s).unwrap();
            let direct = finger.compliance(s).unwrap();
            // The table forms E^T G E from the node forms and the continuous path forms the
            // window of G: the same sums in another order, so they agree to the solve's
            // rounding, which is absolute at G0's level and so relative up to N^3 eps next to
            // q (docs/mechanics.md §2.2; measured at most 2.3e-12 on the two nodes beside q
            // at N = 40, 3.3e-13 elsewhere), 1e-13 away from q.
            let rel = (table.matrix - direct.matrix).norm() / direct.matrix.norm();
            let tol = 1e-13f64.max(16.0 * f64::EPSILON * (n as f64).powi(3));
            assert!(rel <= tol, "node {k}: {rel:e}");
            let dq = (table.couple_q - direct.couple_q).norm();
            match space {
                SweepSpace::Spline => assert!(dq <= 1e-12 * direct.couple_q.norm()),
                // Mesh and user curve differ by O(h⁴) at a node.
                _ => assert!(dq <= 1e-6 * (direct.p - direct.q).norm(), "{dq}"),
            }
            assert!((table.couple_p - direct.couple_p).norm() <= 1e-12 * direct.couple_p.norm());
            assert!((table.s_p - s).abs() <= 4.0 * f64::EPSILON * l);
            // A grid that is not the mesh's nodes takes the continuous path.
            let other = finger.grid_compliance(2 * k, 2 * n, s).unwrap();
            assert_eq!(other.matrix, direct.matrix);
        }
        assert!(matches!(
            finger.grid_compliance(node_q, n, node_q as f64 * l / n as f64),
            Err(FemError::CoincidentContacts { .. })
        ));
    }
}
