//! Fig. 5: the atlas of the second shape at two discretisations.

use grasp::fem_linear::ContactModel;
use grasp::synth::GraspAtlas;
use serde_json::json;

use super::run::Run;
use super::table1::{distinct_groups, key_of};
use crate::XtaskError;
use crate::figures;
use crate::report::{Section, num};
use crate::study::{self, AtlasRun, Engine, Fixture};

/// Fig. 5: 500 against 1000 points on the second shape. `known` holds atlases of the same
/// shape already computed (Table I's); one with the same engine, model and N is reused.
pub(super) fn fig5_section(
    run: &mut Run<'_>,
    fx: &Fixture,
    known: &[AtlasRun],
) -> Result<Section, XtaskError> {
    let mut sec = Section::new(
        "fig5",
        "Fig. 5: finer discretisation on the second shape",
        "Doubling the discretisation of the second Table I shape from 500 to 1000 points finds \
         one more pair of graspable segments; the algorithm cannot guarantee to find all \
         graspable segments.",
    );
    let (n1, n2) = run.sizes.fig5;
    let (rows, atlases) = fig5_atlases(run, fx, (n1, n2), known)?;
    sec.table(
        &[
            "engine (Clamped)",
            "N",
            "grasps",
            "segment pairs",
            "pairs (mirror merged)",
            "time (s)",
        ],
        rows,
    );
    let window = 3.0 * fx.contour.perimeter() / n1 as f64;
    let fresh = new_pairs(run, &atlases, window);
    sec.text(new_pairs_text(fx, &atlases, (n1, n2), window, &fresh));
    for (i, a) in atlases.iter().take(2).enumerate() {
        let n = [n1, n2][i];
        picture(run, &mut sec, fx, n, &a.atlas)?;
    }
    Ok(sec)
}

/// Computes the `Clamped` atlases with the paper's FEM and the exact engine at both N (in
/// that order: FEM n1, FEM n2, exact n1, exact n2), taking those in `known` from there (the
/// engines are deterministic, so the atlas is the same; its time is the one measured there);
/// puts their counts and returns the table rows and the atlases.
fn fig5_atlases(
    run: &mut Run<'_>,
    fx: &Fixture,
    (n1, n2): (usize, usize),
    known: &[AtlasRun],
) -> Result<(Vec<Vec<String>>, Vec<AtlasRun>), XtaskError> {
    let mut rows = Vec::new();
    let mut atlases = Vec::new();
    for engine in [Engine::FEM_UNIFORM, Engine::EXACT] {
        for n in [n1, n2] {
            let model = ContactModel::Clamped;
            let r = match known
                .iter()
                .find(|r| r.engine == engine && r.model == model && r.n == n)
            {
                Some(r) => r.clone(),
                None => study::atlas(fx, engine, model, n)?,
            };
            let key = format!("fig5.{}.{}", key_of(engine), n);
            run.put(&format!("{key}.segments"), json!(r.atlas.segments.len()));
            run.put(&format!("{key}.pairs"), json!(distinct_groups(&r.atlas)));
            run.put(&format!("{key}.grasps"), json!(r.atlas.grasps.len()));
            rows.push(vec![
                engine.name().into(),
                n.to_string(),
                r.atlas.grasps.len().to_string(),
                r.atlas.segments.len().to_string(),
                distinct_groups(&r.atlas).to_string(),
                num(r.seconds, 3),
            ]);
            atlases.push(r);
        }
    }
    Ok((rows, atlases))
}

/// The segment pairs found at the finer N and not at the coarser one.
struct NewPairs {
    /// New FEM pairs: index at the finer N and the fraction of it on the exact chart.
    fem: Vec<(usize, f64)>,
    /// How many of the new FEM pairs lie on the exact chart.
    real: usize,
    /// New pairs of the exact engine.
    exact: usize,
}

/// Which FEM pairs at n2 are new against n1, and are they in the exact atlas? Puts the counts.
fn new_pairs(run: &mut Run<'_>, atlases: &[AtlasRun], window: f64) -> NewPairs {
    let (fem1, fem2, ex2) = (&atlases[0].atlas, &atlases[1].atlas, &atlases[3].atlas);
    let mut fem = Vec::new();
    for k in 0..fem2.segments.len() {
        if study::segment_presence(fem2, k, fem1, window) < 0.5 {
            let real = study::segment_presence(fem2, k, ex2, window);
            fem.push((k, real));
        }
    }
    let real = fem.iter().filter(|(_, f)| *f >= 0.5).count();
    run.put("fig5.fem_new_segments_at_finer", json!(fem.len()));
    run.put("fig5.fem_new_segments_real", json!(real));
    let ex1 = &atlases[2].atlas;
    let exact = (0..ex2.segments.len())
        .filter(|&k| study::segment_presence(ex2, k, ex1, window) < 0.5)
        .count();
    run.put("fig5.exact_new_segments_at_finer", json!(exact));
    NewPairs { fem, real, exact }
}

/// The paragraph comparing the two N, ending with the verdict on the paper's claim.
fn new_pairs_text(
    fx: &Fixture,
    atlases: &[AtlasRun],
    (n1, n2): (usize, usize),
    window: f64,
    fresh: &NewPairs,
) -> String {
    let (fem1, fem2) = (&atlases[0].atlas, &atlases[1].atlas);
    let (ex1_pairs, ex2_pairs) = (
        atlases[2].atlas.segments.len(),
        atlases[3].atlas.segments.len(),
    );
    let NewPairs {
        fem: new_pairs,
        real,
        exact: exact_new,
    } = fresh;
    let (real, exact_new) = (*real, *exact_new);
    let verdict = verdict(fem1, ex1_pairs, (n1, n2), fresh);
    format!(
        "With the paper's literal discretisation (uniform C² mesh, `Clamped`), going from N = {n1} \
         to N = {n2} the number of segment pairs {} (the paper found one more). {} segment pair(s) at N = {n2} have no counterpart at N = {n1} (fewer than \
         half of their chart points within {} mm); of these {} lie on the exact engine's chart \
         at N = {n2} (real) and {} do not (mesh artefacts). The exact engine, which has no \
         discretisation error, finds {ex1_pairs} and {ex2_pairs} segment pairs at the two N, {} \
         of them new at N = {n2}. {verdict}",
        count_change(fem1.segments.len(), fem2.segments.len()),
        new_pairs.len(),
        num(window / fx.unit, 2),
        real,
        new_pairs.len() - real,
        exact_new
    )
}

/// Whether the finer N found real pairs, none, or mesh artefacts.
fn verdict(
    fem1: &GraspAtlas,
    ex1_pairs: usize,
    (n1, n2): (usize, usize),
    fresh: &NewPairs,
) -> String {
    let new_pairs = &fresh.fem;
    let real = fresh.real;
    if new_pairs.is_empty() && fresh.exact == 0 {
        format!(
            "Neither engine finds a new pair at N = {n2} on this shape. The shape is ours, not \
             the paper's, so this does not contradict Fig. 5; it says that here N = {n1} already \
             resolves every pair the exact engine has.{}",
            if fem1.segments.len() > ex1_pairs {
                format!(
                    " The FEM's surplus over the exact count ({} against {ex1_pairs} at \
                     N = {n1}) is artefacts of its O(1/N) error in `Clamped` and short curves (the \
                     validation's last table), which finer N does not remove.",
                    fem1.segments.len()
                )
            } else {
                String::new()
            }
        )
    } else if real == new_pairs.len() {
        "Every new FEM pair at the finer N lies on the exact chart: finer N found real pairs, \
         as the paper says."
            .to_string()
    } else {
        format!(
            "{} of the new FEM pairs are not on the exact chart: mesh artefacts, not real pairs.",
            new_pairs.len() - real
        )
    }
}

/// Draws the paper's-FEM atlas at `n` and adds it to the section.
fn picture(
    run: &mut Run<'_>,
    sec: &mut Section,
    fx: &Fixture,
    n: usize,
    atlas: &GraspAtlas,
) -> Result<(), XtaskError> {
    let title = format!(
        "{}: paper's FEM (uniform C² mesh, Clamped), N = {n}",
        fx.file
    );
    let file = run.picture(
        &format!("fig5-fem-{n}"),
        &figures::atlas_svg(fx, atlas, &title),
    )?;
    sec.figure(
        &file,
        format!(
            "Fig. 5 reproduced, N = {n}: {} segment pairs.",
            atlas.segments.len()
        ),
    );
    Ok(())
}

pub(super) fn count_change(a: usize, b: usize) -> String {
    match b.cmp(&a) {
        std::cmp::Ordering::Equal => format!("stays at {a}"),
        std::cmp::Ordering::Greater => format!("grows from {a} to {b}"),
        std::cmp::Ordering::Less => format!("drops from {a} to {b}"),
    }
}
