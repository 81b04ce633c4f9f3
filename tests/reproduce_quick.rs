//! `cargo xtask reproduce-paper --quick` produces every file, and its numbers are the ones the
//! library computes.
//!
//! The reproduction runs in-process through the xtask's library target (no nested cargo), into
//! a fresh temporary directory; a few numbers are then recomputed here directly from the layers
//! and compared with `report.json`, `report.md` and `index.html`.

use std::path::{Path, PathBuf};

use grasp::fem_linear::ContactModel;
use grasp::fem_linear::exact::ExactEngine;
use grasp::synth::{AtlasParams, GraspAtlas};
use serde_json::Value;

/// JSON carries f64 exactly (shortest round-trip form), so recomputed numbers must agree to
/// rounding of the same operations: a few ulps.
const SAME_COMPUTATION: f64 = 1e-12;

fn fresh_dir() -> PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    let dir = std::env::temp_dir().join(format!("reproduce-quick-{}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures")
}

fn number(numbers: &serde_json::Map<String, Value>, key: &str) -> f64 {
    numbers
        .get(key)
        .and_then(Value::as_f64)
        .unwrap_or_else(|| panic!("report.json lacks {key}"))
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= SAME_COMPUTATION * a.abs().max(b.abs()) + f64::MIN_POSITIVE
}

#[test]
fn quick_reproduction_writes_every_file_with_library_numbers() {
    let out = fresh_dir();
    let settings = xtask::reproduce::Settings {
        quick: true,
        out: out.clone(),
        fixtures: fixtures(),
        progress: false,
    };
    let outcome = xtask::reproduce::reproduce(&settings).expect("quick reproduction runs");

    // Every file it reports is there and non-empty, and the fixed set is among them.
    for f in &outcome.files {
        let len = std::fs::metadata(out.join(f)).map(|m| m.len()).unwrap_or(0);
        assert!(len > 0, "{f} missing or empty");
    }
    let mut required: Vec<String> = ["index.html", "report.md", "report.json"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let (n1, n2) = xtask::reproduce::Sizes::new(true).fig5;
    let mut pictures = vec![
        "fig4".to_string(),
        "table1-a".into(),
        "table1-b".into(),
        "table1-c".into(),
        "table1-a-point".into(),
        "table1-b-point".into(),
        "table1-c-point".into(),
        format!("fig5-fem-{n1}"),
        format!("fig5-fem-{n2}"),
    ];
    if !outcome.numbers.contains_key("fig6.mean_rotation.error") {
        pictures.push("fig6".into());
    }
    for p in &pictures {
        required.push(format!("{p}.svg"));
        if xtask::WRITES_PNG {
            required.push(format!("{p}.png"));
        }
    }
    for f in &required {
        assert!(outcome.files.contains(f), "{f} not produced");
    }

    // report.json is exactly the numbers of the run.
    let text = std::fs::read_to_string(out.join("report.json")).expect("report.json");
    let json: Value = serde_json::from_str(&text).expect("report.json parses");
    let numbers = json.as_object().expect("an object").clone();
    assert_eq!(numbers.len(), outcome.numbers.len());
    for (key, value) in &outcome.numbers {
        let read = numbers
            .get(key)
            .unwrap_or_else(|| panic!("report.json lacks {key}"));
        match (value.as_f64(), read.as_f64()) {
            // serde_json's default float parser may differ from the printed value by an ulp.
            (Some(a), Some(b)) => assert!(close(a, b), "{key}: {a} vs {b}"),
            _ => assert_eq!(value, read, "{key}"),
        }
    }

    // Every step's wall-clock time is in report.json (the last, writing it, cannot be), the
    // steps cover every section, and together they fit in the run's time.
    let keys: Vec<&str> = outcome.steps.iter().map(|(k, _)| *k).collect();
    for k in [
        "table1",
        "fig5",
        "fig6",
        "strength",
        "at_force",
        "validation_literal",
    ] {
        assert!(keys.contains(&k), "no step {k} in {keys:?}");
    }
    assert_eq!(keys.last(), Some(&"report"));
    // The two sections beyond the paper run side by side; every other step runs alone.
    let (mut serial, mut side_by_side) = (0.0f64, 0.0f64);
    for (k, s) in &outcome.steps[..outcome.steps.len() - 1] {
        let recorded = number(&numbers, &format!("run.steps.{k}.seconds"));
        assert!(close(recorded, *s) && *s >= 0.0, "{k}: {recorded} vs {s}");
        if ["strength", "at_force"].contains(k) {
            side_by_side = side_by_side.max(*s);
        } else {
            serial += s;
        }
    }
    let run = number(&numbers, "run.seconds");
    assert!(
        serial + side_by_side <= run,
        "steps {serial} s + {side_by_side} s > {run} s"
    );
    assert!(outcome.step_summary().contains("at_force"));

    // Perimeters, recomputed through the facade's parser.
    for stem in ["fig4", "table1-a", "table1-b", "table1-c"] {
        let shape = grasp::Shape::load(&fixtures().join(format!("{stem}.json"))).expect("fixture");
        let l = shape.len_out(shape.contour.perimeter());
        assert!(
            close(l, number(&numbers, &format!("fixture.{stem}.perimeter_mm"))),
            "{stem}"
        );
    }

    // Table I, shape a, exact engine, Clamped: the atlas recomputed directly.
    let shape = grasp::Shape::load(&fixtures().join("table1-a.json")).expect("fixture");
    let n = xtask::reproduce::Sizes::new(true).table[0];
    let params = AtlasParams::with_fingers(n);
    let atlas = GraspAtlas::compute(
        &shape.contour,
        &shape.material,
        shape.friction,
        ContactModel::Clamped,
        &params,
    )
    .expect("atlas");
    let key = "table1.table1-a.clamped.exact";
    assert_eq!(
        atlas.grasps.len() as f64,
        number(&numbers, &format!("{key}.grasps"))
    );
    assert_eq!(
        atlas.segments.len() as f64,
        number(&numbers, &format!("{key}.segments"))
    );
    let md = std::fs::read_to_string(out.join("report.md")).expect("report.md");
    let row = format!(
        "| `table1-a` | clamped | exact | {n} | {} | {} |",
        atlas.grasps.len(),
        atlas.segments.len()
    );
    assert!(md.contains(&row), "report.md lacks the row {row}");

    // Fig. 4: p's displacement under 0.3 N at the reported placement, from the exact engine.
    let fig4 = grasp::Shape::load(&fixtures().join("fig4.json")).expect("fixture");
    let mm = fig4.units.metres();
    let (s_q, s_p) = (
        number(&numbers, "fig4.s_q_mm") * mm,
        number(&numbers, "fig4.s_p_mm") * mm,
    );
    let engine = ExactEngine::new(fig4.contour.clone(), fig4.material, ContactModel::Clamped)
        .expect("engine");
    let sol = engine.solve(s_q, s_p, 0.3).expect("solve");
    let d = sol.displacement_p().norm();
    let reported = number(&numbers, "fig4.displacement_m_at_0.3N");
    assert!((d / reported - 1.0).abs() < 1e-9, "{d} vs {reported}");
    assert!(
        sol.compliance().g2_sine().abs() < 1e-6,
        "the Fig. 4 placement is a grasp"
    );

    // The HTML shows every picture.
    let html = std::fs::read_to_string(out.join("index.html")).expect("index.html");
    for p in &pictures {
        assert!(html.contains(&format!("{p}.svg")), "index.html lacks {p}");
    }
    remove(&out);
}

fn remove(dir: &Path) {
    let _ = std::fs::remove_dir_all(dir);
}
