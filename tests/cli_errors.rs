//! Every bad input of issue 7, by running the binary: exit status 2 (bad input) or 3
//! (numerical failure), one line on stderr saying what and where, and no partial output file.

mod cli_common;

use cli_common::{data, files_in, grasp, scratch, write_shape};

const MAT: &str = r#""material": {"youngs_modulus": 1e6, "width": 0.1, "height": 0.1}"#;

fn shape_with(curve: &str, material: &str, friction: &str) -> String {
    format!(r#"{{"units": "mm", "curve": {curve}, {material}, "friction": {friction}}}"#)
}

/// Runs `grasp shape` on `text` with an SVG output requested; checks the status, that stderr
/// names the file and every `needle`, and that nothing was written.
fn rejects(name: &str, text: &str, needles: &[&str]) {
    let dir = scratch(&format!("bad-{name}"));
    let path = write_shape(&dir, "shape.json", text);
    let svg = dir.join("out.svg");
    let run = grasp(&["shape", &path, "--svg", svg.to_str().unwrap()]);
    let line = run.fails_with(2);
    assert!(line.contains(&path), "{name}: {line}");
    for n in needles {
        assert!(line.contains(n), "{name}: `{n}` not in: {line}");
    }
    assert_eq!(
        files_in(&dir),
        vec!["shape.json".to_string()],
        "{name}: output left behind"
    );
}

#[test]
fn unreadable_files() {
    let run = grasp(&["shape", "/nonexistent/shape.json"]);
    let line = run.fails_with(2);
    assert!(
        line.contains("/nonexistent/shape.json") && line.contains("cannot read"),
        "{line}"
    );
    let dir = scratch("unreadable");
    let run = grasp(&["shape", dir.to_str().unwrap()]);
    run.fails_with(2);
    let bin = write_shape(&dir, "binary.json", "\u{0}\u{1}\u{2}");
    grasp(&["shape", &bin]).fails_with(2);
}

#[test]
fn malformed_json_says_line_and_column() {
    rejects(
        "truncated",
        r#"{"units": "mm", "curve": {"type": "circle", "radius": 5}"#,
        &["EOF"],
    );
    rejects(
        "comma",
        "{\"units\": \"mm\",\n \"curve\": {\"type\": \"circle\",, \"radius\": 5}}",
        &[":2:"],
    );
    rejects("empty", "", &["EOF"]);
    rejects("array", "[1, 2]", &[]);
    rejects(
        "trailing",
        &format!(
            "{} {{}}",
            shape_with(r#"{"type": "circle", "radius": 5}"#, MAT, "1")
        ),
        &["trailing"],
    );
}

#[test]
fn unknown_keys_and_curve_types_and_units() {
    rejects(
        "top key",
        &shape_with(r#"{"type": "circle", "radius": 5}"#, MAT, "1")
            .replace("\"units\"", "\"colour\": 1, \"units\""),
        &["colour", "unknown field"],
    );
    rejects(
        "curve key",
        &shape_with(r#"{"type": "circle", "radius": 5, "r": 2}"#, MAT, "1"),
        &["curve.r", "unknown field"],
    );
    rejects(
        "material key",
        &shape_with(
            r#"{"type": "circle", "radius": 5}"#,
            r#""material": {"youngs_modulus": 1e6, "width": 0.1, "height": 0.1, "poisson": 0.3}"#,
            "1",
        ),
        &["material", "poisson"],
    );
    rejects(
        "curve type",
        &shape_with(r#"{"type": "square", "side": 5}"#, MAT, "1"),
        &["curve", "unknown variant `square`"],
    );
    rejects(
        "curve value type",
        &shape_with(r#"{"type": "circle", "radius": "5"}"#, MAT, "1"),
        &["curve.radius", "invalid type"],
    );
    rejects(
        "no curve type",
        &shape_with(r#"{"radius": 5}"#, MAT, "1"),
        &["curve", "type"],
    );
    rejects(
        "units",
        &shape_with(r#"{"type": "circle", "radius": 5}"#, MAT, "1").replace("\"mm\"", "\"km\""),
        &["units", "km"],
    );
    rejects(
        "missing key",
        &format!(r#"{{"units": "mm", "curve": {{"type": "circle", "radius": 5}}, {MAT}}}"#),
        &["friction"],
    );
    rejects(
        "wrong type",
        &shape_with(r#"{"type": "circle", "radius": 5}"#, MAT, "\"high\""),
        &["friction"],
    );
    rejects(
        "out of range",
        &shape_with(r#"{"type": "circle", "radius": 1e999}"#, MAT, "1"),
        &["curve.radius"],
    );
}

#[test]
fn invalid_geometry_names_the_field() {
    let cases: [(&str, &str, &[&str]); 11] = [
        (
            "radius",
            r#"{"type": "circle", "radius": -1}"#,
            &["curve.radius", "-1"],
        ),
        (
            "zero radius",
            r#"{"type": "circle", "radius": 0}"#,
            &["curve.radius"],
        ),
        (
            "semi-axis",
            r#"{"type": "ellipse", "a": 3, "b": 0}"#,
            &["curve.b"],
        ),
        (
            "few points",
            r#"{"type": "bspline", "control_points": [[0,0],[1,0],[0,1]]}"#,
            &["curve.control_points", "at least 4"],
        ),
        (
            "repeated",
            r#"{"type": "interpolating", "points": [[0,0],[1,0],[1,0],[1,1],[0,1]]}"#,
            &["curve.points[2]", "coincides"],
        ),
        (
            "figure eight",
            r#"{"type": "interpolating", "points": [[0,0],[2,2],[2,0],[0,2]]}"#,
            &["curve", "intersects itself"],
        ),
        (
            "bad point",
            r#"{"type": "bspline", "control_points": [[0,0],[1],[1,1],[0,1]]}"#,
            &["curve.control_points[1]", "length"],
        ),
        (
            "open path",
            r#"{"type": "svg_path", "d": "M 0 0 L 4 0 L 4 4"}"#,
            &["curve.d", "no subpath is closed"],
        ),
        (
            "sharp corners",
            r#"{"type": "svg_path", "d": "M 0 0 L 4 0 A 2 2 0 0 1 0 4 Z"}"#,
            &["curve.d", "sharp corner", "corner_radius"],
        ),
        (
            "missing subpath",
            r#"{"type": "svg_path", "d": "M0 0 L4 0 L0 4 Z M 8 8 L 9 8 L 8 9 Z", "subpath": 5, "corner_radius": 0.1}"#,
            &["curve.d", "subpath 5", "2 closed subpaths"],
        ),
        (
            "bad command",
            r#"{"type": "svg_path", "d": "M 0 0 X 4 0 Z"}"#,
            &["curve.d", "bad path data"],
        ),
    ];
    for (name, curve, needles) in cases {
        rejects(name, &shape_with(curve, MAT, "1"), needles);
    }
    rejects(
        "samples",
        &shape_with(
            r#"{"type": "svg_path", "d": "M0 0 L4 0 L0 4 Z", "samples": 2}"#,
            MAT,
            "1",
        ),
        &["curve.samples"],
    );
}

#[test]
fn non_positive_material_constants_and_negative_friction() {
    let circle = r#"{"type": "circle", "radius": 5}"#;
    for (field, material) in [
        (
            "material.youngs_modulus",
            r#""material": {"youngs_modulus": 0, "width": 0.1, "height": 0.1}"#,
        ),
        (
            "material.youngs_modulus",
            r#""material": {"youngs_modulus": -1e6, "width": 0.1, "height": 0.1}"#,
        ),
        (
            "material.width",
            r#""material": {"youngs_modulus": 1e6, "width": 0, "height": 0.1}"#,
        ),
        (
            "material.height",
            r#""material": {"youngs_modulus": 1e6, "width": 0.1, "height": -0.1}"#,
        ),
    ] {
        rejects(
            field,
            &shape_with(circle, material, "1"),
            &[field, "positive"],
        );
    }
    rejects(
        "mu",
        &shape_with(circle, MAT, "-0.5"),
        &["friction", "-0.5"],
    );
}

#[test]
fn node_counts_out_of_range() {
    let circle = data("circle_mm.json");
    let line = grasp(&["synth", &circle, "--nodes", "3"]).fails_with(2);
    assert!(
        line.contains("--nodes") && line.contains("at least"),
        "{line}"
    );
    let line = grasp(&["synth", &circle, "--nodes", "1000000000000"]).fails_with(2);
    assert!(line.contains("--nodes"), "{line}");
    grasp(&["synth", &circle, "--nodes", "-5"]).fails_with(2);
    grasp(&["synth", &circle, "--nodes", "99999999999999999999999999"]).fails_with(2);
    grasp(&["synth", &circle]).fails_with(2);
    let line = grasp(&[
        "deform", &circle, "--q", "0", "--p", "15", "--force", "1e-9", "--engine", "fem",
        "--nodes", "2",
    ])
    .fails_with(2);
    assert!(line.contains("--nodes"), "{line}");
    let line = grasp(&[
        "deform",
        &circle,
        "--q",
        "0",
        "--p",
        "15",
        "--force",
        "1e-9",
        "--model",
        "nonlinear",
        "--nodes",
        "4",
    ])
    .fails_with(2);
    assert!(line.contains("--nodes"), "{line}");
    let line = grasp(&[
        "deform",
        &circle,
        "--q",
        "0",
        "--p",
        "15",
        "--force",
        "1e-9",
        "--engine",
        "fem",
        "--nodes",
        "900000000000",
    ])
    .fails_with(2);
    assert!(line.contains("--nodes"), "{line}");
}

#[test]
fn bad_deform_arguments() {
    let circle = data("circle_mm.json");
    let base = ["deform", circle.as_str()];
    for (args, needle) in [
        (vec!["--q", "0", "--p", "15", "--force", "-1"], "--force"),
        (vec!["--q", "0", "--p", "15", "--force", "0"], "--force"),
        (vec!["--q", "0", "--p", "15", "--force", "nan"], "--force"),
        (vec!["--q", "0", "--p", "15", "--force", "inf"], "--force"),
        (vec!["--q", "nan", "--p", "15", "--force", "1e-9"], "--q"),
        (vec!["--q", "0", "--p", "inf", "--force", "1e-9"], "--p"),
        (vec!["--q", "3", "--p", "3", "--force", "1e-9"], "coincide"),
        (
            vec![
                "--q",
                "0",
                "--p",
                "15",
                "--force",
                "1e-9",
                "--contact",
                "sticky",
            ],
            "sticky",
        ),
        (
            vec![
                "--q",
                "0",
                "--p",
                "15",
                "--force",
                "1e-9",
                "--g2-tolerance",
                "-1",
            ],
            "--g2-tolerance",
        ),
        (vec!["--q", "0", "--p", "15"], "--force"),
    ] {
        let all: Vec<&str> = base.iter().copied().chain(args.iter().copied()).collect();
        let line = grasp(&all).fails_with(2);
        assert!(line.contains(needle), "{args:?}: {line}");
    }
    grasp(&["frobnicate"]).fails_with(2);
}

#[test]
fn a_force_the_nonlinear_solver_cannot_follow_is_a_numerical_failure() {
    let dir = scratch("nonlinear-fail");
    let svg = dir.join("squeeze.svg");
    let json = dir.join("squeeze.json");
    let run = grasp(&[
        "deform",
        &data("circle_mm.json"),
        "--q",
        "0",
        "--p",
        "15.7",
        "--force",
        "1e-3",
        "--model",
        "nonlinear",
        "--nodes",
        "64",
        "--max-iterations",
        "2",
        "--svg",
        svg.to_str().unwrap(),
        "-o",
        json.to_str().unwrap(),
    ]);
    let line = run.fails_with(3);
    assert!(line.contains("nonlinear solver"), "{line}");
    assert!(
        files_in(&dir).is_empty(),
        "partial output: {:?}",
        files_in(&dir)
    );
}

#[test]
fn outputs_that_cannot_be_written_leave_nothing() {
    let run = grasp(&[
        "shape",
        &data("circle_mm.json"),
        "--svg",
        "/nonexistent/dir/out.svg",
    ]);
    let line = run.fails_with(2);
    assert!(
        line.contains("/nonexistent/dir/out.svg") && line.contains("cannot write"),
        "{line}"
    );
    // Never overwrite the input.
    let dir = scratch("overwrite");
    let path = write_shape(
        &dir,
        "shape.json",
        &std::fs::read_to_string(data("circle_mm.json")).unwrap(),
    );
    let before = std::fs::read_to_string(&path).unwrap();
    grasp(&["shape", &path, "--svg", &path]).fails_with(2);
    assert_eq!(std::fs::read_to_string(&path).unwrap(), before);
    // One good and one impossible output: neither is written.
    let good = dir.join("good.svg");
    let run = grasp(&[
        "shape",
        &data("circle_mm.json"),
        "--svg",
        good.to_str().unwrap(),
        "--png",
        "/nonexistent/dir/out.png",
    ]);
    run.fails_with(2);
    assert!(
        !good.exists(),
        "a good output was written although the run failed"
    );
    // A directory as output.
    grasp(&[
        "shape",
        &data("circle_mm.json"),
        "--svg",
        dir.to_str().unwrap(),
    ])
    .fails_with(2);
    assert_eq!(files_in(&dir), vec!["shape.json".to_string()]);
}
