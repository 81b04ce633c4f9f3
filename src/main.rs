//! The `grasp` command: shapes in, atlases, deformations and pictures out.
//!
//! Exit status: 0 on success, 2 for bad input (files, keys, values, arguments), 3 for a
//! numerical failure. Every error is one line on stderr; outputs are written atomically.

use std::fmt::Write as _;
use std::io::{IsTerminal as _, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use clap::{Parser, Subcommand};
use grasp::commands::deform::{DeformRequest, Model};
use grasp::commands::synth::SynthRequest;
use grasp::commands::{self, deform, synth};
use grasp::error::{EXIT_BAD_INPUT, EXIT_NUMERICAL, Error};
use grasp::fem_linear::{ContactModel, EngineKind, FemError};
use grasp::fem_nonlinear::NonlinearError;
use grasp::format::Shape;
use grasp::output::{Outputs, StreamedFile};
use grasp::plot::Figure;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

const EXAMPLES: &str = "\
Examples:
  grasp shape bean.json --svg bean.svg
  grasp synth bean.json --fingers 500 --json -o atlas.json --svg chart.svg
  grasp deform bean.json --q 3.2 --p 15.0 --force 1e-7 --svg squeeze.svg
  grasp deform bean.json --q 3.2 --p 15.0 --force 0.6 --model nonlinear --elements 400 --json
  grasp synth bean.json --model nonlinear --force 1e-6 --fingers 100 --svg at-force.svg
  grasp rank bean.json --top 5 --svg rank.svg    # where should a robot grasp this?

Arc lengths (--q, --p) and every printed length are in the shape file's units; forces in N.
Exit status: 0 success, 2 bad input, 3 numerical failure.";

/// Two-finger squeeze grasps of deformable planar loops.
#[derive(Debug, Parser)]
#[command(name = "grasp", version, about, after_help = EXAMPLES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Pictures to write.
#[derive(Debug, Clone, clap::Args)]
struct PictureArgs {
    /// Write an SVG picture here.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
    /// Write the same picture as PNG here.
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Perimeter, curvature extremes and inflections of a shape, and its picture.
    #[command(after_help = "Example:\n  grasp shape bean.json --json --svg bean.svg")]
    Shape {
        /// The shape file (JSON, see docs/formats.md); `-` reads it from standard input.
        shape: PathBuf,
        /// Print one JSON document on stdout instead of text.
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        picture: PictureArgs,
    },
    /// Deformed shape under one squeeze, and whether the placement is a grasp.
    #[command(
        after_help = "Examples:\n  grasp deform bean.json --q 3.2 --p 15 --force 1e-7 --svg squeeze.svg\n  \
        grasp deform bean.json --q 3.2 --p 15 --force 0.6 --model nonlinear --elements 400 --json"
    )]
    Deform {
        /// The shape file.
        shape: PathBuf,
        /// Arc length of the still finger q (file units).
        #[arg(long = "q", value_name = "S_Q", allow_negative_numbers = true)]
        s_q: f64,
        /// Arc length of the squeezing finger p (file units).
        #[arg(long = "p", value_name = "S_P", allow_negative_numbers = true)]
        s_p: f64,
        /// Squeezing force in newtons.
        #[arg(
            long,
            value_name = "F",
            allow_negative_numbers = true,
            required_unless_present = "squeeze"
        )]
        force: Option<f64>,
        /// Displacement control (nonlinear model): prescribe the approach D of p toward q along
        /// u (file units; p free sideways, a frictionless finger) and report the force it needs.
        #[arg(
            long,
            value_name = "D",
            allow_negative_numbers = true,
            conflicts_with = "force"
        )]
        squeeze: Option<f64>,
        /// Elasticity model.
        #[arg(long, value_enum, default_value_t = Model::Linear)]
        model: Model,
        /// Contact model (see docs/formats.md).
        #[arg(long, value_enum, default_value_t = ContactModel::Clamped)]
        contact: ContactModel,
        /// Linear engine (the nonlinear model always uses finite elements).
        #[arg(long, value_enum, default_value_t = EngineKind::Exact)]
        engine: EngineKind,
        /// Number of finite elements M (FEM and nonlinear model; default 256). `--nodes` is
        /// an alias kept from earlier versions.
        #[arg(long = "elements", visible_alias = "nodes", value_name = "M")]
        elements: Option<usize>,
        /// (G2) tolerance: sine of the angle of p -> p~ off the line pq (linear), or distance of
        /// p~ from that line over |pq| (nonlinear).
        #[arg(long, value_name = "TOL", default_value_t = deform::DEFAULT_G2_TOLERANCE, allow_negative_numbers = true)]
        g2_tolerance: f64,
        /// Newton iterations allowed over the whole nonlinear solve.
        #[arg(long, value_name = "N", default_value_t = deform::DEFAULT_MAX_ITERATIONS)]
        max_iterations: usize,
        /// Print one JSON document on stdout instead of text.
        #[arg(long)]
        json: bool,
        /// Also write the JSON document to this file.
        #[arg(short = 'o', long = "output", value_name = "FILE")]
        output: Option<PathBuf>,
        #[command(flatten)]
        picture: PictureArgs,
    },
    /// The grasp atlas: every grasp for the fixed finger at s_q = i L / N, i = 0..N-1.
    #[command(
        after_help = "Example:\n  grasp synth bean.json --fingers 500 --json -o atlas.json --svg chart.svg"
    )]
    Synth {
        /// The shape file.
        shape: PathBuf,
        /// Number N of positions of the still finger, s_q = i L / N. `--nodes` is an alias kept
        /// from earlier versions.
        #[arg(long = "fingers", visible_alias = "nodes", value_name = "N")]
        fingers: usize,
        /// Finite elements M of the mesh with --engine fem (default: N).
        #[arg(long, value_name = "M")]
        elements: Option<usize>,
        /// Contact model (see docs/formats.md).
        #[arg(long, value_enum, default_value_t = ContactModel::Clamped)]
        contact: ContactModel,
        /// Linear engine.
        #[arg(long, value_enum, default_value_t = EngineKind::Exact)]
        engine: EngineKind,
        /// Elasticity model: `linear` (the force-independent atlas) or `nonlinear` (the grasps
        /// at each --force, on a mesh of --elements, default 200).
        #[arg(long, value_enum, default_value_t = Model::Linear)]
        model: Model,
        /// Squeezing force(s) in N for --model nonlinear: `--force 0.1`, `--force 0.1,0.2` or
        /// repeated; several forces overlay their charts in the picture.
        #[arg(
            long,
            value_name = "F",
            value_delimiter = ',',
            allow_hyphen_values = true
        )]
        force: Vec<f64>,
        /// Print one JSON document on stdout instead of text.
        #[arg(long)]
        json: bool,
        /// Also write the atlas JSON to this file.
        #[arg(short = 'o', long = "output", value_name = "FILE")]
        output: Option<PathBuf>,
        #[command(flatten)]
        picture: PictureArgs,
    },
    /// How hard one grasp can be squeezed before it is lost (large deformation): F* and why.
    #[command(
        after_help = "Example:\n  grasp strength bean.json --q 3.2 --p 15 --contact point --json"
    )]
    Strength {
        /// The shape file.
        shape: PathBuf,
        /// Arc length of the still finger q (file units).
        #[arg(long = "q", value_name = "S_Q", allow_negative_numbers = true)]
        s_q: f64,
        /// Arc length of the squeezing finger p (file units), a linear grasp.
        #[arg(long = "p", value_name = "S_P", allow_negative_numbers = true)]
        s_p: f64,
        /// Contact model.
        #[arg(long, value_enum, default_value_t = ContactModel::Clamped)]
        contact: ContactModel,
        /// Finite elements of the nonlinear mesh.
        #[arg(long, value_name = "M", default_value_t = grasp::commands::strength::DEFAULT_ELEMENTS)]
        elements: usize,
        /// Largest dimensionless force F L^2 / EI searched.
        #[arg(long, value_name = "X", default_value_t = grasp::commands::rank::DEFAULT_MAX_LOAD, allow_negative_numbers = true)]
        max_load: f64,
        /// Print one JSON document on stdout instead of text.
        #[arg(long)]
        json: bool,
        /// Also write the JSON document to this file.
        #[arg(short = 'o', long = "output", value_name = "FILE")]
        output: Option<PathBuf>,
    },
    /// Every grasp ordered by robustness: where should a robot grasp this shape?
    #[command(after_help = "Example:\n  grasp rank bean.json --force 1e-6 --top 5 --svg rank.svg")]
    Rank {
        /// The shape file.
        shape: PathBuf,
        /// The force (N) the grasp must hold; weaker grasps score 0.
        #[arg(long, value_name = "F", allow_negative_numbers = true)]
        force: Option<f64>,
        /// Grasps listed in the text and drawn.
        #[arg(long, value_name = "K", default_value_t = 10)]
        top: usize,
        /// Still-finger placements N of the linear atlas.
        #[arg(long, value_name = "N", default_value_t = grasp::commands::rank::DEFAULT_FINGERS)]
        fingers: usize,
        /// Finite elements of the nonlinear mesh.
        #[arg(long, value_name = "M", default_value_t = grasp::commands::rank::DEFAULT_ELEMENTS)]
        elements: usize,
        /// Contact model.
        #[arg(long, value_enum, default_value_t = ContactModel::Clamped)]
        contact: ContactModel,
        /// Largest dimensionless force F L^2 / EI searched for each strength.
        #[arg(long, value_name = "X", default_value_t = grasp::commands::rank::DEFAULT_MAX_LOAD, allow_negative_numbers = true)]
        max_load: f64,
        /// Print one JSON document on stdout instead of text.
        #[arg(long)]
        json: bool,
        /// Also write the JSON document to this file.
        #[arg(short = 'o', long = "output", value_name = "FILE")]
        output: Option<PathBuf>,
        #[command(flatten)]
        picture: PictureArgs,
    },
}

fn main() -> ExitCode {
    // A bug must still end in one line and a status, never a backtrace.
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown".into());
        let first = msg.lines().next().unwrap_or("");
        eprintln!("grasp: internal error: {first}");
    }));
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // clap's first paragraph, on one line (the usage that follows is in --help).
            let rendered = e.render().to_string();
            let paragraph: Vec<&str> = rendered
                .lines()
                .skip_while(|l| l.trim().is_empty())
                .take_while(|l| !l.trim().is_empty())
                .map(str::trim)
                .collect();
            let line = paragraph.join(" ");
            let line = line.trim_start_matches("error: ");
            eprintln!(
                "grasp: {} (see grasp --help)",
                if line.is_empty() {
                    "bad arguments"
                } else {
                    line
                }
            );
            return ExitCode::from(EXIT_BAD_INPUT as u8);
        }
    };
    match std::panic::catch_unwind(|| run(cli)) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(e)) => {
            eprintln!("grasp: {}", error_line(&e));
            ExitCode::from(e.exit_code() as u8)
        }
        Err(_) => ExitCode::from(EXIT_NUMERICAL as u8),
    }
}

/// The option of the command line that sets a request field (`s_q` is `--q`, `fingers` is
/// `--fingers`, `g2_tolerance` is `--g2-tolerance`).
fn flag_of(field: &str) -> String {
    match field {
        "s_q" => "--q".into(),
        "s_p" => "--p".into(),
        f => format!("--{}", f.replace('_', "-")),
    }
}

/// The option behind a layer's refusal of its input, when one option set it: the mesh size
/// (`--elements`), the placement (`--q/--p`) or the force (`--force`).
fn flag_behind(e: &Error) -> Option<&'static str> {
    let fem = |f: &FemError| match f {
        FemError::TooFewElements { .. } => Some("--elements"),
        FemError::CoincidentContacts { .. } | FemError::NonFinite { .. } => Some("--q/--p"),
        FemError::InvalidForce { .. } => Some("--force"),
        _ => None,
    };
    match e {
        Error::Fem(f) | Error::Nonlinear(NonlinearError::Fem(f)) => fem(f),
        Error::Nonlinear(n) => match n {
            NonlinearError::TooFewElements { .. } => Some("--elements"),
            NonlinearError::CoincidentContacts { .. } | NonlinearError::NonFinite { .. } => {
                Some("--q/--p")
            }
            NonlinearError::InvalidForce { .. } | NonlinearError::ForceBeyondModel { .. } => {
                Some("--force")
            }
            _ => None,
        },
        _ => None,
    }
}

/// The one line printed for an error: a request field is named by its option, every other
/// error by its whole source chain (after the option that set the refused value, if one did).
/// This is the one place where library words become command-line words.
fn error_line(e: &Error) -> String {
    match e {
        Error::Request { field, message } => format!("argument {}: {message}", flag_of(field)),
        other => match flag_behind(other) {
            Some(flag) => format!("argument {flag}: {}", other.line()),
            None => other.line(),
        },
    }
}

/// Prints to stdout; a closed pipe is not an error worth a message.
fn print(text: &str) {
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes());
    let _ = out.flush();
}

// serde_json writes a non-finite number as `null`; only these keys may legitimately be null.
use grasp::json::OPTIONAL_KEYS;

/// The JSON path of the first null that stands for a non-finite number, if any.
fn non_finite_at(v: &serde_json::Value, key: &str, path: &mut String) -> bool {
    match v {
        serde_json::Value::Null => !OPTIONAL_KEYS.contains(&key),
        serde_json::Value::Array(items) => items.iter().enumerate().any(|(i, x)| {
            let len = path.len();
            // Written in place: a `format!` per element was 7 % of a synth run's work.
            let _ = write!(path, "[{i}]");
            let bad = non_finite_at(x, key, path);
            if !bad {
                path.truncate(len);
            }
            bad
        }),
        serde_json::Value::Object(map) => map.iter().any(|(k, x)| {
            let len = path.len();
            path.push('.');
            path.push_str(k);
            let bad = non_finite_at(x, k, path);
            if !bad {
                path.truncate(len);
            }
            bad
        }),
        _ => false,
    }
}

fn json_text<T: serde::Serialize>(value: &T) -> Result<String, Error> {
    let tree = serde_json::to_value(value)?;
    // The check and the writing only read the tree: the check runs on a second thread, off the
    // serial end of the run (the text is dropped if the check fails).
    let (bad, text) = std::thread::scope(|scope| {
        let check = scope.spawn(|| {
            let mut at = String::new();
            non_finite_at(&tree, "", &mut at).then_some(at)
        });
        let text = serde_json::to_string_pretty(&tree);
        let bad = check
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (bad, text)
    });
    if let Some(at) = bad {
        return Err(Error::NonFinite { at });
    }
    let mut s = text?;
    s.push('\n');
    Ok(s)
}

fn queue_pictures(
    out: &mut Outputs,
    picture: &PictureArgs,
    fig: impl FnOnce() -> Figure,
) -> Result<(), Error> {
    if picture.svg.is_none() && picture.png.is_none() {
        return Ok(());
    }
    let fig = fig();
    if let Some(p) = &picture.svg {
        out.add(p, fig.to_svg().into_bytes());
    }
    if let Some(p) = &picture.png {
        out.add(p, fig.to_png()?);
    }
    Ok(())
}

/// Finishes a mechanics command: the JSON document (always built, since building it is also
/// the check that nothing non-finite is reported), the `-o` file and the pictures are all
/// computed before anything is written; then the report goes to stdout, as JSON with `--json`
/// and as text otherwise.
fn emit<R: serde::Serialize>(
    report: &R,
    json: bool,
    output: Option<&Path>,
    picture: &PictureArgs,
    figure: impl FnOnce() -> Figure,
    text: impl FnOnce(&R) -> String,
) -> Result<(), Error> {
    let mut out = Outputs::default();
    let doc = json_text(report)?;
    if let Some(p) = output {
        out.add(p, doc.clone().into_bytes());
    }
    queue_pictures(&mut out, picture, figure)?;
    out.write_all()?;
    print(&if json { doc } else { text(report) });
    Ok(())
}

/// Standard output and the `-o` file at once; standard output only takes what it can (a
/// closed pipe is not an error worth a message, as in [`print`]), the file must take all.
struct Tee<'a> {
    file: Option<&'a mut StreamedFile>,
    stdout: Option<std::io::StdoutLock<'static>>,
}

impl Write for Tee<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.write_all(buf)?;
        Ok(buf.len())
    }

    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        if let Some(f) = self.file.as_mut() {
            f.write_all(buf)?;
        }
        if let Some(out) = self.stdout.as_mut() {
            if out.write_all(buf).is_err() {
                self.stdout = None;
            }
        }
        Ok(())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        if let Some(f) = self.file.as_mut() {
            f.flush()?;
        }
        if let Some(out) = self.stdout.as_mut() {
            let _ = out.flush();
        }
        Ok(())
    }
}

/// [`emit`] with the JSON document written as it is produced (`grasp::json`): to stdout with
/// `--json`, and into a temporary file beside the `-o` file that is renamed over it only once
/// the document is whole. Pictures are computed and every destination checked first; the
/// pictures are written after the document.
///
/// A non-finite number stops the document where it stands (no library function returns one,
/// by contract): the `-o` file is then left as it was, while stdout may hold the part written.
fn emit_streamed<R: serde::Serialize>(
    report: &R,
    json: bool,
    output: Option<&Path>,
    picture: &PictureArgs,
    figure: impl FnOnce() -> Figure,
    text: impl FnOnce(&R) -> String,
) -> Result<(), Error> {
    let mut out = Outputs::default();
    queue_pictures(&mut out, picture, figure)?;
    out.check_all()?;
    let mut file = output.map(StreamedFile::create).transpose()?;
    {
        let mut tee = Tee {
            file: file.as_mut(),
            stdout: json.then(|| std::io::stdout().lock()),
        };
        // The serializer's many small writes land in one buffer; the tee sees large chunks.
        let mut buffered = std::io::BufWriter::with_capacity(1 << 16, &mut tee);
        let written = grasp::json::write_pretty(&mut buffered, report);
        if let (Err(e), Some(p)) = (&written, output) {
            if !matches!(e, Error::NonFinite { .. }) {
                return Err(Error::Write {
                    path: p.to_path_buf(),
                    message: e.line(),
                });
            }
        }
        written?;
        if let Some(p) = output {
            buffered.flush().map_err(|e| Error::Write {
                path: p.to_path_buf(),
                message: e.to_string(),
            })?;
        }
        drop(buffered);
        let _ = tee.flush();
    }
    if let Some(f) = file {
        f.commit()?;
    }
    out.write_all()?;
    if !json {
        print(&text(report));
    }
    Ok(())
}

/// The path a write to `p` lands on: symlinks followed (an output symlink is written through,
/// see `grasp::output`), a missing file named by its canonical directory.
fn landing_path(p: &Path) -> Option<PathBuf> {
    if let Ok(c) = std::fs::canonicalize(p) {
        return Some(c);
    }
    let dir = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some(std::fs::canonicalize(dir).ok()?.join(p.file_name()?))
}

/// Refuses to write an output over the input file, or two outputs to the same file (the
/// second would silently replace the first). Outputs are named by their request field
/// (`output`, `svg`, `png`).
fn check_outputs(input: &Path, outputs: &[(&'static str, &Option<PathBuf>)]) -> Result<(), Error> {
    let input_c = if input.as_os_str() == "-" {
        None
    } else {
        std::fs::canonicalize(input).ok()
    };
    let mut seen: Vec<(&'static str, PathBuf)> = Vec::new();
    for (flag, p) in outputs {
        let Some(p) = p.as_ref() else { continue };
        let landing = landing_path(p);
        if p == input || (input_c.is_some() && landing == input_c) {
            return Err(Error::Write {
                path: p.clone(),
                message: "refusing to overwrite the input shape file".into(),
            });
        }
        if let Some(l) = landing {
            if let Some((other, _)) = seen.iter().find(|(_, q)| *q == l) {
                return Err(Error::request(
                    flag,
                    format!(
                        "{} is also the {} file: give each output its own path",
                        p.display(),
                        flag_of(other)
                    ),
                ));
            }
            seen.push((flag, l));
        }
    }
    Ok(())
}

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Shape {
            shape,
            json,
            picture,
        } => {
            check_outputs(&shape, &[("svg", &picture.svg), ("png", &picture.png)])?;
            let shape = Shape::load(&shape)?;
            let report = commands::shape_report(&shape);
            let mut out = Outputs::default();
            queue_pictures(&mut out, &picture, || {
                grasp::plot::shape_figure(&commands::shape_scene(&shape, &report))
            })?;
            let text = if json {
                json_text(&report)?
            } else {
                commands::shape_text(&report)
            };
            out.write_all()?;
            print(&text);
            Ok(())
        }
        Command::Deform {
            shape,
            s_q,
            s_p,
            force,
            squeeze,
            model,
            contact,
            engine,
            elements,
            g2_tolerance,
            max_iterations,
            json,
            output,
            picture,
        } => {
            check_outputs(
                &shape,
                &[
                    ("output", &output),
                    ("svg", &picture.svg),
                    ("png", &picture.png),
                ],
            )?;
            let shape = Shape::load(&shape)?;
            let req = DeformRequest {
                s_q,
                s_p,
                force: force.unwrap_or(0.0),
                squeeze,
                model,
                engine,
                contact,
                elements,
                g2_tolerance,
                max_iterations,
            };
            let outcome = {
                let _progress = Progress::start("solving the squeeze");
                deform::deform(&shape, &req)
            };
            let report = match outcome {
                Ok(r) => r,
                Err(deform::Failure { error, partial }) => {
                    // With --json the last iterate is still printed (not converged); no file
                    // is written.
                    if let (true, Some(partial)) = (json, partial) {
                        print(&json_text(&*partial)?);
                    }
                    return Err(error);
                }
            };
            if let Some(w) = deform::linear_range_warning(&report) {
                eprintln!("grasp: {w}");
            }
            emit(
                &report,
                json,
                output.as_deref(),
                &picture,
                || grasp::plot::deform_figure(&deform::deform_scene(&shape, &report)),
                deform::deform_text,
            )
        }
        Command::Synth {
            shape,
            fingers,
            elements,
            contact,
            engine,
            model,
            force,
            json,
            output,
            picture,
        } => {
            check_outputs(
                &shape,
                &[
                    ("output", &output),
                    ("svg", &picture.svg),
                    ("png", &picture.png),
                ],
            )?;
            if model == Model::Linear && !force.is_empty() {
                return Err(Error::request(
                    "force",
                    "the linear atlas does not depend on the force; use --model nonlinear",
                ));
            }
            if model == Model::Nonlinear && force.is_empty() {
                return Err(Error::request(
                    "force",
                    "--model nonlinear needs the squeezing force(s) in N",
                ));
            }
            let shape = Shape::load(&shape)?;
            if model == Model::Nonlinear {
                let req = synth::ForceRequest {
                    fingers,
                    elements,
                    contact,
                    forces: force.clone(),
                };
                let (_, mut reports) = {
                    let _progress = Progress::start("computing the grasp atlas at a force");
                    synth::atlas_at_forces(&shape, &req)?
                };
                if reports.len() == 1 {
                    let report = reports.remove(0);
                    return emit_streamed(
                        &report,
                        json,
                        output.as_deref(),
                        &picture,
                        || grasp::plot::atlas_figure(&synth::atlas_scene(&shape, &report)),
                        synth::atlas_text,
                    );
                }
                let report = synth::ForceSeriesReport {
                    name: shape.name.clone(),
                    units: shape.units.symbol(),
                    model: "nonlinear",
                    forces: force,
                    atlases: reports,
                };
                return emit_streamed(
                    &report,
                    json,
                    output.as_deref(),
                    &picture,
                    || grasp::plot::atlas_figure(&synth::force_series_scene(&shape, &report)),
                    synth::force_series_text,
                );
            }
            let req = SynthRequest {
                fingers,
                elements,
                contact,
                engine,
            };
            let (_, report) = {
                let _progress = Progress::start("computing the grasp atlas");
                synth::atlas(&shape, &req)?
            };
            emit_streamed(
                &report,
                json,
                output.as_deref(),
                &picture,
                || grasp::plot::atlas_figure(&synth::atlas_scene(&shape, &report)),
                synth::atlas_text,
            )
        }
        Command::Strength {
            shape,
            s_q,
            s_p,
            contact,
            elements,
            max_load,
            json,
            output,
        } => {
            use grasp::commands::strength as st;
            check_outputs(&shape, &[("--output", &output)])?;
            let shape = Shape::load(&shape)?;
            let req = st::StrengthRequest {
                s_q,
                s_p,
                contact,
                elements,
                max_load,
            };
            let report = {
                let _progress = Progress::start("following the grasp to its strength");
                st::strength(&shape, &req)?
            };
            let none = PictureArgs {
                svg: None,
                png: None,
            };
            emit(
                &report,
                json,
                output.as_deref(),
                &none,
                || Figure::new(1, 1),
                st::strength_text,
            )
        }
        Command::Rank {
            shape,
            force,
            top,
            fingers,
            elements,
            contact,
            max_load,
            json,
            output,
            picture,
        } => {
            use grasp::commands::rank as rk;
            check_outputs(
                &shape,
                &[
                    ("--output", &output),
                    ("--svg", &picture.svg),
                    ("--png", &picture.png),
                ],
            )?;
            let shape = Shape::load(&shape)?;
            let req = rk::RankRequest {
                fingers,
                elements,
                contact,
                force,
                top,
                max_load,
            };
            let report = {
                let bar = Progress::counted("ranking grasps");
                rk::rank(&shape, &req, &|done, total| bar.set(done, total))?
            };
            emit(
                &report,
                json,
                output.as_deref(),
                &picture,
                || rk::rank_figure(&shape, &report),
                rk::rank_text,
            )
        }
    }
}

/// A spinner on stderr, shown only when stderr is a terminal and the work takes over a second.
struct Progress {
    bar: Option<ProgressBar>,
}

impl Progress {
    fn start(message: &'static str) -> Self {
        if !std::io::stderr().is_terminal() {
            return Self { bar: None };
        }
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
        if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
            bar.set_style(style);
        }
        bar.set_message(message);
        let shown = bar.clone();
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_secs(1));
            if !shown.is_finished() {
                shown.set_draw_target(ProgressDrawTarget::stderr());
                shown.enable_steady_tick(Duration::from_millis(120));
            }
        });
        Self { bar: Some(bar) }
    }
}

impl Progress {
    /// A bar with percentage and ETA on stderr, only when stderr is a terminal.
    fn counted(message: &'static str) -> Self {
        if !std::io::stderr().is_terminal() {
            return Self { bar: None };
        }
        let bar = ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr());
        if let Ok(style) =
            ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} {percent}% ETA {eta}")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(message);
        Self { bar: Some(bar) }
    }

    /// Work done of the total.
    fn set(&self, done: usize, total: usize) {
        if let Some(bar) = &self.bar {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
