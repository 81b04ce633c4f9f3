//! `grasp shape`, `--help` and the shape file format, by running the binary.

mod cli_common;

use cli_common::{close, data, files_in, grasp, num, point, scratch, write_shape};
use std::f64::consts::PI;

#[test]
fn circle_in_mm_has_perimeter_two_pi_r_in_mm() {
    let run = grasp(&["shape", &data("circle_mm.json"), "--json"]);
    let v = run.ok().json();
    for key in [
        "name",
        "units",
        "perimeter",
        "area",
        "origin",
        "curvature",
        "inflections",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    assert_eq!(v["units"], "mm");
    assert_eq!(v["name"], "ring");
    assert!(close(num(&v["perimeter"]), 2.0 * PI * 5.0, 0.0, 1e-13));
    assert!(close(num(&v["area"]), PI * 25.0, 0.0, 1e-12));
    // κ = 1/R in 1/mm everywhere; no inflections; s = 0 at (R, 0).
    for k in ["min", "max"] {
        assert!(close(num(&v["curvature"][k]["curvature"]), 0.2, 0.0, 1e-12));
    }
    assert_eq!(v["inflections"].as_array().map(Vec::len), Some(0));
    let o = point(&v["origin"]);
    assert!(
        close(o[0], 5.0, 1e-13, 0.0) && close(o[1], 0.0, 1e-13, 0.0),
        "{o:?}"
    );
}

#[test]
fn the_same_shape_in_m_and_in_mm_gives_the_same_answer_scaled() {
    for (m, mm) in [
        ("circle_m.json", "circle_mm.json"),
        ("bean_m.json", "bean_mm.json"),
    ] {
        let a = grasp(&["shape", &data(m), "--json"]).ok().json();
        let b = grasp(&["shape", &data(mm), "--json"]).ok().json();
        assert_eq!(a["units"], "m");
        assert!(
            close(num(&a["perimeter"]) * 1e3, num(&b["perimeter"]), 0.0, 1e-12),
            "{m}"
        );
        assert!(
            close(num(&a["area"]) * 1e6, num(&b["area"]), 0.0, 1e-12),
            "{m}"
        );
        for k in ["min", "max"] {
            let (ka, kb) = (&a["curvature"][k], &b["curvature"][k]);
            assert!(
                close(
                    num(&ka["curvature"]) * 1e-3,
                    num(&kb["curvature"]),
                    1e-12,
                    1e-9
                ),
                "{m} {k}"
            );
            assert!(
                close(num(&ka["s"]) * 1e3, num(&kb["s"]), 1e-9, 1e-9),
                "{m} {k}"
            );
        }
        let (ia, ib) = (
            a["inflections"].as_array().unwrap(),
            b["inflections"].as_array().unwrap(),
        );
        assert_eq!(ia.len(), ib.len());
        for (x, y) in ia.iter().zip(ib) {
            assert!(close(num(&x["s"]) * 1e3, num(&y["s"]), 1e-9, 1e-9));
        }
    }
}

#[test]
fn bean_has_a_concave_stretch_between_two_inflections() {
    let v = grasp(&["shape", &data("bean_mm.json"), "--json"])
        .ok()
        .json();
    let infl = v["inflections"].as_array().unwrap();
    assert_eq!(infl.len(), 2, "{v}");
    let (s0, s1) = (num(&infl[0]["s"]), num(&infl[1]["s"]));
    let s_min = num(&v["curvature"]["min"]["s"]);
    assert!(num(&v["curvature"]["min"]["curvature"]) < 0.0);
    assert!(s0 < s_min && s_min < s1, "{s0} {s_min} {s1}");
    // s = 0 of a B-spline is (P_{M-1} + 4 P_0 + P_1) / 6.
    let o = point(&v["origin"]);
    let want = [(3.8 + 16.0 + 3.6) / 6.0, (-2.4 + 0.0 + 2.6) / 6.0];
    assert!(
        close(o[0], want[0], 1e-12, 0.0) && close(o[1], want[1], 1e-12, 0.0),
        "{o:?}"
    );
}

#[test]
fn interpolating_and_svg_path_curves_start_where_the_file_says() {
    let v = grasp(&["shape", &data("blob_interp_mm.json"), "--json"])
        .ok()
        .json();
    let o = point(&v["origin"]);
    assert!(
        close(o[0], 6.0, 1e-12, 0.0) && close(o[1], 0.0, 1e-12, 0.0),
        "{o:?}"
    );
    let v = grasp(&["shape", &data("drop_svg_mm.json"), "--json"])
        .ok()
        .json();
    let o = point(&v["origin"]);
    assert!(
        close(o[0], 8.0, 1e-12, 0.0) && close(o[1], 0.0, 1e-12, 0.0),
        "{o:?}"
    );
    assert_eq!(v["orientation"], "counter_clockwise");
    // The path's own length (four smooth arcs) and the interpolated curve's agree closely.
    assert!(
        num(&v["perimeter"]) > 35.0 && num(&v["perimeter"]) < 50.0,
        "{v}"
    );
}

#[test]
fn svg_path_relative_and_absolute_forms_agree() {
    let dir = scratch("svgforms");
    let mat = r#""material": {"youngs_modulus": 1e6, "width": 0.1, "height": 0.1}, "friction": 1"#;
    let abs = write_shape(
        &dir,
        "abs.json",
        &format!(
            r#"{{"units": "mm", "curve": {{"type": "svg_path", "d": "M 4 0 Q 4 4 0 4 Q -4 4 -4 0 Q -4 -4 0 -4 Q 4 -4 4 0 Z"}}, {mat}}}"#
        ),
    );
    let rel = write_shape(
        &dir,
        "rel.json",
        &format!(
            r#"{{"units": "mm", "curve": {{"type": "svg_path", "d": "m4 0q0 4-4 4q-4 0-4-4q0-4 4-4q4 0 4 4z"}}, {mat}}}"#
        ),
    );
    let a = grasp(&["shape", &abs, "--json"]).ok().json();
    let b = grasp(&["shape", &rel, "--json"]).ok().json();
    assert!(close(
        num(&a["perimeter"]),
        num(&b["perimeter"]),
        0.0,
        1e-14
    ));
    assert!(close(num(&a["area"]), num(&b["area"]), 0.0, 1e-14));
}

#[test]
fn pictures_are_written_as_svg_and_png_and_text_goes_to_stdout() {
    let dir = scratch("pictures");
    let svg = dir.join("bean.svg");
    let png = dir.join("bean.png");
    let run = grasp(&[
        "shape",
        &data("bean_mm.json"),
        "--svg",
        svg.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
    ]);
    run.ok();
    assert!(run.stdout.contains("perimeter"), "{}", run.stdout);
    assert!(run.stderr.is_empty(), "{}", run.stderr);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<?xml") && text.contains("<svg") && text.trim_end().ends_with("</svg>")
    );
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    // Only the two outputs: no temporary files left behind.
    assert_eq!(
        files_in(&dir),
        vec!["bean.png".to_string(), "bean.svg".to_string()]
    );
    // Outputs are ordinary files, not the temporary's private mode.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(&svg).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o644, "mode {mode:o}");
    }
    // Deterministic output.
    let again = dir.join("again.svg");
    grasp(&[
        "shape",
        &data("bean_mm.json"),
        "--svg",
        again.to_str().unwrap(),
    ])
    .ok();
    assert_eq!(std::fs::read_to_string(&again).unwrap(), text);
}

#[test]
fn help_lists_the_commands_with_examples() {
    let run = grasp(&["--help"]);
    run.ok();
    for word in ["shape", "synth", "deform", "Examples", "Exit status"] {
        assert!(run.stdout.contains(word), "{word}: {}", run.stdout);
    }
    for cmd in ["shape", "synth", "deform"] {
        let run = grasp(&[cmd, "--help"]);
        run.ok();
        assert!(run.stdout.contains("grasp "), "{cmd}: {}", run.stdout);
    }
    let run = grasp(&["deform", "--help"]);
    for opt in [
        "--contact",
        "--engine",
        "--model",
        "--nodes",
        "--force",
        "--svg",
        "--json",
    ] {
        assert!(run.stdout.contains(opt), "{opt}");
    }
}
