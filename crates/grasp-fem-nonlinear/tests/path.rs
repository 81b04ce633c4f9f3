//! The dead-load path of a ring squeezed across a diameter, against references written here:
//! the extensible elastica (shooting, in `common`) on the stable symmetric branch, and, past
//! the sway bifurcation, an independent discrete rod (a polygon with stretching and turning-
//! angle bending) whose equilibria are found by a modified Newton method on a finite-difference
//! Hessian — a different model, a different discretisation and a different minimiser.

mod common;

use grasp_fem_linear::Material;
use grasp_fem_nonlinear::{NewtonParams, NonlinearModel, PathEventKind, Squeeze, Support};
use grasp_geom::{Circle, Contour, Vec2, cross};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

const R: f64 = 4e-3;

fn material() -> Material {
    Material::new(1e6, 1e-4, 1e-4).unwrap()
}

/// q at the bottom of the ring, p at the top: the load pushes p down.
fn ring_squeeze(support: Support, n: usize) -> Squeeze {
    let c = Contour::new(Circle::new(Vec2::zeros(), R).unwrap()).unwrap();
    let l = c.perimeter();
    NonlinearModel::new(c, material(), n, support)
        .unwrap()
        .squeeze(0.75 * l, 0.25 * l)
        .unwrap()
}

#[test]
fn clamped_ring_matches_the_extensible_elastica_on_the_stable_branch() {
    let m = material();
    let (ei, ea) = (m.bending_stiffness(), m.axial_stiffness());
    let sq = ring_squeeze(Support::Clamped, 128);
    for load in [0.5, 1.0, 2.0] {
        let p = load * ei / (R * R);
        let sol = sq.solve(p, &NewtonParams::default()).unwrap();
        assert!(sol.info.events.is_empty());
        let want = common::ring_elastica_extensible(R, ei, ea, p);
        let got = (sol.p_tilde - sol.p).norm();
        assert!((got / want - 1.0).abs() < 5e-4, "{load}: {got} vs {want}");
    }
}

/// A closed polygon of `n` nodes on the ring (node 0 at the bottom = q, node n/2 at the top
/// = p), edges stretching with EA and turning angles bending with EI, under the dead load
/// `force` pushing the top node down. q is fixed and its tangent held (its neighbours share a
/// height); with `clamp_p` p's tangent is held too.
struct DiscreteRod {
    n: usize,
    rest: Vec<Vec2>,
    l0: f64,
    ea: f64,
    ei: f64,
    force: f64,
    clamp_p: bool,
}

impl DiscreteRod {
    fn new(n: usize, force: f64, clamp_p: bool) -> Self {
        let m = material();
        let rest = (0..n)
            .map(|i| {
                let a = -0.5 * PI + 2.0 * PI * i as f64 / n as f64;
                R * Vec2::new(a.cos(), a.sin())
            })
            .collect::<Vec<_>>();
        let l0 = (rest[1] - rest[0]).norm();
        Self {
            n,
            rest,
            l0,
            ea: m.axial_stiffness(),
            ei: m.bending_stiffness(),
            force,
            clamp_p,
        }
    }

    /// Free unknowns z → node positions. Fixed: node 0; y of node n−1 equals y of node 1
    /// (q's tangent horizontal); with `clamp_p`, y of node n/2+1 equals y of node n/2−1.
    fn dependent(&self, k: usize) -> Option<usize> {
        let (n, top) = (self.n, self.n / 2);
        if k == 0 || k == 1 {
            return None; // node 0 fixed
        }
        if k == 2 * (n - 1) + 1 {
            return None; // y of node n−1 follows y of node 1
        }
        if self.clamp_p && k == 2 * (top + 1) + 1 {
            return None;
        }
        Some(k)
    }

    fn free(&self) -> Vec<usize> {
        (0..2 * self.n).filter_map(|k| self.dependent(k)).collect()
    }

    fn positions(&self, z: &[f64], free: &[usize]) -> Vec<Vec2> {
        let mut d = vec![0.0; 2 * self.n];
        for (a, &k) in free.iter().enumerate() {
            d[k] = z[a];
        }
        let (n, top) = (self.n, self.n / 2);
        d[2 * (n - 1) + 1] = d[3];
        if self.clamp_p {
            d[2 * (top + 1) + 1] = d[2 * (top - 1) + 1];
        }
        (0..n)
            .map(|i| self.rest[i] + Vec2::new(d[2 * i], d[2 * i + 1]))
            .collect()
    }

    /// Total potential energy and its gradient with respect to the node positions.
    fn energy_and_gradient(&self, x: &[Vec2]) -> (f64, Vec<Vec2>) {
        let n = self.n;
        let mut e = 0.0;
        let mut g = vec![Vec2::zeros(); n];
        let turn0 = 2.0 * PI / n as f64;
        for i in 0..n {
            let j = (i + 1) % n;
            let d = x[j] - x[i];
            let len = d.norm();
            let strain = (len - self.l0) / self.l0;
            e += 0.5 * self.ea * strain * strain * self.l0;
            let f = self.ea * strain * d / len;
            g[j] += f;
            g[i] -= f;
        }
        for i in 0..n {
            let (h, j) = ((i + n - 1) % n, (i + 1) % n);
            let (a, b) = (x[i] - x[h], x[j] - x[i]);
            let turn = cross(&a, &b).atan2(a.dot(&b));
            let k = self.ei * (turn - turn0) / self.l0;
            e += 0.5 * self.ei * (turn - turn0).powi(2) / self.l0;
            // dθ/db = perp(b)/|b|², dθ/da = −perp(a)/|a|², perp(v) = (−v_y, v_x).
            let db = Vec2::new(-b.y, b.x) / b.norm_squared();
            let da = -Vec2::new(-a.y, a.x) / a.norm_squared();
            g[j] += k * db;
            g[i] += k * (da - db);
            g[h] -= k * da;
        }
        let top = n / 2;
        // Dead load −f ŷ at the top node: W = f (y_rest − y).
        e += self.force * (x[top].y - self.rest[top].y);
        g[top].y += self.force;
        (e, g)
    }

    fn reduced(&self, z: &[f64], free: &[usize]) -> (f64, DVector<f64>) {
        let x = self.positions(z, free);
        let (e, g) = self.energy_and_gradient(&x);
        let mut full = vec![0.0; 2 * self.n];
        for i in 0..self.n {
            full[2 * i] = g[i].x;
            full[2 * i + 1] = g[i].y;
        }
        // Chain rule through the dependent heights.
        let (n, top) = (self.n, self.n / 2);
        full[3] += full[2 * (n - 1) + 1];
        if self.clamp_p {
            full[2 * (top - 1) + 1] += full[2 * (top + 1) + 1];
        }
        (
            e,
            DVector::from_iterator(free.len(), free.iter().map(|&k| full[k])),
        )
    }

    /// Newton with a finite-difference Hessian from `z`; `modified` flips and floors negative
    /// eigenvalues (a descent method that leaves saddles), otherwise plain Newton (which keeps
    /// the symmetry of a symmetric start). Returns the converged z and energy.
    fn minimise(&self, mut z: Vec<f64>, free: &[usize], modified: bool) -> (Vec<f64>, f64) {
        let dim = z.len();
        let fd = 1e-9 * R;
        for _ in 0..300 {
            let (e, g) = self.reduced(&z, free);
            if g.norm() <= 1e-8 * self.force.max(1e-300) {
                return (z, e);
            }
            let mut h = DMatrix::zeros(dim, dim);
            for k in 0..dim {
                let mut zp = z.clone();
                let mut zm = z.clone();
                zp[k] += fd;
                zm[k] -= fd;
                let col = (self.reduced(&zp, free).1 - self.reduced(&zm, free).1) / (2.0 * fd);
                h.set_column(k, &col);
            }
            let h = 0.5 * (&h + h.transpose());
            let step = if modified {
                let eig = h.symmetric_eigen();
                let top = eig.eigenvalues.amax();
                let lam = eig.eigenvalues.map(|v| v.abs().max(1e-10 * top));
                let q = &eig.eigenvectors;
                -(q * DMatrix::from_diagonal(&lam.map(|v| 1.0 / v)) * q.transpose() * &g)
            } else {
                -h.lu().solve(&g).expect("non-singular")
            };
            // Backtracking on the energy for the descent method; full steps for plain Newton.
            let mut t = 1.0;
            if modified {
                while t > 1e-8 {
                    let trial: Vec<f64> =
                        z.iter().zip(step.iter()).map(|(a, b)| a + t * b).collect();
                    if self.reduced(&trial, free).0 <= e {
                        break;
                    }
                    t *= 0.5;
                }
            }
            for (zi, si) in z.iter_mut().zip(step.iter()) {
                *zi += t * si;
            }
        }
        panic!("the discrete rod did not converge");
    }

    /// The symmetric branch at the load (plain Newton by load steps from rest) and the state a
    /// descent reaches from it after a sideways kick: (energy, sideways displacement of p) each.
    fn branches(&self, steps: usize) -> ((f64, f64), (f64, f64)) {
        let free = self.free();
        let mut z = vec![0.0; free.len()];
        let full = self.force;
        let mut sym = 0.0;
        for k in 1..=steps {
            let rod = Self {
                force: full * k as f64 / steps as f64,
                rest: self.rest.clone(),
                ..*self
            };
            let (zn, e) = rod.minimise(z, &free, false);
            z = zn;
            sym = e;
        }
        let top = self.n / 2;
        let sway_of = |z: &[f64]| self.positions(z, &free)[top].x - self.rest[top].x;
        let sym_sway = sway_of(&z);
        // Kick every node sideways in proportion to its height above q (a sway), then descend.
        let kicked: Vec<f64> = free
            .iter()
            .zip(&z)
            .map(|(&k, &v)| {
                if k % 2 == 0 {
                    v + 0.2 * (self.rest[k / 2].y + R)
                } else {
                    v
                }
            })
            .collect();
        let (zs, e) = self.minimise(kicked, &free, true);
        ((sym, sym_sway), (e, sway_of(&zs)))
    }
}

#[test]
fn swayed_equilibria_are_stable_and_below_the_symmetric_branch() {
    let ei = material().bending_stiffness();
    for (support, load, critical) in [(Support::Clamped, 4.0, 2.786), (Support::Point, 2.5, 1.946)]
    {
        let p = load * ei / (R * R);
        let sq = ring_squeeze(support, 128);
        let sol = sq.solve(p, &NewtonParams::default()).unwrap();
        // The path met one bifurcation, at the critical load, and switched branch.
        assert_eq!(sol.info.events.len(), 1, "{:?}", sol.info.events);
        let ev = sol.info.events[0];
        assert_eq!(ev.kind, PathEventKind::Bifurcation);
        let at = ev.force * R * R / ei;
        assert!((at / critical - 1.0).abs() < 2e-3, "{support:?}: {at}");
        // The answer is a stable equilibrium (no negative eigenvalue).
        assert_eq!(sq.negative_eigenvalues(&sol.dofs, 0.0).unwrap(), 0);
        let sway = cross(&sol.direction, &(sol.p_tilde - sol.p));

        // The same ring as an independent discrete rod, at two resolutions. Its swayed state
        // converges slowly (about first order at these sizes: the loop bends sharply), so it
        // is extrapolated in 1/n from n = 64 and 128, and its own change between them is the
        // scale of its error.
        let mut rods = Vec::new();
        for n in [64, 128] {
            let rod = DiscreteRod::new(n, p, support == Support::Clamped);
            let ((e_sym, sym_sway), (e_sway, rod_sway)) = rod.branches(16);
            assert!(
                sym_sway.abs() < 1e-9 * R,
                "the symmetric branch kept its symmetry"
            );
            assert!(
                e_sway < e_sym,
                "{support:?}: rod sway {e_sway} vs symmetric {e_sym}"
            );
            // The FEM's swayed state has less energy than the symmetric branch.
            assert!(
                sol.info.energy < e_sym,
                "{support:?}: {} vs {e_sym}",
                sol.info.energy
            );
            rods.push((e_sway, rod_sway.abs()));
        }
        let (e_ext, s_ext) = (2.0 * rods[1].0 - rods[0].0, 2.0 * rods[1].1 - rods[0].1);
        let (de, ds) = ((rods[1].0 - rods[0].0).abs(), (rods[1].1 - rods[0].1).abs());
        eprintln!(
            "{support:?}: FEM energy {:e} J, sway {:.5} R; rod (64, 128, extrapolated) energy \
             {:e}, {:e}, {e_ext:e}; sway {:.5}, {:.5}, {:.5}",
            sol.info.energy,
            sway.abs() / R,
            rods[0].0,
            rods[1].0,
            rods[0].1 / R,
            rods[1].1 / R,
            s_ext / R
        );
        assert!(
            (sol.info.energy - e_ext).abs() < 0.5 * de,
            "{support:?} energy"
        );
        assert!((sway.abs() - s_ext).abs() < 0.5 * ds, "{support:?} sway");
    }
}

#[test]
fn bifurcation_loads_of_the_ring() {
    let ei = material().bending_stiffness();
    for (support, critical) in [(Support::Clamped, 2.786), (Support::Point, 1.946)] {
        let sq = ring_squeeze(support, 128);
        let sol = sq
            .solve(1.1 * critical * ei / (R * R), &NewtonParams::default())
            .unwrap();
        let ev = sol.info.events[0];
        assert_eq!(ev.kind, PathEventKind::Bifurcation);
        assert!(
            ev.load_alignment < 1e-6,
            "a pure sway: {}",
            ev.load_alignment
        );
        let at = ev.force * R * R / ei;
        assert!((at / critical - 1.0).abs() < 2e-3, "{support:?}: {at}");
    }
}
