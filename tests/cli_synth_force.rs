//! `grasp synth --model nonlinear --force F`, by running the binary: the JSON of the atlas at a
//! force, its vanishing-force limit, several forces, and bad input.

mod cli_common;

use cli_common::{data, grasp, num, scratch};

fn synth_json(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["synth"];
    all.extend_from_slice(args);
    all.push("--json");
    grasp(&all).ok().json()
}

#[test]
fn at_a_small_force_the_nonlinear_atlas_has_the_linear_roots() {
    let bean = data("bean_mm.json");
    let lin = synth_json(&[&bean, "--fingers", "16"]);
    // EI / L² is about 9e-9 N for the bean: 1e-11 N is deep in the linear range.
    let nl = synth_json(&[
        &bean,
        "--fingers",
        "16",
        "--model",
        "nonlinear",
        "--force",
        "1e-11",
        "--elements",
        "160",
    ]);
    assert_eq!(nl["model"], "nonlinear");
    assert_eq!(lin["model"], "linear");
    // The nonlinear model is a finite-element model.
    assert_eq!(nl["engine"], "fem");
    assert_eq!(num(&nl["force"]), 1e-11);
    assert_eq!(nl["elements"], 160);
    let l = num(&lin["perimeter"]);
    let (a, b) = (
        nl["grasps"].as_array().unwrap(),
        lin["grasps"].as_array().unwrap(),
    );
    assert!(b.len() >= 10);
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x["finger"], y["finger"]);
        let d = (num(&x["s_p"]) - num(&y["s_p"])).rem_euclid(l);
        assert!(d.min(l - d) <= 1e-5 * l, "{x} vs {y}");
    }
}

#[test]
fn several_forces_give_one_atlas_each_and_one_picture() {
    let svg = scratch("force_series").join("series.svg");
    let run = grasp(&[
        "synth",
        &data("bean_mm.json"),
        "--fingers",
        "8",
        "--elements",
        "64",
        "--model",
        "nonlinear",
        "--force",
        "1e-10,2e-10",
        "--json",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let v = run.ok().json();
    assert_eq!(v["model"], "nonlinear");
    assert_eq!(v["forces"].as_array().unwrap().len(), 2);
    let atlases = v["atlases"].as_array().unwrap();
    assert_eq!(atlases.len(), 2);
    assert_eq!(num(&atlases[1]["force"]), 2e-10);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("<svg"));
}

#[test]
fn bad_forces_and_models_are_bad_input() {
    let bean = data("bean_mm.json");
    let base = ["synth", bean.as_str(), "--fingers", "8"];
    for (extra, needle) in [
        (vec!["--model", "nonlinear"], "--force"),
        (vec!["--force", "1e-10"], "--model nonlinear"),
        (vec!["--model", "nonlinear", "--force", "nan"], "--force"),
        (vec!["--model", "nonlinear", "--force", "-1"], "--force"),
        (vec!["--model", "nonlinear", "--force", "0"], "--force"),
        (vec!["--model", "nonlinear", "--force", "1e300"], "--force"),
        (
            vec![
                "--model",
                "nonlinear",
                "--force",
                "1e-10",
                "--elements",
                "3",
            ],
            "--elements",
        ),
    ] {
        let mut args: Vec<&str> = base.to_vec();
        args.extend(extra.iter().copied());
        let line = grasp(&args).fails_with(2);
        assert!(line.contains(needle), "{args:?}: {line}");
    }
}
