//! Fig. 4: one grasp of the first shape, squeezed by the paper's force in both models.

use grasp::fem_linear::ContactModel;
use serde_json::json;

use super::run::Run;
use super::{PAPER_FORCE, VISIBLE_FRACTION};
use crate::XtaskError;
use crate::figures;
use crate::report::{Section, num};
use crate::study::{self, Engine, Fixture};

/// Fig. 4: returns the section and the placement (s_q, s_p) in metres.
pub(super) fn fig4_section(
    run: &mut Run<'_>,
    fx: &Fixture,
) -> Result<(Section, (f64, f64)), XtaskError> {
    let mut sec = Section::new(
        "fig4",
        "Fig. 4: a grasp of a closed cubic spline, linear elasticity",
        "A computed grasp G(p, q) of a cubic spline, small deformation; friction cones drawn at \
         the contacts. Under a squeezing force of 0.3 N along q − p the upper contact moves from \
         p to p̃ along the segment pq.",
    );
    let n = run.sizes.fig4;
    let atlas = study::atlas(fx, Engine::EXACT, ContactModel::Clamped, n)?;
    let (s_q, s_p) = study::fig4_grasp(&atlas)
        .ok_or_else(|| XtaskError::Missing("the Fig. 4 shape has no traced grasp".into()))?;
    let lin = study::linear_squeeze(fx, ContactModel::Clamped, s_q, s_p, PAPER_FORCE, 400)?;
    let pq = (lin.q - lin.p).norm();
    let d = lin.displacement.norm();
    let scale = VISIBLE_FRACTION * pq / d;
    let drawn_p = lin.p + scale * lin.displacement;
    let drawn: Vec<_> = fx
        .contour
        .sample(lin.deformed.len())
        .iter()
        .zip(&lin.deformed)
        .map(|(a, b)| a + scale * (b - a))
        .collect();
    let svg = figures::deform_svg(
        fx,
        s_q,
        s_p,
        drawn_p,
        Some(&drawn),
        &format!(
            "Fig. 4: G(p, q), linear elasticity; δ drawn ×{}",
            num(scale, 3)
        ),
    )?;
    let file = run.picture("fig4", &svg)?;
    let u = fx.unit;
    for (k, v) in [
        ("fig4.n", json!(n)),
        ("fig4.s_q_mm", json!(s_q / u)),
        ("fig4.s_p_mm", json!(s_p / u)),
        ("fig4.pq_mm", json!(pq / u)),
        ("fig4.displacement_m_at_0.3N", json!(d)),
        ("fig4.displacement_over_pq", json!(d / pq)),
        ("fig4.g2_sine", json!(lin.g2_sine)),
        ("fig4.max_strain_at_0.3N", json!(lin.max_strain)),
        ("fig4.drawing_scale", json!(scale)),
        ("fig4.force_drawn_N", json!(PAPER_FORCE * scale)),
        ("fig4.atlas_grasps", json!(atlas.atlas.grasps.len())),
    ] {
        run.put(k, v);
    }
    sec.text(format!(
        "Placement: in the exact `Clamped` atlas of the Fig. 4 shape (N = {n}), among the \
         grasps on traced segment pairs with at least half the widest friction margin, the one \
         most compliant along pq (a visible squeeze at the smallest force): s_q = {} mm, s_p = {} mm, |pq| = {} mm. The (G2) residual \
         there is sin∠(δ_p, pq) = {} (a root refined in continuous arc length).",
        num(s_q / u, 5),
        num(s_p / u, 5),
        num(pq / u, 4),
        num(lin.g2_sine, 2)
    ));
    sec.text(format!(
        "**Displacement scale.** With the paper's SI numbers (EI = {} N m²) linear theory moves p \
         by |δ_p| = {} m under 0.3 N, {} times |pq|, with a largest fibre strain of {}: far \
         outside linear theory (docs/mechanics.md, section 7). Linear displacements are proportional to the force, \
         so the picture draws δ scaled by {} (|p̃ − p| = {} |pq|), which is the linear answer \
         for a force of {} N. The direction of p → p̃ does not depend on the scale (Theorem 2).",
        num(fx.material.bending_stiffness(), 3),
        num(d, 3),
        num(d / pq, 3),
        num(lin.max_strain, 3),
        num(scale, 3),
        num(VISIBLE_FRACTION, 2),
        num(PAPER_FORCE * scale, 3)
    ));
    sec.figure(
        &file,
        "Fig. 4 reproduced: shape (black), friction cones at p and q (green), p → p̃ (red), \
         deformed shape (dashed blue) at the stated scale; black dot: s = 0.",
    );
    Ok((sec, (s_q, s_p)))
}
