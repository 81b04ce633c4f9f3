//! Every shape file the repository ships (fixtures and test shapes) is valid against the
//! published schema, and the schema is not vacuous: files the reader refuses for their form
//! are refused by the schema too.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn validator() -> jsonschema::Validator {
    let text = std::fs::read_to_string(root().join("docs/shape.schema.json")).unwrap();
    let schema: serde_json::Value = serde_json::from_str(&text).unwrap();
    jsonschema::validator_for(&schema).expect("the schema is itself a valid JSON Schema")
}

fn shape_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_shipped_shape_file_satisfies_the_schema() {
    let v = validator();
    let mut checked = 0;
    for dir in ["fixtures", "tests/data"] {
        for path in shape_files(&root().join(dir)) {
            let doc: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
            let errors: Vec<String> = v.iter_errors(&doc).map(|e| e.to_string()).collect();
            assert!(errors.is_empty(), "{}: {errors:?}", path.display());
            // What the schema accepts, the reader accepts.
            grasp::format::Shape::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            checked += 1;
        }
    }
    assert!(checked >= 8, "only {checked} shape files found");
}

#[test]
fn the_schema_refuses_what_the_reader_refuses() {
    let v = validator();
    let good: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("tests/data/circle_mm.json")).unwrap(),
    )
    .unwrap();
    assert!(v.is_valid(&good));
    let mut cases = Vec::new();
    for (field, value) in [
        ("units", serde_json::json!("furlong")),
        ("friction", serde_json::json!(-1.0)),
        ("curve", serde_json::json!({"type": "spiral"})),
    ] {
        let mut bad = good.clone();
        bad[field] = value;
        cases.push(bad);
    }
    let mut extra = good.clone();
    extra["colour"] = serde_json::json!("red");
    cases.push(extra);
    let mut missing = good.clone();
    missing.as_object_mut().unwrap().remove("material");
    cases.push(missing);
    for bad in &cases {
        assert!(!v.is_valid(bad), "schema accepts {bad}");
        assert!(!reader_accepts(bad), "reader accepts {bad}");
    }
}

fn reader_accepts(doc: &serde_json::Value) -> bool {
    use grasp::format::{Shape, ShapeFile};
    let path = Path::new("case.json");
    let text = serde_json::to_string(doc).unwrap();
    ShapeFile::from_json(&text, path)
        .and_then(|f| Shape::from_file(f, path))
        .is_ok()
}
