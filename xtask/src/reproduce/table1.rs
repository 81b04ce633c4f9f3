//! Table I: atlases of the three shapes, both contact models, both engines, and their times.

use grasp::fem_linear::ContactModel;
use serde_json::json;

use super::machine;
use super::run::Run;
use crate::XtaskError;
use crate::figures;
use crate::report::{Section, num};
use crate::study::{self, AtlasRun, Engine, Fixture};

pub(super) fn model_name(m: ContactModel) -> &'static str {
    m.name()
}

/// Table I: atlases on the three shapes, both models, both engines.
pub(super) fn table1_section(
    run: &mut Run<'_>,
    table: &[Fixture],
) -> Result<(Section, Vec<Vec<AtlasRun>>), XtaskError> {
    let mut sec = Section::new(
        "table1",
        "Table I: graspable segments, charts, discretisations and times",
        "Row 1: pairs of graspable boundary segments on three shapes (perimeters 24.2, 35.6, \
         117.5 mm), the two segments of a pair coloured and numbered the same; row 2: the chart \
         of all pairs (p, q) in arc length; rows 3–4: discretisations and execution times in \
         seconds on a Dell OptiPlex 960 (Intel Core, 3.33 GHz). The black dot is s = 0. The \
         numbers of rows 3–4 are not in the text we have (the table is an image).",
    );
    let mut all = Vec::new();
    let mut rows = Vec::new();
    for (k, fx) in table.iter().enumerate() {
        let runs = shape_atlases(fx, run.sizes.table[k])?;
        for r in &runs {
            put_atlas(run, fx, r);
            rows.push(atlas_row(fx, r));
        }
        shape_pictures(run, &mut sec, fx, &runs)?;
        all.push(runs);
    }
    sec.text(format!(
        "Rows 3–4 measured on this machine ({}), wall-clock seconds for the whole atlas \
         (engine set-up, the sweep over every q on all threads, root refinement and segment \
         tracing). \"pairs\" counts a segment pair and its q ↔ p mirror once, as the paper's \
         pictures number them; a pair is one connected curve of roots (a curve that folds back \
         in s_q stays one pair), and pairs of at most 3 roots are short curves (clipped by \
         the friction cones or ended by a rejected root). The \"uniform C² mesh\" rows use \
         the paper's algorithm as printed: that mesh, and only sign changes of the (G2) \
         residual count as grasps. The \"C¹ cubics\" rows are the library's default FEM (a \
         double knot at every node, fourth order in both models, regions judged with its \
         own error bound); they should match the exact rows.",
        machine()
    ));
    sec.table(
        &[
            "shape",
            "model",
            "engine",
            "N",
            "grasps (roots)",
            "segment pairs",
            "pairs (mirror merged)",
            "pairs of ≤ 3 roots",
            "degenerate regions",
            "time (s)",
        ],
        rows,
    );
    dense_comparison(run, &mut sec, table, &all)?;
    Ok((sec, all))
}

/// The atlases of one shape: exact and uniform-FEM in both models (runs 0–3, model-major),
/// then the library's default FEM in both models (runs 4 and 5).
fn shape_atlases(fx: &Fixture, n: usize) -> Result<Vec<AtlasRun>, XtaskError> {
    let mut runs = Vec::new();
    for model in [ContactModel::Clamped, ContactModel::Point] {
        for engine in [Engine::EXACT, Engine::FEM_UNIFORM] {
            runs.push(study::atlas(fx, engine, model, n)?);
        }
    }
    // The library's default FEM after the four runs above (runs[4], runs[5]).
    for model in [ContactModel::Clamped, ContactModel::Point] {
        runs.push(study::atlas(fx, Engine::FEM_C1, model, n)?);
    }
    Ok(runs)
}

/// Puts the counts and the time of one atlas.
fn put_atlas(run: &mut Run<'_>, fx: &Fixture, r: &AtlasRun) {
    let key = format!(
        "table1.{}.{}.{}",
        fx.file,
        model_name(r.model),
        key_of(r.engine)
    );
    run.put(&format!("{key}.n"), json!(r.n));
    run.put(&format!("{key}.grasps"), json!(r.atlas.grasps.len()));
    run.put(&format!("{key}.segments"), json!(r.atlas.segments.len()));
    run.put(&format!("{key}.pairs"), json!(distinct_groups(&r.atlas)));
    run.put(&format!("{key}.regions"), json!(r.atlas.regions.len()));
    run.put(
        &format!("{key}.short_segments"),
        json!(short_segments(&r.atlas)),
    );
    run.put(&format!("{key}.seconds"), json!(r.seconds));
}

/// The table row of one atlas.
fn atlas_row(fx: &Fixture, r: &AtlasRun) -> Vec<String> {
    vec![
        format!("`{}`", fx.file),
        r.model.name().to_string(),
        r.engine.name().to_string(),
        r.n.to_string(),
        r.atlas.grasps.len().to_string(),
        r.atlas.segments.len().to_string(),
        distinct_groups(&r.atlas).to_string(),
        short_segments(&r.atlas).to_string(),
        r.atlas.regions.len().to_string(),
        num(r.seconds, 3),
    ]
}

/// Rows 1–2 of one shape (the paper's model, exact engine) and the same in the `Point` model.
fn shape_pictures(
    run: &mut Run<'_>,
    sec: &mut Section,
    fx: &Fixture,
    runs: &[AtlasRun],
) -> Result<(), XtaskError> {
    // Rows 1–2 with the paper's model and the exact engine.
    let main = &runs[0];
    let title = format!(
        "{} (L = {} mm), exact engine, Clamped, N = {}",
        fx.file,
        num(fx.perimeter_out(), 4),
        main.n
    );
    let file = run.picture(
        &format!("table1-{}", &fx.file[7..]),
        &figures::atlas_svg(fx, &main.atlas, &title),
    )?;
    sec.figure(
        &file,
        format!(
            "Table I, rows 1–2, shape {}: {} segment pairs ({} up to the q ↔ p mirror), \
             chart of (s_p, s_q) in mm.",
            &fx.file[7..],
            main.atlas.segments.len(),
            distinct_groups(&main.atlas)
        ),
    );
    let point = &runs[2];
    let title = format!(
        "{} — Point contact model, exact engine, N = {}",
        fx.file, point.n
    );
    let file = run.picture(
        &format!("table1-{}-point", &fx.file[7..]),
        &figures::atlas_svg(fx, &point.atlas, &title),
    )?;
    sec.figure(
        &file,
        format!(
            "The same shape in the `Point` contact model (tangent at p free): {} segment pairs.",
            point.atlas.segments.len()
        ),
    );
    Ok(())
}

/// The paper's dense inverse, timed for one q and extrapolated to a chart, against the
/// measured sweeps of `all`.
fn dense_comparison(
    run: &mut Run<'_>,
    sec: &mut Section,
    table: &[Fixture],
    all: &[Vec<AtlasRun>],
) -> Result<(), XtaskError> {
    let mut dense_rows = Vec::new();
    let mut lu = "";
    for (k, fx) in table.iter().enumerate() {
        let n = run.sizes.table[k];
        let per_q;
        (per_q, lu) = study::dense_seconds_per_q(fx, ContactModel::Clamped, n)?;
        run.put(
            &format!("table1.{}.dense_seconds_per_q", fx.file),
            json!(per_q),
        );
        let measured = all[k][1].seconds;
        dense_rows.push(vec![
            format!("`{}`", fx.file),
            n.to_string(),
            lu.to_string(),
            num(per_q, 3),
            num(per_q * n as f64, 3),
            num(measured, 3),
            num(all[k][0].seconds, 3),
        ]);
    }
    run.put("table1.dense_lu", json!(lu));
    sec.text(format!(
        "The paper's own method, for comparison: the dense inverse of the bordered q-system \
         (Section V-C), timed here for one q on the same mesh; a chart needs N of them, so the \
         chart column is that time × N (extrapolated, not run). LU used: {}.",
        dense_lu_words(lu)
    ));
    sec.table(
        &[
            "shape",
            "N",
            "LU",
            "dense inverse, one q (s)",
            "× N for the chart (s, extrapolated)",
            "FEM sweep, measured (s)",
            "exact engine, measured (s)",
        ],
        dense_rows,
    );
    Ok(())
}

/// The LU named by `grasp_fem_linear::fem::low_level::dense::DenseLu::name`, in words.
fn dense_lu_words(lu: &str) -> &'static str {
    match lu {
        "faer" => "faer's LU with partial pivoting (xtask built with `--features faer`)",
        _ => {
            "the library's blocked LU with partial pivoting on nalgebra matrices (build xtask \
             with `--features faer` to time faer's)"
        }
    }
}

pub(super) fn key_of(e: Engine) -> &'static str {
    e.key()
}

/// Segment pairs traced through at most this many roots count as short.
pub(super) const SHORT_SEGMENT: usize = 3;

pub(super) fn short_segments(a: &grasp::synth::GraspAtlas) -> usize {
    a.segments
        .iter()
        .filter(|s| s.grasps.len() <= SHORT_SEGMENT)
        .count()
}

pub(super) fn distinct_groups(a: &grasp::synth::GraspAtlas) -> usize {
    figures::pair_groups(a)
        .into_iter()
        .max()
        .map_or(0, |g| g + 1)
}
