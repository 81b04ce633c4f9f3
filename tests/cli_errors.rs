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
        line.contains("--fingers") && line.contains("at least"),
        "{line}"
    );
    let line = grasp(&["synth", &circle, "--nodes", "1000000000000"]).fails_with(2);
    assert!(line.contains("--fingers"), "{line}");
    grasp(&["synth", &circle, "--nodes", "-5"]).fails_with(2);
    grasp(&["synth", &circle, "--nodes", "99999999999999999999999999"]).fails_with(2);
    grasp(&["synth", &circle]).fails_with(2);
    let line = grasp(&[
        "deform", &circle, "--q", "0", "--p", "15", "--force", "1e-9", "--engine", "fem",
        "--nodes", "2",
    ])
    .fails_with(2);
    assert!(line.contains("--elements"), "{line}");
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
    assert!(line.contains("--elements"), "{line}");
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
    assert!(line.contains("--elements"), "{line}");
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
    // A layer's refusal is printed as its source chain, after the option that set the value.
    let line = grasp(&["deform", &circle, "--q", "3", "--p", "3", "--force", "1e-9"]).fails_with(2);
    assert!(
        line.starts_with("grasp: argument --q/--p: linear engine: contacts coincide: s_q = "),
        "{line}"
    );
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

/// Points on a three-lobed loop of radius about 10 (file units), as JSON.
fn lobes(n: usize) -> String {
    let pts: Vec<String> = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            let r = 10.0 * (1.0 + 0.3 * (3.0 * a).cos());
            format!("[{:.9},{:.9}]", r * a.cos(), r * a.sin())
        })
        .collect();
    format!("[{}]", pts.join(","))
}

#[test]
fn inputs_past_the_size_limits_are_refused_with_the_limit_named() {
    // Issue 13: 1e6 B-spline points hung `shape`, 1e6 interpolating points hung `synth`, 1e5
    // B-spline points aborted after 40 s, svg samples of 100000 hung.
    let dir = scratch("limits");
    for (ty, key) in [("bspline", "control_points"), ("interpolating", "points")] {
        let text = shape_with(
            &format!(r#"{{"type": "{ty}", "{key}": {}}}"#, lobes(30_000)),
            MAT,
            "1",
        );
        let path = write_shape(&dir, &format!("{ty}.json"), &text);
        let line = grasp(&["shape", &path]).fails_with(2);
        assert!(
            line.contains(&format!("curve.{key}")) && line.contains("at most 20000"),
            "{line}"
        );
        let line = grasp(&["synth", &path, "--nodes", "100"]).fails_with(2);
        assert!(line.contains("at most 20000"), "{line}");
    }
    // A million points is a file over the size limit: refused before it is parsed.
    let big = shape_with(
        &format!(
            r#"{{"type": "bspline", "control_points": {}}}"#,
            lobes(1_000_000)
        ),
        MAT,
        "1",
    );
    let path = write_shape(&dir, "million.json", &big);
    let line = grasp(&["shape", &path]).fails_with(2);
    assert!(line.contains("16777216 bytes"), "{line}");
    // /dev/zero has no end: read up to the limit and refused.
    #[cfg(unix)]
    {
        let line = grasp(&["shape", "/dev/zero"]).fails_with(2);
        assert!(
            line.contains("/dev/zero") && line.contains("bytes"),
            "{line}"
        );
    }
    let svg = shape_with(
        r#"{"type": "svg_path", "d": "M 10 0 A 10 10 0 0 1 -10 0 A 10 10 0 0 1 10 0 Z", "samples": 100000}"#,
        MAT,
        "1",
    );
    let line = grasp(&["shape", &write_shape(&dir, "svg.json", &svg)]).fails_with(2);
    assert!(
        line.contains("curve.samples") && line.contains("20000"),
        "{line}"
    );
    // Fingers past the engines' limits.
    let line = grasp(&["synth", &data("bean_mm.json"), "--nodes", "100000"]).fails_with(2);
    assert!(
        line.contains("--fingers") && line.contains("20000"),
        "{line}"
    );
    let line = grasp(&[
        "synth",
        &data("bean_mm.json"),
        "--nodes",
        "5000",
        "--engine",
        "fem",
    ])
    .fails_with(2);
    assert!(
        line.contains("--fingers") && line.contains("1500"),
        "{line}"
    );
    // At the limits the work is done (a 20 000-point outline, a 20 000-sample path).
    let text = shape_with(
        &format!(
            r#"{{"type": "bspline", "control_points": {}}}"#,
            lobes(20_000)
        ),
        MAT,
        "1",
    );
    let path = write_shape(&dir, "at-limit.json", &text);
    let v = grasp(&["shape", &path, "--json"]).ok().json();
    assert!(
        v["perimeter"]
            .as_f64()
            .is_some_and(|l| l > 60.0 && l < 80.0),
        "{v}"
    );
    let svg = svg.replace("100000", "20000");
    let v = grasp(&["shape", &write_shape(&dir, "svg-ok.json", &svg), "--json"])
        .ok()
        .json();
    let l = v["perimeter"].as_f64().unwrap();
    assert!((l - std::f64::consts::TAU * 10.0).abs() < 1e-6, "{l}");
}

#[test]
fn slivers_far_shapes_and_extreme_materials_name_the_right_field() {
    // A loop of no width: area 0 and curvature 5e14 per mm used to be accepted.
    rejects(
        "sliver",
        &shape_with(r#"{"type": "ellipse", "a": 10, "b": 1e-6}"#, MAT, "1"),
        &["curve", "almost no area"],
    );
    rejects(
        "flat loop",
        &shape_with(
            r#"{"type": "interpolating", "points": [[0,0],[10,1e-9],[20,0],[10,-1e-9]]}"#,
            MAT,
            "1",
        ),
        &["curve", "degenerate"],
    );
    // E = 5e-324 and width = 1e308 were reported as "height must be finite and positive".
    rejects(
        "tiny modulus",
        &shape_with(
            r#"{"type": "circle", "radius": 5}"#,
            r#""material": {"youngs_modulus": 5e-324, "width": 0.1, "height": 0.1}"#,
            "1",
        ),
        &["material.youngs_modulus", "underflows"],
    );
    rejects(
        "huge width",
        &shape_with(
            r#"{"type": "circle", "radius": 5}"#,
            r#""material": {"youngs_modulus": 1e6, "width": 1e308, "height": 0.1}"#,
            "1",
        ),
        &["material.width", "1e308 mm", "overflows"],
    );
    // A shape too small for its distance from the origin keeps no digits of its shape.
    rejects(
        "too far",
        &shape_with(
            r#"{"type": "bspline", "control_points": [[1e11, 0], [1e11, 1e-5], [1.0000000000000001e11, 1e-5], [1.0000000000000001e11, 0]]}"#,
            MAT,
            "1",
        ),
        &["curve.control_points"],
    );
    rejects(
        "beyond the coordinate limit",
        &shape_with(
            r#"{"type": "circle", "radius": 5, "center": [1e13, 0]}"#,
            MAT,
            "1",
        ),
        &["curve.center", "1e12"],
    );
    rejects(
        "scale",
        &shape_with(r#"{"type": "circle", "radius": 5}"#, MAT, "1")
            .replace("\"friction\"", "\"scale\": -1, \"friction\""),
        &["scale", "positive"],
    );
    rejects(
        "fit tolerance",
        &shape_with(
            &format!(
                r#"{{"type": "fitted", "points": {}, "tolerance": 0}}"#,
                lobes(40)
            ),
            MAT,
            "1",
        ),
        &["curve.tolerance", "positive"],
    );
    rejects(
        "unreachable fit",
        &shape_with(
            &format!(
                r#"{{"type": "fitted", "points": {}, "tolerance": 1e-9, "control_points": 8}}"#,
                lobes(40)
            ),
            MAT,
            "1",
        ),
        &["curve.tolerance", "8 control points"],
    );
}

#[test]
fn output_paths_that_clash_or_are_links() {
    let dir = scratch("clash");
    let shape = data("bean_mm.json");
    let same = dir.join("same.out");
    let s = same.to_str().unwrap();
    let squeeze = [
        "deform",
        shape.as_str(),
        "--q",
        "3.2",
        "--p",
        "15",
        "--force",
        "1e-9",
    ];
    // -o and --svg on one file: the JSON used to be lost without a word.
    let mut args = squeeze.to_vec();
    args.extend(["-o", s, "--svg", s]);
    let line = grasp(&args).fails_with(2);
    assert!(
        line.contains("--svg") && line.contains("--output"),
        "{line}"
    );
    // --svg and --png on one file, spelled differently.
    let dotted = dir.join(".").join("same.out");
    let line = grasp(&[
        "shape",
        &shape,
        "--svg",
        s,
        "--png",
        dotted.to_str().unwrap(),
    ])
    .fails_with(2);
    assert!(line.contains("--png") && line.contains("--svg"), "{line}");
    let line = grasp(&["synth", &shape, "--nodes", "40", "-o", s, "--png", s]).fails_with(2);
    assert!(line.contains("--png"), "{line}");
    assert!(files_in(&dir).is_empty(), "{:?}", files_in(&dir));
    // An output symlink is written through: the link stays, its target gets the picture.
    #[cfg(unix)]
    {
        let target = dir.join("real.svg");
        std::fs::write(&target, "old").unwrap();
        let link = dir.join("link.svg");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        grasp(&["shape", &shape, "--svg", link.to_str().unwrap()]).ok();
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert!(std::fs::read_to_string(&target).unwrap().contains("<svg"));
        // A link and its target named as two outputs are one file.
        let line = grasp(&[
            "shape",
            &shape,
            "--svg",
            link.to_str().unwrap(),
            "--png",
            target.to_str().unwrap(),
        ])
        .fails_with(2);
        assert!(line.contains("--png"), "{line}");
    }
}

#[test]
fn arc_lengths_and_forces_at_the_edge_of_doubles() {
    let ring = data("circle_mm.json");
    // --q 1e300 used to be reduced silently to a meaningless remainder.
    let line = grasp(&[
        "deform", &ring, "--q", "1e300", "--p", "3", "--force", "0.1",
    ])
    .fails_with(2);
    assert!(
        line.contains("--q") && line.contains("perimeters"),
        "{line}"
    );
    let line = grasp(&[
        "deform", &ring, "--q", "0", "--p", "-1e20", "--force", "0.1",
    ])
    .fails_with(2);
    assert!(line.contains("--p"), "{line}");
    // Several turns are still fine: s = 0 and s = 3 L are the same point.
    let l = 10.0 * std::f64::consts::PI;
    let a = grasp(&[
        "deform",
        &ring,
        "--q",
        "0",
        "--p",
        &format!("{}", 0.5 * l),
        "--force",
        "1e-6",
        "--json",
    ])
    .ok()
    .json();
    let b = grasp(&[
        "deform",
        &ring,
        "--q",
        &format!("{}", 3.0 * l),
        "--p",
        &format!("{}", 0.5 * l),
        "--force",
        "1e-6",
        "--json",
    ])
    .ok()
    .json();
    assert!((a["s_q"].as_f64().unwrap() - b["s_q"].as_f64().unwrap().rem_euclid(l)).abs() < 1e-9);
    // A force of 1e-320 N underflowed the displacement and made (G2) false. On a ring every
    // diameter is a grasp in the clamped model, whatever the force.
    for force in ["1e-320", "1e-9"] {
        let v = grasp(&[
            "deform",
            &ring,
            "--q",
            "0",
            "--p",
            &format!("{}", 0.5 * l),
            "--force",
            force,
            "--json",
        ])
        .ok()
        .json();
        assert_eq!(v["g2"]["holds"], true, "{force}: {v}");
        assert_eq!(v["is_grasp"], true, "{force}");
        assert!(v["g2"]["sine"].as_f64().unwrap().abs() < 1e-9, "{force}");
    }
}

#[test]
fn linear_answers_outside_linear_theory_are_warned_about() {
    // The --help example: 0.3 N on the paper's material moves p by metres in linear theory.
    let run = grasp(&[
        "deform",
        &data("bean_mm.json"),
        "--q",
        "3.2",
        "--p",
        "15",
        "--force",
        "0.3",
    ]);
    run.ok();
    assert!(
        run.stderr.contains("warning") && run.stderr.contains("outside linear theory"),
        "{}",
        run.stderr
    );
    assert!(
        run.stdout.contains("outside linear theory"),
        "{}",
        run.stdout
    );
    let v = grasp(&[
        "deform",
        &data("bean_mm.json"),
        "--q",
        "3.2",
        "--p",
        "15",
        "--force",
        "0.3",
        "--json",
    ])
    .ok()
    .json();
    assert_eq!(v["within_linear_range"], false);
    // The force at the bound: linear theory scales with the force, so at that force the
    // largest of strain / 1e-2, rotation / 0.1 and |δp| / (0.1 |pq|) is one.
    let limit = v["linear_limit_force"].as_f64().unwrap();
    assert!(limit > 0.0 && limit < 0.3, "{limit}");
    let at = grasp(&[
        "deform",
        &data("bean_mm.json"),
        "--q",
        "3.2",
        "--p",
        "15",
        "--force",
        &format!("{}", limit * 0.999),
        "--json",
    ]);
    assert!(at.stderr.is_empty(), "{}", at.stderr);
    let w = at.ok().json();
    assert_eq!(w["within_linear_range"], true);
    let d = w["displacement"].as_array().unwrap();
    let (p, q) = (&w["p"], &w["q"]);
    let pq = (q[0].as_f64().unwrap() - p[0].as_f64().unwrap())
        .hypot(q[1].as_f64().unwrap() - p[1].as_f64().unwrap());
    let ratio = d[0].as_f64().unwrap().hypot(d[1].as_f64().unwrap()) / pq / 0.1;
    let strain = w["max_strain"].as_f64().unwrap() / 1e-2;
    let rotation = w["max_rotation"].as_f64().unwrap() / 0.1;
    let worst = ratio.max(strain).max(rotation);
    assert!(worst <= 1.0 && worst > 0.99, "{ratio} {strain} {rotation}");
}

#[test]
fn numbers_keep_their_digits_at_any_scale() {
    // A 0.2 mm part in metres printed `area 0.000000 m^2`.
    let dir = scratch("digits");
    let tiny = r#"{"units": "m", "curve": {"type": "circle", "radius": 1e-4},
        "material": {"youngs_modulus": 1e6, "width": 1e-5, "height": 1e-5}, "friction": 1}"#;
    let run = grasp(&["shape", &write_shape(&dir, "tiny.json", tiny)]);
    run.ok();
    assert!(
        run.stdout.contains("area       3.14159e-8 m^2"),
        "{}",
        run.stdout
    );
    assert!(!run.stdout.contains("0.000000"), "{}", run.stdout);
    let huge = tiny.replace("1e-4", "1e10");
    let run = grasp(&["shape", &write_shape(&dir, "huge.json", &huge)]);
    run.ok();
    assert!(
        run.stdout.contains("perimeter  6.28319e10 m"),
        "{}",
        run.stdout
    );
    assert!(run.stdout.lines().all(|l| l.len() < 120), "{}", run.stdout);
}

#[test]
fn the_shape_can_come_from_standard_input() {
    let text = std::fs::read(data("circle_mm.json")).unwrap();
    let run = cli_common::grasp_with_stdin(&["shape", "-", "--json"], &text);
    let v = run.ok().json();
    assert!((v["perimeter"].as_f64().unwrap() - 10.0 * std::f64::consts::PI).abs() < 1e-12);
    let run = cli_common::grasp_with_stdin(&["shape", "-"], b"{ not json");
    let line = run.fails_with(2);
    assert!(line.starts_with("grasp: -:"), "{line}");
    let run = cli_common::grasp_with_stdin(&["shape", "-"], &vec![b' '; 17 << 20]);
    let line = run.fails_with(2);
    assert!(line.contains("bytes"), "{line}");
}

/// The fuzz target's corpus (`fuzz/corpus/shape_reader`), replayed in-process by the same
/// property the fuzzer checks: an answer with finite numbers or a typed error, no panic.
#[test]
fn the_fuzz_corpus_replays_cleanly() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/shape_reader");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).expect("the corpus exists") {
        let path = entry.unwrap().path();
        let bytes = std::fs::read(&path).unwrap();
        let outcome = std::panic::catch_unwind(|| grasp::format::check_shape_bytes(&bytes));
        assert!(
            outcome.is_ok(),
            "{} fails the fuzz property",
            path.display()
        );
        seen += 1;
    }
    assert!(seen >= 10, "{seen} corpus files");
}
