//! Convergence in N of the FEM towards the exact engine at the Fig. 4 placement.

use grasp::fem_linear::ContactModel;
use serde_json::json;

use crate::XtaskError;
use crate::report::{Section, num};
use crate::reproduce::run::Run;
use crate::study::{self, Fixture};

pub(crate) fn convergence_checks(
    run: &mut Run<'_>,
    sec: &mut Section,
    fx: &Fixture,
    (s_q, s_p): (f64, f64),
) -> Result<(), XtaskError> {
    let sizes = run.sizes.convergence.clone();
    let mut errs: Vec<[f64; 4]> = Vec::new();
    for &n in &sizes {
        let mut e = [0.0; 4];
        for (m, model) in [ContactModel::Clamped, ContactModel::Point]
            .into_iter()
            .enumerate()
        {
            let (rel, g2) = study::fem_error(fx, model, n, s_q, s_p)?;
            run.put(
                &format!("convergence.{}.n{n}.knots_rel_err", model.name()),
                json!(rel),
            );
            run.put(
                &format!("convergence.{}.n{n}.uniform_g2_err", model.name()),
                json!(g2),
            );
            e[2 * m] = rel;
            e[2 * m + 1] = g2;
        }
        errs.push(e);
    }
    let mut rows = Vec::new();
    for (i, &n) in sizes.iter().enumerate() {
        let mut row = vec![n.to_string()];
        for (c, &e) in errs[i].iter().enumerate() {
            row.push(num(e, 2));
            // Observed order against the previous N.
            row.push(if i == 0 {
                "—".into()
            } else {
                let r = (errs[i - 1][c] / e).ln() / (n as f64 / sizes[i - 1] as f64).ln();
                num(r, 2)
            });
        }
        rows.push(row);
    }
    sec.text(
        "**Convergence in N** at the Fig. 4 placement, against the exact engine: the relative \
         error of B from the FEM with contact knots (designed fourth order in both models), and \
         the error of the (G2) residual sin∠(Bu, u) from the paper's uniform C² mesh with its \
         fixed-finger sweep (first order is expected in `Clamped`, where the bending \
         moment jumps at the contacts). \"order\" is log(e_prev/e)/log(N/N_prev), measured.",
    );
    sec.table(
        &[
            "N",
            "Clamped ‖ΔB‖/‖B‖, knots",
            "order",
            "Clamped Δsin, uniform",
            "order",
            "Point ‖ΔB‖/‖B‖, knots",
            "order",
            "Point Δsin, uniform",
            "order",
        ],
        rows,
    );
    Ok(())
}
