//! The fixtures section: the shapes of Fig. 4 and Table I, their perimeters beside the paper's.

use serde_json::json;

use super::run::Run;
use crate::figures;
use crate::report::{Section, num};
use crate::study::Fixture;

pub(super) fn fixtures_section(run: &mut Run<'_>, fig4: &Fixture, table: &[Fixture]) -> Section {
    let mut sec = Section::new(
        "fixtures",
        "The shapes",
        "Cross-sections 0.1 mm × 0.1 mm, lengths over 20 mm, E = 10⁶ Pa, μ = 1.0 at all \
         contacts; Table I's shapes have perimeters 24.2 mm, 35.6 mm and 117.5 mm. No \
         coordinates are printed.",
    );
    sec.text(
        "The paper gives pictures only, so the shapes were designed here (`cargo xtask \
         design-fixtures`, `fixtures/*.json`): closed uniform cubic B-splines with control points \
         on smooth polar curves, non-convex, scaled to the paper's perimeters.",
    );
    let mut rows = Vec::new();
    let paper = [None, Some(24.2), Some(35.6), Some(117.5)];
    for (fx, paper) in std::iter::once(fig4).chain(table.iter()).zip(paper) {
        let l = fx.perimeter_out();
        let infl = grasp::geom::inflections(&fx.contour).len();
        run.put(&format!("fixture.{}.perimeter_mm", fx.file), json!(l));
        run.put(&format!("fixture.{}.inflections", fx.file), json!(infl));
        rows.push(vec![
            format!("`{}`", fx.file),
            fx.name.clone(),
            paper.map_or("> 20".into(), |p| num(p, 4)),
            num(l, 6),
            infl.to_string(),
        ]);
    }
    sec.table(
        &["file", "name", "paper L (mm)", "L (mm)", "inflections"],
        rows,
    );
    sec.text(figures::material_line(&fig4.material));
    sec
}
