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
    // The same path in SVG's own y-down frame (the default) is its mirror image.
    let dir = scratch("ydown");
    let text = std::fs::read_to_string(data("drop_svg_mm.json"))
        .unwrap()
        .replace("\"y_axis\": \"up\",", "");
    let down = grasp(&["shape", &write_shape(&dir, "down.json", &text), "--json"])
        .ok()
        .json();
    assert_eq!(down["orientation"], "clockwise");
    assert!(close(
        num(&down["perimeter"]),
        num(&v["perimeter"]),
        0.0,
        1e-12
    ));
    let b = &down["bounding_box"];
    let b_up = &v["bounding_box"];
    assert!(
        close(num(&b[0][1]), -num(&b_up[1][1]), 1e-9, 0.0),
        "{b} vs {b_up}"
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

/// The bean of `tests/data/bean_mm.json` rounded to sixteenths of a millimetre, so that its
/// coordinates stay exact when moved by any whole number of millimetres up to 2^30.
const BEAN_16: [[f64; 2]; 10] = [
    [4.0, 0.0],
    [3.625, 2.625],
    [1.25, 3.375],
    [-1.25, 2.25],
    [-3.375, 3.25],
    [-5.0, 1.0],
    [-4.25, -2.25],
    [-1.25, -3.0],
    [1.625, -3.25],
    [3.75, -2.375],
];

fn bean_file(units: &str, points: &[[f64; 2]], section: f64) -> String {
    let pts: Vec<String> = points
        .iter()
        .map(|p| format!("[{:?}, {:?}]", p[0], p[1]))
        .collect();
    format!(
        r#"{{"name": "bean", "units": "{units}", "curve": {{"type": "bspline", "control_points": [{}]}},
            "material": {{"youngs_modulus": 1e6, "width": {section:?}, "height": {section:?}}}, "friction": 1.0}}"#,
        pts.join(", ")
    )
}

/// (s_q, s_p) of every grasp of a `synth --json` document, and its perimeter.
fn grasps_of(v: &serde_json::Value) -> (f64, Vec<[f64; 2]>) {
    let g = v["grasps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| [num(&g["s_q"]), num(&g["s_p"])])
        .collect();
    (num(&v["perimeter"]), g)
}

#[test]
fn the_same_shape_anywhere_gives_the_same_atlas() {
    let dir = scratch("invariance");
    let moved =
        |d: f64| -> Vec<[f64; 2]> { BEAN_16.iter().map(|p| [p[0] + d, p[1] - d]).collect() };
    // Rotation by a quarter turn is exact in binary: (x, y) -> (−y, x).
    let turned: Vec<[f64; 2]> = BEAN_16.iter().map(|p| [-p[1], p[0]]).collect();
    let in_m: Vec<[f64; 2]> = BEAN_16.iter().map(|p| [p[0] / 1e3, p[1] / 1e3]).collect();
    let cases = [
        ("origin", bean_file("mm", &BEAN_16, 0.1), 1.0),
        ("1 m", bean_file("mm", &moved(1e3), 0.1), 1.0),
        ("30 m", bean_file("mm", &moved(3e4), 0.1), 1.0),
        ("1e6 m", bean_file("mm", &moved(1e9), 0.1), 1.0),
        ("turned", bean_file("mm", &turned, 0.1), 1.0),
        ("in m", bean_file("m", &in_m, 1e-4), 1e3),
    ];
    for engine in [
        &["--engine", "exact", "--nodes", "240"][..],
        &["--engine", "fem", "--nodes", "120"][..],
    ] {
        let mut reference: Option<(f64, Vec<[f64; 2]>)> = None;
        for (name, text, to_mm) in &cases {
            let path = write_shape(&dir, &format!("{}.json", name.replace(' ', "_")), text);
            let mut args = vec!["synth", path.as_str(), "--json"];
            args.extend_from_slice(engine);
            let (l, g) = grasps_of(&grasp(&args).ok().json());
            let (l, g): (f64, Vec<[f64; 2]>) = (
                l * to_mm,
                g.iter().map(|p| [p[0] * to_mm, p[1] * to_mm]).collect(),
            );
            match &reference {
                None => {
                    assert!(!g.is_empty(), "the bean has grasps");
                    reference = Some((l, g));
                }
                Some((l0, g0)) => {
                    assert!(
                        close(l, *l0, 0.0, 1e-12),
                        "{name} {engine:?}: L {l} vs {l0}"
                    );
                    assert_eq!(g.len(), g0.len(), "{name} {engine:?}: grasp count");
                    for (a, b) in g.iter().zip(g0) {
                        for k in 0..2 {
                            assert!(
                                (a[k] - b[k]).abs() <= 1e-9 * l0,
                                "{name} {engine:?}: {a:?} vs {b:?}"
                            );
                        }
                    }
                }
            }
        }
    }
    // Positions come back in the file's frame.
    let far = write_shape(&dir, "far.json", &bean_file("mm", &moved(1e9), 0.1));
    let v = grasp(&["shape", &far, "--json"]).ok().json();
    let o = point(&v["origin"]);
    // σ(0) = (P_9 + 4 P_0 + P_1) / 6, moved.
    let s0 = [
        (BEAN_16[9][0] + 4.0 * BEAN_16[0][0] + BEAN_16[1][0]) / 6.0 + 1e9,
        (BEAN_16[9][1] + 4.0 * BEAN_16[0][1] + BEAN_16[1][1]) / 6.0 - 1e9,
    ];
    assert!(
        close(o[0], s0[0], 2e-7, 0.0) && close(o[1], s0[1], 2e-7, 0.0),
        "{o:?} vs {s0:?}"
    );
}

#[test]
fn a_far_shape_takes_no_more_memory_than_at_the_origin() {
    // Before the fix the bean at 1 m made the FEM allocate 6.4 GB, and `shape` at 30 m grew
    // without end. With address space capped at 1 GB both must now simply succeed.
    let dir = scratch("far-memory");
    let far = write_shape(
        &dir,
        "far.json",
        &bean_file(
            "mm",
            &BEAN_16
                .iter()
                .map(|p| [p[0] + 3e4, p[1]])
                .collect::<Vec<_>>(),
            0.1,
        ),
    );
    #[cfg(target_os = "linux")]
    {
        let bin = env!("CARGO_BIN_EXE_grasp");
        for args in [
            format!("'{bin}' shape '{far}'"),
            format!("'{bin}' deform '{far}' --q 3.2 --p 15 --force 1e-3 --engine fem"),
        ] {
            let out = std::process::Command::new("sh")
                .arg("-c")
                .arg(format!("ulimit -v 1000000; timeout 60 {args}"))
                .output()
                .unwrap();
            assert!(
                out.status.success(),
                "{args}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
    }
    let _ = far;
}

mod moved_shapes {
    use super::{BEAN_16, bean_file};
    use grasp::commands::synth::{SynthRequest, atlas};
    use grasp::fem_linear::ContactModel;
    use grasp::fem_linear::EngineKind as Engine;
    use grasp::{Shape, ShapeFile};
    use proptest::prelude::*;
    use std::path::Path;

    fn atlas_of(text: &str) -> (f64, Vec<[f64; 2]>) {
        let p = Path::new("moved.json");
        let shape = Shape::from_file(ShapeFile::from_json(text, p).unwrap(), p).unwrap();
        let req = SynthRequest {
            fingers: 64,
            elements: None,
            contact: ContactModel::Clamped,
            engine: Engine::Exact,
        };
        let (_, r) = atlas(&shape, &req).unwrap();
        (
            r.perimeter,
            r.grasps.iter().map(|g| [g.s_q, g.s_p]).collect(),
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        /// A rigid motion and a change of scale (shape and cross-section together) leave the
        /// atlas unchanged, in units of the perimeter. The coordinates of the moved shape are
        /// rounded once (ε times the offset); the tolerance is that rounding, well above the
        /// 1e-9 L the exact test above meets.
        #[test]
        fn rigid_motions_and_scales_leave_the_atlas_unchanged(
            angle in 0.0..std::f64::consts::TAU,
            tx in -1.0f64..1.0,
            ty in -1.0f64..1.0,
            far in 0.0f64..6.0,
            scale_exp in -6i32..=4,
        ) {
            let (l0, g0) = atlas_of(&bean_file("mm", &BEAN_16, 0.1));
            let k = 10f64.powi(scale_exp);
            let offset = 10f64.powf(far) * 10.0 * k;
            let (s, c) = angle.sin_cos();
            let pts: Vec<[f64; 2]> = BEAN_16
                .iter()
                .map(|p| [k * (c * p[0] - s * p[1]) + tx * offset, k * (s * p[0] + c * p[1]) + ty * offset])
                .collect();
            let (l, g) = atlas_of(&bean_file("mm", &pts, 0.1 * k));
            prop_assert!((l / k - l0).abs() <= 1e-12 * l0 + 4.0 * f64::EPSILON * offset / k * 10.0);
            prop_assert_eq!(g.len(), g0.len());
            let tol = 1e-9 * l0 + 1e3 * f64::EPSILON * offset / k;
            for (a, b) in g.iter().zip(&g0) {
                for i in 0..2 {
                    prop_assert!((a[i] / k - b[i]).abs() <= tol, "{:?} vs {:?} (tol {})", a, b, tol);
                }
            }
        }
    }
}

/// Ten icon outlines written the way drawing tools write them (S, A, H, V, T, relative forms,
/// two subpaths), with what is known about each: a radius for its corners (none when smooth)
/// and, for the round ones, the exact perimeter.
const ICONS: [(&str, &str, Option<f64>, Option<f64>); 10] = [
    (
        "circle",
        "M12 2a10 10 0 1 0 0 20a10 10 0 1 0 0-20z",
        None,
        Some(20.0 * std::f64::consts::PI),
    ),
    (
        "rounded square",
        "M6 3h12a3 3 0 0 1 3 3v12a3 3 0 0 1-3 3H6a3 3 0 0 1-3-3V6a3 3 0 0 1 3-3z",
        None,
        Some(48.0 + 6.0 * std::f64::consts::PI),
    ),
    (
        "heart",
        "M12 21C12 21 3 14 3 8.5C3 5.4 5.4 3 8.3 3c1.6 0 3 .8 3.7 2c.7-1.2 2.1-2 3.7-2C18.6 3 21 5.4 21 8.5C21 14 12 21 12 21z",
        Some(0.5),
        None,
    ),
    (
        "blob",
        "M4 12C4 7 8 4 12 4S20 7 20 12S16 20 12 20S4 17 4 12z",
        None,
        None,
    ),
    ("quadratic", "M2 12Q2 2 12 2T22 12T12 22T2 12z", None, None),
    (
        "ellipse",
        "M4 12a8 5 0 1 0 16 0a8 5 0 1 0-16 0z",
        None,
        None,
    ),
    (
        "ring",
        "M12 2a10 10 0 1 1 0 20a10 10 0 1 1 0-20zm0 4a6 6 0 1 0 0 12a6 6 0 1 0 0-12z",
        None,
        Some(20.0 * std::f64::consts::PI),
    ),
    (
        "shield",
        "M12 2l8 3v6c0 5-3.5 9.5-8 11c-4.5-1.5-8-6-8-11V5z",
        Some(0.5),
        None,
    ),
    (
        "cloud",
        "M7 18a4 4 0 0 1-.5-7.97A6 6 0 0 1 18 9a4.5 4.5 0 0 1-.5 9z",
        Some(0.5),
        None,
    ),
    (
        "drop",
        "M12 2c0 0-7 8-7 13a7 7 0 0 0 14 0c0-5-7-13-7-13z",
        Some(0.3),
        None,
    ),
];

fn icon_file(d: &str, extra: &str) -> String {
    format!(
        r#"{{"units": "mm", "curve": {{"type": "svg_path", "d": "{d}"{extra}}},
            "material": {{"youngs_modulus": 1e6, "width": 0.1, "height": 0.1}}, "friction": 1}}"#
    )
}

#[test]
fn ten_icon_paths_from_drawing_tools_load() {
    let dir = scratch("icons");
    for (name, d, radius, perimeter) in ICONS {
        let extra = radius.map_or(String::new(), |r| format!(r#", "corner_radius": {r}"#));
        let path = write_shape(
            &dir,
            &format!("{}.json", name.replace(' ', "_")),
            &icon_file(d, &extra),
        );
        let run = grasp(&["shape", &path, "--json"]);
        let v = run.ok().json();
        let l = num(&v["perimeter"]);
        assert!(num(&v["area"]) > 1.0 && l > 10.0, "{name}: {v}");
        if let Some(p) = perimeter {
            // 256 samples interpolated: the ring converges at fourth order, the square (line
            // to arc: the curvature jumps) at second order, 2e-6 here.
            assert!(close(l, p, 0.0, 1e-5), "{name}: {l} vs {p}");
        }
        // Drawn y-down, read y-up: every icon above is drawn in [0, 24]², so it lands in
        // [0, 24] × [−24, 0].
        let b = &v["bounding_box"];
        assert!(
            num(&b[0][1]) >= -24.0 - 1e-9 && num(&b[1][1]) <= 1e-9,
            "{name}: {b}"
        );
        if radius.is_some() {
            // Sharp corners without a radius are an error that says where.
            let bare = write_shape(&dir, "bare.json", &icon_file(d, ""));
            let line = grasp(&["shape", &bare]).fails_with(2);
            assert!(
                line.contains("sharp corner") && line.contains("corner_radius"),
                "{name}: {line}"
            );
        }
    }
}

#[test]
fn icon_details_subpaths_corners_and_the_heart_notch() {
    let dir = scratch("icon-details");
    // The ring's hole is the second subpath; the largest is the default.
    let ring = ICONS[6].1;
    let hole = write_shape(&dir, "hole.json", &icon_file(ring, r#", "subpath": 1"#));
    let v = grasp(&["shape", &hole, "--json"]).ok().json();
    assert!(
        close(num(&v["perimeter"]), 12.0 * std::f64::consts::PI, 0.0, 1e-6),
        "{v}"
    );
    let text = grasp(&["shape", &hole]).ok().stdout.clone();
    assert!(text.contains("subpath 1 of 2"), "{text}");
    // The heart: rounded corners are stated, and fitted at 0.05 mm its one concave notch
    // gives exactly two inflections, both in the notch (the issue measured 22 when the
    // corners were rounded silently). Interpolated instead, two more weak pairs show beside
    // the tip, where the drawing's handles are degenerate (C12 21 ...: a control point on
    // the end point).
    let heart = write_shape(
        &dir,
        "heart.json",
        &icon_file(
            ICONS[2].1,
            r#", "corner_radius": 0.5, "tolerance": 0.05, "samples": 512"#,
        ),
    );
    let v = grasp(&["shape", &heart, "--json"]).ok().json();
    let infl = v["inflections"].as_array().unwrap();
    assert_eq!(infl.len(), 2, "{v}");
    for i in infl {
        let p = point(&i["point"]);
        assert!(
            (p[0] - 12.0).abs() < 1.5 && (p[1] + 4.5).abs() < 1.0,
            "{p:?}"
        );
    }
    let notes: Vec<&str> = v["notes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert!(
        notes
            .iter()
            .any(|n| n.contains("2 sharp corner(s) rounded with radius 0.5")),
        "{notes:?}"
    );
    assert!(
        notes.iter().any(|n| n.contains("fit: 128 control points")),
        "{notes:?}"
    );
    // The shield's four corners are rounded and said so.
    let shield = write_shape(
        &dir,
        "shield.json",
        &icon_file(ICONS[7].1, r#", "corner_radius": 0.5"#),
    );
    let v = grasp(&["shape", &shield, "--json"]).ok().json();
    let notes = format!("{}", v["notes"]);
    assert!(notes.contains("4 sharp corner(s) rounded"), "{notes}");
}

/// A 30 × 20 mm rectangle with 4 mm corners, `n` points evenly in arc length, counter-
/// clockwise from (15, −6); `noise` mm of deterministic uniform noise on each coordinate.
fn traced_rectangle(n: usize, noise: f64) -> Vec<[f64; 2]> {
    let (a, b, r) = (15.0f64, 10.0f64, 4.0f64);
    let (sx, sy) = (a - r, b - r);
    let q = std::f64::consts::FRAC_PI_2 * r;
    let edges = [
        ([a, -sy], [0.0, 1.0], 2.0 * sy, [sx, sy]),
        ([sx, b], [-1.0, 0.0], 2.0 * sx, [-sx, sy]),
        ([-a, sy], [0.0, -1.0], 2.0 * sy, [-sx, -sy]),
        ([-sx, -b], [1.0, 0.0], 2.0 * sx, [sx, -sy]),
    ];
    let total: f64 = edges.iter().map(|e| e.2 + q).sum();
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut rand = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..n)
        .map(|k| {
            let mut s = k as f64 * total / n as f64;
            let mut p = edges[0].0;
            for (i, &(from, dir, len, c)) in edges.iter().enumerate() {
                if s < len {
                    p = [from[0] + s * dir[0], from[1] + s * dir[1]];
                    break;
                }
                s -= len;
                if s < q {
                    let ang = i as f64 * std::f64::consts::FRAC_PI_2 + s / r;
                    p = [c[0] + r * ang.cos(), c[1] + r * ang.sin()];
                    break;
                }
                s -= q;
            }
            [p[0] + noise * rand(), p[1] + noise * rand()]
        })
        .collect()
}

fn distance_to_rectangle(p: [f64; 2]) -> f64 {
    let q = [p[0].abs() - 11.0, p[1].abs() - 6.0];
    let outside = q[0].max(0.0).hypot(q[1].max(0.0));
    (outside + q[0].max(q[1]).min(0.0) - 4.0).abs()
}

#[test]
fn a_traced_outline_is_fitted_within_its_tolerance() {
    let dir = scratch("fitted");
    for noise in [0.0, 0.05] {
        let mut pts = traced_rectangle(120, noise);
        // A repeated closing point, as tracing tools write it.
        pts.push(pts[0]);
        let list: Vec<String> = pts
            .iter()
            .map(|p| format!("[{:?}, {:?}]", p[0], p[1]))
            .collect();
        let text = format!(
            r#"{{"units": "mm", "curve": {{"type": "fitted", "points": [{}], "tolerance": 0.1}},
                "material": {{"youngs_modulus": 1e6, "width": 0.1, "height": 0.1}}, "friction": 1}}"#,
            list.join(", ")
        );
        let path = write_shape(&dir, "traced.json", &text);
        let v = grasp(&["shape", &path, "--json"]).ok().json();
        let notes = format!("{}", v["notes"]);
        assert!(
            notes.contains("1 repeated dropped") && notes.contains("tolerance 0.1 mm"),
            "{notes}"
        );
        // The fit reports its error, and the curve is within tolerance + noise of the truth.
        let err: f64 = notes
            .split("max error ")
            .nth(1)
            .and_then(|t| t.split(' ').next())
            .and_then(|t| t.parse().ok())
            .unwrap();
        assert!(err <= 0.1, "{err}");
        let svg = dir.join("traced.svg");
        let run = grasp(&["shape", &path, "--svg", svg.to_str().unwrap()]);
        assert!(run.ok().stdout.contains("fit: "), "{}", run.stdout);
        let picture = std::fs::read_to_string(&svg).unwrap();
        assert!(
            picture.contains("fit: ") && picture.contains("κ max"),
            "the picture shows the fit and κ extremes"
        );
        // Curvature: 1/4 per mm on the corners, never the ±9 per mm of an interpolation;
        // convex like the outline it was traced from (noise below the tolerance), so no
        // inflection and no negative curvature.
        let kmax = num(&v["curvature"]["max"]["curvature"]);
        let kmin = num(&v["curvature"]["min"]["curvature"]);
        assert!(kmax > 0.2 && kmax < 0.35 && kmin > -1e-9, "{kmin} {kmax}");
        assert_eq!(
            v["inflections"].as_array().map(Vec::len),
            Some(0),
            "noise {noise}: {}",
            v["inflections"]
        );
        let deform = grasp(&[
            "deform", &path, "--q", "0", "--p", "40", "--force", "1e-15", "--json",
        ])
        .ok()
        .json();
        for p in deform["curve"].as_array().unwrap().iter().step_by(10) {
            let d = distance_to_rectangle(point(p));
            assert!(d <= 0.1 + noise + 1e-3, "noise {noise}: {d}");
        }
    }
}

#[test]
fn units_and_a_pixel_scale() {
    let dir = scratch("units");
    let mat = |w: f64| {
        format!(
            r#""material": {{"youngs_modulus": 1e6, "width": {w:?}, "height": {w:?}}}, "friction": 1"#
        )
    };
    // The same 5 mm ring in m, cm, mm and in, and as 100 px at 0.05 mm per pixel.
    let cases = [
        (
            "m",
            r#"{"type": "circle", "radius": 0.005}"#.to_string(),
            1e-4,
            1e3,
            "",
        ),
        (
            "cm",
            r#"{"type": "circle", "radius": 0.5}"#.to_string(),
            1e-2,
            10.0,
            "",
        ),
        (
            "mm",
            r#"{"type": "circle", "radius": 5}"#.to_string(),
            0.1,
            1.0,
            "",
        ),
        (
            "in",
            format!(r#"{{"type": "circle", "radius": {:?}}}"#, 5.0 / 25.4),
            0.1 / 25.4,
            25.4,
            "",
        ),
        (
            "mm",
            r#"{"type": "circle", "radius": 100, "center": [320, 240]}"#.to_string(),
            0.1,
            1.0,
            r#""scale": 0.05, "#,
        ),
    ];
    for (units, curve, w, to_mm, scale) in cases {
        let text = format!(
            r#"{{"units": "{units}", {scale}"curve": {curve}, {}}}"#,
            mat(w)
        );
        let v = grasp(&["shape", &write_shape(&dir, "ring.json", &text), "--json"])
            .ok()
            .json();
        assert_eq!(v["units"], units);
        let l = num(&v["perimeter"]) * to_mm;
        assert!(close(l, 10.0 * PI, 0.0, 1e-12), "{units} {scale}: {l}");
        let k = num(&v["curvature"]["max"]["curvature"]) / to_mm;
        assert!(close(k, 0.2, 0.0, 1e-10), "{units}: {k}");
        if !scale.is_empty() {
            // Positions come back in file units: the centre is at (16, 12) mm.
            let o = point(&v["origin"]);
            assert!(
                close(o[0], 21.0, 1e-12, 0.0) && close(o[1], 12.0, 1e-12, 0.0),
                "{o:?}"
            );
        }
    }
}
