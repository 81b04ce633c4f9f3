//! `grasp deform`: one squeeze, solved by a linear engine or the nonlinear model.

use grasp_fem_linear::exact::ExactEngine;
use grasp_fem_linear::fem::FemEngine;
use grasp_fem_linear::{ContactModel, EngineKind, G2Measure};
use grasp_fem_nonlinear::{
    GraspParams, NewtonParams, NonlinearError, NonlinearModel, PathEventKind, Solution, Support,
};
use grasp_geom::{FrictionCone, Vec2, force_closure_at};
use serde::Serialize;

use super::OUTLINE_POINTS;
use crate::error::Error;
use crate::format::Shape;
use crate::numfmt::{sig, sig_n};
use crate::plot::{self, ContactMark};

/// Elasticity model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum Model {
    /// Linear (small deformation).
    Linear,
    /// Nonlinear (large deformation).
    Nonlinear,
}

/// Elements used by the FEM and the nonlinear model when `--nodes` is not given.
pub const DEFAULT_NODES: usize = 256;
/// Most elements accepted (memory and time grow linearly; beyond this nothing is gained).
pub const MAX_NODES: usize = 100_000;
/// Default (G2) tolerance: largest sine of the angle between p̃ − p and u (linear) or distance
/// of p̃ from the line pq over |pq| (nonlinear) that still counts as on the segment.
pub const DEFAULT_G2_TOLERANCE: f64 = 1e-6;

/// Largest |s_q|, |s_p| accepted, in perimeters: an arc length of many turns keeps no digits
/// of where on the loop it lands (1e300 mm would be reduced to a meaningless remainder).
pub const MAX_TURNS: f64 = 1e3;

/// Bound on |δ_p| / |pq| up to which a linear answer is inside linear theory (with the strain
/// and rotation bounds of `grasp_fem_linear::fem`); past it `deform` warns, and says at which
/// force the answer would reach the bound.
pub const LINEAR_DISPLACEMENT_RATIO: f64 = 0.1;

/// Default cap on Newton iterations over a whole nonlinear solve.
pub const DEFAULT_MAX_ITERATIONS: usize = 400;

/// What to solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeformRequest {
    /// Arc length of q, file units (any real; wrapped into [0, L)).
    pub s_q: f64,
    /// Arc length of p, file units.
    pub s_p: f64,
    /// Squeezing force (N).
    pub force: f64,
    /// Elasticity model.
    pub model: Model,
    /// Linear engine (ignored by the nonlinear model, which is a FEM).
    pub engine: EngineKind,
    /// Contact model.
    pub contact: ContactModel,
    /// Elements (FEM and nonlinear), default [`DEFAULT_NODES`].
    pub elements: Option<usize>,
    /// (G2) tolerance.
    pub g2_tolerance: f64,
    /// Newton iterations allowed over the whole nonlinear solve.
    pub max_iterations: usize,
    /// Displacement control (nonlinear model only): the prescribed approach of p toward q
    /// along u (file units); `force` is then ignored and reported as the force it needs.
    pub squeeze: Option<f64>,
}

/// The reaction of one finger on the loop, against the friction cone of the deformed tangent
/// (displacement control).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReactionReport {
    /// Along the deformed inward normal (N; positive when pushing).
    pub normal_force: f64,
    /// Along the deformed tangent (N): what friction must carry.
    pub tangential_force: f64,
    /// `stick` when inside the friction cone of the shape's μ, else `slip`.
    pub contact: &'static str,
}

/// Displacement control: what was prescribed and what the fingers must do.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SqueezeReport {
    /// The prescribed approach (file units).
    pub approach: f64,
    /// The force it needs (N), also in `force`.
    pub force: f64,
    /// Reaction at q.
    pub reaction_q: ReactionReport,
    /// Reaction at p.
    pub reaction_p: ReactionReport,
    /// The last stable (approach, force) before the path switched branch, if it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub critical: Option<[f64; 2]>,
}

/// (G1) on the undeformed shape.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct G1Report {
    /// Whether pq lies in both friction cones.
    pub holds: bool,
    /// Angular margin (rad) at p; ≥ 0 inside the cone.
    pub margin_p: f64,
    /// Angular margin (rad) at q.
    pub margin_q: f64,
}

/// (G2): p̃ on segment pq.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct G2Report {
    /// Whether it holds to the tolerance.
    pub holds: bool,
    /// Sine of the angle from u = (q − p)/|q − p| to p̃ − p.
    pub sine: f64,
    /// Signed distance of p̃ from the line pq, over |pq|.
    pub offset: f64,
    /// (p̃ − p)·u / |pq|: 0 at p, 1 at q; (G2) needs it in [0, 1).
    pub along: f64,
    /// The tolerance used (on `sine` for the linear model, on `offset` for the nonlinear).
    pub tolerance: f64,
}

/// The reaction couples of the fingers (N·unit, counter-clockwise positive).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Couples {
    /// At q.
    pub q: Option<f64>,
    /// At p (zero or absent in the point-contact model).
    pub p: Option<f64>,
}

/// Convergence of the nonlinear solver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SolverReport {
    /// Whether the residual reached the tolerance.
    pub converged: bool,
    /// Newton iterations over all load steps.
    pub iterations: usize,
    /// Load steps.
    pub load_steps: usize,
    /// Final relative residual.
    pub residual: f64,
}

/// Friction-cone margins at the contacts of the deformed shape (nonlinear model).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DeformedCones {
    /// Margin (rad) of p̃q in the cone at p̃.
    pub margin_p: f64,
    /// Margin (rad) of qp̃ in the cone at q.
    pub margin_q: f64,
}

/// Output of `grasp deform`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DeformReport {
    /// Shape name.
    pub name: String,
    /// Units of every length here.
    pub units: &'static str,
    /// Perimeter.
    pub perimeter: f64,
    /// `linear` or `nonlinear`.
    pub model: &'static str,
    /// `exact` or `fem` (the nonlinear model is always `fem`).
    pub engine: &'static str,
    /// `clamped` or `point`.
    pub contact: &'static str,
    /// Elements of the mesh (absent for the exact engine).
    pub nodes: Option<usize>,
    /// Force (N).
    pub force: f64,
    /// Arc length of q (wrapped into [0, L)).
    pub s_q: f64,
    /// Arc length of p.
    pub s_p: f64,
    /// q.
    pub q: [f64; 2],
    /// p.
    pub p: [f64; 2],
    /// p̃, where p moves to.
    pub p_displaced: [f64; 2],
    /// p̃ − p.
    pub displacement: [f64; 2],
    /// Reaction couples.
    pub couples: Couples,
    /// (G1) and (G2) both hold (and, nonlinear, the deformed cones still close).
    pub is_grasp: bool,
    /// (G1).
    pub g1: G1Report,
    /// (G2).
    pub g2: G2Report,
    /// Largest fibre strain (dimensionless).
    pub max_strain: f64,
    /// Linear model: whether strains, rotations and |δ_p| are small enough for linear theory
    /// (|ε| ≤ 1e-2, |φ| ≤ 0.1 rad, |δ_p| ≤ 0.1 |pq|).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub within_linear_range: Option<bool>,
    /// Linear model: largest rotation of the loop's tangent (rad).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_rotation: Option<f64>,
    /// Linear model: the force (N) at which the answer reaches the first of those bounds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub linear_limit_force: Option<f64>,
    /// Nonlinear model: the friction cones of the deformed shape.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deformed_cones: Option<DeformedCones>,
    /// Nonlinear model: the solver's record.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solver: Option<SolverReport>,
    /// Nonlinear model: `converged`, or `failed` (the report then shows the last stable
    /// state, and `force` is the force it was found at).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub status: Option<&'static str>,
    /// Nonlinear failure: why the path stopped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Nonlinear failure: the force asked for (N).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub requested_force: Option<f64>,
    /// Nonlinear model: the critical points the equilibrium path passed (bifurcations where
    /// it switched to the stable swayed branch, folds where it jumped).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path_events: Option<Vec<PathEventReport>>,
    /// Nonlinear model: the deformed loop passes through a finger, so the state is not
    /// physical (the model has no contact but at p and q).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub passes_through_finger: Option<bool>,
    /// Nonlinear model: the placement nearest to p (q fixed) where the (G2) offset vanishes at
    /// this force, tracked by a secant in s_p within 5 % of the perimeter; absent when none
    /// was found there or the solve failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nearest_grasp: Option<NearestGraspReport>,
    /// Nonlinear model under `--squeeze`: the prescribed approach and the reactions.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub squeeze: Option<SqueezeReport>,
    /// The deformed curve at points evenly spaced in undeformed arc length from s = 0.
    pub curve: Vec<[f64; 2]>,
}

/// Where (G2) holds exactly at the force, nearest to the given p.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NearestGraspReport {
    /// Arc length of that p (file units).
    pub s_p: f64,
    /// Its shift from the given p (file units, signed).
    pub shift: f64,
    /// The (G2) offset there.
    pub offset: f64,
}

/// One critical point of the nonlinear equilibrium path.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PathEventReport {
    /// `bifurcation` or `fold`.
    pub kind: &'static str,
    /// Critical force (N).
    pub force: f64,
    /// |u·φ(p)|/|φ(p)| of the critical mode (0: a pure sideways sway).
    pub load_alignment: f64,
    /// Sideways position cross(u, p̃ − p) on the branch taken (file units; its sign is the
    /// side).
    pub sway: f64,
}

fn check_request(shape: &Shape, req: &DeformRequest) -> Result<(f64, f64), Error> {
    for (name, v) in [("s_q", req.s_q), ("s_p", req.s_p)] {
        if !v.is_finite() {
            return Err(Error::request(
                name,
                format!("arc length must be finite, got {v}"),
            ));
        }
    }
    if let Some(d) = req.squeeze {
        if req.model != Model::Nonlinear {
            return Err(Error::request(
                "squeeze",
                "displacement control needs the nonlinear model",
            ));
        }
        if !(d.is_finite() && d > 0.0) {
            return Err(Error::request(
                "squeeze",
                format!("must be finite and positive, got {d}"),
            ));
        }
    } else if !(req.force.is_finite() && req.force > 0.0) {
        return Err(Error::request(
            "force",
            format!("must be finite and positive, got {}", req.force),
        ));
    }
    if !(req.g2_tolerance.is_finite() && req.g2_tolerance > 0.0 && req.g2_tolerance < 1.0) {
        return Err(Error::request(
            "g2_tolerance",
            format!("must be in (0, 1), got {}", req.g2_tolerance),
        ));
    }
    if req.max_iterations == 0 {
        return Err(Error::request("max_iterations", "must be at least 1"));
    }
    if let Some(n) = req.elements
        && n > MAX_NODES
    {
        return Err(Error::request(
            "elements",
            format!("{n} is more than the {MAX_NODES} supported"),
        ));
    }
    let c = &shape.contour;
    let l_file = shape.units.from_si(c.perimeter());
    for (name, v) in [("s_q", req.s_q), ("s_p", req.s_p)] {
        if v.abs() > MAX_TURNS * l_file {
            return Err(Error::request(
                name,
                format!(
                    "{} {u} is more than {} perimeters ({} {u} each): an arc length that large \
                     keeps no digits of where it lands on the loop",
                    crate::numfmt::sig(v),
                    crate::numfmt::sig(MAX_TURNS),
                    crate::numfmt::sig(l_file),
                    u = shape.units.symbol()
                ),
            ));
        }
    }
    Ok((
        c.wrap(shape.units.to_si(req.s_q)),
        c.wrap(shape.units.to_si(req.s_p)),
    ))
}

fn g1_of(shape: &Shape, s_q: f64, s_p: f64) -> Result<G1Report, Error> {
    let fc = force_closure_at(&shape.contour, s_q, s_p, shape.friction)?;
    Ok(G1Report {
        holds: fc.holds,
        margin_p: fc.margin_p,
        margin_q: fc.margin_q,
    })
}

/// (G2) numbers from p, q and p̃ (SI): the layer's one definition for every model.
fn g2_numbers(p: Vec2, q: Vec2, p_tilde: Vec2) -> (f64, f64, f64) {
    let g = G2Measure::of(p, q, p_tilde);
    (g.sine, g.offset, g.along)
}

/// A failed `deform`: the error, and the report of the solver's last iterate when there is one
/// (nonlinear model; its `solver.converged` is false and `is_grasp` false).
#[derive(Debug)]
pub struct Failure {
    /// What went wrong.
    pub error: Error,
    /// The last iterate, reported.
    pub partial: Option<Box<DeformReport>>,
}

impl From<Error> for Failure {
    fn from(error: Error) -> Self {
        Self {
            error,
            partial: None,
        }
    }
}

/// Solves the squeeze and builds its report.
///
/// # Errors
/// [`Error::Request`] for bad arc lengths, force or mesh size; [`Error::Fem`] or
/// [`Error::Nonlinear`] for a placement or force the layer refuses, or when a solver fails
/// (the nonlinear solver cannot follow the force, a singular system), with the report of the
/// last iterate when the solver kept one.
///
/// ```
/// use std::path::Path;
/// use grasp::commands::deform::{DEFAULT_G2_TOLERANCE, DeformRequest, Model, deform};
/// use grasp::fem_linear::{ContactModel, EngineKind, FemError};
/// use grasp::{Error, Shape, ShapeFile};
/// let text = r#"{"units": "mm", "curve": {"type": "circle", "radius": 5},
///     "material": {"youngs_modulus": 1e6, "width": 0.1, "height": 0.1}, "friction": 1}"#;
/// let path = Path::new("ring.json");
/// let shape = Shape::from_file(ShapeFile::from_json(text, path)?, path)?;
/// let l = std::f64::consts::TAU * 5.0; // mm, the file's units
/// let mut req = DeformRequest {
///     s_q: 0.0,
///     s_p: 0.5 * l,
///     force: 1e-9,
///     model: Model::Linear,
///     engine: EngineKind::Exact,
///     contact: ContactModel::Point,
///     elements: None,
///     g2_tolerance: DEFAULT_G2_TOLERANCE,
///     max_iterations: 100,
///     squeeze: None,
/// };
/// // A diametral squeeze of a ring is a grasp.
/// let report = deform(&shape, &req).map_err(|f| f.error)?;
/// assert!(report.is_grasp && report.g2.holds);
/// // The engine's refusal comes back typed, as the source of the facade's error.
/// req.s_p = 0.0;
/// let failure = deform(&shape, &req).unwrap_err();
/// assert!(matches!(failure.error, Error::Fem(FemError::CoincidentContacts { .. })));
/// assert_eq!(failure.error.exit_code(), grasp::error::EXIT_BAD_INPUT);
/// # Ok::<(), Error>(())
/// ```
pub fn deform(shape: &Shape, req: &DeformRequest) -> Result<DeformReport, Failure> {
    let (s_q, s_p) = check_request(shape, req)?;
    let u = shape.units;
    let g1 = g1_of(shape, s_q, s_p)?;
    let contour = &shape.contour;
    let l = contour.perimeter();
    let base = DeformReport {
        name: shape.name.clone(),
        units: u.symbol(),
        perimeter: u.from_si(l),
        model: match req.model {
            Model::Linear => "linear",
            Model::Nonlinear => "nonlinear",
        },
        engine: match req.model {
            Model::Linear => req.engine.name(),
            Model::Nonlinear => EngineKind::Fem.name(),
        },
        contact: req.contact.name(),
        nodes: None,
        force: req.force,
        s_q: u.from_si(s_q),
        s_p: u.from_si(s_p),
        q: [0.0; 2],
        p: [0.0; 2],
        p_displaced: [0.0; 2],
        displacement: [0.0; 2],
        couples: Couples { q: None, p: None },
        is_grasp: false,
        g1,
        g2: G2Report {
            holds: false,
            sine: 0.0,
            offset: 0.0,
            along: 0.0,
            tolerance: req.g2_tolerance,
        },
        max_strain: 0.0,
        within_linear_range: None,
        linear_limit_force: None,
        max_rotation: None,
        deformed_cones: None,
        solver: None,
        status: None,
        reason: None,
        requested_force: None,
        path_events: None,
        passes_through_finger: None,
        nearest_grasp: None,
        squeeze: None,
        curve: Vec::new(),
    };
    let couple_out = |c: f64| c / u.metres();
    // The linear answer is solved for 1 N and scaled by the force: the (G2) direction does not
    // depend on the force, and a force of 1e-320 N must not underflow it to nothing.
    let f = req.force;
    let finish_linear = |mut r: DeformReport,
                         p: Vec2,
                         q: Vec2,
                         d_unit: Vec2,
                         couples: (f64, f64),
                         strain_unit: f64,
                         rotation_unit: f64,
                         limit: Option<f64>,
                         curve: Vec<Vec2>| {
        let d = d_unit * f;
        // Offset and along are linear in the force: scale them rather than recompute them
        // from a displacement that may have underflowed.
        let (sine, offset_unit, along_unit) = g2_numbers(p, q, p + d_unit);
        let (offset, along) = (offset_unit * f, along_unit * f);
        let holds = sine.abs() <= req.g2_tolerance && along_unit > 0.0 && along < 1.0;
        r.q = shape.point_out(q);
        r.p = shape.point_out(p);
        r.p_displaced = shape.point_out(p + d);
        r.displacement = u.point_from_si(d);
        r.couples = Couples {
            q: Some(couple_out(couples.0 * f)),
            p: Some(couple_out(couples.1 * f)),
        };
        r.g2 = G2Report {
            holds,
            sine,
            offset,
            along,
            tolerance: req.g2_tolerance,
        };
        r.is_grasp = r.g1.holds && holds;
        r.max_strain = strain_unit * f;
        r.max_rotation = Some(rotation_unit * f);
        // Solved for 1 N: the factor on its load is the force.
        r.within_linear_range = Some(limit.is_none_or(|limit| f <= limit));
        r.linear_limit_force = limit;
        r.curve = curve.into_iter().map(|c| shape.point_out(c)).collect();
        r
    };
    match (req.model, req.engine) {
        (Model::Linear, EngineKind::Exact) => {
            let engine = ExactEngine::new(contour.clone(), shape.material, req.contact)
                .map_err(Error::from)?;
            let sol = engine.solve(s_q, s_p, 1.0).map_err(Error::from)?;
            let curve = sol
                .deformed_curve_scaled(OUTLINE_POINTS, f)
                .map_err(Error::from)?;
            let c = sol.compliance();
            Ok(finish_linear(
                base,
                c.p,
                c.q,
                sol.displacement_p(),
                sol.couples(),
                sol.max_strain(),
                sol.max_rotation(),
                sol.linear_limit_factor(LINEAR_DISPLACEMENT_RATIO),
                curve,
            ))
        }
        (Model::Linear, EngineKind::Fem) => {
            let n = req.elements.unwrap_or(DEFAULT_NODES);
            let engine = FemEngine::new(contour.clone(), shape.material, req.contact, n)
                .map_err(Error::from)?;
            let sol = engine.solve(s_q, s_p, 1.0).map_err(Error::from)?;
            let c = sol.compliance();
            let r = DeformReport {
                nodes: Some(n),
                ..base
            };
            let curve = sol.deformed_curve_scaled(OUTLINE_POINTS, f);
            Ok(finish_linear(
                r,
                c.p,
                c.q,
                sol.displacement_p(),
                sol.couples(),
                sol.max_strain(),
                sol.max_rotation(),
                sol.linear_limit_factor(LINEAR_DISPLACEMENT_RATIO),
                curve,
            ))
        }
        (Model::Nonlinear, _) => {
            let n = req.elements.unwrap_or(DEFAULT_NODES);
            let model = NonlinearModel::new(
                contour.clone(),
                shape.material,
                n,
                Support::from(req.contact),
            )
            .map_err(Error::from)?;
            let squeeze = model.squeeze(s_q, s_p).map_err(Error::from)?;
            if let Some(d) = req.squeeze {
                // p cannot move past q: say so in the user's units, before the solver
                // refuses the approach in metres.
                let gap = (contour.point(s_p) - contour.point(s_q)).norm();
                if u.to_si(d) >= gap {
                    return Err(Error::request(
                        "squeeze",
                        format!(
                            "an approach of {d} {sym} is not shorter than the distance \
                             |pq| = {:.6} {sym} between the contacts",
                            u.from_si(gap),
                            sym = u.symbol()
                        ),
                    )
                    .into());
                }
            }
            let params = GraspParams {
                friction: shape.friction,
                g2_tolerance: req.g2_tolerance,
                newton: NewtonParams {
                    max_total_iterations: req.max_iterations,
                    max_iterations: NewtonParams::default()
                        .max_iterations
                        .min(req.max_iterations),
                    ..NewtonParams::default()
                },
            };
            // A solver failure keeps its last iterate: it is reported (not converged) with the
            // error, so a caller can see how far the solve got.
            let outcome = match req.squeeze {
                None => squeeze.check_grasp(req.force, &params).map(|c| (c, None)),
                Some(d) => squeeze
                    .check_squeeze(u.to_si(d), &params)
                    .map(|(c, ctl)| (c, Some(ctl))),
            };
            let mut controlled = None;
            let (solution, check, failure) = match outcome {
                Ok((c, ctl)) => {
                    controlled = ctl;
                    (c.solution.clone(), Some(c), None)
                }
                Err(e) => {
                    let last = match &e {
                        NonlinearError::NoConvergence { last, .. }
                        | NonlinearError::SingularTangent { last, .. }
                        | NonlinearError::LimitPoint { last, .. }
                        | NonlinearError::NoStableEquilibrium { last, .. } => {
                            Some(last.as_ref().clone())
                        }
                        _ => None,
                    };
                    match last {
                        Some(sol) => (sol, None, Some(Error::from(e))),
                        None => return Err(Error::from(e).into()),
                    }
                }
            };
            let sol: &Solution = &solution;
            let curve: Vec<[f64; 2]> = squeeze
                .deformed_curve(sol, OUTLINE_POINTS)
                .map_err(Error::from)?
                .into_iter()
                .map(|p| shape.point_out(p))
                .collect();
            let max_strain = squeeze.max_strain(sol).map_err(Error::from)?;
            let (sine, offset, along) = g2_numbers(sol.p, sol.q, sol.p_tilde);
            let (g1_margin_p, g1_margin_q) =
                check.as_ref().map_or((g1.margin_p, g1.margin_q), |c| {
                    (c.g1_margin_p, c.g1_margin_q)
                });
            let (offset, along) = check
                .as_ref()
                .map_or((offset, along), |c| (c.g2_offset, c.g2_along));
            let info = &sol.info;
            let report = DeformReport {
                nodes: Some(n),
                q: shape.point_out(sol.q),
                p: shape.point_out(sol.p),
                p_displaced: shape.point_out(sol.p_tilde),
                displacement: u.point_from_si(sol.p_tilde - sol.p),
                couples: Couples {
                    q: sol.couple_q.map(couple_out),
                    p: sol.couple_p.map(couple_out),
                },
                is_grasp: check.as_ref().is_some_and(|c| c.is_grasp),
                g1: G1Report {
                    holds: g1.holds,
                    margin_p: g1_margin_p,
                    margin_q: g1_margin_q,
                },
                g2: G2Report {
                    holds: offset.abs() <= req.g2_tolerance && (0.0..1.0).contains(&along),
                    sine,
                    offset,
                    along,
                    tolerance: req.g2_tolerance,
                },
                max_strain,
                deformed_cones: check.as_ref().map(|c| DeformedCones {
                    margin_p: c.deformed_margin_p,
                    margin_q: c.deformed_margin_q,
                }),
                solver: Some(SolverReport {
                    converged: info.converged && failure.is_none(),
                    iterations: info.iterations,
                    load_steps: info.load_steps,
                    residual: info.relative_residual,
                }),
                path_events: Some(
                    info.events
                        .iter()
                        .map(|e| PathEventReport {
                            kind: match e.kind {
                                PathEventKind::Bifurcation => "bifurcation",
                                PathEventKind::Fold => "fold",
                            },
                            force: e.force,
                            load_alignment: e.load_alignment,
                            sway: u.from_si(e.sway),
                        })
                        .collect(),
                ),
                passes_through_finger: Some(squeeze.loop_crosses_fingers(sol)),
                nearest_grasp: if failure.is_none() {
                    model
                        .nearest_grasp(s_q, s_p, sol.force, &params, 0.05 * l)
                        .ok()
                        .flatten()
                        .map(|g| NearestGraspReport {
                            s_p: u.from_si(g.s_p),
                            shift: u.from_si(g.shift),
                            offset: g.offset,
                        })
                } else {
                    None
                },
                squeeze: controlled.as_ref().map(|c| {
                    let reaction = |r: &grasp_fem_nonlinear::ContactReaction| ReactionReport {
                        normal_force: r.normal_force(),
                        tangential_force: r.tangential_force(),
                        contact: if r.sticks(shape.friction) {
                            "stick"
                        } else {
                            "slip"
                        },
                    };
                    SqueezeReport {
                        approach: u.from_si(c.approach),
                        force: c.solution.force,
                        reaction_q: reaction(&c.reactions[0]),
                        reaction_p: reaction(&c.reactions[1]),
                        critical: c.critical.map(|(a, f)| [u.from_si(a), f]),
                    }
                }),
                force: sol.force,
                curve,
                ..base
            };
            let sol_force = sol.force;
            match failure {
                None => Ok(DeformReport {
                    status: Some("converged"),
                    ..report
                }),
                Some(error) => {
                    // The document describes the last stable state, at its own force.
                    let report = DeformReport {
                        status: Some("failed"),
                        reason: Some(error.line()),
                        // Under --squeeze no force was asked for.
                        requested_force: req.squeeze.is_none().then_some(req.force),
                        force: sol_force,
                        is_grasp: false,
                        ..report
                    };
                    Err(Failure {
                        error,
                        partial: Some(Box::new(report)),
                    })
                }
            }
        }
    }
}

/// A friction cone's edges at arc length `s` (SI), as plot vectors.
pub(crate) fn cone_at(shape: &Shape, s: f64) -> Option<(plot::Point, plot::Point)> {
    let pt = shape.contour.at(s);
    let cone = FrictionCone::new(pt.position, pt.normal, shape.friction).ok()?;
    let (r, l) = cone.edges();
    Some(([r.x, r.y], [l.x, l.y]))
}

/// The picture of `grasp deform`.
pub fn deform_scene(shape: &Shape, r: &DeformReport) -> plot::DeformScene {
    let u = shape.units;
    let mark = |s: f64, position: [f64; 2], label: &str| ContactMark {
        position,
        cone_edges: cone_at(shape, u.to_si(s)).unwrap_or(([0.0, 0.0], [0.0, 0.0])),
        label: label.into(),
    };
    let verdict = match (r.is_grasp, r.within_linear_range) {
        (true, Some(false)) => "grasp, OUTSIDE LINEAR THEORY",
        (false, Some(false)) => "not a grasp, OUTSIDE LINEAR THEORY",
        (true, _) => "grasp",
        (false, _) => "not a grasp",
    };
    plot::DeformScene {
        title: format!(
            "{}: {} {}, f = {} N, {}",
            r.name,
            r.model,
            r.contact,
            super::short_number(r.force),
            verdict
        ),
        outline: super::outline(shape),
        origin: shape.point_out(shape.contour.at(0.0).position),
        deformed: Some(r.curve.clone()),
        q: mark(r.s_q, r.q, "q"),
        p: mark(r.s_p, r.p, "p"),
        p_displaced: r.p_displaced,
    }
}

/// The warning for a linear answer outside linear theory, if it is.
pub fn linear_range_warning(r: &DeformReport) -> Option<String> {
    if r.within_linear_range != Some(false) {
        return None;
    }
    let at = r.linear_limit_force.map_or_else(String::new, |f| {
        format!("; it reaches the bound at a force of {} N", sig(f))
    });
    Some(format!(
        "warning: this answer is outside linear theory (strain {}, |p~ - p| / |pq| = {}; the \
         bounds are 1e-2 strain, 0.1 rad rotation, 0.1 |pq|){at}: use --model nonlinear or a \
         smaller force",
        sig(r.max_strain),
        sig(r.displacement[0].hypot(r.displacement[1]) / (r.q[0] - r.p[0]).hypot(r.q[1] - r.p[1])),
    ))
}

/// A human-readable summary.
pub fn deform_text(r: &DeformReport) -> String {
    let un = r.units;
    let pt = |p: [f64; 2]| format!("({}, {})", sig(p[0]), sig(p[1]));
    let mut s = format!(
        "{}: {} model, {} engine, {} contact, force {} N\n  q at s = {} {un}: {}\n  \
         p at s = {} {un}: {} -> {}\n",
        r.name,
        r.model,
        r.engine,
        r.contact,
        sig(r.force),
        sig(r.s_q),
        pt(r.q),
        sig(r.s_p),
        pt(r.p),
        pt(r.p_displaced)
    );
    s.push_str(&format!(
        "  G1 {} (margins {}, {} rad)\n  G2 {} (sine {}, offset {}, along {}; tolerance {} on {})\n  grasp: {}\n  max strain {}\n",
        if r.g1.holds { "holds" } else { "fails" },
        sig_n(r.g1.margin_p, 4),
        sig_n(r.g1.margin_q, 4),
        if r.g2.holds { "holds" } else { "fails" },
        sig_n(r.g2.sine, 4),
        sig_n(r.g2.offset, 4),
        sig_n(r.g2.along, 4),
        sig_n(r.g2.tolerance, 2),
        if r.model == "nonlinear" { "offset" } else { "sine" },
        if r.is_grasp { "yes" } else { "no" },
        sig_n(r.max_strain, 4)
    ));
    if let Some(w) = linear_range_warning(r) {
        s.push_str(&format!("  {w}\n"));
    }
    if let Some(c) = &r.squeeze {
        let react = |x: &ReactionReport| {
            format!(
                "normal {} N, tangential {} N ({})",
                sig(x.normal_force),
                sig_n(x.tangential_force, 4),
                x.contact
            )
        };
        s.push_str(&format!(
            "  displacement control: approach {} {un} needs force {} N\n  reaction at q: {}\n  \
             reaction at p: {}\n",
            sig(c.approach),
            sig(c.force),
            react(&c.reaction_q),
            react(&c.reaction_p)
        ));
        if let Some([a, f]) = c.critical {
            s.push_str(&format!(
                "  path: lost stability after approach {} {un} (force {} N), continued along the \
                 critical mode\n",
                sig(a),
                sig(f)
            ));
        }
    }
    for e in r.path_events.iter().flatten() {
        s.push_str(&format!(
            "  path: {} at {} N (sway {} {un} on the branch taken)\n",
            e.kind,
            sig(e.force),
            sig_n(e.sway, 5)
        ));
    }
    if let Some(g) = &r.nearest_grasp {
        s.push_str(&format!(
            "  nearest grasp at this force: p at s = {} {un} (shift {} {un}, offset {})\n",
            sig(g.s_p),
            sig_n(g.shift, 4),
            sig_n(g.offset, 2)
        ));
    }
    if r.passes_through_finger == Some(true) {
        s.push_str("  warning: the deformed loop passes through a finger: not a physical state\n");
    }
    if let (Some("failed"), Some(why), Some(asked)) = (r.status, &r.reason, r.requested_force) {
        s.push_str(&format!(
            "  FAILED at {} N: {why}; shown is the last stable state, at {} N\n",
            sig(asked),
            sig(r.force)
        ));
    }
    if let Some(sv) = &r.solver {
        s.push_str(&format!(
            "  solver: {} after {} iterations, residual {}\n",
            if sv.converged {
                "converged"
            } else {
                "not converged"
            },
            sv.iterations,
            sig_n(sv.residual, 3)
        ));
    }
    s
}
