//! The symmetry checks on circle and ellipse atlases.

use grasp::fem_linear::ContactModel;
use serde_json::json;

use crate::XtaskError;
use crate::report::{Section, num};
use crate::reproduce::run::Run;
use crate::study::{self, Engine, Fixture};

/// The symmetries of docs/mechanics.md, section 6: circle and ellipse atlases.
pub(crate) fn symmetry_checks(
    run: &mut Run<'_>,
    sec: &mut Section,
    fig4: &Fixture,
) -> Result<(), XtaskError> {
    use grasp::geom::{Contour, Ellipse, Vec2};
    let n = run.sizes.table[0];
    let ring = study::ring(fig4.material)?;
    let ellipse = Fixture {
        file: "ellipse".into(),
        name: "ellipse 6 mm × 3.5 mm".into(),
        contour: Contour::new(Ellipse::new(Vec2::zeros(), 6e-3, 3.5e-3)?)?,
        ..ring.clone()
    };
    let mut rows = Vec::new();
    for fx in [&ring, &ellipse] {
        let l = fx.contour.perimeter();
        for model in [ContactModel::Clamped, ContactModel::Point] {
            let r = study::atlas(fx, Engine::EXACT, model, n)?;
            let a = &r.atlas;
            // Antipode distance (circle) and axis alignment of the chord (ellipse).
            let antipode = a
                .grasps
                .iter()
                .map(|g| study::arc_distance(g.s_p, g.s_q + 0.5 * l, l) / l)
                .fold(0.0, f64::max);
            let off_axis = a
                .grasps
                .iter()
                .map(|g| {
                    let u = (g.q - g.p).normalize();
                    u.x.abs().min(u.y.abs())
                })
                .fold(0.0, f64::max);
            let key = format!("symmetry.{}.{}", fx.file, model.name());
            run.put(&format!("{key}.grasps"), json!(a.grasps.len()));
            run.put(&format!("{key}.regions"), json!(a.regions.len()));
            run.put(
                &format!("{key}.max_antipode_distance_over_l"),
                json!(antipode),
            );
            run.put(&format!("{key}.max_off_axis"), json!(off_axis));
            rows.push(vec![
                fx.name.clone(),
                model.name().into(),
                a.grasps.len().to_string(),
                a.regions.len().to_string(),
                num(antipode, 2),
                num(off_axis, 2),
            ]);
        }
    }
    sec.text(format!(
        "**Symmetries** (docs/mechanics.md, section 6), exact engine, N = {n}. On a circle in the `Clamped` model \
         every force-closure chord is a grasp: the residual vanishes identically and the atlas \
         must report a graspable region, not roots; in the `Point` model the only grasp is the \
         antipode (largest |s_p − s_q − L/2| / L over the roots). On an ellipse the `Clamped` \
         grasps are the chords perpendicular to an axis (largest min(|u_x|, |u_y|) over the \
         roots, u the chord direction)."
    ));
    sec.table(
        &[
            "shape",
            "model",
            "isolated grasps",
            "regions",
            "max |s_p − s_q − L/2| / L",
            "max min(|u_x|, |u_y|)",
        ],
        rows,
    );
    Ok(())
}
