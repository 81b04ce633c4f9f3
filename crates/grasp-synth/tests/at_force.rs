//! The atlas at a force against references that do not use its solver: the linear atlas of the
//! exact engine as F → 0, and an independent large-deformation rod solved by shooting.

use grasp_fem_linear::{ContactModel, Material};
use grasp_geom::{Contour, CubicBSpline, Vec2, cross};
use grasp_synth::{AtlasParams, ForceAtlas, ForceParams, GraspAtlas};

/// The non-convex bean of `tests/data/bean_mm.json` (mm → m) and its material.
fn bean() -> (Contour, Material) {
    let pts = [
        [4.0, 0.0],
        [3.6, 2.6],
        [1.2, 3.4],
        [-1.2, 2.2],
        [-3.4, 3.2],
        [-5.0, 1.0],
        [-4.2, -2.2],
        [-1.2, -3.0],
        [1.6, -3.2],
        [3.8, -2.4],
    ];
    let cps = pts
        .iter()
        .map(|p| Vec2::new(p[0] * 1e-3, p[1] * 1e-3))
        .collect();
    let contour = Contour::new(CubicBSpline::new(cps).unwrap()).unwrap();
    (contour, Material::new(1e6, 1e-4, 1e-4).unwrap())
}

fn cyclic(a: f64, b: f64, l: f64) -> f64 {
    let d = (a - b).rem_euclid(l);
    d.min(l - d)
}

#[test]
fn at_vanishing_force_it_is_the_linear_atlas_of_the_exact_engine() {
    let (contour, material) = bean();
    let l = contour.perimeter();
    let ei = material.bending_stiffness();
    let fingers = 16;
    for model in [ContactModel::Clamped, ContactModel::Point] {
        let linear = GraspAtlas::compute(
            &contour,
            &material,
            1.0,
            model,
            &AtlasParams::with_fingers(fingers),
        )
        .unwrap();
        let mut params = ForceParams::new(1e-6 * ei / (l * l), fingers);
        params.p_samples = Some(fingers);
        params.elements = 400;
        let at = ForceAtlas::compute(&contour, &material, 1.0, model, &params).unwrap();
        let nl = &at.atlas;
        assert!(linear.grasps.len() >= 10, "{model:?}: a real test");
        assert_eq!(nl.grasps.len(), linear.grasps.len(), "{model:?}");
        let mut worst = 0.0f64;
        for (a, b) in nl.grasps.iter().zip(&linear.grasps) {
            assert_eq!(a.finger, b.finger);
            worst = worst.max(cyclic(a.s_p, b.s_p, l) / l);
        }
        assert!(worst <= 1e-6, "{model:?}: roots differ by {worst:.2e} L");
        assert_eq!(nl.segments.len(), linear.segments.len(), "{model:?}");
        for (a, b) in nl.segments.iter().zip(&linear.segments) {
            assert_eq!(a.grasps, b.grasps);
            assert_eq!(a.closed, b.closed);
        }
        assert_eq!(at.info.rejected_path, 0);
    }
}

/// A planar extensible rod with the FEM's energy per unit rest length,
/// W = EA/2 ((λ² − 1)/2)² + EI/2 λ⁴ (θ' − κ)², with r' = λ (cos θ, sin θ), solved by shooting
/// around the loop from q with RK4 — an independent solution of the same continuum problem.
/// Dimensionless: lengths over L, EI = 1.
struct Rod {
    ea: f64,
    /// Rest curvature (signed dθ/ds) on the RK4 nodes of both arcs (nodes and midpoints).
    kappa: Vec<f64>,
    /// Steps on the arc q → p and on p → q.
    steps: (usize, usize),
    /// Step lengths of the two arcs.
    h: (f64, f64),
    q: Vec2,
    theta_q: f64,
    /// Force direction u (unit), and the rest positions p.
    u: Vec2,
    p: Vec2,
    clamped: bool,
    /// Rest state at p and at the end (from the same integrator).
    rest_p: [f64; 4],
    rest_end: [f64; 4],
}

impl Rod {
    fn new(
        contour: &Contour,
        material: &Material,
        s_q: f64,
        s_p: f64,
        n: usize,
        clamped: bool,
    ) -> Self {
        let l = contour.perimeter();
        let ei = material.bending_stiffness();
        let ea = material.axial_stiffness() * l * l / ei;
        let arc1 = (s_p - s_q).rem_euclid(l);
        let n1 = ((n as f64 * arc1 / l).round() as usize).max(8);
        let n2 = n.saturating_sub(n1).max(8);
        let h = (arc1 / n1 as f64, (l - arc1) / n2 as f64);
        let signed = |s: f64| {
            let c = contour.at(s);
            c.curvature * cross(&c.tangent, &c.normal) * l
        };
        let mut kappa = Vec::with_capacity(2 * (n1 + n2) + 2);
        for k in 0..=2 * n1 {
            kappa.push(signed(s_q + 0.5 * k as f64 * h.0));
        }
        for k in 0..=2 * n2 {
            kappa.push(signed(s_q + arc1 + 0.5 * k as f64 * h.1));
        }
        let cq = contour.at(s_q);
        let q = (cq.position - contour.point(0.0)) / l;
        let p = (contour.point(s_p) - contour.point(0.0)) / l;
        let mut rod = Self {
            ea,
            kappa,
            steps: (n1, n2),
            h: (h.0 / l, h.1 / l),
            q,
            theta_q: cq.tangent.y.atan2(cq.tangent.x),
            u: (q - p).normalize(),
            p,
            clamped,
            rest_p: [0.0; 4],
            rest_end: [0.0; 4],
        };
        let (at_p, end) = rod.shoot(&[0.0; 4], 0.0);
        rod.rest_p = at_p;
        rod.rest_end = end;
        rod
    }

    /// Stretch λ for axial force t and moment m: EA λ(λ² − 1)/2 + 2 m²/λ⁵ = t.
    fn stretch(&self, t: f64, m: f64) -> f64 {
        let mut lam = 1.0;
        for _ in 0..30 {
            let f = self.ea * lam * (lam * lam - 1.0) / 2.0 + 2.0 * m * m / lam.powi(5) - t;
            let df = self.ea * (3.0 * lam * lam - 1.0) / 2.0 - 10.0 * m * m / lam.powi(6);
            let step = f / df;
            lam -= step;
            if step.abs() < 1e-16 {
                break;
            }
        }
        lam
    }

    fn rhs(&self, y: &[f64; 4], kappa: f64, n: Vec2) -> [f64; 4] {
        let (s, c) = y[2].sin_cos();
        let lam = self.stretch(n.x * c + n.y * s, y[3]);
        [
            lam * c,
            lam * s,
            kappa + y[3] / lam.powi(4),
            -lam * (c * n.y - s * n.x),
        ]
    }

    fn arc(&self, mut y: [f64; 4], steps: usize, h: f64, kappa: &[f64], n: Vec2) -> [f64; 4] {
        let add = |y: &[f64; 4], k: &[f64; 4], a: f64| {
            [
                y[0] + a * k[0],
                y[1] + a * k[1],
                y[2] + a * k[2],
                y[3] + a * k[3],
            ]
        };
        for i in 0..steps {
            let (k0, km, k1) = (kappa[2 * i], kappa[2 * i + 1], kappa[2 * i + 2]);
            let a = self.rhs(&y, k0, n);
            let b = self.rhs(&add(&y, &a, 0.5 * h), km, n);
            let c = self.rhs(&add(&y, &b, 0.5 * h), km, n);
            let d = self.rhs(&add(&y, &c, h), k1, n);
            for j in 0..4 {
                y[j] += h / 6.0 * (a[j] + 2.0 * b[j] + 2.0 * c[j] + d[j]);
            }
        }
        y
    }

    /// Integrates from q with the unknowns z = (n_x, n_y, m_0, couple at p) under force f:
    /// the state at p (before the couple) and at the end.
    fn shoot(&self, z: &[f64; 4], f: f64) -> ([f64; 4], [f64; 4]) {
        let (n1, n2) = self.steps;
        let n0 = Vec2::new(z[0], z[1]);
        let y0 = [self.q.x, self.q.y, self.theta_q, z[2]];
        let at_p = self.arc(y0, n1, self.h.0, &self.kappa[..=2 * n1], n0);
        let mut y = at_p;
        if self.clamped {
            y[3] += z[3];
        }
        let end = self.arc(y, n2, self.h.1, &self.kappa[2 * n1 + 1..], n0 - f * self.u);
        (at_p, end)
    }

    /// Closure at q (position, tangent), and p's tangent held in the clamped model.
    fn residual(&self, z: &[f64; 4], f: f64) -> [f64; 4] {
        let (at_p, end) = self.shoot(z, f);
        [
            end[0] - self.rest_end[0],
            end[1] - self.rest_end[1],
            end[2] - self.rest_end[2],
            if self.clamped {
                at_p[2] - self.rest_p[2]
            } else {
                z[3]
            },
        ]
    }

    /// Newton with a finite-difference Jacobian from `z`.
    fn solve(&self, mut z: [f64; 4], f: f64) -> [f64; 4] {
        for _ in 0..30 {
            let r = self.residual(&z, f);
            if r.iter().map(|v| v.abs()).fold(0.0, f64::max) < 1e-13 {
                return z;
            }
            let mut jac = nalgebra::Matrix4::zeros();
            for j in 0..4 {
                let d = 1e-7 * (1.0 + z[j].abs());
                let (mut zp, mut zm) = (z, z);
                zp[j] += d;
                zm[j] -= d;
                let (rp, rm) = (self.residual(&zp, f), self.residual(&zm, f));
                for i in 0..4 {
                    jac[(i, j)] = (rp[i] - rm[i]) / (2.0 * d);
                }
            }
            let dz = jac
                .lu()
                .solve(&nalgebra::Vector4::new(-r[0], -r[1], -r[2], -r[3]))
                .expect("shooting Jacobian is regular");
            for j in 0..4 {
                z[j] += dz[j];
            }
        }
        panic!("shooting did not converge at f = {f}");
    }

    /// The (G2) offset cross(u, p̃ − p) / |pq| of the solved rod.
    fn offset(&self, z: &[f64; 4], f: f64) -> f64 {
        let (at_p, _) = self.shoot(z, f);
        let d = Vec2::new(at_p[0] - self.rest_p[0], at_p[1] - self.rest_p[1]);
        cross(&self.u, &d) / (self.q - self.p).norm()
    }
}

/// The rod's root in s_p near `guess` (secant on the offset, continuing the unknowns).
fn rod_root(
    contour: &Contour,
    material: &Material,
    s_q: f64,
    guess: f64,
    force_hat: f64,
    n: usize,
) -> f64 {
    let l = contour.perimeter();
    // Load path from rest at the first placement.
    let rod = Rod::new(contour, material, s_q, guess, n, true);
    let mut z = [0.0; 4];
    let steps = 10;
    for k in 1..=steps {
        z = rod.solve(z, force_hat * k as f64 / steps as f64);
    }
    let eval = |s: f64, z: &mut [f64; 4]| {
        let rod = Rod::new(contour, material, s_q, s, n, true);
        *z = rod.solve(*z, force_hat);
        rod.offset(z, force_hat)
    };
    let (mut a, mut b) = (guess, guess + 1e-4 * l);
    let mut fa = eval(a, &mut z);
    let mut fb = eval(b, &mut z);
    for _ in 0..20 {
        if (b - a).abs() < 1e-12 * l {
            break;
        }
        let c = b - fb * (b - a) / (fb - fa);
        (a, fa) = (b, fb);
        b = c;
        fb = eval(b, &mut z);
    }
    b
}

#[test]
fn roots_at_a_large_force_match_a_shooting_rod() {
    let (contour, material) = bean();
    let l = contour.perimeter();
    let ei = material.bending_stiffness();
    // F L² / EI = 60: p̃ moves up to 16 % of |pq| along it and the roots move by up to 1.7e-2 L
    // from the linear ones.
    let load = 60.0;
    let mut params = ForceParams::new(load * ei / (l * l), 8);
    params.p_samples = Some(64);
    params.elements = 200;
    let linear = GraspAtlas::compute(
        &contour,
        &material,
        1.0,
        ContactModel::Clamped,
        &AtlasParams::with_fingers(8),
    )
    .unwrap();
    let mut checked = 0;
    for finger in [0, 2] {
        let grasps = ForceAtlas::finger_grasps(
            &contour,
            &material,
            1.0,
            ContactModel::Clamped,
            &params,
            finger,
        )
        .unwrap();
        assert!(!grasps.is_empty());
        for (g, d) in &grasps {
            assert_eq!(
                d.path_events, 0,
                "the path from rest stays on its first branch"
            );
            let from_linear = linear
                .grasps
                .iter()
                .filter(|x| x.finger == finger)
                .map(|x| cyclic(x.s_p, g.s_p, l) / l)
                .fold(f64::INFINITY, f64::min);
            let rod = rod_root(&contour, &material, g.s_q, g.s_p, load, 2000);
            let err = cyclic(rod, g.s_p, l) / l;
            assert!(
                err <= 1e-4,
                "finger {finger}: FEM root {:.7} L, rod {:.7} L",
                g.s_p / l,
                rod / l
            );
            // Only roots that moved far more than the tolerance make the check meaningful.
            if from_linear > 1e-3 {
                checked += 1;
            }
        }
    }
    assert!(
        checked >= 2,
        "{checked} roots moved clearly away from the linear ones"
    );
}

#[test]
fn the_coarse_scan_finds_the_grasps_of_solving_every_sample() {
    // The bean at F L² / EI = 60 (the roots moved well away from the linear ones), with a p
    // grid fine enough that most cells are far from any root: the coarse scan must pass over
    // samples, and still give the grasps, crossings and segments of the scan that solves every
    // sample.
    let (contour, material) = bean();
    let l = contour.perimeter();
    let ei = material.bending_stiffness();
    let mut params = ForceParams::new(60.0 * ei / (l * l), 12);
    params.p_samples = Some(96);
    params.elements = 80;
    let coarse =
        ForceAtlas::compute(&contour, &material, 1.0, ContactModel::Clamped, &params).unwrap();
    params.coarse_scan = false;
    let full =
        ForceAtlas::compute(&contour, &material, 1.0, ContactModel::Clamped, &params).unwrap();
    assert_eq!(full.info.skipped_samples, 0);
    assert_eq!(coarse.info.samples, full.info.samples);
    assert!(
        coarse.info.skipped_samples * 4 >= coarse.info.samples,
        "{:?}",
        coarse.info
    );
    let (a, b) = (&coarse.atlas, &full.atlas);
    assert!(!b.grasps.is_empty());
    assert_eq!(
        a.grasps.len(),
        b.grasps.len(),
        "{:?}\n{:?}",
        a.grasps,
        b.grasps
    );
    for (x, y) in a.grasps.iter().zip(&b.grasps) {
        assert_eq!(x.finger, y.finger);
        // Both are within the root tolerance (1e-9 L) of the same sign change; Brent's iterates
        // start from states that differ by the samples' rounding.
        assert!(
            cyclic(x.s_p, y.s_p, l) <= 2e-9 * l,
            "finger {}: {} vs {}",
            x.finger,
            x.s_p,
            y.s_p
        );
    }
    assert_eq!(coarse.info.sign_changes, full.info.sign_changes);
    assert_eq!(a.segments.len(), b.segments.len());
    for (x, y) in a.segments.iter().zip(&b.segments) {
        assert_eq!(
            (&x.grasps, x.closed, x.folds),
            (&y.grasps, y.closed, y.folds)
        );
    }
}
