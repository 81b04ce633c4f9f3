//! `grasp synth`, by running the binary: JSON keys, the symmetries of `docs/mechanics.md` §6, units.

mod cli_common;

use cli_common::{close, data, files_in, grasp, num, point, scratch};

fn synth_json(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["synth"];
    all.extend_from_slice(args);
    all.push("--json");
    grasp(&all).ok().json()
}

#[test]
fn ellipse_grasps_are_exactly_the_chords_perpendicular_to_an_axis() {
    let v = synth_json(&[&data("ellipse_mm.json"), "--nodes", "64"]);
    for key in [
        "units",
        "perimeter",
        "nodes",
        "contact",
        "engine",
        "grasps",
        "regions",
        "segments",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["units"], "mm");
    assert_eq!(v["nodes"], 64);
    assert_eq!(v["contact"], "clamped");
    assert_eq!(v["engine"], "exact");
    let l = num(&v["perimeter"]);
    let grasps = v["grasps"].as_array().unwrap();
    assert!(grasps.len() >= 64, "{}", grasps.len());
    for g in grasps {
        let (q, p) = (point(&g["q"]), point(&g["p"]));
        let (s_q, s_p) = (num(&g["s_q"]), num(&g["s_p"]));
        assert!((0.0..l).contains(&s_q) && (0.0..=l).contains(&s_p), "{g}");
        // q is a grid placement s_q = i L / N.
        let i = (s_q / l * 64.0).round();
        assert!(close(s_q, i * l / 64.0, 1e-12, 1e-12), "{g}");
        // Vertical or horizontal chord (a ≠ b: no other chord is a grasp).
        let vertical = (q[0] - p[0]).abs() < 1e-6;
        let horizontal = (q[1] - p[1]).abs() < 1e-6;
        assert!(vertical || horizontal, "{g}");
    }
    assert!(v["regions"].as_array().unwrap().is_empty());
    let segments = v["segments"].as_array().unwrap();
    assert!(!segments.is_empty());
    for s in segments {
        for key in ["q_range", "p_range", "samples"] {
            assert!(s.get(key).is_some(), "missing {key}: {s}");
        }
        let q = point(&s["q_range"]);
        assert!(q[0] <= q[1] && q[1] - q[0] <= l + 1e-12, "{s}");
        for sample in s["samples"].as_array().unwrap() {
            let [s_q, s_p] = point(sample);
            assert!(s_q.is_finite() && s_p.is_finite());
        }
    }
}

#[test]
fn the_same_atlas_in_m_and_in_mm_scaled() {
    let mm = synth_json(&[&data("bean_mm.json"), "--nodes", "96"]);
    let m = synth_json(&[&data("bean_m.json"), "--nodes", "96"]);
    assert_eq!(m["units"], "m");
    assert!(close(
        num(&m["perimeter"]) * 1e3,
        num(&mm["perimeter"]),
        0.0,
        1e-12
    ));
    let (gm, gmm) = (
        m["grasps"].as_array().unwrap(),
        mm["grasps"].as_array().unwrap(),
    );
    assert_eq!(gm.len(), gmm.len());
    assert!(!gm.is_empty());
    for (a, b) in gm.iter().zip(gmm) {
        assert_eq!(a["finger"], b["finger"]);
        assert!(
            close(num(&a["s_p"]) * 1e3, num(&b["s_p"]), 1e-9, 1e-8),
            "{a} {b}"
        );
    }
    assert_eq!(
        m["segments"].as_array().unwrap().len(),
        mm["segments"].as_array().unwrap().len()
    );
}

#[test]
fn circle_is_a_graspable_region_when_clamped_and_antipodal_with_point_contact() {
    let clamped = synth_json(&[&data("circle_mm.json"), "--nodes", "48"]);
    assert!(
        !clamped["regions"].as_array().unwrap().is_empty(),
        "{}",
        clamped["regions"]
    );
    for r in clamped["regions"].as_array().unwrap() {
        for key in ["q_range", "p_range", "rows"] {
            assert!(r.get(key).is_some());
        }
    }
    let point_model = synth_json(&[
        &data("circle_mm.json"),
        "--nodes",
        "48",
        "--contact",
        "point",
    ]);
    assert_eq!(point_model["contact"], "point");
    let l = num(&point_model["perimeter"]);
    let grasps = point_model["grasps"].as_array().unwrap();
    assert_eq!(grasps.len(), 48);
    for g in grasps {
        let gap = (num(&g["s_p"]) - num(&g["s_q"])).rem_euclid(l);
        assert!(close(gap, 0.5 * l, 1e-6, 0.0), "{g}");
    }
}

#[test]
fn fem_engine_finds_the_same_ellipse_grasps() {
    let exact = synth_json(&[&data("ellipse_mm.json"), "--nodes", "64"]);
    let fem = synth_json(&[&data("ellipse_mm.json"), "--nodes", "64", "--engine", "fem"]);
    assert_eq!(fem["engine"], "fem");
    let (a, b) = (
        exact["grasps"].as_array().unwrap(),
        fem["grasps"].as_array().unwrap(),
    );
    // Every FEM grasp is an exact one (same finger, s_p within 1e-3 mm). At N = 64 the FEM
    // misses a few near the ends of the (G1) arcs, so only most of them are required.
    for y in b {
        let found = a.iter().any(|x| {
            x["finger"] == y["finger"] && close(num(&x["s_p"]), num(&y["s_p"]), 1e-3, 0.0)
        });
        assert!(found, "FEM grasp not found by the exact engine: {y}");
    }
    assert!(4 * b.len() >= 3 * a.len(), "{} of {}", b.len(), a.len());
}

#[test]
fn atlas_file_and_pictures_are_written() {
    let dir = scratch("synth-out");
    let (json, svg, png) = (
        dir.join("atlas.json"),
        dir.join("chart.svg"),
        dir.join("chart.png"),
    );
    let run = grasp(&[
        "synth",
        &data("ellipse_mm.json"),
        "--nodes",
        "64",
        "--json",
        "-o",
        json.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
    ]);
    run.ok();
    assert_eq!(std::fs::read_to_string(&json).unwrap(), run.stdout);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("s_p (mm)") && text.contains("s_q (mm)"),
        "chart axes are labelled"
    );
    assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");
    assert_eq!(files_in(&dir).len(), 3);
    let text_run = grasp(&["synth", &data("ellipse_mm.json"), "--nodes", "64"]);
    assert!(
        text_run.ok().stdout.contains("grasps"),
        "{}",
        text_run.stdout
    );
}

/// A FEM mesh past its accurate range is stated in both outputs, and only then.
#[test]
fn a_fem_mesh_past_its_accurate_range_is_stated() {
    let dir = scratch("accurate-range");
    // A 10 nm section on an 8 mm ellipse: EA L²/EI = 12 L²/h² ≈ 5e13, so the rounding
    // estimate dominates already at N = 64.
    let thin = cli_common::write_shape(
        &dir,
        "thin.json",
        r#"{ "name": "thin", "units": "mm",
             "curve": {"type": "ellipse", "center": [0, 0], "a": 4.0, "b": 2.5},
             "material": {"youngs_modulus": 1e6, "width": 0.1, "height": 1e-5},
             "friction": 1.0 }"#,
    );
    let v = synth_json(&[&thin, "--nodes", "64", "--engine", "fem"]);
    let warnings = v["warnings"].as_array().expect("warnings array");
    assert_eq!(warnings.len(), 1, "{v}");
    assert!(
        warnings[0]
            .as_str()
            .unwrap()
            .contains("past its accurate range"),
        "{warnings:?}"
    );
    let text = grasp(&["synth", &thin, "--nodes", "64", "--engine", "fem"])
        .ok()
        .stdout
        .clone();
    assert!(text.contains("warning: FEM mesh of 64 elements"), "{text}");
    // The paper's section at the same N, and the exact engine, state nothing.
    let v = synth_json(&[&data("ellipse_mm.json"), "--nodes", "64", "--engine", "fem"]);
    assert!(v["warnings"].as_array().unwrap().is_empty(), "{v}");
    let v = synth_json(&[&thin, "--nodes", "64"]);
    assert!(v["warnings"].as_array().unwrap().is_empty(), "{v}");
}

/// `--fingers` counts still-finger positions and `--elements` the FEM mesh; `--nodes` is the
/// old spelling of `--fingers` and gives the same atlas.
#[test]
fn fingers_and_elements_are_separate_and_nodes_is_an_alias() {
    let shape = data("ellipse_mm.json");
    let new = synth_json(&[&shape, "--fingers", "48"]);
    let old = synth_json(&[&shape, "--nodes", "48"]);
    assert_eq!(new, old);
    assert_eq!(new["nodes"], 48);
    assert!(
        new.get("elements").is_none(),
        "the exact engine has no mesh"
    );

    // A finer mesh than the finger grid: the same fingers, the mesh reported.
    let fem = synth_json(&[
        &shape,
        "--fingers",
        "48",
        "--engine",
        "fem",
        "--elements",
        "96",
    ]);
    assert_eq!(fem["nodes"], 48);
    assert_eq!(fem["elements"], 96);
    let grasps = |v: &serde_json::Value| v["grasps"].as_array().unwrap().len();
    assert!(grasps(&fem) > 0);
    let coarse = synth_json(&[&shape, "--fingers", "48", "--engine", "fem"]);
    assert_eq!(coarse["elements"], 48);
    // Every finger's grasps are the same chords whatever the mesh (ellipse: axis chords).
    assert_eq!(grasps(&fem), grasps(&coarse));

    let line = grasp(&["synth", &shape, "--fingers", "48", "--elements", "96"]).fails_with(2);
    assert!(
        line.contains("--elements") && line.contains("fem"),
        "{line}"
    );
    let line = grasp(&[
        "synth",
        &shape,
        "--fingers",
        "48",
        "--engine",
        "fem",
        "--elements",
        "3",
    ])
    .fails_with(2);
    assert!(line.contains("--elements") && line.contains('3'), "{line}");
}
