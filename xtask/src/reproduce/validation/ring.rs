//! The ring checks: closed forms of a circular ring and the elastica against both engines.

use grasp::fem_linear::ContactModel;
use grasp::fem_linear::exact::ExactEngine;
use grasp::fem_linear::fem::FemEngine;
use grasp::fem_nonlinear::{NewtonParams, NonlinearModel, Squeeze, Support, g2_offset};
use serde_json::json;

use crate::XtaskError;
use crate::report::{Section, num};
use crate::reproduce::run::Run;
use crate::study::{self, Fixture};

/// The loads of the elastica table, as P R²/EI.
const ELASTICA_LOADS: [f64; 4] = [0.5, 1.0, 2.0, 5.0];

pub(crate) fn ring_checks(
    run: &mut Run<'_>,
    sec: &mut Section,
    fig4: &Fixture,
) -> Result<(), XtaskError> {
    let ring = study::ring(fig4.material)?;
    closed_form_check(run, sec, &ring)?;
    elastica_check(run, sec, &ring)
}

/// The ring against the closed form: the exact engine and the FEM in both contact models.
fn closed_form_check(
    run: &mut Run<'_>,
    sec: &mut Section,
    ring: &Fixture,
) -> Result<(), XtaskError> {
    let rows = closed_form_rows(run, ring)?;
    sec.text(format!(
        "**Ring against the closed form** (R = {} mm, the fixtures' material). Loaded diameter: \
         (π/4 − 2/π) P R³/EI + (π/4) P R/EA; other diameter (inextensible): (2/π − 1/2) P R³/EI, \
         whose neglected axial part is of relative size h²/R² ≈ {}. By symmetry the contact \
         tangents do not turn, so both contact models must agree.",
        num(study::RING_RADIUS * 1e3, 2),
        num((ring.material.height / study::RING_RADIUS).powi(2), 2)
    ));
    sec.table(
        &[
            "model",
            "engine",
            "rel. error, loaded diameter",
            "rel. error, other diameter",
        ],
        rows,
    );
    Ok(())
}

/// Computes the closed-form errors of each engine, puts them and returns the table rows.
fn closed_form_rows(run: &mut Run<'_>, ring: &Fixture) -> Result<Vec<Vec<String>>, XtaskError> {
    let (short_cf, long_cf) = study::ring_closed_form(&ring.material);
    let mut rows = Vec::new();
    for model in [ContactModel::Clamped, ContactModel::Point] {
        let exact = ExactEngine::new(ring.contour.clone(), ring.material, model)?;
        let (s, lng) = study::ring_response(&exact, Some(&exact))?;
        run.put(
            &format!("ring.{}.exact.shortening_rel_err", model.name()),
            json!(s / short_cf - 1.0),
        );
        run.put(
            &format!("ring.{}.exact.lengthening_rel_err", model.name()),
            json!(lng / long_cf - 1.0),
        );
        rows.push(vec![
            model.name().into(),
            "exact".into(),
            num(s / short_cf - 1.0, 2),
            num(lng / long_cf - 1.0, 2),
        ]);
        for &n in &run.sizes.ring.clone() {
            let fem = FemEngine::new(ring.contour.clone(), ring.material, model, n)?;
            let (s, _) = study::ring_response(&fem, None)?;
            run.put(
                &format!("ring.{}.fem{n}.shortening_rel_err", model.name()),
                json!(s / short_cf - 1.0),
            );
            rows.push(vec![
                model.name().into(),
                format!("FEM, N = {n}"),
                num(s / short_cf - 1.0, 2),
                "—".into(),
            ]);
        }
    }
    Ok(rows)
}

/// The nonlinear model against the elastica on its symmetric branch, then what a default
/// solve does past the sway bifurcation.
fn elastica_check(run: &mut Run<'_>, sec: &mut Section, ring: &Fixture) -> Result<(), XtaskError> {
    let elements = run.sizes.nonlinear.min(200);
    let squeezes = ring_squeezes(ring, elements)?;
    let (rows, failures) = elastica_rows(run, ring, &squeezes);
    sec.text(format!(
        "**Large deflection against the elastica.** Shooting on a quarter ring (inextensible, \
         tangent horizontal at the load, vertical at the side, internal force P/2; RK4, secant \
         on the moment at the load), written in `xtask/src/study.rs` independently of the FEM, \
         against the nonlinear model ({elements} elements; the `clamped` support holds both \
         tangents, as the symmetric elastica has them; `point` leaves p's free). Differences of \
         order h²/R² come from the model's extensibility."
    ));
    sec.table(
        &[
            "P R²/EI",
            "elastica / R",
            "linear theory / R",
            "clamped FEM / R",
            "rel. diff.",
            "point FEM / R",
            "rel. diff.",
        ],
        rows,
    );
    if !failures.is_empty() {
        sec.text(format!(
            "Nonlinear solves on the symmetric branch that stopped (reported by the library, not \
             hidden): {}.",
            failures.join("; ")
        ));
    }
    let events = sway_events(run, ring, &squeezes);
    sec.text(format!(
        "The table follows the symmetric branch, which the elastica describes; under a dead load \
         it loses stability by a sideways sway of p. Solved by default (stability checked, \
         branches switched) at P R²/EI = 5 the library follows the stable path: {}.",
        events.join("; ")
    ));
    Ok(())
}

/// The ring squeezed across a diameter in the nonlinear model, with each support.
fn ring_squeezes(ring: &Fixture, elements: usize) -> Result<Vec<(Support, Squeeze)>, XtaskError> {
    let half = 0.5 * ring.contour.perimeter();
    let mut squeezes = Vec::new();
    for support in [Support::Clamped, Support::Point] {
        let model = NonlinearModel::new(ring.contour.clone(), ring.material, elements, support)?;
        squeezes.push((support, model.squeeze(0.0, half)?));
    }
    Ok(squeezes)
}

/// Solves each squeeze on the symmetric branch at each load; puts the numbers and returns the
/// table rows and the failed solves.
fn elastica_rows(
    run: &mut Run<'_>,
    ring: &Fixture,
    squeezes: &[(Support, Squeeze)],
) -> (Vec<Vec<String>>, Vec<String>) {
    let ei = ring.material.bending_stiffness();
    let r = study::RING_RADIUS;
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    let symmetric = NewtonParams {
        check_stability: false,
        switch_branches: false,
        ..study::newton()
    };
    for load in ELASTICA_LOADS {
        let p = load * ei / (r * r);
        let el = study::elastica_shortening(r, ei, p);
        let lin = load * (std::f64::consts::PI / 4.0 - 2.0 / std::f64::consts::PI) * r;
        run.put(
            &format!("elastica.load{load}.shortening_over_r"),
            json!(el.map(|e| e / r)),
        );
        let mut row = vec![
            num(load, 2),
            el.map_or("no convergence".into(), |e| num(e / r, 5)),
            num(lin / r, 4),
        ];
        for (support, sq) in squeezes {
            // The elastica is the symmetric branch; past the sway bifurcation that branch is
            // unstable, and a default solve leaves it (reported below), so follow it here.
            match sq.solve(p, &symmetric) {
                Ok(sol) => {
                    let short = (sol.p_tilde - sol.p).norm();
                    let rel = el.map_or(f64::NAN, |e| short / e - 1.0);
                    run.put(
                        &format!("elastica.load{load}.{}.rel_err", support.name()),
                        json!(rel),
                    );
                    row.push(num(short / r, 5));
                    row.push(num(rel, 2));
                }
                Err(e) => {
                    run.put(
                        &format!("elastica.load{load}.{}.error", support.name()),
                        json!(e.to_string()),
                    );
                    failures.push(format!(
                        "`{}` at P R²/EI = {}: {e}",
                        support.name(),
                        num(load, 2)
                    ));
                    row.push("failed".into());
                    row.push("—".into());
                }
            }
        }
        rows.push(row);
    }
    (rows, failures)
}

/// What a default solve does past the sway bifurcation (it follows the stable path): puts the
/// numbers and returns one phrase per event and per support.
fn sway_events(run: &mut Run<'_>, ring: &Fixture, squeezes: &[(Support, Squeeze)]) -> Vec<String> {
    let ei = ring.material.bending_stiffness();
    let r = study::RING_RADIUS;
    let mut events = Vec::new();
    let p5 = 5.0 * ei / (r * r);
    for (support, sq) in squeezes {
        match sq.solve(p5, &study::newton()) {
            Ok(sol) => {
                let key = format!("elastica.load5.{}", support.name());
                for e in &sol.info.events {
                    run.put(&format!("{key}.event.load"), json!(e.force * r * r / ei));
                    events.push(format!(
                        "`{}`: {:?} at P R²/EI = {}",
                        support.name(),
                        e.kind,
                        num(e.force * r * r / ei, 4)
                    ));
                }
                // Sideways position of p̃ at P R²/EI = 5, off the line of the load.
                let pq = (sol.q - sol.p).norm();
                let sway = g2_offset(sol.p, sol.q, sol.p_tilde) * pq;
                run.put(&format!("{key}.sway_over_r"), json!(sway / r));
                events.push(format!(
                    "`{}` at P R²/EI = 5: p̃ {} R off the line of the load",
                    support.name(),
                    num(sway.abs() / r, 3)
                ));
            }
            Err(e) => events.push(format!("`{}`: {e}", support.name())),
        }
    }
    events
}
