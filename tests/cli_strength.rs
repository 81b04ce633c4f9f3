//! `grasp strength` and `grasp rank` by running the binary: the ring's strength against its
//! sway bifurcation, the rank terms against symmetry (the ring's and the ellipse's) and the
//! ring's closed form, bad input.

mod cli_common;

use cli_common::{close, data, grasp, num};

const R: f64 = 5e-3; // tests/data/circle_mm.json
const EI: f64 = 1e6 * 1e-4 * 1e-12 / 12.0;

#[test]
fn strength_of_a_diametral_ring_grasp_is_its_sway_bifurcation() {
    let p = format!("{}", std::f64::consts::PI * 5.0);
    let run = grasp(&[
        "strength",
        &data("circle_mm.json"),
        "--q",
        "0",
        "--p",
        &p,
        "--contact",
        "point",
        "--json",
    ]);
    let v = run.ok().json();
    assert_eq!(v["limited_by"], "bifurcation", "{v}");
    let load = num(&v["strength"]) * R * R / EI;
    // P R² / EI = 1.946 (two independent discrete rods); bisection to 1e-3, 64 elements.
    assert!(close(load, 1.946, 0.0, 2e-3), "{load}");
    assert!(num(&v["fails_at"]) > num(&v["strength"]));
    assert!(num(&v["shift_at_limit"]).abs() < 1e-9 * 10.0 * std::f64::consts::PI);
    // Text mode says the same.
    let text = grasp(&[
        "strength",
        &data("circle_mm.json"),
        "--q",
        "0",
        "--p",
        &p,
        "--contact",
        "point",
    ]);
    assert!(
        text.ok().stdout.contains("lost by bifurcation"),
        "{}",
        text.stdout
    );
}

#[test]
fn rank_of_a_ring_scores_every_antipodal_grasp_alike_with_the_closed_form_stiffness() {
    let run = grasp(&[
        "rank",
        &data("circle_mm.json"),
        "--contact",
        "point",
        "--fingers",
        "8",
        "--json",
    ]);
    let v = run.ok().json();
    let grasps = v["grasps"].as_array().unwrap();
    assert_eq!(grasps.len(), 8, "{v}");
    // Every antipodal grasp of a ring is the same grasp turned: same terms, same score.
    let first = &grasps[0];
    for g in grasps {
        for key in [
            "score",
            "strength",
            "stiffness",
            "resistance",
            "placement_tolerance",
        ] {
            assert!(
                close(num(&g[key]), num(&first[key]), 0.0, 1e-6),
                "{key}: {} vs {}",
                g[key],
                first[key]
            );
        }
        // Squeeze stiffness: the thin ring's diameter shortens by (π/4 − 2/π) P R³ / EI
        // (inextensible; stretching adds 2e-4 here).
        let k = EI / ((std::f64::consts::FRAC_PI_4 - 2.0 / std::f64::consts::PI) * R.powi(3));
        assert!(
            close(num(&g["stiffness"]), k, 0.0, 1e-3),
            "{} vs {k}",
            g["stiffness"]
        );
        assert_eq!(g["limited_by"], "bifurcation");
    }
    // Ranks are 1..n.
    for (i, g) in grasps.iter().enumerate() {
        assert_eq!(g["rank"].as_u64(), Some(i as u64 + 1));
    }
}

#[test]
fn rank_of_an_ellipse_gives_mirror_grasps_the_same_strength_and_verdict() {
    // The ellipse x²/a² + y²/b² = 1 is symmetric about both axes, arc length from (a, 0): the
    // maps s -> -s, s -> L/2 - s and s -> s + L/2 take the still-finger grid (40 placements)
    // and the nonlinear mesh (48 elements) onto themselves, so a grasp and its mirror images
    // are the same discrete problem mirrored: same strength (to rounding), same end.
    let run = grasp(&["rank", &data("ellipse_mm.json"), "--json"]);
    let v = run.ok().json();
    let l = num(&v["perimeter"]);
    let grasps = v["grasps"].as_array().unwrap();
    assert_eq!(grasps.len(), 40, "{v}");
    let wrap = |s: f64| s.rem_euclid(l);
    let cyclic = |a: f64, b: f64| {
        let d = wrap(a - b);
        d.min(l - d)
    };
    let mut compared = 0;
    for g in grasps {
        let (q, p) = (num(&g["s_q"]), num(&g["s_p"]));
        for (mq, mp) in [
            (-q, -p),
            (0.5 * l - q, 0.5 * l - p),
            (q + 0.5 * l, p + 0.5 * l),
        ] {
            let Some(m) = grasps.iter().find(|h| {
                cyclic(num(&h["s_q"]), mq) < 1e-9 * l && cyclic(num(&h["s_p"]), mp) < 1e-6 * l
            }) else {
                panic!("no mirror image of the grasp at q = {q}, p = {p} mm");
            };
            assert_eq!(m["limited_by"], g["limited_by"], "q = {q}, p = {p}");
            assert!(
                close(num(&m["strength"]), num(&g["strength"]), 0.0, 1e-6),
                "q = {q}, p = {p}: F* {} vs {}",
                g["strength"],
                m["strength"]
            );
            compared += 1;
        }
    }
    assert_eq!(compared, 120);
}

#[test]
fn bad_strength_and_rank_arguments_exit_2() {
    let shape = data("circle_mm.json");
    for args in [
        vec!["strength", &shape, "--q", "nan", "--p", "3"],
        vec!["strength", &shape, "--q", "0", "--p", "inf"],
        vec![
            "strength",
            &shape,
            "--q",
            "0",
            "--p",
            "15",
            "--elements",
            "3",
        ],
        vec![
            "strength",
            &shape,
            "--q",
            "0",
            "--p",
            "15",
            "--max-load",
            "0",
        ],
        vec!["strength", &shape, "--q", "0", "--p", "0.01"],
        vec!["rank", &shape, "--top", "0"],
        vec!["rank", &shape, "--force", "-1"],
        vec!["rank", &shape, "--fingers", "2"],
        vec!["rank", &shape, "--elements", "100000"],
    ] {
        let line = grasp(&args).fails_with(2);
        assert!(line.contains("argument"), "{args:?}: {line}");
    }
}
