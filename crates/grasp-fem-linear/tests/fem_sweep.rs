//! The sweep reads curve data from the engine's node table; it must give exactly what the
//! fixed finger computes for a node (regression for the node table of the fast sweep): from
//! arc lengths in the paper's space (to rounding: the table reads node forms, the continuous
//! path a window), and through `grid_compliance` in either space (bit for bit).
use grasp_fem_linear::fem::{FemEngine, SweepSpace};
use grasp_fem_linear::{Compliance, ContactModel, FixedFinger, Material};
use grasp_geom::{Contour, Ellipse, Vec2};

fn fields(c: &Compliance) -> [f64; 14] {
    [
        c.s_q,
        c.s_p,
        c.q.x,
        c.q.y,
        c.p.x,
        c.p.y,
        c.matrix[(0, 0)],
        c.matrix[(0, 1)],
        c.matrix[(1, 0)],
        c.matrix[(1, 1)],
        c.couple_q.x,
        c.couple_q.y,
        c.couple_p.x,
        c.couple_p.y,
    ]
}

#[test]
fn sweep_equals_the_fixed_finger_at_every_node_bit_for_bit() {
    let contour = Contour::new(Ellipse::new(Vec2::zeros(), 0.012, 0.007).unwrap()).unwrap();
    let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
    for (model, space) in [ContactModel::Clamped, ContactModel::Point]
        .into_iter()
        .flat_map(|m| [(m, SweepSpace::Hermite), (m, SweepSpace::Spline)])
    {
        for n in [40, 97] {
            let fem = FemEngine::with_space(contour.clone(), material, model, n, space).unwrap();
            let h = contour.perimeter() / n as f64;
            for node_q in [0, 5, n - 1] {
                // Twice: the second sweep reads the node table built by the first.
                for _ in 0..2 {
                    let row = fem.sweep(node_q).unwrap();
                    assert_eq!(row.len(), n - 1);
                    let finger = fem.uniform_finger(node_q as f64 * h).unwrap();
                    for (k, c) in (1..n).zip(&row) {
                        let node = (node_q + k) % n;
                        let s = node as f64 * h;
                        let grid = finger.grid_compliance(node, n, s).unwrap();
                        assert_eq!(
                            fields(c),
                            fields(&grid),
                            "{model:?} N = {n} q {node_q} k {k}"
                        );
                        if space == SweepSpace::Spline {
                            // The continuous path forms the window of G, the table the node
                            // forms E^T G E: the same place and points bit for bit, the same
                            // sums in another order (rounding absolute at G0's level, so up to
                            // N^3 eps relative next to q; docs/mechanics.md §2.2).
                            let want = finger.compliance(s).unwrap();
                            let msg = format!("{model:?} N = {n} q {node_q} k {k}");
                            assert_eq!(fields(c)[..6], fields(&want)[..6], "{msg}");
                            let tol = 1e-13f64.max(16.0 * f64::EPSILON * (n as f64).powi(3));
                            let rel = |a: f64, b: f64| a / b.max(f64::MIN_POSITIVE);
                            let dm = (c.matrix - want.matrix).norm();
                            assert!(rel(dm, want.matrix.norm()) <= tol, "{msg}: B {dm:e}");
                            let dq = (c.couple_q - want.couple_q).norm();
                            assert!(rel(dq, want.couple_q.norm()) <= tol, "{msg}: C_q {dq:e}");
                            let dp = (c.couple_p - want.couple_p).norm();
                            let cp = want.couple_p.norm();
                            assert!(cp == 0.0 && dp == 0.0 || rel(dp, cp) <= tol, "{msg}: C_p");
                        }
                    }
                }
            }
        }
    }
    let fem = FemEngine::new(contour, material, ContactModel::Point, 40).unwrap();
    assert!(fem.sweep(40).is_err());
}
