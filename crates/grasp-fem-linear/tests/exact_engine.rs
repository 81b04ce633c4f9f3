//! Integration tests of the exact curved-beam engine against closed forms, symmetries,
//! reciprocity, invariances and independent checks of the displacement field.

use std::f64::consts::PI;

use grasp_fem_linear::exact::ExactEngine;
use grasp_fem_linear::{Compliance, ContactModel, FemError, LinearEngine, Material};
use grasp_geom::quadrature::gauss_legendre_on;
use grasp_geom::{Circle, Contour, CubicBSpline, Ellipse, RigidMotion, Vec2};

const MODELS: [ContactModel; 2] = [ContactModel::Clamped, ContactModel::Point];

fn material() -> Material {
    // A thin strip: h = 0.2 mm on a loop of a few cm, so stretching is a ~1e-4 correction.
    Material::new(2.0e6, 1.0e-3, 2.0e-4).unwrap()
}

fn ring(r: f64, model: ContactModel) -> ExactEngine {
    let c = Contour::new(Circle::new(Vec2::new(0.013, -0.004), r).unwrap()).unwrap();
    ExactEngine::new(c, material(), model).unwrap()
}

fn pts(xy: &[(f64, f64)]) -> Vec<Vec2> {
    xy.iter().map(|&(x, y)| Vec2::new(x, y)).collect()
}

/// A non-convex blob (a kidney), in metres.
fn blob_points() -> Vec<Vec2> {
    let xy = [
        (0.030, 0.000),
        (0.028, 0.016),
        (0.012, 0.022),
        (0.000, 0.010),
        (-0.012, 0.022),
        (-0.028, 0.016),
        (-0.030, 0.000),
        (-0.020, -0.018),
        (0.000, -0.024),
        (0.020, -0.018),
    ];
    pts(&xy)
}

fn blob(model: ContactModel) -> ExactEngine {
    let c = Contour::new(CubicBSpline::new(blob_points()).unwrap()).unwrap();
    ExactEngine::new(c, material(), model).unwrap()
}

/// Mirror-symmetric about the x axis, with P_0 on the axis so that s ↦ L − s is the mirror.
fn symmetric_blob(model: ContactModel) -> ExactEngine {
    let upper = [
        (0.030, 0.0),
        (0.026, 0.014),
        (0.010, 0.012),
        (-0.004, 0.020),
        (-0.024, 0.012),
    ];
    let mut p = pts(&upper);
    p.push(Vec2::new(-0.030, 0.0));
    for k in (1..upper.len()).rev() {
        p.push(Vec2::new(upper[k].0, -upper[k].1));
    }
    let c = Contour::new(CubicBSpline::new(p).unwrap()).unwrap();
    ExactEngine::new(c, material(), model).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn matrix_rel(a: &Compliance, b: &Compliance) -> f64 {
    (a.matrix - b.matrix).norm() / b.matrix.norm()
}

#[test]
fn ring_squeezed_across_a_diameter_matches_the_closed_form() {
    let r: f64 = 0.02;
    let (p_force, m) = (1e-3, material());
    let (ei, ea) = (m.bending_stiffness(), m.axial_stiffness());
    let loaded = (PI / 4.0 - 2.0 / PI) * p_force * r.powi(3) / ei + PI / 4.0 * p_force * r / ea;
    // Unit-load method with the dummy pair on the other diameter: the bending term is the
    // classical one, and the axial forces N = −(P/2) cos θ and N' = ½ sin θ (θ from the side
    // point) give ∫ N N'/EA ds = −P R / (2 EA): compression shortens the other diameter.
    let other = (2.0 / PI - 0.5) * p_force * r.powi(3) / ei - 0.5 * p_force * r / ea;
    for model in MODELS {
        let e = ring(r, model);
        let l = e.contour().perimeter();
        for &s_q in &[0.0, 0.1 * l, 0.37 * l] {
            let sol = e.solve(s_q, s_q + 0.5 * l, p_force).unwrap();
            let u = sol.compliance().direction();
            let shortening = sol.displacement_p().dot(&u);
            assert!(
                rel(shortening, loaded) < 1e-9,
                "{model:?} {s_q}: {shortening} vs {loaded}"
            );
            // Side points a, b at ±90°: their distance grows by `other`.
            let a = sol.displacement_at(s_q + 0.25 * l).unwrap();
            let b = sol.displacement_at(s_q + 0.75 * l).unwrap();
            let axis =
                (e.contour().point(s_q + 0.75 * l) - e.contour().point(s_q + 0.25 * l)).normalize();
            let lengthening = (b - a).dot(&axis);
            assert!(
                rel(lengthening, other) < 1e-9,
                "{model:?}: {lengthening} vs {other}"
            );
            // By symmetry the contact couples vanish and p moves straight toward q.
            let (cq, cp) = sol.couples();
            assert!(cq.abs() < 1e-12 * p_force * r && cp.abs() < 1e-12 * p_force * r);
            assert!(sol.compliance().g2_sine().abs() < 1e-13);
        }
    }
}

#[test]
fn clamped_model_is_swap_symmetric() {
    let e = blob(ContactModel::Clamped);
    let l = e.contour().perimeter();
    for k in 0..23 {
        let s_q = l * (k as f64 + 0.3) / 23.0;
        let s_p = s_q + l * (0.11 + 0.8 * ((k * 7) % 23) as f64 / 23.0);
        let a = e.compliance(s_q, s_p).unwrap();
        let b = e.compliance(s_p, s_q).unwrap();
        assert!(matrix_rel(&a, &b) < 1e-12, "{k}: {}", matrix_rel(&a, &b));
        // Same physical system: the couple at q of one is the couple at p of the other, with
        // the force reversed.
        let scale = (a.p - a.q).norm();
        assert!((a.couple_q + b.couple_p).norm() < 1e-12 * scale);
        assert!((a.couple_p + b.couple_q).norm() < 1e-12 * scale);
        assert!((a.g2_sine() - b.g2_sine()).abs() < 1e-12);
    }
}

#[test]
fn chords_perpendicular_to_a_mirror_line_have_rounding_level_residuals() {
    // Clamped model: the mirror maps the loading and both constraints onto themselves, so
    // the relative displacement of p and q is along the chord.
    let ellipse = Contour::new(Ellipse::new(Vec2::new(0.01, 0.02), 0.03, 0.017).unwrap()).unwrap();
    let engines = [
        ExactEngine::new(ellipse.clone(), material(), ContactModel::Clamped).unwrap(),
        symmetric_blob(ContactModel::Clamped),
    ];
    for e in &engines {
        let l = e.contour().perimeter();
        let mut worst: f64 = 0.0;
        let mut typical: f64 = 0.0;
        for k in 1..40 {
            let s = l * k as f64 / 80.0; // upper half; mirror image at L − s
            let c = e.compliance(s, l - s).unwrap();
            assert!((c.p - c.q).x.abs() < 1e-12 * l, "chord not vertical");
            worst = worst.max(c.g2_sine().abs() / e.g2_sine_error_estimate(&c));
            // The same q with a p off the mirror image is not a grasp.
            if k < 30 {
                let off = e.compliance(s, l - s - 0.05 * l).unwrap();
                typical = typical.max(off.g2_sine().abs());
            }
        }
        assert!(worst <= 1.0, "residual {worst} × estimate");
        assert!(typical > 1e-3, "off-mirror residuals should not vanish");
    }
    // Point model: holding q's tangent breaks the mirror symmetry (the free loop's symmetric
    // deformation rotates q; undoing that rotation moves p sideways), so only the chord on the
    // second axis of the ellipse, symmetric about both mirrors, stays a grasp.
    let e = ExactEngine::new(ellipse, material(), ContactModel::Point).unwrap();
    let l = e.contour().perimeter();
    let axis = e.compliance(0.25 * l, 0.75 * l).unwrap();
    assert!(axis.g2_sine().abs() <= e.g2_sine_error_estimate(&axis));
    let other = e.compliance(0.125 * l, 0.875 * l).unwrap();
    assert!(other.g2_sine().abs() > 1e3 * e.g2_sine_error_estimate(&other));
}

#[test]
fn on_a_circle_every_chord_is_a_grasp_when_clamped_and_only_the_antipode_when_not() {
    let clamped = ring(0.015, ContactModel::Clamped);
    let point = ring(0.015, ContactModel::Point);
    let l = clamped.contour().perimeter();
    let bound = clamped.g2_sine_error_bound();
    for k in 1..60 {
        let s_q = 0.3 * l;
        let s_p = s_q + l * k as f64 / 60.0;
        let c = clamped.compliance(s_q, s_p).unwrap();
        assert!(c.g2_sine().abs() <= bound, "clamped {k}: {}", c.g2_sine());
        let p = point.compliance(s_q, s_p).unwrap();
        if k == 30 {
            assert!(p.g2_sine().abs() <= bound, "antipode {}", p.g2_sine());
        } else {
            assert!(
                p.g2_sine().abs() > 1e3 * bound,
                "point {k}: {}",
                p.g2_sine()
            );
        }
    }
    // The point model's residual changes sign at the antipode, as a root should.
    let before = point.compliance(0.0, 0.49 * l).unwrap().g2_sine();
    let after = point.compliance(0.0, 0.51 * l).unwrap().g2_sine();
    assert!(before * after < 0.0);
}

#[test]
fn maxwell_reciprocity_between_loads_at_different_points() {
    // Loop clamped at q, tangent at p free (Point): the displacement at a due to a force G at
    // p, projected on H, equals the displacement at p due to H at a, projected on G.
    let e = blob(ContactModel::Point);
    let l = e.contour().perimeter();
    let s_q = 0.07 * l;
    for &(fa, fp) in &[(0.3, 0.55), (0.62, 0.2), (0.9, 0.45)] {
        let (s_a, s_p) = (s_q + fa * l, s_q + fp * l);
        let g = Vec2::new(0.3e-3, -0.7e-3);
        let h = Vec2::new(-0.5e-3, 0.2e-3);
        let at_a = e
            .solve_with_load(s_q, s_p, g)
            .unwrap()
            .displacement_at(s_a)
            .unwrap();
        let at_p = e
            .solve_with_load(s_q, s_a, h)
            .unwrap()
            .displacement_at(s_p)
            .unwrap();
        let (w1, w2) = (at_a.dot(&h), at_p.dot(&g));
        assert!(rel(w1, w2) < 1e-11, "{w1} vs {w2}");
    }
    // And B is symmetric and positive definite.
    for model in MODELS {
        let c = blob(model).compliance(0.1 * l, 0.6 * l).unwrap();
        assert!((c.matrix[(0, 1)] - c.matrix[(1, 0)]).abs() <= 1e-15 * c.matrix.norm());
        assert!(c.matrix.symmetric_eigenvalues().iter().all(|&v| v > 0.0));
    }
}

#[test]
fn invariant_under_rigid_motions() {
    let motion = RigidMotion {
        angle: 0.7,
        translation: Vec2::new(0.3, -0.11),
    };
    for model in MODELS {
        let e = blob(model);
        let moved =
            ExactEngine::new(e.contour().transformed(&motion).unwrap(), material(), model).unwrap();
        let l = e.contour().perimeter();
        assert!(rel(moved.contour().perimeter(), l) < 1e-14);
        for k in 0..9 {
            let (s_q, s_p) = (
                l * k as f64 / 9.0,
                l * (k as f64 / 9.0 + 0.23 + 0.05 * k as f64),
            );
            let a = e.compliance(s_q, s_p).unwrap();
            let b = moved.compliance(s_q, s_p).unwrap();
            let rot = nalgebra::Rotation2::new(motion.angle).into_inner();
            let want = rot * a.matrix * rot.transpose();
            assert!(
                (b.matrix - want).norm() < 1e-12 * want.norm(),
                "{model:?} {k}"
            );
            let scale = (a.p - a.q).norm();
            assert!((b.couple_p - rot * a.couple_p).norm() < 1e-12 * scale);
            assert!((b.couple_q - rot * a.couple_q).norm() < 1e-12 * scale);
            assert!((b.g2_sine() - a.g2_sine()).abs() < 1e-12);
        }
    }
}

#[test]
fn invariant_under_the_choice_of_arc_length_origin() {
    let p = blob_points();
    for model in MODELS {
        let e = blob(model);
        let l = e.contour().perimeter();
        for shift in [1usize, 4, 7] {
            let mut rotated = p.clone();
            rotated.rotate_left(shift);
            let c = Contour::new(CubicBSpline::new(rotated).unwrap()).unwrap();
            let moved = ExactEngine::new(c, material(), model).unwrap();
            // The new origin σ'(0) is the old σ(shift): arc lengths shift by its arc length.
            let ds = e.contour().arc_length_at(shift as f64);
            for k in 0..7 {
                let (s_q, s_p) = (l * (k as f64 + 0.2) / 7.0, l * (k as f64 + 3.9) / 7.0);
                let a = e.compliance(s_q, s_p).unwrap();
                let b = moved.compliance(s_q - ds, s_p - ds).unwrap();
                assert!((a.p - b.p).norm() < 1e-12 * l && (a.q - b.q).norm() < 1e-12 * l);
                assert!(
                    matrix_rel(&b, &a) < 1e-11,
                    "{model:?} {shift} {k}: {}",
                    matrix_rel(&b, &a)
                );
            }
        }
    }
}

#[test]
fn grid_paths_agree_with_the_continuous_path() {
    for model in MODELS {
        let e = blob(model);
        let n = 97;
        let grid = e.grid(n).unwrap();
        let chart = grid.g2_sine_chart();
        for i in (0..n).step_by(5) {
            let row = grid.g2_sine_row(i);
            assert_eq!(
                &row[..],
                &chart[i * n..(i + 1) * n],
                "parallel chart differs from row"
            );
            for j in (0..n).filter(|&j| j != i) {
                let tabled = grid.compliance(i, j).unwrap();
                let direct = e
                    .compliance(grid.arc_length(i), grid.arc_length(j))
                    .unwrap();
                assert!(matrix_rel(&tabled, &direct) < 1e-12, "{i} {j}");
                let scale = (direct.p - direct.q).norm();
                assert!((tabled.couple_p - direct.couple_p).norm() < 1e-12 * scale);
                let bound = e.g2_sine_error_estimate(&direct);
                assert!(
                    (row[j] - direct.g2_sine()).abs() <= bound,
                    "{i} {j}: {} {}",
                    row[j],
                    direct.g2_sine()
                );
            }
        }
        assert!(matches!(
            grid.compliance(3, 3 + n),
            Err(FemError::CoincidentContacts { .. })
        ));
    }
}

#[test]
fn nearby_contacts_behave_like_a_short_cantilever() {
    // For p → q the short arc carries nearly everything: transverse compliance ℓ³/(3EI) with
    // the tangent at p free, ℓ³/(12EI) with it held. Corrections: O(κℓ) from the curvature,
    // and O(κ² h²) from the stretching compliance seen through the chord's tilt; a very thin
    // strip makes the latter negligible. Naive prefix sums would lose (L/ℓ)³ ≈ 1e24 here.
    let r: f64 = 0.02;
    let thin = Material::new(2.0e6, 1.0e-3, 2.0e-7).unwrap();
    let ei = thin.bending_stiffness();
    for (model, factor) in [(ContactModel::Point, 3.0), (ContactModel::Clamped, 12.0)] {
        let c = Contour::new(Circle::new(Vec2::new(0.013, -0.004), r).unwrap()).unwrap();
        let e = ExactEngine::new(c, thin, model).unwrap();
        for &ell in &[1e-3 * r, 1e-5 * r, 1e-7 * r] {
            let c = e.compliance(0.4, 0.4 + ell).unwrap();
            let t = e.contour().at(0.4).tangent;
            let nrm = Vec2::new(-t.y, t.x);
            let b_nn = nrm.dot(&(c.matrix * nrm));
            let want = ell.powi(3) / (factor * ei);
            let tol = 10.0 * ell / r + 10.0 * thin.height.powi(2) / (r * r);
            assert!(
                rel(b_nn, want) < tol,
                "{model:?} ℓ = {ell}: {b_nn} vs {want}"
            );
        }
    }
}

/// ∫ f over the loop by Gauss–Legendre on the contour's pieces (split in four, and at `cuts`),
/// so that no interval straddles a knot of the curve or a contact.
fn loop_integral(e: &ExactEngine, cuts: &[f64], f: impl Fn(f64) -> f64) -> f64 {
    let mut breaks: Vec<f64> = Vec::new();
    for p in e.contour().pieces() {
        for k in 0..4 {
            breaks.push(p.s0 + (p.s1 - p.s0) * k as f64 / 4.0);
        }
    }
    breaks.extend_from_slice(cuts);
    breaks.push(e.contour().perimeter());
    breaks.sort_by(f64::total_cmp);
    breaks
        .windows(2)
        .map(|w| {
            gauss_legendre_on(w[0], w[1])
                .iter()
                .map(|&(s, wt)| wt * f(s))
                .sum::<f64>()
        })
        .sum()
}

#[test]
fn displacement_field_is_compatible_with_the_internal_forces() {
    let m = material();
    let (ei, ea) = (m.bending_stiffness(), m.axial_stiffness());
    for model in MODELS {
        let e = blob(model);
        let l = e.contour().perimeter();
        let s_q = 0.1 * l;
        let s_p = 0.55 * l;
        let sol = e.solve(s_q, s_p, 2e-4).unwrap();
        // Clapeyron, with U from an independent quadrature of M²/2EI + N²/2EA.
        let u = loop_integral(&e, &[s_q, s_p], |s| {
            let mm = sol.moment_at(s).unwrap();
            let nn = sol.axial_force_at(s).unwrap();
            0.5 * mm * mm / ei + 0.5 * nn * nn / ea
        });
        let work = 0.5 * sol.load().dot(&sol.displacement_p());
        assert!(rel(u, work) < 1e-10, "{model:?}: {u} vs {work}");
        assert!(rel(sol.strain_energy(), work) < 1e-13);
        // δ(q) = 0 and θ(q) = 0 from both sides; δ(s_p) = δ_p from both arcs.
        let h = 1e-9 * l;
        let scale = sol.displacement_p().norm();
        for s in [s_q + h, s_q - h] {
            assert!(sol.displacement_at(s).unwrap().norm() < 1e-6 * scale);
        }
        for s in [s_p - h, s_p + h] {
            assert!((sol.displacement_at(s).unwrap() - sol.displacement_p()).norm() < 1e-6 * scale);
        }
        let theta_scale = sol.max_rotation();
        if model == ContactModel::Clamped {
            assert!(sol.rotation_at(s_p).unwrap().abs() < 1e-11 * theta_scale);
        } else {
            assert!(sol.couples().1 == 0.0);
        }
        // Finite differences: θ' = M/EI and δ' = (N/EA) t + θ t⊥.
        let step = 1e-5 * l;
        for k in 0..17 {
            let s = l * (k as f64 + 0.31) / 17.0;
            let fd_theta = (sol.rotation_at(s + step).unwrap()
                - sol.rotation_at(s - step).unwrap())
                / (2.0 * step);
            let want_theta = sol.moment_at(s).unwrap() / ei;
            let theta_ref = theta_scale / l;
            assert!(
                (fd_theta - want_theta).abs() < 1e-6 * theta_ref,
                "θ' at {k}"
            );
            let fd_delta = (sol.displacement_at(s + step).unwrap()
                - sol.displacement_at(s - step).unwrap())
                / (2.0 * step);
            let pt = e.contour().at(s);
            let t = pt.tangent;
            let want_delta = sol.axial_force_at(s).unwrap() / ea * t
                + sol.rotation_at(s).unwrap() * Vec2::new(-t.y, t.x);
            assert!(
                (fd_delta - want_delta).norm() < 1e-6 * theta_scale,
                "δ' at {k}"
            );
        }
        assert!(sol.max_strain() > 0.0 && sol.max_strain().is_finite());
    }
}

#[test]
fn bad_input_gives_typed_errors() {
    let e = blob(ContactModel::Clamped);
    let l = e.contour().perimeter();
    assert!(matches!(
        e.compliance(f64::NAN, 1.0),
        Err(FemError::NonFinite { .. })
    ));
    assert!(matches!(
        e.compliance(0.0, f64::INFINITY),
        Err(FemError::NonFinite { .. })
    ));
    assert!(matches!(
        e.compliance(0.2, 0.2 + l),
        Err(FemError::CoincidentContacts { .. })
    ));
    assert!(matches!(
        e.fixed_finger(f64::NAN),
        Err(FemError::NonFinite { .. })
    ));
    let finger = e.fixed_finger(0.1 * l).unwrap();
    assert!(matches!(
        finger.compliance(0.1 * l),
        Err(FemError::CoincidentContacts { .. })
    ));
    assert!(matches!(
        e.solve(0.0, 0.5 * l, -1.0),
        Err(FemError::InvalidForce { .. })
    ));
    assert!(matches!(
        e.solve(0.0, 0.5 * l, f64::NAN),
        Err(FemError::InvalidForce { .. })
    ));
    assert!(matches!(
        e.solve_with_load(0.0, 0.5 * l, Vec2::new(f64::NAN, 0.0)),
        Err(FemError::NonFinite { .. })
    ));
    assert!(matches!(e.grid(1), Err(FemError::TooFewElements { .. })));
    let bad = Material {
        youngs_modulus: -1.0,
        width: 1e-3,
        height: 1e-4,
    };
    let c = e.contour().clone();
    assert!(matches!(
        ExactEngine::new(c, bad, ContactModel::Point),
        Err(FemError::InvalidMaterial { .. })
    ));
    // The fixed finger agrees with the one-shot call.
    let a = finger.compliance(0.6 * l).unwrap();
    let b = e.compliance(0.1 * l, 0.6 * l).unwrap();
    assert_eq!(a, b);
}

#[test]
fn circle_chart_residuals_stay_below_the_engine_bound() {
    // Every chord of a circle is a grasp in the Clamped model: the whole chart is noise.
    let e = ring(0.015, ContactModel::Clamped);
    let n = 240;
    let grid = e.grid(n).unwrap();
    let chart = grid.g2_sine_chart();
    let bound = e.g2_sine_error_bound();
    let mut worst: f64 = 0.0;
    for i in 0..n {
        for j in 0..n {
            let gap = (i + n - j) % n;
            if gap.min(n - gap) >= n / 8 {
                worst = worst.max(chart[i * n + j].abs());
            }
        }
    }
    println!("circle chart: max |g2_sine| = {worst:e}, bound {bound:e}");
    assert!(worst <= bound, "{worst} > {bound}");
}
