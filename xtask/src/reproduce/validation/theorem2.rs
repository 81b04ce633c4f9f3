//! Theorem 2: the linear grasps do not depend on the force.

use grasp::fem_linear::LinearEngine;
use grasp::fem_linear::exact::ExactEngine;
use serde_json::json;

use crate::XtaskError;
use crate::report::{Section, num};
use crate::reproduce::PAPER_FORCE;
use crate::reproduce::run::Run;
use crate::study::{AtlasRun, Fixture};

pub(crate) fn theorem2_checks(
    run: &mut Run<'_>,
    sec: &mut Section,
    table: &[Fixture],
    runs: &[Vec<AtlasRun>],
) -> Result<(), XtaskError> {
    let mut rows = Vec::new();
    for (fx, shape_runs) in table.iter().zip(runs) {
        for model_runs in [&shape_runs[0], &shape_runs[2]] {
            let model = model_runs.model;
            let engine = ExactEngine::new(fx.contour.clone(), fx.material, model)?;
            let (mut worst_force, mut worst_swap, mut ratio_err) = (0.0f64, 0.0f64, 0.0f64);
            for g in &model_runs.atlas.grasps {
                let a = engine.solve(g.s_q, g.s_p, PAPER_FORCE)?;
                let b = engine.solve(g.s_q, g.s_p, 2.0 * PAPER_FORCE)?;
                worst_force = worst_force
                    .max(a.compliance().g2_sine().abs())
                    .max(b.compliance().g2_sine().abs());
                ratio_err = ratio_err.max(
                    (b.displacement_p() - 2.0 * a.displacement_p()).norm()
                        / b.displacement_p().norm(),
                );
                let swapped = engine.compliance(g.s_p, g.s_q)?;
                worst_swap = worst_swap.max(swapped.g2_sine().abs());
            }
            let key = format!("theorem2.{}.{}", fx.file, model.name());
            run.put(&format!("{key}.max_sine"), json!(worst_force));
            run.put(&format!("{key}.max_swapped_sine"), json!(worst_swap));
            rows.push(vec![
                format!("`{}`", fx.file),
                model.name().into(),
                model_runs.atlas.grasps.len().to_string(),
                num(worst_force, 2),
                num(ratio_err, 2),
                num(worst_swap, 2),
            ]);
        }
    }
    sec.text(
        "**Theorem 2 on the fixtures.** Every grasp of the exact atlases, solved at 0.3 N and \
         0.6 N: p̃ stays on the line pq (largest sin∠(δ_p, pq)), the displacement doubles \
         exactly, and, in the `Clamped` model, swapping the fingers gives a grasp again \
         (docs/mechanics.md, section 6); in the `Point` model the swap is not a grasp in general.",
    );
    sec.table(
        &[
            "shape",
            "model",
            "grasps",
            "max sin∠(δ_p, pq)",
            "max ‖δ(2f) − 2δ(f)‖/‖δ(2f)‖",
            "max sin after q ↔ p",
        ],
        rows,
    );
    Ok(())
}
