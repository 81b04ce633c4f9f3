//! `cargo xtask <task>`: see `docs/reproduce-paper.md`.

use std::path::PathBuf;
use std::process::ExitCode;

use xtask::XtaskError;

const USAGE: &str = "usage: cargo xtask <task>

tasks:
  reproduce-paper [--quick] [--out DIR]   regenerate Section VI (default DIR: target/reproduce-paper)
  design-fixtures [--out DIR]             rewrite the shape files of fixtures/ (default DIR: fixtures)";

fn workspace_root() -> PathBuf {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    manifest
        .parent()
        .map_or_else(|| manifest.join(".."), PathBuf::from)
}

fn run(args: &[String]) -> Result<(), XtaskError> {
    let Some(task) = args.first() else {
        return Err(XtaskError::Usage(USAGE.to_string()));
    };
    let mut out: Option<PathBuf> = None;
    let mut quick = false;
    let mut rest = args[1..].iter();
    while let Some(a) = rest.next() {
        match a.as_str() {
            "--quick" => quick = true,
            "--out" => {
                let dir = rest.next().ok_or_else(|| {
                    XtaskError::Usage(format!("--out needs a directory\n{USAGE}"))
                })?;
                out = Some(PathBuf::from(dir));
            }
            "-h" | "--help" => {
                println!("{USAGE}");
                return Ok(());
            }
            other => {
                return Err(XtaskError::Usage(format!(
                    "unknown argument {other}\n{USAGE}"
                )));
            }
        }
    }
    let root = workspace_root();
    match task.as_str() {
        "design-fixtures" => {
            let dir = out.unwrap_or_else(|| root.join("fixtures"));
            for s in xtask::fixtures::write_fixtures(&dir)? {
                println!(
                    "{:<10} perimeter {:8.4} mm  curvature [{:+.4}, {:+.4}] 1/mm  inflections {}",
                    s.file, s.perimeter_mm, s.curvature_range.0, s.curvature_range.1, s.inflections
                );
            }
            Ok(())
        }
        "reproduce-paper" => {
            let settings = xtask::reproduce::Settings {
                quick,
                out: out.unwrap_or_else(|| xtask::reproduce::default_out(&root)),
                fixtures: root.join("fixtures"),
                progress: true,
            };
            let outcome = xtask::reproduce::reproduce(&settings)?;
            println!(
                "wrote {} files to {} in {:.1} s; open {}",
                outcome.files.len(),
                settings.out.display(),
                outcome.seconds,
                settings.out.join("index.html").display()
            );
            println!("{}", outcome.step_summary());
            Ok(())
        }
        "-h" | "--help" | "help" => {
            println!("{USAGE}");
            Ok(())
        }
        other => Err(XtaskError::Usage(format!("unknown task {other}\n{USAGE}"))),
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e @ XtaskError::Usage(_)) => {
            eprintln!("{e}");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        }
    }
}
