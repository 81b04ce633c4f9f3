//! `cargo xtask reproduce-paper`: Section VI of the paper, regenerated and set beside what the
//! paper states. See `docs/reproduce-paper.md`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde_json::{Map, Value, json};

use crate::XtaskError;
use crate::report::{Document, Section, num};
use crate::study::{AtlasRun, Fixture};

mod fig4;
mod fig5;
mod fig6;
mod progress;
mod run;
mod shapes;
mod table1;
mod validation;

use fig4::fig4_section;
use fig5::fig5_section;
use fig6::fig6_section;
use progress::Progress;
use run::{Run, STEPS};
use shapes::fixtures_section;
use table1::table1_section;
use validation::{
    convergence_checks, literal_checks, ring_checks, symmetry_checks, theorem2_checks,
};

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
    /// Wall-clock seconds of each step, in run order (keys as in `run.steps.<key>.seconds`;
    /// the last, `report`, is not in report.json, which it writes).
    pub steps: Vec<(&'static str, f64)>,
}

impl Outcome {
    /// One line: every step's wall-clock seconds, in run order.
    pub fn step_summary(&self) -> String {
        let parts: Vec<String> = self
            .steps
            .iter()
            .map(|(k, s)| format!("{k} {s:.1}"))
            .collect();
        format!("steps (s): {}", parts.join(", "))
    }
}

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
    let mut run = Run {
        settings,
        sizes: Sizes::new(settings.quick),
        numbers: Map::new(),
        files: Vec::new(),
        bar: Progress::new(settings.progress, STEPS),
        current: None,
        steps: Vec::new(),
    };
    let mut doc = Document {
        title: "Section VI of “On Two-Finger Grasping of Deformable Planar Objects”, reproduced"
            .into(),
        ..Default::default()
    };

    run.step("fixtures", "fixtures");
    let fig4 = Fixture::load(&settings.fixtures, "fig4")?;
    let table: Vec<Fixture> = TABLE1
        .iter()
        .map(|(f, _)| Fixture::load(&settings.fixtures, f))
        .collect::<Result<_, _>>()?;
    doc.sections.push(fixtures_section(&mut run, &fig4, &table));
    run.done();

    // Each item that fails is reported in its place (and the run fails at the end), so one
    // layer's error never hides the others' results.
    let mut failed = Failures::default();
    let (placement, runs) = paper_sections(&mut run, &mut doc, &mut failed, &fig4, &table);
    beyond_sections(&mut run, &mut doc, &mut failed, &fig4, placement);
    let val = validation_section(
        &mut run,
        &mut failed,
        &fig4,
        &table,
        placement,
        runs.as_deref(),
    );
    doc.sections.push(val);
    run.bar.finish_and_clear();

    // The report itself (Markdown, HTML, JSON) is written after this step's time is taken.
    run.step("report", "writing the report");
    let seconds = t0.elapsed().as_secs_f64();
    run.put("run.seconds", json!(seconds));
    run.put("run.quick", json!(settings.quick));
    run.put("run.machine", json!(machine()));
    doc.preamble = preamble(settings, &run.sizes, seconds);
    let numbers = write_report(&mut run, &doc)?;
    run.finish_step();
    if !failed.0.is_empty() {
        return Err(XtaskError::Failed(failed.0));
    }
    Ok(Outcome {
        numbers,
        files: run.files,
        seconds,
        steps: run.steps,
    })
}

/// The items that failed in this run, each said in its place in the report.
#[derive(Default)]
struct Failures(Vec<String>);

impl Failures {
    /// A section that says item `title` failed, in place of the item.
    fn section(&mut self, doc: &mut Document, id: &str, title: &str, e: &XtaskError) {
        let mut sec = Section::new(id, title, "—");
        sec.text(format!("**This item failed in this run:** {e}"));
        doc.sections.push(sec);
        self.0.push(format!("{title}: {e}"));
    }

    /// Notes in the validation section that check `name` failed, if it did.
    fn check(&mut self, val: &mut Section, name: &str, r: Result<(), XtaskError>) {
        if let Err(e) = r {
            val.text(format!("**{name} failed in this run:** {e}"));
            self.0.push(format!("validation, {name}: {e}"));
        }
    }
}

fn no_placement() -> XtaskError {
    XtaskError::Missing("needs the Fig. 4 placement, which failed".into())
}

fn no_atlases() -> XtaskError {
    XtaskError::Missing("needs the Table I atlases, which failed".into())
}

/// What later items need of the paper's: the Fig. 4 placement (s_q, s_p) in metres and the
/// Table I atlases (per shape), each `None` if its item failed.
type PaperResults = (Option<(f64, f64)>, Option<Vec<Vec<AtlasRun>>>);

/// The paper's items: Fig. 4, Table I, Fig. 5 and Fig. 6. Returns the Fig. 4 placement and
/// the Table I atlases, which later items need, unless they failed.
fn paper_sections(
    run: &mut Run<'_>,
    doc: &mut Document,
    failed: &mut Failures,
    fig4: &Fixture,
    table: &[Fixture],
) -> PaperResults {
    run.step("fig4", "Fig. 4");
    let placement = match fig4_section(run, fig4) {
        Ok((sec, placement)) => {
            doc.sections.push(sec);
            Some(placement)
        }
        Err(e) => {
            failed.section(doc, "fig4", "Fig. 4", &e);
            None
        }
    };
    run.done();

    run.step("table1", "Table I");
    let runs = match table1_section(run, table) {
        Ok((sec, runs)) => {
            doc.sections.push(sec);
            Some(runs)
        }
        Err(e) => {
            failed.section(doc, "table1", "Table I", &e);
            None
        }
    };
    run.done();

    run.step("fig5", "Fig. 5");
    // Fig. 5's shape is Table I's second: its atlases at the same N are reused.
    let known = runs.as_ref().map_or(&[][..], |r| &r[1][..]);
    match fig5_section(run, &table[1], known) {
        Ok(sec) => doc.sections.push(sec),
        Err(e) => failed.section(doc, "fig5", "Fig. 5", &e),
    }
    run.done();

    run.step("fig6", "Fig. 6 (nonlinear)");
    match placement
        .ok_or_else(no_placement)
        .and_then(|p| fig6_section(run, fig4, p))
    {
        Ok(sec) => doc.sections.push(sec),
        Err(e) => failed.section(doc, "fig6", "Fig. 6", &e),
    }
    run.done();
    (placement, runs)
}

/// Beyond the paper: the strength map and the grasps at a force.
///
/// The two sections need nothing of each other, and the strength map follows its grasps one
/// after the other on one core, so they run side by side (`rayon::join`): on two cores the
/// pair takes about as long as the longer of the two instead of their sum. Each computes its
/// numbers apart from `run`, which gets them afterwards in the report's order, so the report
/// is the same as when they ran one after the other; each step's time is its own wall-clock
/// time, and the two overlap.
fn beyond_sections(
    run: &mut Run<'_>,
    doc: &mut Document,
    failed: &mut Failures,
    fig4: &Fixture,
    placement: Option<(f64, f64)>,
) {
    run.finish_step();
    run.bar
        .set_message("beyond the paper: strength and grasps at a force, side by side");
    let report_root = run
        .numbers
        .get("fig6.mean_rotation.root_s_p_mm")
        .and_then(Value::as_f64);
    let f1 = run.numbers.get("fig6.f1_N").and_then(Value::as_f64);
    let quick = run.settings.quick;
    let nonlinear = run.sizes.nonlinear;
    let ((strength, strength_s), (at_force, at_force_s)) = rayon::join(
        || {
            timed(|| {
                let fingers = if quick {
                    16
                } else {
                    crate::strength_map::MAP_FINGERS
                };
                placement.ok_or_else(no_placement).and_then(|p| {
                    crate::strength_map::strength_section(fig4, fingers, p, nonlinear, report_root)
                })
            })
        },
        || {
            timed(|| {
                f1.ok_or_else(|| XtaskError::Missing("needs f1 from Fig. 6, which failed".into()))
                    .and_then(|f1| crate::beyond_paper::section(fig4, f1, quick))
            })
        },
    );

    match strength {
        Ok((sec, numbers)) => {
            for (k, v) in numbers {
                run.put(&k, v);
            }
            doc.sections.push(sec);
        }
        Err(e) => failed.section(doc, "strength", "Strength", &e),
    }
    run.record("strength", strength_s);
    run.bar.inc();

    let beyond = at_force.and_then(|b| {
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
        Err(e) => failed.section(doc, "beyond", "Beyond the paper", &e),
    }
    run.record("at_force", at_force_s);
    run.bar.inc();
}

/// `f()` and its wall-clock seconds.
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = Instant::now();
    let r = f();
    (r, t.elapsed().as_secs_f64())
}

/// The validation section: every check, each one's failure noted in its place.
fn validation_section(
    run: &mut Run<'_>,
    failed: &mut Failures,
    fig4: &Fixture,
    table: &[Fixture],
    placement: Option<(f64, f64)>,
    runs: Option<&[Vec<AtlasRun>]>,
) -> Section {
    let mut val = Section::new(
        "validation",
        "Validation",
        "The paper gives no validation of its FEM; these checks use mechanics that nobody here \
         wrote (closed forms, the elastica) and the exact curved-beam engine as the oracle.",
    );
    run.step(
        "validation_ring_symmetries",
        "validation: ring and symmetries",
    );
    let r = ring_checks(run, &mut val, fig4);
    failed.check(&mut val, "ring", r);
    let r = symmetry_checks(run, &mut val, fig4);
    failed.check(&mut val, "symmetries", r);
    run.done();
    run.step("validation_convergence", "validation: convergence in N");
    let r = placement
        .ok_or_else(no_placement)
        .and_then(|p| convergence_checks(run, &mut val, fig4, p));
    failed.check(&mut val, "convergence", r);
    run.done();
    run.step("validation_theorem2", "validation: Theorem 2");
    let r = runs
        .ok_or_else(no_atlases)
        .and_then(|runs| theorem2_checks(run, &mut val, table, runs));
    failed.check(&mut val, "Theorem 2", r);
    run.done();
    run.step("validation_literal", "validation: literal discretisation");
    let r = runs
        .ok_or_else(no_atlases)
        .and_then(|runs| literal_checks(run, &mut val, table, runs));
    failed.check(&mut val, "literal discretisation", r);
    run.done();
    val
}

/// The lines above the first section: machine, sizes and the whole run's time.
fn preamble(settings: &Settings, sizes: &Sizes, seconds: f64) -> Vec<String> {
    vec![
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
            sizes.table[0],
            sizes.table[1],
            sizes.table[2],
            sizes.fig5.0,
            sizes.fig5.1,
            if settings.quick { "" } else { " (the paper's)" },
            sizes.fig4,
            sizes.nonlinear,
            num(seconds, 3)
        ),
        "Every number below is computed by the library in this run; `report.json` holds them \
         all, keyed as in the text. Lengths in mm (the shape files' units) unless stated."
            .into(),
    ]
}

/// Writes `report.md`, `index.html` and `report.json`; returns the numbers.
fn write_report(run: &mut Run<'_>, doc: &Document) -> Result<Map<String, Value>, XtaskError> {
    let md = doc.to_markdown();
    let html = doc.to_html();
    run.write("report.md", md.as_bytes())?;
    run.write("index.html", html.as_bytes())?;
    let numbers = run.numbers.clone();
    let json_text = serde_json::to_string_pretty(&Value::Object(numbers.clone()))?;
    run.write("report.json", json_text.as_bytes())?;
    Ok(numbers)
}

/// Default output directory under the workspace's target directory.
pub fn default_out(root: &Path) -> PathBuf {
    root.join("target").join("reproduce-paper")
}
