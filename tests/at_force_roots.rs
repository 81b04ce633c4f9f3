//! Every grasp of the atlas at a force is a root of the (G2) offset of the equilibrium that the
//! load path from rest reaches, checked by solving each placement again on its own, outside
//! the atlas (no warm start, no shared mesh), and no grasp is listed twice.
//!
//! The atlas samples the offset with warm starts, and a chain of warm starts can move onto
//! another equilibrium; where it does, the sampled offset jumps, and a jump must not be taken
//! for a root. This case (the Fig. 4 shape at twice the force f₁ of the report) had one.

use std::path::Path;

use grasp::Shape;
use grasp::fem_linear::{ContactModel, g2_offset};
use grasp::fem_nonlinear::{NewtonParams, NonlinearModel};
use grasp::synth::{ForceAtlas, ForceParams};

#[test]
fn every_grasp_at_a_force_is_a_root_of_its_own_load_path() {
    let shape = Shape::load(Path::new("fixtures/fig4.json")).unwrap();
    // 2 f₁ of the report: f₁ moves the Fig. 4 placement's p by a tenth of |pq| in linear theory.
    let force = 3.430_599_499_166_9e-7;
    let mut params = ForceParams::new(force, 48);
    params.elements = 120;
    let atlas = ForceAtlas::compute(
        &shape.contour,
        &shape.material,
        shape.friction,
        ContactModel::Clamped,
        &params,
    )
    .unwrap();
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
