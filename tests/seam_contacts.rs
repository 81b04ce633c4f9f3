//! A contact at or next to the periodic seam s = 0 (mesh parameter u = 0 = N) is an ordinary
//! contact: in the linear regime the nonlinear model's (G2) offset per unit force, and the
//! linear FEM's compliance, are continuous across the seam and agree with the exact linear
//! engine there as well as they do elsewhere on the loop.
//!
//! (The fault this guards against: when a clamped contact moved the knot at u = 0 just past 0,
//! or wrapped it to just below N, the quadrature points of [0, first knot) were evaluated on the
//! basis interval shifted by one period, i.e. its cubics extrapolated N elements away.)

use std::path::PathBuf;

use grasp_fem_linear::exact::ExactEngine;
use grasp_fem_linear::fem::FemEngine;
use grasp_fem_linear::{Compliance, ContactModel, LinearEngine, Material};
use grasp_fem_nonlinear::{NewtonParams, NonlinearModel, Support, g2_offset};
use grasp_geom::{Contour, cross};

/// Elements of both FEM models (the report's mesh).
const N: usize = 120;
/// A force in the linear regime (N): the offset per unit force is the linear compliance's.
const TINY: f64 = 1e-12;

fn fig4() -> Contour {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures/fig4.json");
    grasp::Shape::load(&path).expect("fixture loads").contour
}

/// The (G2) offset per unit force of a linear compliance: cross(û, B û) / |pq|.
fn linear_offset(c: &Compliance) -> f64 {
    let u = c.direction();
    cross(&u, &(c.matrix * u)) / (c.q - c.p).norm()
}

struct Engines {
    l: f64,
    nonlinear: NonlinearModel,
    exact: ExactEngine,
    fem: FemEngine,
}

impl Engines {
    fn new() -> Self {
        let c = fig4();
        let material = Material::new(1e6, 1e-4, 1e-4).expect("paper's material");
        Self {
            l: c.perimeter(),
            nonlinear: NonlinearModel::new(c.clone(), material, N, Support::Clamped)
                .expect("nonlinear model"),
            exact: ExactEngine::new(c.clone(), material, ContactModel::Clamped)
                .expect("exact engine"),
            fem: FemEngine::new(c, material, ContactModel::Clamped, N).expect("fem engine"),
        }
    }

    /// The nonlinear model's (G2) offset per unit force at a tiny force; the solve must
    /// converge.
    fn nonlinear(&self, s_q: f64, s_p: f64) -> f64 {
        let sq = self.nonlinear.squeeze(s_q, s_p).expect("placement");
        let sol = sq
            .solve(TINY, &NewtonParams::default())
            .unwrap_or_else(|e| panic!("s_q {s_q:e} s_p {s_p:e}: {e}"));
        assert!(sol.info.converged);
        g2_offset(sol.p, sol.q, sol.p_tilde) / TINY
    }

    fn exact(&self, s_q: f64, s_p: f64) -> Compliance {
        let w = |s: f64| s.rem_euclid(self.l);
        self.exact.compliance(w(s_q), w(s_p)).expect("exact")
    }

    fn fem(&self, s_q: f64, s_p: f64) -> Compliance {
        let w = |s: f64| s.rem_euclid(self.l);
        self.fem.compliance(w(s_q), w(s_p)).expect("fem")
    }
}

/// Relative accuracy of the nonlinear model at 120 elements against the exact linear engine,
/// checked first away from the seam and then required at the seam.
const NONLINEAR_ACCURACY: f64 = 1e-3;

#[test]
fn the_clamped_offset_is_continuous_across_the_seam_and_matches_the_exact_engine() {
    let e = Engines::new();
    let l = e.l;
    let sq = 23.0 / 48.0 * l;
    let bound = e.fem.g2_sine_error_bound();

    // Away from the seam (p on and between nodes, off any knot at u = 0): the accuracy the
    // seam must meet too.
    for sp in [0.3 * l, 0.1234 * l, 0.8 * l] {
        let want = linear_offset(&e.exact(sq, sp));
        let got = e.nonlinear(sq, sp);
        assert!(
            (got - want).abs() <= NONLINEAR_ACCURACY * want.abs(),
            "away from the seam s_p = {sp:e}: {got} vs exact {want}"
        );
    }

    let seam = [-2e-5, -1e-5, -1e-9, 0.0, 1e-9, 1e-5].map(|x| x * l);
    let mut nonlinear = Vec::new();
    let mut exact = Vec::new();
    let mut fem = Vec::new();
    for &sp in &seam {
        let ex = e.exact(sq, sp);
        let fe = e.fem(sq, sp);
        let nl = e.nonlinear(sq, sp);
        let want = linear_offset(&ex);
        assert!(
            (nl - want).abs() <= NONLINEAR_ACCURACY * want.abs(),
            "nonlinear at s_p = {:e} L: {nl} vs exact {want}",
            sp / l
        );
        // The linear FEM's (G2) sine within its own stated error bound.
        let err = (fe.g2_sine() - ex.g2_sine()).abs();
        assert!(
            err <= bound,
            "linear FEM at s_p = {:e} L: sine error {err:e} above its bound {bound:e}",
            sp / l
        );
        nonlinear.push(nl);
        exact.push(want);
        fem.push(linear_offset(&fe));
    }
    // Continuity: over 1e-9 L on either side of the seam each model changes as the exact
    // offset does (by ~1e-6 relative), to 1e-6 of the value.
    let zero = 3;
    for i in [2, 4] {
        let d_exact = exact[i] - exact[zero];
        for (name, v) in [("nonlinear", &nonlinear), ("linear FEM", &fem)] {
            let d = v[i] - v[zero];
            assert!(
                (d - d_exact).abs() <= 1e-6 * exact[zero].abs(),
                "{name} jumps across the seam: {} at s_p = {:e} L, {} at 0 (exact changes by \
                 {d_exact})",
                v[i],
                seam[i] / l,
                v[zero]
            );
        }
    }
}

#[test]
fn a_still_finger_at_the_seam_gives_the_same_offsets_as_one_just_past_it() {
    let e = Engines::new();
    let l = e.l;
    for sp in [0.3 * l, 0.55 * l] {
        let at_zero = e.nonlinear(0.0, sp);
        let fem_zero = linear_offset(&e.fem(0.0, sp));
        let want = linear_offset(&e.exact(0.0, sp));
        assert!((at_zero - want).abs() <= NONLINEAR_ACCURACY * want.abs());
        for sq in [1e-9 * l, -1e-9 * l] {
            let d_exact = linear_offset(&e.exact(sq, sp)) - want;
            for (name, base, v) in [
                ("nonlinear", at_zero, e.nonlinear(sq, sp)),
                ("linear FEM", fem_zero, linear_offset(&e.fem(sq, sp))),
            ] {
                assert!(
                    (v - base - d_exact).abs() <= 1e-6 * want.abs(),
                    "{name}: s_q = {:e} L gives {v}, s_q = 0 gives {base} (s_p = {:e} L)",
                    sq / l,
                    sp / l
                );
            }
        }
    }
}
