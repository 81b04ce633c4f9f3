//! Every grasp of the atlas at a force is a root of the (G2) offset of the equilibrium that the
//! load path from rest reaches, checked by solving each placement again on its own, outside
//! the atlas (no warm start, no shared mesh), and no grasp is listed twice.
//!
//! The atlas samples the offset with warm starts, and a chain of warm starts can move onto
//! another equilibrium; where it does, the sampled offset jumps, and a jump must not be taken
//! for a root. This case (the Fig. 4 shape at twice the force f₁ of the report) had one.

use std::path::Path;
use std::sync::OnceLock;

use grasp::Shape;
use grasp::fem_linear::{ContactModel, g2_offset};
use grasp::fem_nonlinear::{NewtonParams, NonlinearModel};
use grasp::synth::{ForceAtlas, ForceParams};

/// 2 f₁ of the report: f₁ moves the Fig. 4 placement's p by a tenth of |pq| in linear theory.
const FORCE: f64 = 3.430_599_499_166_9e-7;

/// The Fig. 4 shape and its atlas at 2 f₁ (48 still fingers, 120 elements, `Clamped`),
/// computed once for both tests.
fn fig4_atlas() -> &'static (Shape, ForceAtlas) {
    static ATLAS: OnceLock<(Shape, ForceAtlas)> = OnceLock::new();
    ATLAS.get_or_init(|| {
        let shape = Shape::load(Path::new("fixtures/fig4.json")).unwrap();
        let mut params = ForceParams::new(FORCE, 48);
        params.elements = 120;
        let atlas = ForceAtlas::compute(
            &shape.contour,
            &shape.material,
            shape.friction,
            ContactModel::Clamped,
            &params,
        )
        .unwrap();
        (shape, atlas)
    })
}

#[test]
fn every_grasp_at_a_force_is_a_root_of_its_own_load_path() {
    let (shape, atlas) = fig4_atlas();
    let force = FORCE;
    let grasps = &atlas.atlas.grasps;
    assert!(grasps.len() >= 30, "only {} grasps", grasps.len());
    let model = NonlinearModel::new(
        shape.contour.clone(),
        shape.material,
        120,
        ContactModel::Clamped.into(),
    )
    .unwrap();
    let l = shape.contour.perimeter();
    for (i, g) in grasps.iter().enumerate() {
        for h in &grasps[..i] {
            let same = h.finger == g.finger && (h.s_p - g.s_p).abs() < 1e-6 * l;
            assert!(
                !same,
                "grasp at (s_q, s_p) = ({}, {}) listed twice",
                g.s_q, g.s_p
            );
        }
        let sol = model
            .squeeze(g.s_q, g.s_p)
            .unwrap()
            .solve(force, &NewtonParams::default())
            .unwrap();
        let offset = g2_offset(sol.p, sol.q, sol.p_tilde);
        assert!(
            offset.abs() < 1e-6,
            "(s_q, s_p) = ({:.6}, {:.6}) m: the load path's offset is {offset:e}",
            g.s_q,
            g.s_p
        );
    }
}

/// Regression: the same atlas's still finger 24 (s_q = 15.0 mm) has a real root at
/// s_p ≈ 28.653 mm, where the load path from rest crosses the (G2) line. The chain of
/// warm-started samples used to move onto another equilibrium branch at the sample just past
/// it (offset −0.0196 instead of +0.0008), so the samples showed no sign change there and the
/// root was lost. The root is found here by bisection on load-path solves alone (no atlas, no
/// warm start), and the atlas must list it for that finger to 1e-4 L.
#[test]
fn a_warm_start_chain_that_changes_branch_does_not_lose_the_load_paths_root() {
    // A bracket of 1 mm (1/30 of L) about the root.
    assert_the_atlas_lists_the_load_paths_root(24, (28.0e-3, 29.0e-3));
}

/// Regression: finger 23 (s_q = 23 L / 48) has a root of the load path's offset just past the
/// seam, s_p ≈ 5e-5 L, at a stable equilibrium whose deformed cones hold the segment (margins
/// about 0.65 and 0.73 rad). The atlas refined it by Brent but rejected it: the load path from
/// rest at the root had converged to a state with q translated (the KKT solves of the unpivoted
/// band factorisation left the constraint rows C dx = 0 off where the rigid motions are nearly
/// free, and Newton's projected residual does not see a violated constraint), whose offset was
/// −6.5e-3. The root is found here by bisection on load-path solves alone, and the
/// atlas must list it for that finger to 1e-4 L.
#[test]
fn the_root_just_past_the_seam_is_listed() {
    // A bracket across the seam, 4e-3 L on each side.
    let l = fig4_atlas().0.contour.perimeter();
    assert_the_atlas_lists_the_load_paths_root(23, (-4e-3 * l, 4e-3 * l));
}

/// The root of the (G2) offset of still finger `finger` (of 48) in the arc-length bracket
/// `(lo, hi)` (it may reach past the seam), located by bisection to 1e-9 L on load-path solves
/// from rest alone (no atlas, no warm start) after checking the bracket's signs, must be among
/// the atlas's grasps of that finger to 1e-4 L (cyclic distance).
fn assert_the_atlas_lists_the_load_paths_root(finger: usize, (mut lo, mut hi): (f64, f64)) {
    let (shape, atlas) = fig4_atlas();
    let l = shape.contour.perimeter();
    let s_q = finger as f64 * l / 48.0;
    let model = NonlinearModel::new(
        shape.contour.clone(),
        shape.material,
        120,
        ContactModel::Clamped.into(),
    )
    .unwrap();
    let offset = |s_p: f64| {
        let sol = model
            .squeeze(s_q, shape.contour.wrap(s_p))
            .unwrap()
            .solve(FORCE, &NewtonParams::default())
            .unwrap();
        g2_offset(sol.p, sol.q, sol.p_tilde)
    };
    let (f_lo, f_hi) = (offset(lo), offset(hi));
    assert!(f_lo < 0.0 && f_hi > 0.0, "no bracket: {f_lo:e}, {f_hi:e}");
    while hi - lo > 1e-9 * l {
        let mid = 0.5 * (lo + hi);
        if offset(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let root = shape.contour.wrap(0.5 * (lo + hi));
    let grasps: Vec<_> = atlas
        .atlas
        .grasps
        .iter()
        .filter(|g| g.finger == finger)
        .collect();
    let nearest = grasps
        .iter()
        .map(|g| {
            let d = (g.s_p - root).rem_euclid(l);
            d.min(l - d)
        })
        .fold(f64::INFINITY, f64::min);
    assert!(
        nearest < 1e-4 * l,
        "finger {finger}: the load path's root s_p = {:.6e} L is not among its grasps {:?} (L)",
        root / l,
        grasps.iter().map(|g| g.s_p / l).collect::<Vec<_>>()
    );
}

/// The load path from rest ends on the constraints: q does not move (C x = 0 to rounding).
/// At this placement (finger 23, s_p = 0.1 L / 48, where the knot of p sits a quarter element
/// past the seam) the KKT solves used to leave q translated by 3.7e-5 m (1.2e-3 L), a state
/// that is no equilibrium of the squeeze (another solve there reached the equilibrium).
#[test]
fn the_load_path_keeps_q_fixed_past_the_seam() {
    let (shape, _) = fig4_atlas();
    let l = shape.contour.perimeter();
    let model = NonlinearModel::new(
        shape.contour.clone(),
        shape.material,
        120,
        ContactModel::Clamped.into(),
    )
    .unwrap();
    let s_q = 23.0 * l / 48.0;
    let squeeze = model.squeeze(s_q, 0.1 * l / 48.0).unwrap();
    let sol = squeeze.solve(FORCE, &NewtonParams::default()).unwrap();
    let moved = (squeeze.deformed_point(&sol, s_q).unwrap() - sol.q).norm();
    assert!(moved < 1e-12 * l, "q moved by {moved:e} m");
    let scale = sol.dofs.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for row in squeeze.constraint_rows() {
        let c: f64 = row.iter().map(|&(i, v)| v * sol.dofs[i]).sum();
        let size: f64 = row.iter().map(|&(_, v)| v.abs()).sum();
        assert!(c.abs() <= 1e-10 * size * scale, "C x = {c:e}");
    }
}
