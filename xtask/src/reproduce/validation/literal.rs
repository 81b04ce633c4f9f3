//! The paper's literal discretisation against the one used here.

use serde_json::json;

use crate::XtaskError;
use crate::report::{Section, num};
use crate::reproduce::run::Run;
use crate::study::{self, AtlasRun, Fixture};

pub(crate) fn literal_checks(
    run: &mut Run<'_>,
    sec: &mut Section,
    table: &[Fixture],
    runs: &[Vec<AtlasRun>],
) -> Result<(), XtaskError> {
    let mut rows = Vec::new();
    for (fx, shape_runs) in table.iter().zip(runs) {
        for (exact, fem) in [
            (&shape_runs[0], &shape_runs[1]),
            (&shape_runs[2], &shape_runs[3]),
        ] {
            let h = fx.contour.perimeter() / exact.n as f64;
            let cmp = study::compare_roots(&fem.atlas, &exact.atlas, 4.0 * h);
            let artefacts = cmp.artefact_segments();
            let key = format!("literal.{}.{}", fx.file, exact.model.name());
            run.put(
                &format!("{key}.max_shift_elements"),
                json!(cmp.max_shift / h),
            );
            run.put(
                &format!("{key}.median_shift_elements"),
                json!(cmp.median_shift / h),
            );
            run.put(&format!("{key}.spurious_roots"), json!(cmp.spurious));
            run.put(&format!("{key}.missed_roots"), json!(cmp.missed));
            run.put(&format!("{key}.artefact_segments"), json!(artefacts.len()));
            run.put(
                &format!("{key}.exact_segments_hit"),
                json!(cmp.reference_segments_hit),
            );
            rows.push(vec![
                format!("`{}`", fx.file),
                exact.model.name().into(),
                exact.n.to_string(),
                format!("{} / {}", cmp.test_roots, cmp.reference_roots),
                num(cmp.median_shift / h, 2),
                num(cmp.max_shift / h, 2),
                cmp.spurious.to_string(),
                cmp.missed.to_string(),
                format!("{} of {}", artefacts.len(), fem.atlas.segments.len()),
                format!(
                    "{} → {} of {}",
                    fem.atlas.segments.len(),
                    cmp.reference_segments_hit,
                    exact.atlas.segments.len()
                ),
            ]);
        }
    }
    sec.text(
        "**The paper's literal discretisation against the exact engine** on the Table I shapes, \
         the same N and the same placements of q. A FEM root matches an exact root at the same q \
         within 4 elements; shifts are in elements h = L/N; a FEM segment pair is an artefact \
         when fewer than half of its roots match. The last column says onto how many of the exact \
         engine's segment pairs the FEM's pairs fall: more FEM pairs than that means the mesh \
         breaks true segments into pieces (missed roots interrupt the tracing). Both contact \
         models side by side.",
    );
    sec.table(
        &[
            "shape",
            "model",
            "N",
            "roots FEM / exact",
            "median shift (h)",
            "max shift (h)",
            "spurious FEM roots",
            "missed exact roots",
            "artefact segment pairs",
            "FEM pairs → exact pairs they lie on",
        ],
        rows,
    );
    Ok(())
}
