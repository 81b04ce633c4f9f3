//! `cargo xtask reproduce-paper`: Section VI of the paper, regenerated and set beside what the
//! paper states. See `docs/reproduce-paper.md`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use grasp::fem_linear::exact::ExactEngine;
use grasp::fem_linear::fem::FemEngine;
use grasp::fem_linear::{ContactModel, LinearEngine};
use grasp::fem_nonlinear::{NewtonParams, NonlinearModel, Support, g2_offset};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::{Map, Value, json};

use crate::XtaskError;
use crate::figures;
use crate::report::{Document, Section, num};
use crate::study::{self, AtlasRun, Engine, Fixture};

/// What to run and where to write it.
#[derive(Debug, Clone)]
pub struct Settings {
    /// Reduced sizes (for the test): same items, smaller N.
    pub quick: bool,
    /// Output directory.
    pub out: PathBuf,
    /// Directory of the shape files.
    pub fixtures: PathBuf,
    /// Show a progress bar on stderr (hidden anyway when stderr is not a terminal).
    pub progress: bool,
}

/// Discretisations of one run.
#[derive(Debug, Clone)]
pub struct Sizes {
    /// N of the Fig. 4 atlas.
    pub fig4: usize,
    /// N of each Table I shape (a, b, c).
    pub table: [usize; 3],
    /// Fig. 5: the two N on the second shape.
    pub fig5: (usize, usize),
    /// N of the convergence study.
    pub convergence: Vec<usize>,
    /// Elements of the nonlinear model.
    pub nonlinear: usize,
    /// Elements of the ring FEM checks.
    pub ring: Vec<usize>,
}

impl Sizes {
    /// The paper's sizes, or the reduced ones.
    pub fn new(quick: bool) -> Self {
        if quick {
            Self {
                fig4: 120,
                table: [100, 100, 160],
                fig5: (100, 200),
                convergence: vec![25, 50, 100],
                nonlinear: 96,
                ring: vec![16, 32],
            }
        } else {
            Self {
                fig4: 500,
                table: [500, 500, 1000],
                fig5: (500, 1000),
                convergence: vec![25, 50, 100, 200, 400, 800],
                nonlinear: 400,
                ring: vec![16, 32, 64, 128],
            }
        }
    }
}

/// Table I shapes (file stems) and the perimeters the paper gives (mm).
pub const TABLE1: [(&str, f64); 3] = [("table1-a", 24.2), ("table1-b", 35.6), ("table1-c", 117.5)];

/// The paper's squeezing force of Fig. 4 (N), and Fig. 6 doubles it.
pub const PAPER_FORCE: f64 = 0.3;

/// Linear displacement of p, as a fraction of |pq|, that the load of Fig. 4 and Fig. 6 is
/// chosen to give (the paper's figures show a visible but small move of p; its SI numbers do
/// not, see the Fig. 6 section).
pub const VISIBLE_FRACTION: f64 = 0.1;

/// Everything a run produced: the numbers (also written as `report.json`) and the files.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The numbers, by key.
    pub numbers: Map<String, Value>,
    /// Files written, relative to the output directory.
    pub files: Vec<String>,
    /// Seconds for the whole run.
    pub seconds: f64,
}

struct Run<'a> {
    settings: &'a Settings,
    sizes: Sizes,
    numbers: Map<String, Value>,
    files: Vec<String>,
    bar: ProgressBar,
}

impl Run<'_> {
    fn put(&mut self, key: &str, v: Value) {
        self.numbers.insert(key.to_string(), v);
    }

    fn step(&self, msg: &str) {
        self.bar.set_message(msg.to_string());
    }

    fn done(&self) {
        self.bar.inc(1);
    }

    fn write(&mut self, name: &str, bytes: &[u8]) -> Result<(), XtaskError> {
        let path = self.settings.out.join(name);
        std::fs::write(&path, bytes).map_err(|e| XtaskError::io(&path, e))?;
        self.files.push(name.to_string());
        Ok(())
    }

    /// Writes an SVG and its PNG rendering; returns the name of the SVG.
    fn picture(&mut self, stem: &str, svg: &str) -> Result<String, XtaskError> {
        let name = format!("{stem}.svg");
        self.write(&name, svg.as_bytes())?;
        let png = grasp::plot::svg_to_png(svg)?;
        self.write(&format!("{stem}.png"), &png)?;
        Ok(name)
    }
}

/// Steps of the progress bar.
const STEPS: u64 = 11;

/// The CPU named in /proc/cpuinfo and the number of hardware threads.
pub fn machine() -> String {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let field = |name: &str| {
        info.lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split(':').nth(1))
            .map(|s| s.trim().to_string())
    };
    let cpu = field("model name").unwrap_or_else(|| "unknown CPU (no /proc/cpuinfo)".into());
    let clock = field("cpu MHz")
        .and_then(|m| m.parse::<f64>().ok())
        .map_or(String::new(), |mhz| format!(" at {:.2} GHz", mhz / 1e3));
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    format!("{cpu}{clock}, {threads} hardware threads available")
}

/// Runs the whole reproduction.
///
/// # Errors
/// Any layer's error, or an I/O error writing the outputs.
pub fn reproduce(settings: &Settings) -> Result<Outcome, XtaskError> {
    let t0 = Instant::now();
    std::fs::create_dir_all(&settings.out).map_err(|e| XtaskError::io(&settings.out, e))?;
    let bar = if settings.progress {
        ProgressBar::with_draw_target(Some(STEPS), ProgressDrawTarget::stderr())
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{elapsed:>4} [{bar:30}] {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let mut run = Run {
        settings,
        sizes: Sizes::new(settings.quick),
        numbers: Map::new(),
        files: Vec::new(),
        bar,
    };
    let mut doc = Document {
        title: "Section VI of “On Two-Finger Grasping of Deformable Planar Objects”, reproduced"
            .into(),
        ..Default::default()
    };

    run.step("fixtures");
    let fig4 = Fixture::load(&settings.fixtures, "fig4")?;
    let table: Vec<Fixture> = TABLE1
        .iter()
        .map(|(f, _)| Fixture::load(&settings.fixtures, f))
        .collect::<Result<_, _>>()?;
    doc.sections.push(fixtures_section(&mut run, &fig4, &table));
    run.done();

    // Each item that fails is reported in its place (and the run fails at the end), so one
    // layer's error never hides the others' results.
    let mut failed: Vec<String> = Vec::new();
    let mut failure = |doc: &mut Document, id: &str, title: &str, e: &XtaskError| {
        let mut sec = Section::new(id, title, "—");
        sec.text(format!("**This item failed in this run:** {e}"));
        doc.sections.push(sec);
        failed.push(format!("{title}: {e}"));
    };

    run.step("Fig. 4");
    let placement = match fig4_section(&mut run, &fig4) {
        Ok((sec, placement)) => {
            doc.sections.push(sec);
            Some(placement)
        }
        Err(e) => {
            failure(&mut doc, "fig4", "Fig. 4", &e);
            None
        }
    };
    run.done();

    run.step("Table I");
    let runs = match table1_section(&mut run, &table) {
        Ok((sec, runs)) => {
            doc.sections.push(sec);
            Some(runs)
        }
        Err(e) => {
            failure(&mut doc, "table1", "Table I", &e);
            None
        }
    };
    run.done();

    run.step("Fig. 5");
    match fig5_section(&mut run, &table[1]) {
        Ok(sec) => doc.sections.push(sec),
        Err(e) => failure(&mut doc, "fig5", "Fig. 5", &e),
    }
    run.done();

    let no_placement = || XtaskError::Missing("needs the Fig. 4 placement, which failed".into());
    let no_atlases = || XtaskError::Missing("needs the Table I atlases, which failed".into());
    run.step("Fig. 6 (nonlinear)");
    match placement
        .ok_or_else(no_placement)
        .and_then(|p| fig6_section(&mut run, &fig4, p))
    {
        Ok(sec) => doc.sections.push(sec),
        Err(e) => failure(&mut doc, "fig6", "Fig. 6", &e),
    }
    run.done();

    run.step("beyond the paper: strength");
    let report_root = run
        .numbers
        .get("fig6.mean_rotation.root_s_p_mm")
        .and_then(Value::as_f64);
    match placement.ok_or_else(no_placement).and_then(|p| {
        let fingers = if run.settings.quick {
            16
        } else {
            crate::strength_map::MAP_FINGERS
        };
        crate::strength_map::strength_section(&fig4, fingers, p, run.sizes.nonlinear, report_root)
    }) {
        Ok((sec, numbers)) => {
            for (k, v) in numbers {
                run.put(&k, v);
            }
            doc.sections.push(sec);
        }
        Err(e) => failure(&mut doc, "strength", "Strength", &e),
    }
    run.done();

    run.step("Beyond the paper: grasps at a force");
    let quick = run.settings.quick;
    let beyond = run
        .numbers
        .get("fig6.f1_N")
        .and_then(Value::as_f64)
        .ok_or_else(|| XtaskError::Missing("needs f1 from Fig. 6, which failed".into()))
        .and_then(|f1| crate::beyond_paper::section(&fig4, f1, quick))
        .and_then(|b| {
            let mut sec = b.section;
            let file = run.picture(&b.picture.0, &b.picture.1)?;
            sec.figure(
                &file,
                "Charts (s_p, s_q) of the Fig. 4 shape: linear (1) and at f₁, 2 f₁, 5 f₁ (2–4), \
                 nonlinear model, Clamped.",
            );
            for (k, v) in b.numbers {
                run.put(&k, v);
            }
            Ok(sec)
        });
    match beyond {
        Ok(sec) => doc.sections.push(sec),
        Err(e) => failure(&mut doc, "beyond", "Beyond the paper", &e),
    }

    let mut val = Section::new(
        "validation",
        "Validation",
        "The paper gives no validation of its FEM; these checks use mechanics that nobody here \
         wrote (closed forms, the elastica) and the exact curved-beam engine as the oracle.",
    );
    let mut check = |val: &mut Section, name: &str, r: Result<(), XtaskError>| {
        if let Err(e) = r {
            val.text(format!("**{name} failed in this run:** {e}"));
            failed.push(format!("validation, {name}: {e}"));
        }
    };
    run.step("validation: ring and symmetries");
    let r = ring_checks(&mut run, &mut val, &fig4);
    check(&mut val, "ring", r);
    let r = symmetry_checks(&mut run, &mut val, &fig4);
    check(&mut val, "symmetries", r);
    run.done();
    run.step("validation: convergence in N");
    let r = placement
        .ok_or_else(no_placement)
        .and_then(|p| convergence_checks(&mut run, &mut val, &fig4, p));
    check(&mut val, "convergence", r);
    run.done();
    run.step("validation: Theorem 2");
    let r = runs
        .as_deref()
        .ok_or_else(no_atlases)
        .and_then(|runs| theorem2_checks(&mut run, &mut val, &table, runs));
    check(&mut val, "Theorem 2", r);
    run.done();
    run.step("validation: literal discretisation");
    let r = runs
        .as_deref()
        .ok_or_else(no_atlases)
        .and_then(|runs| literal_checks(&mut run, &mut val, &table, runs));
    check(&mut val, "literal discretisation", r);
    doc.sections.push(val);
    run.done();
    run.bar.finish_and_clear();

    let seconds = t0.elapsed().as_secs_f64();
    run.put("run.seconds", json!(seconds));
    run.put("run.quick", json!(settings.quick));
    run.put("run.machine", json!(machine()));
    doc.preamble = vec![
        format!(
            "Machine: {} (the paper: Dell OptiPlex 960, Intel Core 3.33 GHz).",
            machine()
        ),
        format!(
            "Setting: {}: N = {}, {}, {} for Table I, {} and {} for Fig. 5{}, {} for \
             Fig. 4, {} nonlinear elements; whole run {} s (wall clock, including the pictures).",
            if settings.quick {
                "`--quick` (reduced N, for the test)"
            } else {
                "full"
            },
            run.sizes.table[0],
            run.sizes.table[1],
            run.sizes.table[2],
            run.sizes.fig5.0,
            run.sizes.fig5.1,
            if settings.quick { "" } else { " (the paper's)" },
            run.sizes.fig4,
            run.sizes.nonlinear,
            num(seconds, 3)
        ),
        "Every number below is computed by the library in this run; `report.json` holds them \
         all, keyed as in the text. Lengths in mm (the shape files' units) unless stated."
            .into(),
    ];
    let md = doc.to_markdown();
    let html = doc.to_html();
    run.write("report.md", md.as_bytes())?;
    run.write("index.html", html.as_bytes())?;
    let numbers = run.numbers.clone();
    let json_text = serde_json::to_string_pretty(&Value::Object(numbers.clone()))?;
    run.write("report.json", json_text.as_bytes())?;
    if !failed.is_empty() {
        return Err(XtaskError::Failed(failed));
    }
    Ok(Outcome {
        numbers,
        files: run.files,
        seconds,
    })
}

fn fixtures_section(run: &mut Run<'_>, fig4: &Fixture, table: &[Fixture]) -> Section {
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

/// Fig. 4: returns the section and the placement (s_q, s_p) in metres.
fn fig4_section(run: &mut Run<'_>, fx: &Fixture) -> Result<(Section, (f64, f64)), XtaskError> {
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

fn model_name(m: ContactModel) -> &'static str {
    m.name()
}

/// Table I: atlases on the three shapes, both models, both engines.
fn table1_section(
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
        let n = run.sizes.table[k];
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
        for r in &runs {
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
            rows.push(vec![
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
            ]);
        }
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
        sec.figure(&file, format!("The same shape in the `Point` contact model (tangent at p free): {} segment pairs.", point.atlas.segments.len()));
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
    let mut dense_rows = Vec::new();
    for (k, fx) in table.iter().enumerate() {
        let n = run.sizes.table[k];
        let per_q = study::dense_seconds_per_q(fx, ContactModel::Clamped, n)?;
        run.put(
            &format!("table1.{}.dense_seconds_per_q", fx.file),
            json!(per_q),
        );
        let measured = all[k][1].seconds;
        dense_rows.push(vec![
            format!("`{}`", fx.file),
            n.to_string(),
            num(per_q, 3),
            num(per_q * n as f64, 3),
            num(measured, 3),
            num(all[k][0].seconds, 3),
        ]);
    }
    sec.text(
        "The paper's own method, for comparison: the dense inverse of the bordered q-system \
         (Section V-C), timed here for one q on the same mesh; a chart needs N of them, so the \
         chart column is that time × N (extrapolated, not run).",
    );
    sec.table(
        &[
            "shape",
            "N",
            "dense inverse, one q (s)",
            "× N for the chart (s, extrapolated)",
            "FEM sweep, measured (s)",
            "exact engine, measured (s)",
        ],
        dense_rows,
    );
    Ok((sec, all))
}

fn key_of(e: Engine) -> &'static str {
    e.key()
}

/// Segment pairs traced through at most this many roots count as short.
const SHORT_SEGMENT: usize = 3;

fn short_segments(a: &grasp::synth::GraspAtlas) -> usize {
    a.segments
        .iter()
        .filter(|s| s.grasps.len() <= SHORT_SEGMENT)
        .count()
}

fn distinct_groups(a: &grasp::synth::GraspAtlas) -> usize {
    figures::pair_groups(a)
        .into_iter()
        .max()
        .map_or(0, |g| g + 1)
}

/// Fig. 5: 500 against 1000 points on the second shape.
fn fig5_section(run: &mut Run<'_>, fx: &Fixture) -> Result<Section, XtaskError> {
    let mut sec = Section::new(
        "fig5",
        "Fig. 5: finer discretisation on the second shape",
        "Doubling the discretisation of the second Table I shape from 500 to 1000 points finds \
         one more pair of graspable segments; the algorithm cannot guarantee to find all \
         graspable segments.",
    );
    let (n1, n2) = run.sizes.fig5;
    let mut rows = Vec::new();
    let mut atlases = Vec::new();
    for engine in [Engine::FEM_UNIFORM, Engine::EXACT] {
        for n in [n1, n2] {
            let r = study::atlas(fx, engine, ContactModel::Clamped, n)?;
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
    // Which FEM pairs at n2 are new against n1, and are they in the exact atlas?
    let window = 3.0 * fx.contour.perimeter() / n1 as f64;
    let (fem1, fem2, ex2) = (&atlases[0].atlas, &atlases[1].atlas, &atlases[3].atlas);
    let mut new_pairs = Vec::new();
    for k in 0..fem2.segments.len() {
        if study::segment_presence(fem2, k, fem1, window) < 0.5 {
            let real = study::segment_presence(fem2, k, ex2, window);
            new_pairs.push((k, real));
        }
    }
    let real = new_pairs.iter().filter(|(_, f)| *f >= 0.5).count();
    run.put("fig5.fem_new_segments_at_finer", json!(new_pairs.len()));
    run.put("fig5.fem_new_segments_real", json!(real));
    let ex1 = &atlases[2].atlas;
    let exact_new = (0..ex2.segments.len())
        .filter(|&k| study::segment_presence(ex2, k, ex1, window) < 0.5)
        .count();
    run.put("fig5.exact_new_segments_at_finer", json!(exact_new));
    let (ex1_pairs, ex2_pairs) = (ex1.segments.len(), ex2.segments.len());
    let verdict = if new_pairs.is_empty() && exact_new == 0 {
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
    };
    sec.text(format!(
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
    ));
    for (i, a) in atlases.iter().take(2).enumerate() {
        let n = [n1, n2][i];
        let title = format!(
            "{}: paper's FEM (uniform C² mesh, Clamped), N = {n}",
            fx.file
        );
        let file = run.picture(
            &format!("fig5-fem-{n}"),
            &figures::atlas_svg(fx, &a.atlas, &title),
        )?;
        sec.figure(
            &file,
            format!(
                "Fig. 5 reproduced, N = {n}: {} segment pairs.",
                a.atlas.segments.len()
            ),
        );
    }
    Ok(sec)
}

fn count_change(a: usize, b: usize) -> String {
    match b.cmp(&a) {
        std::cmp::Ordering::Equal => format!("stays at {a}"),
        std::cmp::Ordering::Greater => format!("grows from {a} to {b}"),
        std::cmp::Ordering::Less => format!("drops from {a} to {b}"),
    }
}

/// Fig. 6: the Fig. 4 placement under twice the (visible) force, nonlinear.
fn fig6_section(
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
    // What the paper's 0.6 N does in the nonlinear model.
    let elements = run.sizes.nonlinear;
    let model = NonlinearModel::new(
        fx.contour.clone(),
        fx.material,
        elements,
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
    sec.text(format!(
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
    ));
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
        rows.push(vec![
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
        ]);
        if support == Support::MeanRotation {
            shown = Some(nl);
        }
    }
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
            sec.text(format!(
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
            ));
        }
        Err(e) => {
            run.put("fig6.mean_rotation.root_error", json!(e.to_string()));
            sec.text(format!(
                "The search for the nonlinear grasp near s_p failed: {e}."
            ));
        }
    }
    if let Some(nl) = shown {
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
    }
    Ok(sec)
}

fn ring_checks(run: &mut Run<'_>, sec: &mut Section, fig4: &Fixture) -> Result<(), XtaskError> {
    let ring = study::ring(fig4.material)?;
    let (short_cf, long_cf) = study::ring_closed_form(&ring.material);
    let mut rows = Vec::new();
    for model in [ContactModel::Clamped, ContactModel::Point] {
        let exact = ExactEngine::new(ring.contour.clone(), ring.material, model)?;
        let (s, lng) = study::ring_response(&exact, Some(&exact))?;
        run.put(
            &format!("ring.{}.exact.shortening_rel_err", model.name()),
            json!(s / short_cf - 1.0),
        );
        run.put(
            &format!("ring.{}.exact.lengthening_rel_err", model.name()),
            json!(lng / long_cf - 1.0),
        );
        rows.push(vec![
            model.name().into(),
            "exact".into(),
            num(s / short_cf - 1.0, 2),
            num(lng / long_cf - 1.0, 2),
        ]);
        for &n in &run.sizes.ring.clone() {
            let fem = FemEngine::new(ring.contour.clone(), ring.material, model, n)?;
            let (s, _) = study::ring_response(&fem, None)?;
            run.put(
                &format!("ring.{}.fem{n}.shortening_rel_err", model.name()),
                json!(s / short_cf - 1.0),
            );
            rows.push(vec![
                model.name().into(),
                format!("FEM, N = {n}"),
                num(s / short_cf - 1.0, 2),
                "—".into(),
            ]);
        }
    }
    sec.text(format!(
        "**Ring against the closed form** (R = {} mm, the fixtures' material). Loaded diameter: \
         (π/4 − 2/π) P R³/EI + (π/4) P R/EA; other diameter (inextensible): (2/π − 1/2) P R³/EI, \
         whose neglected axial part is of relative size h²/R² ≈ {}. By symmetry the contact \
         tangents do not turn, so both contact models must agree.",
        num(study::RING_RADIUS * 1e3, 2),
        num((ring.material.height / study::RING_RADIUS).powi(2), 2)
    ));
    sec.table(
        &[
            "model",
            "engine",
            "rel. error, loaded diameter",
            "rel. error, other diameter",
        ],
        rows,
    );
    // Elastica.
    let ei = ring.material.bending_stiffness();
    let r = study::RING_RADIUS;
    let mut rows = Vec::new();
    let elements = run.sizes.nonlinear.min(200);
    let half = 0.5 * ring.contour.perimeter();
    let mut squeezes = Vec::new();
    for support in [Support::Clamped, Support::Point] {
        let model = NonlinearModel::new(ring.contour.clone(), ring.material, elements, support)?;
        squeezes.push((support, model.squeeze(0.0, half)?));
    }
    let mut failures = Vec::new();
    let symmetric = NewtonParams {
        check_stability: false,
        switch_branches: false,
        ..study::newton()
    };
    for load in [0.5, 1.0, 2.0, 5.0] {
        let p = load * ei / (r * r);
        let el = study::elastica_shortening(r, ei, p);
        let lin = load * (std::f64::consts::PI / 4.0 - 2.0 / std::f64::consts::PI) * r;
        run.put(
            &format!("elastica.load{load}.shortening_over_r"),
            json!(el.map(|e| e / r)),
        );
        let mut row = vec![
            num(load, 2),
            el.map_or("no convergence".into(), |e| num(e / r, 5)),
            num(lin / r, 4),
        ];
        for (support, sq) in &squeezes {
            // The elastica is the symmetric branch; past the sway bifurcation that branch is
            // unstable, and a default solve leaves it (reported below), so follow it here.
            match sq.solve(p, &symmetric) {
                Ok(sol) => {
                    let short = (sol.p_tilde - sol.p).norm();
                    let rel = el.map_or(f64::NAN, |e| short / e - 1.0);
                    run.put(
                        &format!("elastica.load{load}.{}.rel_err", support.name()),
                        json!(rel),
                    );
                    row.push(num(short / r, 5));
                    row.push(num(rel, 2));
                }
                Err(e) => {
                    run.put(
                        &format!("elastica.load{load}.{}.error", support.name()),
                        json!(e.to_string()),
                    );
                    failures.push(format!(
                        "`{}` at P R²/EI = {}: {e}",
                        support.name(),
                        num(load, 2)
                    ));
                    row.push("failed".into());
                    row.push("—".into());
                }
            }
        }
        rows.push(row);
    }
    sec.text(format!(
        "**Large deflection against the elastica.** Shooting on a quarter ring (inextensible, \
         tangent horizontal at the load, vertical at the side, internal force P/2; RK4, secant \
         on the moment at the load), written in `xtask/src/study.rs` independently of the FEM, \
         against the nonlinear model ({elements} elements; the `clamped` support holds both \
         tangents, as the symmetric elastica has them; `point` leaves p's free). Differences of \
         order h²/R² come from the model's extensibility."
    ));
    sec.table(
        &[
            "P R²/EI",
            "elastica / R",
            "linear theory / R",
            "clamped FEM / R",
            "rel. diff.",
            "point FEM / R",
            "rel. diff.",
        ],
        rows,
    );
    if !failures.is_empty() {
        sec.text(format!(
            "Nonlinear solves on the symmetric branch that stopped (reported by the library, not \
             hidden): {}.",
            failures.join("; ")
        ));
    }
    // What a default solve does past the sway bifurcation: it follows the stable path.
    let mut events = Vec::new();
    let p5 = 5.0 * ei / (r * r);
    for (support, sq) in &squeezes {
        match sq.solve(p5, &study::newton()) {
            Ok(sol) => {
                let key = format!("elastica.load5.{}", support.name());
                for e in &sol.info.events {
                    run.put(&format!("{key}.event.load"), json!(e.force * r * r / ei));
                    events.push(format!(
                        "`{}`: {:?} at P R²/EI = {}",
                        support.name(),
                        e.kind,
                        num(e.force * r * r / ei, 4)
                    ));
                }
                // Sideways position of p̃ at P R²/EI = 5, off the line of the load.
                let pq = (sol.q - sol.p).norm();
                let sway = g2_offset(sol.p, sol.q, sol.p_tilde) * pq;
                run.put(&format!("{key}.sway_over_r"), json!(sway / r));
                events.push(format!(
                    "`{}` at P R²/EI = 5: p̃ {} R off the line of the load",
                    support.name(),
                    num(sway.abs() / r, 3)
                ));
            }
            Err(e) => events.push(format!("`{}`: {e}", support.name())),
        }
    }
    sec.text(format!(
        "The table follows the symmetric branch, which the elastica describes; under a dead load \
         it loses stability by a sideways sway of p. Solved by default (stability checked, \
         branches switched) at P R²/EI = 5 the library follows the stable path: {}.",
        events.join("; ")
    ));
    Ok(())
}

/// The symmetries of docs/mechanics.md, section 6: circle and ellipse atlases.
fn symmetry_checks(run: &mut Run<'_>, sec: &mut Section, fig4: &Fixture) -> Result<(), XtaskError> {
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

fn convergence_checks(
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

fn theorem2_checks(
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

fn literal_checks(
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

/// Default output directory under the workspace's target directory.
pub fn default_out(root: &Path) -> PathBuf {
    root.join("target").join("reproduce-paper")
}
