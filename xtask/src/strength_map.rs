//! Beyond the paper: how hard the Fig. 4 shape's grasps can be squeezed under large
//! deformation (the strength map), and the Fig. 6 placement's strength F* and re-adjusted p.

use grasp::fem_linear::ContactModel;
use grasp::fem_nonlinear::{NonlinearModel, Support};
use grasp::synth::{StrengthLimit, StrengthParams, follow_grasp, strength, strength_map};
use serde_json::{Value, json};

use crate::XtaskError;
use crate::report::{Section, num};
use crate::reproduce::VISIBLE_FRACTION;
use crate::study::{self, Engine, Fixture};

/// Still-finger placements of the strength map's atlas (a full run; `--quick` uses 16).
pub const MAP_FINGERS: usize = 40;
/// Elements of the strength map's nonlinear mesh.
pub const MAP_ELEMENTS: usize = 48;

fn strength_error(e: grasp::synth::StrengthError) -> XtaskError {
    XtaskError::Missing(format!("strength: {e}"))
}

/// The Fig. 6 placement followed to 2 f₁ along its root (`grasp_synth::follow_grasp`), in the
/// footnote-5 model with `elements` elements: the re-adjusted s_p (m), and f₁ (N).
///
/// # Errors
/// Any layer's error; [`XtaskError::Missing`] when the grasp is lost before 2 f₁.
pub fn fig6_readjusted(
    fx: &Fixture,
    (s_q, s_p): (f64, f64),
    elements: usize,
) -> Result<(f64, f64), XtaskError> {
    let unit = study::linear_squeeze(fx, ContactModel::Clamped, s_q, s_p, 1.0, 8)?;
    let pq = (unit.q - unit.p).norm();
    let f1 = VISIBLE_FRACTION * pq / unit.displacement.norm();
    let model = NonlinearModel::new(
        fx.contour.clone(),
        fx.material,
        elements,
        Support::MeanRotation,
    )?;
    let params = StrengthParams {
        steps: 4,
        newton: study::newton(),
        ..StrengthParams::default()
    };
    match follow_grasp(&model, s_q, s_p, fx.friction, 2.0 * f1, &params).map_err(strength_error)? {
        Ok(point) => Ok((fx.contour.wrap(point.s_p), f1)),
        Err(why) => Err(XtaskError::Missing(format!(
            "the Fig. 6 placement is lost before 2 f1 ({})",
            why.name()
        ))),
    }
}

/// The Fig. 6 placement's strength in the footnote-5 model with `elements` elements, and
/// [`fig6_readjusted`]'s re-adjusted s_p (m) and f₁ (N).
fn fig6_strength(
    fx: &Fixture,
    (s_q, s_p): (f64, f64),
    elements: usize,
) -> Result<(grasp::synth::Strength, f64, f64), XtaskError> {
    let fig6 = NonlinearModel::new(
        fx.contour.clone(),
        fx.material,
        elements,
        Support::MeanRotation,
    )?;
    let st = strength(
        &fig6,
        s_q,
        s_p,
        fx.friction,
        &StrengthParams {
            newton: study::newton(),
            ..StrengthParams::default()
        },
    )
    .map_err(strength_error)?;
    let (root, f1) = fig6_readjusted(fx, (s_q, s_p), elements)?;
    Ok((st, root, f1))
}

/// The section and its numbers (keys `strength.*`). `report_root_mm` is the Fig. 6 section's
/// secant search result (s_p in mm), if it ran.
///
/// # Errors
/// Any layer's error.
pub fn strength_section(
    fx: &Fixture,
    fingers: usize,
    placement: (f64, f64),
    elements: usize,
    report_root_mm: Option<f64>,
) -> Result<(Section, Vec<(String, Value)>), XtaskError> {
    let mut sec = Section::new(
        "strength",
        "Beyond the paper: the strength of every grasp under large deformation",
        "The paper's grasps are force-independent (linear theory); it names large deformation as \
         future work.",
    );
    let mut out: Vec<(String, Value)> = Vec::new();
    let u = fx.unit;
    // The map.
    let run = study::atlas(fx, Engine::EXACT, ContactModel::Clamped, fingers)?;
    let model = NonlinearModel::new(
        fx.contour.clone(),
        fx.material,
        MAP_ELEMENTS,
        Support::Clamped,
    )?;
    let params = StrengthParams::default();
    // The map and the Fig. 6 placement are independent: side by side, the placement's solves
    // fill the core the map's last grasps leave idle.
    let (mapped, fig6) = rayon::join(
        || {
            let t = std::time::Instant::now();
            strength_map(&model, &run.atlas, &params, &|| {})
                .map_err(strength_error)
                .map(|map| (map, t.elapsed().as_secs_f64()))
        },
        || fig6_strength(fx, placement, elements),
    );
    let (map, seconds) = mapped?;
    let (st, root, f1) = fig6?;
    let mut forces: Vec<f64> = map.iter().map(|s| s.force).collect();
    forces.sort_by(f64::total_cmp);
    let mut by_limit: Vec<(StrengthLimit, usize)> = Vec::new();
    for s in &map {
        match by_limit.iter_mut().find(|(l, _)| *l == s.limited_by) {
            Some((_, n)) => *n += 1,
            None => by_limit.push((s.limited_by, 1)),
        }
    }
    out.push(("strength.map_grasps".into(), json!(map.len())));
    out.push(("strength.map_seconds".into(), json!(seconds)));
    if let (Some(lo), Some(hi)) = (forces.first(), forces.last()) {
        let median = forces[forces.len() / 2];
        out.push(("strength.map_min_N".into(), json!(lo)));
        out.push(("strength.map_median_N".into(), json!(median)));
        out.push(("strength.map_max_N".into(), json!(hi)));
        sec.text(format!(
            "Every grasp of the exact `Clamped` atlas of the Fig. 4 shape (N = {fingers}, {} \
             grasps) followed under the nonlinear model ({MAP_ELEMENTS} elements) with p moved \
             along its root as the force grows, to the force F* at which it is lost \
             (docs/mechanics.md, section 8): F* from {} N to {} N, median {} N ({} s). A \
             grasp that ends in `solver_failure` was not shown lost: the solver gave up there, \
             so its F* is only a lower bound.",
            map.len(),
            num(*lo, 3),
            num(*hi, 3),
            num(median, 3),
            num(seconds, 2)
        ));
    }
    let rows = by_limit
        .iter()
        .map(|(l, n)| {
            out.push((format!("strength.map_limited_by.{}", l.name()), json!(n)));
            vec![l.name().to_string(), n.to_string()]
        })
        .collect();
    sec.table(&["what ends the grasp", "grasps"], rows);
    let mut rows = Vec::new();
    for (s, g) in map.iter().zip(&run.atlas.grasps) {
        rows.push(vec![
            num(g.s_q / u, 4),
            num(g.s_p / u, 5),
            num(s.force, 3),
            s.limited_by.name().to_string(),
            num(s.shift_at_limit / u, 3),
        ]);
    }
    sec.table(
        &[
            "s_q (mm)",
            "s_p (mm)",
            "F* (N)",
            "ends by",
            "shift of p at F* (mm)",
        ],
        rows,
    );
    // The Fig. 6 placement.
    out.push(("strength.fig6_F_star_N".into(), json!(st.force)));
    out.push(("strength.fig6_F_star_over_f1".into(), json!(st.force / f1)));
    out.push((
        "strength.fig6_limited_by".into(),
        json!(st.limited_by.name()),
    ));
    out.push(("strength.fig6_root_s_p_mm".into(), json!(root / u)));
    let agreement = match report_root_mm {
        Some(r) => {
            out.push((
                "strength.fig6_root_minus_report_mm".into(),
                json!(root / u - r),
            ));
            format!(
                "; the Fig. 6 section's secant search gives {} mm (difference {} mm)",
                num(r, 6),
                num(root / u - r, 2)
            )
        }
        None => String::new(),
    };
    sec.text(format!(
        "**The Fig. 6 placement** (footnote-5 support, {elements} elements): strength F* = {} N \
         = {} f₁, ended by {}. Followed along its root to 2 f₁ = {} N, p re-adjusts to \
         s_p = {} mm{agreement}.",
        num(st.force, 3),
        num(st.force / f1, 3),
        st.limited_by.name(),
        num(2.0 * f1, 3),
        num(root / u, 6),
    ));
    Ok((sec, out))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The root followed by `follow_grasp` and the report's own secant search
    /// (`study::nonlinear_root`, tolerance 1e-6 on the offset) find the same grasp at 2 f₁.
    #[test]
    fn fig6_readjusted_p_matches_the_reports_secant_search() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures");
        let fx = Fixture::load(&dir, "fig4").unwrap();
        let run = study::atlas(&fx, Engine::EXACT, ContactModel::Clamped, 120).unwrap();
        let placement = study::fig4_grasp(&run).unwrap();
        let elements = 96;
        let (root, f1) = fig6_readjusted(&fx, placement, elements).unwrap();
        let report = study::nonlinear_root(
            &fx,
            Support::MeanRotation,
            elements,
            placement.0,
            placement.1,
            2.0 * f1,
        )
        .unwrap();
        let l = fx.contour.perimeter();
        let d = study::arc_distance(root, report.s_p, l);
        // The report stops at |offset| ≤ 1e-6, i.e. within 1e-6 / |d offset/ds| of the root;
        // the shift itself is tens of micrometres, so agreeing to 1e-6 L is a real check.
        assert!(d < 1e-6 * l, "follow {root} vs report {} (m)", report.s_p);
        assert!((root - placement.1).abs() > 1e-5 * l, "the root did move");
    }
}
