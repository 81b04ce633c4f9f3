//! `grasp deform`, by running the binary, against mechanics nobody here wrote (the thin ring
//! squeezed across a diameter, Timoshenko / Roark) and the symmetries of `docs/mechanics.md` §6.

mod cli_common;

use cli_common::{close, data, grasp, num, point, scratch};
use std::f64::consts::PI;

/// R = 5 mm, E = 1 MPa, w = h = 0.1 mm (tests/data/circle_mm.json).
const R: f64 = 5e-3;
const FORCE: f64 = 1e-9;

fn ring_shortening_mm(force: f64) -> f64 {
    let (e, w, h) = (1e6, 1e-4, 1e-4);
    let ei = e * w * h * h * h / 12.0;
    let ea = e * w * h;
    ((PI / 4.0 - 2.0 / PI) * force * R.powi(3) / ei + PI / 4.0 * force * R / ea) * 1e3
}

fn deform_json(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["deform"];
    all.extend_from_slice(args);
    all.push("--json");
    grasp(&all).ok().json()
}

#[test]
fn ring_squeezed_across_a_diameter_matches_the_curved_beam_formula() {
    let half = format!("{}", PI * 5.0);
    let force = format!("{FORCE:e}");
    let want = ring_shortening_mm(FORCE);
    for contact in ["clamped", "point"] {
        let v = deform_json(&[
            &data("circle_mm.json"),
            "--q",
            "0",
            "--p",
            &half,
            "--force",
            &force,
            "--contact",
            contact,
        ]);
        for key in [
            "p_displaced",
            "displacement",
            "curve",
            "couples",
            "is_grasp",
            "g1",
            "g2",
            "max_strain",
            "units",
            "contact",
            "engine",
            "model",
        ] {
            assert!(v.get(key).is_some(), "missing {key}");
        }
        assert_eq!(v["units"], "mm");
        assert_eq!(v["contact"], contact);
        assert_eq!(v["engine"], "exact");
        let d = point(&v["displacement"]);
        // p = (−R, 0) moves toward q = (R, 0) by the classical shortening.
        assert!(
            close(d[0], want, 0.0, 1e-9),
            "{contact}: {} vs {want}",
            d[0]
        );
        assert!(d[1].abs() < 1e-9 * want, "{contact}: {d:?}");
        let pt = point(&v["p_displaced"]);
        assert!(close(pt[0], -5.0 + want, 1e-12, 0.0));
        assert_eq!(v["is_grasp"], true);
        assert_eq!(v["g1"]["holds"], true);
        assert_eq!(v["g2"]["holds"], true);
        assert!(num(&v["g2"]["sine"]).abs() < 1e-9);
        assert_eq!(v["within_linear_range"], true);
        let strain = num(&v["max_strain"]);
        assert!(strain > 0.0 && strain < 1e-3, "{strain}");
        let curve = v["curve"].as_array().unwrap();
        assert!(curve.len() >= 100);
        // The deformed curve starts at q (s = 0), which does not move.
        let c0 = point(&curve[0]);
        assert!(
            close(c0[0], 5.0, 1e-12, 0.0) && c0[1].abs() < 1e-12,
            "{c0:?}"
        );
        // By symmetry the contact tangents do not rotate: the clamped couples are the
        // statically indeterminate ring moment, the point model's vanish at p.
        assert!(v["couples"]["q"].is_number());
    }
}

#[test]
fn finite_elements_converge_to_the_exact_engine() {
    let half = format!("{}", PI * 5.0);
    let exact = deform_json(&[
        &data("circle_mm.json"),
        "--q",
        "0",
        "--p",
        &half,
        "--force",
        "1e-9",
    ]);
    let fem = deform_json(&[
        &data("circle_mm.json"),
        "--q",
        "0",
        "--p",
        &half,
        "--force",
        "1e-9",
        "--engine",
        "fem",
        "--nodes",
        "128",
    ]);
    assert_eq!(fem["engine"], "fem");
    assert_eq!(fem["nodes"], 128);
    let (a, b) = (point(&exact["displacement"]), point(&fem["displacement"]));
    assert!(close(a[0], b[0], 0.0, 1e-4), "{a:?} {b:?}");
    // A generic placement on the bean: the two engines agree there too.
    let args = |engine: &str| {
        deform_json(&[
            &data("bean_mm.json"),
            "--q",
            "3",
            "--p",
            "15",
            "--force",
            "1e-9",
            "--engine",
            engine,
            "--nodes",
            "256",
        ])
    };
    let (e, f) = (args("exact"), args("fem"));
    let (a, b) = (point(&e["displacement"]), point(&f["displacement"]));
    let scale = a[0].hypot(a[1]);
    assert!(
        (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-3 * scale,
        "{a:?} {b:?}"
    );
    assert_eq!(e["is_grasp"], f["is_grasp"]);
}

#[test]
fn the_same_squeeze_in_m_and_in_mm_gives_the_same_answer_scaled() {
    let mm = deform_json(&[
        &data("bean_mm.json"),
        "--q",
        "3",
        "--p",
        "15",
        "--force",
        "1e-9",
    ]);
    let m = deform_json(&[
        &data("bean_m.json"),
        "--q",
        "0.003",
        "--p",
        "0.015",
        "--force",
        "1e-9",
    ]);
    assert_eq!(m["units"], "m");
    for key in ["q", "p", "p_displaced", "displacement"] {
        let (a, b) = (point(&m[key]), point(&mm[key]));
        for k in 0..2 {
            assert!(close(a[k] * 1e3, b[k], 1e-12, 1e-8), "{key}: {a:?} {b:?}");
        }
    }
    // Couples in N·m and N·mm.
    for key in ["q", "p"] {
        let (a, b) = (num(&m["couples"][key]), num(&mm["couples"][key]));
        assert!(close(a * 1e3, b, 1e-20, 1e-8), "{key}: {a} {b}");
    }
    assert!(close(
        num(&m["max_strain"]),
        num(&mm["max_strain"]),
        0.0,
        1e-8
    ));
    assert_eq!(m["is_grasp"], mm["is_grasp"]);
}

#[test]
fn chords_perpendicular_to_a_mirror_line_are_grasps_and_others_are_not() {
    let shape = grasp(&["shape", &data("ellipse_mm.json"), "--json"])
        .ok()
        .json();
    let l = num(&shape["perimeter"]);
    let (q, p) = (format!("{}", 0.25 * l), format!("{}", 0.75 * l));
    for contact in ["clamped", "point"] {
        let v = deform_json(&[
            &data("ellipse_mm.json"),
            "--q",
            &q,
            "--p",
            &p,
            "--force",
            "1e-9",
            "--contact",
            contact,
        ]);
        assert_eq!(v["is_grasp"], true, "{contact}: {}", v["g2"]);
        let d = point(&v["displacement"]);
        // p at the bottom of the minor axis moves straight up toward q.
        assert!(d[1] > 0.0 && d[0].abs() < 1e-9 * d[1].abs(), "{d:?}");
    }
    let v = deform_json(&[
        &data("bean_mm.json"),
        "--q",
        "3",
        "--p",
        "15",
        "--force",
        "1e-9",
    ]);
    assert_eq!(v["g1"]["holds"], true);
    assert_eq!(v["g2"]["holds"], false);
    assert_eq!(v["is_grasp"], false);
}

#[test]
fn nonlinear_model_reports_its_solver_and_agrees_with_linear_at_small_force() {
    let half = format!("{}", PI * 5.0);
    let v = deform_json(&[
        &data("circle_mm.json"),
        "--q",
        "0",
        "--p",
        &half,
        "--force",
        "1e-10",
        "--model",
        "nonlinear",
        "--nodes",
        "128",
    ]);
    assert_eq!(v["model"], "nonlinear");
    let solver = &v["solver"];
    assert_eq!(solver["converged"], true);
    assert!(solver["iterations"].as_u64().unwrap() >= 1);
    assert!(num(&solver["residual"]) <= 1e-8);
    let d = point(&v["displacement"]);
    let want = ring_shortening_mm(1e-10);
    assert!(close(d[0], want, 0.0, 1e-2), "{} vs {want}", d[0]);
    assert_eq!(v["is_grasp"], true);
    assert!(v["deformed_cones"].is_object());
    // A moderate squeeze (P R² / EI = 0.3): still converges, and stays within a few per cent of
    // linear theory (geometric nonlinearity is a second-order effect there).
    let big = deform_json(&[
        &data("circle_mm.json"),
        "--q",
        "0",
        "--p",
        &half,
        "--force",
        "1e-7",
        "--model",
        "nonlinear",
        "--nodes",
        "128",
        "--contact",
        "point",
    ]);
    assert_eq!(big["solver"]["converged"], true);
    let db = point(&big["displacement"])[0];
    assert!(close(db, ring_shortening_mm(1e-7), 0.0, 0.1), "{db}");
}

#[test]
fn outputs_are_written_and_match_stdout() {
    let dir = scratch("deform-out");
    let (json, svg, png) = (dir.join("d.json"), dir.join("d.svg"), dir.join("d.png"));
    let run = grasp(&[
        "deform",
        &data("bean_mm.json"),
        "--q",
        "3",
        "--p",
        "15",
        "--force",
        "1e-7",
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
        text.contains("<svg") && text.contains("stroke-dasharray"),
        "the deformed shape is dashed"
    );
    assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");
    let text_run = grasp(&[
        "deform",
        &data("bean_mm.json"),
        "--q",
        "3",
        "--p",
        "15",
        "--force",
        "1e-7",
    ]);
    assert!(
        text_run.ok().stdout.contains("grasp: no"),
        "{}",
        text_run.stdout
    );
}

/// EI / R² (N) of tests/data/circle_mm.json.
fn ring_force_unit() -> f64 {
    1e6 * 1e-4 * 1e-12 / 12.0 / (R * R)
}

#[test]
fn nonlinear_deform_past_the_sway_bifurcation_reports_the_path() {
    let half = format!("{}", PI * 5.0);
    let force = format!("{:e}", 4.0 * ring_force_unit());
    let v = deform_json(&[
        &data("circle_mm.json"),
        "--q",
        "0",
        "--p",
        &half,
        "--force",
        &force,
        "--model",
        "nonlinear",
        "--nodes",
        "128",
    ]);
    assert_eq!(v["status"], "converged");
    assert_eq!(v["solver"]["converged"], true);
    let events = v["path_events"].as_array().unwrap();
    assert_eq!(events.len(), 1, "{events:?}");
    assert_eq!(events[0]["kind"], "bifurcation");
    let critical = num(&events[0]["force"]) / ring_force_unit();
    assert!(close(critical, 2.786, 0.0, 2e-3), "{critical}");
    // The answer is the swayed state: p̃ far off the line pq.
    assert!(num(&v["g2"]["offset"]).abs() > 0.1);
    assert_eq!(v["passes_through_finger"], false);
    // The text says so too.
    let text = grasp(&[
        "deform",
        &data("circle_mm.json"),
        "--q",
        "0",
        "--p",
        &half,
        "--force",
        &force,
        "--model",
        "nonlinear",
        "--nodes",
        "128",
    ]);
    assert!(
        text.ok().stdout.contains("path: bifurcation at"),
        "{}",
        text.stdout
    );
}

#[test]
fn a_failed_nonlinear_solve_prints_an_honest_document() {
    let half = format!("{}", PI * 5.0);
    let asked = 1.0 * ring_force_unit();
    let force = format!("{asked:e}");
    let run = grasp(&[
        "deform",
        &data("circle_mm.json"),
        "--q",
        "0",
        "--p",
        &half,
        "--force",
        &force,
        "--model",
        "nonlinear",
        "--nodes",
        "128",
        "--max-iterations",
        "3",
        "--json",
    ]);
    run.fails_with(3);
    let v = run.json();
    assert_eq!(v["status"], "failed");
    assert_eq!(v["solver"]["converged"], false);
    assert_eq!(v["is_grasp"], false);
    assert!(!v["reason"].as_str().unwrap().is_empty());
    assert!(close(num(&v["requested_force"]), asked, 0.0, 1e-12));
    // Labelled with the force of the state it shows, never the requested one.
    assert!(num(&v["force"]) < asked, "{}", v["force"]);
}

#[test]
fn linear_and_nonlinear_offsets_agree_in_sign_at_a_small_force() {
    // Off the antipode in the point-contact model the offset is non-zero; both models define
    // it as cross(u, p̃ − p)/|pq|, so at a small force they must agree.
    let p = format!("{}", 0.42 * 2.0 * PI * 5.0);
    let p_other = format!("{}", 0.58 * 2.0 * PI * 5.0);
    for s_p in [&p, &p_other] {
        let run = |model: &str| {
            deform_json(&[
                &data("circle_mm.json"),
                "--q",
                "0",
                "--p",
                s_p,
                "--force",
                "1e-11",
                "--model",
                model,
                "--contact",
                "point",
                "--nodes",
                "128",
            ])
        };
        let (lin, non) = (run("linear"), run("nonlinear"));
        let (a, b) = (num(&lin["g2"]["offset"]), num(&non["g2"]["offset"]));
        assert!(
            a != 0.0 && a.signum() == b.signum(),
            "linear {a} vs nonlinear {b}"
        );
        assert!(close(a, b, 0.0, 2e-2), "linear {a} vs nonlinear {b}");
    }
}

#[test]
fn every_fixture_solves_at_4096_elements() {
    let root = env!("CARGO_MANIFEST_DIR");
    for name in ["fig4", "table1-a", "table1-b", "table1-c"] {
        let file = format!("{root}/fixtures/{name}.json");
        let probe = deform_json(&[&file, "--q", "0", "--p", "1", "--force", "1e-12"]);
        let half = format!("{}", 0.5 * num(&probe["perimeter"]));
        for force in ["1e-10", "1e-8"] {
            let v = deform_json(&[
                &file,
                "--q",
                "0",
                "--p",
                &half,
                "--force",
                force,
                "--model",
                "nonlinear",
                "--nodes",
                "4096",
            ]);
            assert_eq!(v["status"], "converged", "{name} at {force} N");
            assert!(num(&v["solver"]["residual"]) <= 1e-10, "{name}");
            assert!(point(&v["displacement"]).iter().all(|c| c.is_finite()));
        }
    }
}

#[test]
fn nonlinear_deform_reports_the_nearest_grasp_at_its_force() {
    // The README's grasp of the Fig. 4 bean, at twice its force: p̃ leaves the line pq a
    // little, and the root of the offset moves a little along the curve.
    let root = env!("CARGO_MANIFEST_DIR");
    let file = format!("{root}/fixtures/fig4.json");
    let v = deform_json(&[
        &file,
        "--q",
        "21.839993",
        "--p",
        "7.078887",
        "--force",
        "6.8e-7",
        "--model",
        "nonlinear",
    ]);
    let g = &v["nearest_grasp"];
    assert!(num(&g["offset"]).abs() < 1e-9, "{g}");
    assert!(num(&g["shift"]).abs() < 0.5, "{g}");
    assert!(close(
        num(&g["s_p"]),
        7.078887 + num(&g["shift"]),
        1e-9,
        0.0
    ));
    // At the root itself the fixed-placement test passes with the default tolerance.
    let s = format!("{}", num(&g["s_p"]));
    let at = deform_json(&[
        &file,
        "--q",
        "21.839993",
        "--p",
        &s,
        "--force",
        "6.8e-7",
        "--model",
        "nonlinear",
    ]);
    assert!(num(&at["g2"]["offset"]).abs() < 1e-6, "{}", at["g2"]);
    assert_eq!(at["g2"]["holds"], true);
}

#[test]
fn squeeze_prescribes_the_approach_and_reports_the_force() {
    let half = format!("{}", PI * 5.0);
    // A small approach: the force is the linear stiffness times it, to first order in D/R.
    let d = 0.01; // mm
    let v = deform_json(&[
        &data("circle_mm.json"),
        "--q",
        "0",
        "--p",
        &half,
        "--model",
        "nonlinear",
        "--contact",
        "point",
        "--squeeze",
        &format!("{d}"),
    ]);
    let f = num(&v["force"]);
    let linear = d / ring_shortening_mm(1.0);
    assert!((f / linear - 1.0).abs() < 5e-3, "{f} {linear}");
    let sq = &v["squeeze"];
    assert!(close(num(&sq["approach"]), d, 0.0, 1e-12));
    assert!(close(num(&sq["force"]), f, 0.0, 1e-12));
    // Across a diameter both reactions are normal: they stick.
    for key in ["reaction_q", "reaction_p"] {
        assert_eq!(sq[key]["contact"], "stick");
        assert!(close(num(&sq[key]["normal_force"]), f, 0.0, 1e-9));
    }
    // The dead load at that force moves p by the prescribed approach.
    let dead = deform_json(&[
        &data("circle_mm.json"),
        "--q",
        "0",
        "--p",
        &half,
        "--model",
        "nonlinear",
        "--contact",
        "point",
        "--force",
        &format!("{f:e}"),
    ]);
    let disp = point(&dead["displacement"]);
    assert!(close(disp[0].hypot(disp[1]), d, 0.0, 1e-6), "{disp:?}");
}

#[test]
fn squeeze_needs_the_nonlinear_model_and_a_positive_approach() {
    let half = format!("{}", PI * 5.0);
    let shape = data("circle_mm.json");
    let base = ["deform", shape.as_str(), "--q", "0", "--p", half.as_str()];
    let mut linear = base.to_vec();
    linear.extend(["--squeeze", "0.01"]);
    grasp(&linear).fails_with(2);
    for bad in ["-0.01", "nan", "20"] {
        let mut args = base.to_vec();
        args.extend(["--model", "nonlinear", "--squeeze", bad]);
        let line = grasp(&args).fails_with(2);
        assert!(line.contains("--squeeze"), "{line}");
    }
    // An approach past the other contact is refused in the file's units (the diameter here).
    let mut args = base.to_vec();
    args.extend(["--model", "nonlinear", "--squeeze", "20"]);
    let line = grasp(&args).fails_with(2);
    assert!(line.contains("|pq| = 10.000000 mm"), "{line}");
    let mut both = base.to_vec();
    both.extend([
        "--model",
        "nonlinear",
        "--squeeze",
        "0.01",
        "--force",
        "1e-9",
    ]);
    grasp(&both).fails_with(2);
}
