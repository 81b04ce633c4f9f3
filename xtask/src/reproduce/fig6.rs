//! Fig. 6: the Fig. 4 placement under a larger force, solved with the nonlinear model.

use grasp::fem_linear::ContactModel;
use grasp::fem_nonlinear::{NonlinearModel, Support};
use serde_json::json;

use super::run::Run;
use super::{PAPER_FORCE, VISIBLE_FRACTION};
use crate::XtaskError;
use crate::figures;
use crate::report::{Section, num};
use crate::study::{self, Fixture, LinearSqueeze, NonlinearSqueeze};

/// Fig. 6: the Fig. 4 placement under twice the (visible) force, nonlinear.
pub(super) fn fig6_section(
    run: &mut Run<'_>,
    fx: &Fixture,
    (s_q, s_p): (f64, f64),
) -> Result<Section, XtaskError> {
    let mut sec = Section::new(
        "fig6",
        "Fig. 6: the same placement under twice the force, nonlinear elasticity",
        "Increase the squeezing force of Fig. 4 from 0.3 to 0.6; due to the large deformation \
         nonlinear elasticity is used; only the constraint of no rigid-body rotation is imposed, \
         the contact tangents are free (footnote 5). The placement retains the grasp.",
    );
    let scale = linear_scale(run, fx, s_q, s_p)?;
    let paper_outcome = paper_force_outcome(run, fx, &scale, s_q, s_p)?;
    sec.text(units_text(fx, &scale, &paper_outcome));
    let elements = run.sizes.nonlinear;
    let (rows, shown) = support_rows(run, fx, elements, s_q, s_p, scale.f1);
    sec.table(
        &[
            "support",
            "(p̃ − p)·u / |pq|",
            "offset of p̃ from line pq / |pq|",
            "deformed cone margin (rad)",
            "grasp (G2 tol. 1e-6)",
            "Newton its",
            "residual",
            "time (s)",
        ],
        rows,
    );
    sec.text(format!(
        "Nonlinear model: {elements} elements, Newton on the exact Hessian with load stepping. \
         `mean_rotation` is footnote 5 (both contact tangents free, rigid rotation removed on \
         average); `clamped` is the model of Fig. 4; `point` holds only q's tangent. The \
         placement is a root of the linear (G2) residual in the `Clamped` model; under large \
         deformation the root moves, so the offset column says how far p̃ ends from the line \
         pq. Linear theory at 2 f₁ would give (p̃ − p)·u / |pq| = {}.",
        num(2.0 * VISIBLE_FRACTION, 2)
    ));
    sec.text(root_text(run, fx, elements, s_q, s_p, scale.f1));
    if let Some(nl) = shown {
        picture(run, &mut sec, fx, s_q, s_p, scale.f1, &nl)?;
    }
    Ok(sec)
}

/// The linear model's scale at the placement: the loop's compliance, the "visible" force f₁
/// and what the paper's 0.6 N does in linear theory.
struct LinearScale {
    /// |pq| (m).
    pq: f64,
    /// The force that moves p by `VISIBLE_FRACTION` |pq| in linear theory (N).
    f1: f64,
    /// The linear squeeze under the paper's 0.6 N.
    at_paper_force: LinearSqueeze,
}

/// Computes the linear scale and puts its numbers.
fn linear_scale(
    run: &mut Run<'_>,
    fx: &Fixture,
    s_q: f64,
    s_p: f64,
) -> Result<LinearScale, XtaskError> {
    let unit_force = study::linear_squeeze(fx, ContactModel::Clamped, s_q, s_p, 1.0, 8)?;
    let pq = (unit_force.q - unit_force.p).norm();
    let compliance = unit_force.displacement.norm(); // m per N
    let f1 = VISIBLE_FRACTION * pq / compliance;
    let lin06 = study::linear_squeeze(fx, ContactModel::Clamped, s_q, s_p, 2.0 * PAPER_FORCE, 8)?;
    run.put(
        "fig6.linear_displacement_m_at_0.6N",
        json!(lin06.displacement.norm()),
    );
    run.put("fig6.linear_max_strain_at_0.6N", json!(lin06.max_strain));
    run.put("fig6.f1_N", json!(f1));
    run.put("fig6.force_N", json!(2.0 * f1));
    Ok(LinearScale {
        pq,
        f1,
        at_paper_force: lin06,
    })
}

/// Solves the nonlinear model under the paper's 0.6 N; returns the sentence that says what
/// happened.
fn paper_force_outcome(
    run: &mut Run<'_>,
    fx: &Fixture,
    scale: &LinearScale,
    s_q: f64,
    s_p: f64,
) -> Result<String, XtaskError> {
    let pq = scale.pq;
    let model = NonlinearModel::new(
        fx.contour.clone(),
        fx.material,
        run.sizes.nonlinear,
        Support::MeanRotation,
    )?;
    let paper_attempt = model
        .squeeze(s_q, s_p)?
        .solve(2.0 * PAPER_FORCE, &study::newton());
    let paper_outcome = match &paper_attempt {
        Ok(sol) => {
            let along = (sol.p_tilde - sol.p).dot(&sol.direction) / pq;
            format!(
                "converges ({} Newton iterations) to |p̃ − p| = {} mm = {} |pq|{}",
                sol.info.iterations,
                num((sol.p_tilde - sol.p).norm() / fx.unit, 3),
                num((sol.p_tilde - sol.p).norm() / pq, 3),
                if along >= 1.0 {
                    ", with p̃ beyond q: the loop would pass through the still finger (the model \
                     has no contact), so not a grasp and not a physical state"
                } else {
                    ""
                }
            )
        }
        Err(e) => format!("stops (the library reports: {e})"),
    };
    run.put(
        "fig6.paper_force_nonlinear_converged",
        json!(paper_attempt.is_ok()),
    );
    Ok(paper_outcome)
}

/// The paragraph on the paper's units and the force this run uses instead.
fn units_text(fx: &Fixture, scale: &LinearScale, paper_outcome: &str) -> String {
    let LinearScale {
        pq,
        f1,
        at_paper_force: lin06,
    } = scale;
    let (pq, f1) = (*pq, *f1);
    format!(
        "**The paper's numbers are not consistent in SI.** With E = 10⁶ Pa and a 0.1 mm × 0.1 mm \
         section, EI = {} N m². At the Fig. 4 placement linear theory moves p by {} m under \
         0.6 N ({} |pq|, largest strain {}), far past q and far outside the theory. The nonlinear \
         solver at 0.6 N {}. The force that moves p by {} |pq| in linear theory is f₁ = {} N \
         (dimensionless f₁ L²/EI = {}). The paper calls Fig. 4 a small deformation with p̃ on the \
         segment pq, so this run uses f₁ for Fig. 4's \"0.3 N\" and **2 f₁ = {} N** for Fig. 6's \
         \"0.6 N\": the same ratio of the two loads, with a visible but moderate squeeze (the \
         10 % is our choice; the text gives no size). The paper's 0.3 N is {} \
         times f₁; read as E = 10⁶ N/mm² (10¹² Pa) instead of Pa, EI would be 10⁶ times larger \
         and the same visible squeeze would need {} N, the order of the paper's forces, which \
         suggests a slip of units in the paper, but that is a guess.",
        num(fx.material.bending_stiffness(), 3),
        num(lin06.displacement.norm(), 3),
        num(lin06.displacement.norm() / pq, 3),
        num(lin06.max_strain, 3),
        paper_outcome,
        num(VISIBLE_FRACTION, 2),
        num(f1, 3),
        num(
            f1 * fx.contour.perimeter().powi(2) / fx.material.bending_stiffness(),
            3
        ),
        num(2.0 * f1, 3),
        num(PAPER_FORCE / f1, 3),
        num(f1 * 1e6, 3)
    )
}

/// Solves the nonlinear squeeze at 2 f₁ with each support; puts the numbers and returns the
/// table rows and the footnote-5 solution (the one the picture shows).
fn support_rows(
    run: &mut Run<'_>,
    fx: &Fixture,
    elements: usize,
    s_q: f64,
    s_p: f64,
    f1: f64,
) -> (Vec<Vec<String>>, Option<NonlinearSqueeze>) {
    let mut rows = Vec::new();
    let mut shown = None;
    for support in [Support::MeanRotation, Support::Clamped, Support::Point] {
        let key = format!("fig6.{}", support.name());
        let nl = match study::nonlinear_squeeze(fx, support, elements, s_q, s_p, 2.0 * f1, 400) {
            Ok(nl) => nl,
            Err(e) => {
                run.put(&format!("{key}.error"), json!(e.to_string()));
                let mut row = vec![support.name().to_string(), format!("solver failed: {e}")];
                row.extend(std::iter::repeat_n("—".to_string(), 6));
                rows.push(row);
                continue;
            }
        };
        put_support(run, &key, &nl);
        rows.push(support_row(support, &nl));
        if support == Support::MeanRotation {
            shown = Some(nl);
        }
    }
    (rows, shown)
}

/// Puts the numbers of one support's nonlinear squeeze under `key`.
fn put_support(run: &mut Run<'_>, key: &str, nl: &NonlinearSqueeze) {
    let c = &nl.check;
    run.put(&format!("{key}.g2_offset"), json!(c.g2_offset));
    run.put(&format!("{key}.g2_along"), json!(c.g2_along));
    run.put(&format!("{key}.is_grasp"), json!(c.is_grasp));
    run.put(
        &format!("{key}.iterations"),
        json!(c.solution.info.iterations),
    );
    run.put(
        &format!("{key}.residual"),
        json!(c.solution.info.relative_residual),
    );
    run.put(&format!("{key}.seconds"), json!(nl.seconds));
}

/// The table row of one support's nonlinear squeeze.
fn support_row(support: Support, nl: &NonlinearSqueeze) -> Vec<String> {
    let c = &nl.check;
    vec![
        support.name().to_string(),
        num(c.g2_along, 4),
        num(c.g2_offset, 3),
        num(c.deformed_margin_p.min(c.deformed_margin_q), 3),
        if c.is_grasp {
            "yes".into()
        } else {
            "no".into()
        },
        c.solution.info.iterations.to_string(),
        num(c.solution.info.relative_residual, 2),
        num(nl.seconds, 3),
    ]
}

/// Searches the footnote-5 model's grasp near s_p at 2 f₁; puts the numbers and returns the
/// paragraph that reports it (or the failure).
fn root_text(
    run: &mut Run<'_>,
    fx: &Fixture,
    elements: usize,
    s_q: f64,
    s_p: f64,
    f1: f64,
) -> String {
    match study::nonlinear_root(fx, Support::MeanRotation, elements, s_q, s_p, 2.0 * f1) {
        Ok(root) => {
            let h = fx.contour.perimeter() / elements as f64;
            run.put("fig6.mean_rotation.root_s_p_mm", json!(root.s_p / fx.unit));
            run.put(
                "fig6.mean_rotation.root_shift_mm",
                json!((root.s_p - s_p) / fx.unit),
            );
            run.put(
                "fig6.mean_rotation.root_is_grasp",
                json!(root.check.is_grasp),
            );
            format!(
                "Keeping q and searching s_p (secant on the offset, {} nonlinear solves), the \
                 footnote-5 model at 2 f₁ has its grasp at s_p = {} mm, {} mm ({} elements of \
                 the nonlinear mesh) from the linear placement; there the offset is {} |pq| and \
                 the check says {}. So the placement of Fig. 4 stays a grasp under the larger \
                 force up to a shift of p by that much: the paper's \"retains the grasp\" holds \
                 in that sense, not exactly.",
                root.solves,
                num(root.s_p / fx.unit, 6),
                num((root.s_p - s_p) / fx.unit, 2),
                num((root.s_p - s_p) / h, 2),
                num(root.check.g2_offset, 2),
                if root.check.is_grasp {
                    "grasp"
                } else {
                    "not a grasp"
                }
            )
        }
        Err(e) => {
            run.put("fig6.mean_rotation.root_error", json!(e.to_string()));
            format!("The search for the nonlinear grasp near s_p failed: {e}.")
        }
    }
}

/// Draws the footnote-5 solution at 2 f₁ and adds it to the section.
fn picture(
    run: &mut Run<'_>,
    sec: &mut Section,
    fx: &Fixture,
    s_q: f64,
    s_p: f64,
    f1: f64,
    nl: &NonlinearSqueeze,
) -> Result<(), XtaskError> {
    let svg = figures::deform_svg(
        fx,
        s_q,
        s_p,
        nl.check.solution.p_tilde,
        Some(&nl.deformed),
        &format!(
            "Fig. 6: nonlinear, f = 2 f₁ = {} N, footnote-5 support",
            num(2.0 * f1, 3)
        ),
    )?;
    let file = run.picture("fig6", &svg)?;
    sec.figure(
        &file,
        "Fig. 6 reproduced: deformed shape (dashed, true scale) under 2 f₁.",
    );
    Ok(())
}
