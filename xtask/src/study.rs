//! The computations of the reproduction, independent of how they are reported.
//!
//! Every number that the report prints comes out of a function here, which calls the library;
//! nothing is typed in by hand.

use std::f64::consts::PI;
use std::path::Path;
use std::time::Instant;

use grasp::fem_linear::exact::ExactEngine;
use grasp::fem_linear::fem::{FemEngine, SweepSpace};
use grasp::fem_linear::{ContactModel, EngineKind, FemError, FixedFinger, LinearEngine, Material};
use grasp::fem_nonlinear::{GraspCheck, GraspParams, NewtonParams, NonlinearModel, Support};
use grasp::geom::{Circle, Contour, Vec2};
use grasp::synth::{AtlasParams, GraspAtlas};

use crate::XtaskError;

/// A fixture read through the facade's shape-file parser, in SI units.
#[derive(Debug, Clone)]
pub struct Fixture {
    /// File stem (`table1-b`).
    pub file: String,
    /// Name in the file.
    pub name: String,
    /// The curve, in metres.
    pub contour: Contour,
    /// Material, SI.
    pub material: Material,
    /// μ.
    pub friction: f64,
    /// Metres per unit of the file (1e-3 for mm).
    pub unit: f64,
    /// The unit's symbol.
    pub unit_symbol: &'static str,
}

impl Fixture {
    /// Reads `dir/stem.json`.
    ///
    /// # Errors
    /// The facade's error for an unreadable or invalid file.
    pub fn load(dir: &Path, stem: &str) -> Result<Self, XtaskError> {
        let shape = grasp::Shape::load(&dir.join(format!("{stem}.json")))?;
        Ok(Self {
            file: stem.to_string(),
            name: shape.name.clone(),
            unit: shape.units.metres(),
            unit_symbol: shape.units.symbol(),
            contour: shape.contour,
            material: shape.material,
            friction: shape.friction,
        })
    }

    /// Perimeter in the file's units.
    pub fn perimeter_out(&self) -> f64 {
        self.contour.perimeter() / self.unit
    }
}

/// Which linear engine a report row uses: the library's [`EngineKind`], and for the FEM the
/// space of its mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Engine {
    /// The engine.
    pub kind: EngineKind,
    /// The FEM's space (ignored by the exact engine).
    pub space: SweepSpace,
}

impl Engine {
    /// The exact curved-beam engine.
    pub const EXACT: Engine = Engine {
        kind: EngineKind::Exact,
        space: SweepSpace::Hermite,
    };
    /// The paper's literal discretisation: uniform C² cubic B-spline mesh, N elements, the
    /// fixed finger factorised once per q (`FemEngine::fixed_finger`).
    pub const FEM_UNIFORM: Engine = Engine {
        kind: EngineKind::Fem,
        space: SweepSpace::Spline,
    };
    /// The library's default FEM: C¹ cubics with a double knot at every node
    /// (`SweepSpace::Hermite`), fourth order in both contact models, its own error bound.
    pub const FEM_C1: Engine = Engine {
        kind: EngineKind::Fem,
        space: SweepSpace::Hermite,
    };

    /// Name in tables.
    pub fn name(self) -> &'static str {
        match (self.kind, self.space) {
            (EngineKind::Exact, _) => "exact",
            (EngineKind::Fem, SweepSpace::Spline) => "FEM, uniform C² mesh",
            (EngineKind::Fem, SweepSpace::Hermite) => "FEM, C¹ cubics (default)",
        }
    }

    /// Key in report.json.
    pub fn key(self) -> &'static str {
        match (self.kind, self.space) {
            (EngineKind::Exact, _) => "exact",
            (EngineKind::Fem, SweepSpace::Spline) => "fem_uniform",
            (EngineKind::Fem, SweepSpace::Hermite) => "fem_c1",
        }
    }
}

/// One computed atlas and the wall-clock time it took.
#[derive(Debug, Clone)]
pub struct AtlasRun {
    /// Engine.
    pub engine: Engine,
    /// Contact model.
    pub model: ContactModel,
    /// N (still-finger placements = FEM elements).
    pub n: usize,
    /// The atlas.
    pub atlas: GraspAtlas,
    /// Seconds, including building the engine.
    pub seconds: f64,
}

/// Computes the atlas of `fx` with `engine`, `model` and `n`.
///
/// # Errors
/// The synthesis layer's error.
pub fn atlas(
    fx: &Fixture,
    engine: Engine,
    model: ContactModel,
    n: usize,
) -> Result<AtlasRun, XtaskError> {
    let mut params = AtlasParams::with_fingers(n);
    let t = Instant::now();
    let atlas = match (engine.kind, engine.space) {
        (EngineKind::Exact, _) => {
            GraspAtlas::compute(&fx.contour, &fx.material, fx.friction, model, &params)?
        }
        (EngineKind::Fem, SweepSpace::Hermite) => {
            params.engine = EngineKind::Fem;
            GraspAtlas::compute(&fx.contour, &fx.material, fx.friction, model, &params)?
        }
        (EngineKind::Fem, SweepSpace::Spline) => {
            let fem = FemEngine::with_space(
                fx.contour.clone(),
                fx.material,
                model,
                n,
                SweepSpace::Spline,
            )?;
            GraspAtlas::from_engine(&SignChangesOnly(fem), fx.friction, &params)?
        }
    };
    Ok(AtlasRun {
        engine,
        model,
        n,
        atlas,
        seconds: t.elapsed().as_secs_f64(),
    })
}

/// The FEM engine as the paper uses it: the uniform mesh's fixed finger for every p, and only
/// sign changes of the (G2) residual count (an error bound of zero, so the synthesis never
/// declares a degenerate region; the paper has no such notion).
struct SignChangesOnly(FemEngine);

impl LinearEngine for SignChangesOnly {
    fn contour(&self) -> &Contour {
        self.0.contour()
    }
    fn material(&self) -> &Material {
        self.0.material()
    }
    fn contact_model(&self) -> ContactModel {
        self.0.contact_model()
    }
    fn kind(&self) -> EngineKind {
        EngineKind::Fem
    }
    fn g2_sine_error_bound(&self) -> f64 {
        0.0
    }
    fn fixed_finger(&self, s_q: f64) -> Result<Box<dyn FixedFinger + '_>, FemError> {
        self.0.fixed_finger(s_q)
    }
}

/// Seconds to build and invert the paper's dense bordered system for one q (Section V-C taken
/// literally, `grasp_fem_linear::fem::low_level::dense::DenseReference`), on the uniform
/// N-element mesh, and the name of the LU that inverted it (faer's when xtask is built with
/// `--features faer`, else the built-in blocked LU on nalgebra matrices).
///
/// # Errors
/// The linear layer's error.
pub fn dense_seconds_per_q(
    fx: &Fixture,
    model: ContactModel,
    n: usize,
) -> Result<(f64, &'static str), XtaskError> {
    let fem = FemEngine::with_space(
        fx.contour.clone(),
        fx.material,
        model,
        n,
        SweepSpace::Spline,
    )?;
    let t = Instant::now();
    let dense = grasp::fem_linear::fem::low_level::dense::DenseReference::new(&fem, 0.0)?;
    let seconds = t.elapsed().as_secs_f64();
    // One query, so the inverse is used and checked finite.
    dense.compliance(0.5 * fx.contour.perimeter())?;
    Ok((seconds, dense.lu().name()))
}

/// Periodic distance of two arc lengths on a loop of length `l`.
pub fn arc_distance(a: f64, b: f64, l: f64) -> f64 {
    let d = (a - b).rem_euclid(l);
    d.min(l - d)
}

/// How a test atlas's roots compare with a reference atlas at the same placements of q.
#[derive(Debug, Clone, Default)]
pub struct RootComparison {
    /// Roots of the test atlas.
    pub test_roots: usize,
    /// Roots of the reference.
    pub reference_roots: usize,
    /// Test roots with a reference root within the window at the same q.
    pub matched: usize,
    /// Test roots with none (spurious).
    pub spurious: usize,
    /// Reference roots that no test root matches (missed).
    pub missed: usize,
    /// Largest |Δs_p| over matched roots (metres).
    pub max_shift: f64,
    /// Median |Δs_p| over matched roots (metres).
    pub median_shift: f64,
    /// For each test segment pair: the fraction of its grasps that are matched.
    pub segment_match: Vec<f64>,
    /// Distinct reference segment pairs that the test segment pairs' matched roots fall on.
    pub reference_segments_hit: usize,
}

impl RootComparison {
    /// Segment pairs of the test atlas with fewer than half of their grasps matched.
    pub fn artefact_segments(&self) -> Vec<usize> {
        self.segment_match
            .iter()
            .enumerate()
            .filter(|(_, f)| **f < 0.5)
            .map(|(k, _)| k)
            .collect()
    }
}

/// Compares `test` with `reference`; both must use the same N. A root matches when a
/// reference root at the same q lies within `window` (metres) in s_p.
pub fn compare_roots(test: &GraspAtlas, reference: &GraspAtlas, window: f64) -> RootComparison {
    let l = reference.perimeter;
    let n = reference.params.fingers;
    let mut by_finger: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
    for (k, g) in reference.grasps.iter().enumerate() {
        if g.finger < n {
            by_finger[g.finger].push((k, g.s_p));
        }
    }
    let mut used = vec![false; reference.grasps.len()];
    let mut matched_flags = vec![false; test.grasps.len()];
    let mut shifts = Vec::new();
    let mut matched_to = vec![None; test.grasps.len()];
    for (t, g) in test.grasps.iter().enumerate() {
        let best = by_finger
            .get(g.finger)
            .into_iter()
            .flatten()
            .map(|&(k, s)| (k, arc_distance(s, g.s_p, l)))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((k, d)) = best {
            if d <= window {
                used[k] = true;
                matched_flags[t] = true;
                matched_to[t] = Some(k);
                shifts.push(d);
            }
        }
    }
    shifts.sort_by(f64::total_cmp);
    let segment_match = test
        .segments
        .iter()
        .map(|seg| {
            if seg.grasps.is_empty() {
                return 0.0;
            }
            let m = seg
                .grasps
                .iter()
                .filter(|&&i| matched_flags.get(i) == Some(&true))
                .count();
            m as f64 / seg.grasps.len() as f64
        })
        .collect();
    let mut segment_of = vec![None; reference.grasps.len()];
    for (j, seg) in reference.segments.iter().enumerate() {
        for &i in &seg.grasps {
            if let Some(slot) = segment_of.get_mut(i) {
                *slot = Some(j);
            }
        }
    }
    let mut hit: Vec<usize> = matched_to
        .iter()
        .flatten()
        .filter_map(|&k| segment_of.get(k).copied().flatten())
        .collect();
    hit.sort_unstable();
    hit.dedup();
    RootComparison {
        reference_segments_hit: hit.len(),
        test_roots: test.grasps.len(),
        reference_roots: reference.grasps.len(),
        matched: shifts.len(),
        spurious: test.grasps.len() - shifts.len(),
        missed: used.iter().filter(|u| !**u).count(),
        max_shift: shifts.last().copied().unwrap_or(0.0),
        median_shift: shifts.get(shifts.len() / 2).copied().unwrap_or(0.0),
        segment_match,
    }
}

/// Fraction of segment `k` of `a` whose chart points lie within `window` (Chebyshev, periodic)
/// of some chart point of `b`.
pub fn segment_presence(a: &GraspAtlas, k: usize, b: &GraspAtlas, window: f64) -> f64 {
    let l = a.perimeter;
    let pts = &a.segments[k].omega;
    if pts.is_empty() {
        return 0.0;
    }
    let near = pts
        .iter()
        .filter(|p| {
            b.chart().any(|(_, c)| {
                arc_distance(c.s_q, p.s_q, l).max(arc_distance(c.s_p, p.s_p, l)) <= window
            })
        })
        .count();
    near as f64 / pts.len() as f64
}

/// The placement shown in Fig. 4: among the grasps on traced segment pairs whose friction
/// margin min(margin_p, margin_q) is at least half the best one, the most compliant along pq
/// (largest u·B u), so that a small force gives a visible squeeze.
pub fn fig4_grasp(run: &AtlasRun) -> Option<(f64, f64)> {
    let a = &run.atlas;
    let on_segments: Vec<_> = a
        .segments
        .iter()
        .flat_map(|s| s.grasps.iter())
        .filter_map(|&i| a.grasps.get(i))
        .collect();
    let margin = |g: &grasp::synth::Grasp| g.margin_p.min(g.margin_q);
    let best = on_segments
        .iter()
        .map(|g| margin(g))
        .fold(f64::NEG_INFINITY, f64::max);
    on_segments
        .into_iter()
        .filter(|g| margin(g) >= 0.5 * best)
        .max_by(|x, y| x.compliance.total_cmp(&y.compliance))
        .map(|g| (g.s_q, g.s_p))
}

/// The linear squeeze of one placement at one force (exact engine).
#[derive(Debug, Clone)]
pub struct LinearSqueeze {
    /// Force (N).
    pub force: f64,
    /// q, p (m).
    pub q: Vec2,
    /// p (m).
    pub p: Vec2,
    /// δ_p (m).
    pub displacement: Vec2,
    /// Largest fibre strain.
    pub max_strain: f64,
    /// Largest rotation (rad).
    pub max_rotation: f64,
    /// sin of the angle between δ_p and pq.
    pub g2_sine: f64,
    /// Deformed curve (m), `samples` points.
    pub deformed: Vec<Vec2>,
}

/// Solves one placement linearly.
///
/// # Errors
/// The linear layer's error.
pub fn linear_squeeze(
    fx: &Fixture,
    model: ContactModel,
    s_q: f64,
    s_p: f64,
    force: f64,
    samples: usize,
) -> Result<LinearSqueeze, XtaskError> {
    let engine = ExactEngine::new(fx.contour.clone(), fx.material, model)?;
    let sol = engine.solve(s_q, s_p, force)?;
    let l = fx.contour.perimeter();
    let mut deformed = Vec::with_capacity(samples);
    for i in 0..samples {
        let s = l * i as f64 / samples as f64;
        deformed.push(fx.contour.point(s) + sol.displacement_at(s)?);
    }
    Ok(LinearSqueeze {
        force,
        q: fx.contour.point(s_q),
        p: fx.contour.point(s_p),
        displacement: sol.displacement_p(),
        max_strain: sol.max_strain(),
        max_rotation: sol.max_rotation(),
        g2_sine: sol.compliance().g2_sine(),
        deformed,
    })
}

/// Newton parameters of every nonlinear solve here: the library's defaults, except that the
/// load is applied in at least ten steps with a larger iteration budget, since the loads of
/// Fig. 6 and the elastica are far beyond the linear range.
pub fn newton() -> NewtonParams {
    NewtonParams {
        initial_load_step: 0.1,
        max_total_iterations: 2000,
        ..NewtonParams::default()
    }
}

/// A nonlinear squeeze and its grasp check.
#[derive(Debug, Clone)]
pub struct NonlinearSqueeze {
    /// Support.
    pub support: Support,
    /// Elements.
    pub elements: usize,
    /// Force (N).
    pub force: f64,
    /// The check.
    pub check: GraspCheck,
    /// Deformed curve (m).
    pub deformed: Vec<Vec2>,
    /// Seconds.
    pub seconds: f64,
}

/// Solves one placement with the nonlinear model.
///
/// # Errors
/// The nonlinear layer's error.
pub fn nonlinear_squeeze(
    fx: &Fixture,
    support: Support,
    elements: usize,
    s_q: f64,
    s_p: f64,
    force: f64,
    samples: usize,
) -> Result<NonlinearSqueeze, XtaskError> {
    let t = Instant::now();
    let model = NonlinearModel::new(fx.contour.clone(), fx.material, elements, support)?;
    let sq = model.squeeze(s_q, s_p)?;
    let params = GraspParams {
        newton: newton(),
        ..GraspParams::new(fx.friction)
    };
    let check = sq.check_grasp(force, &params)?;
    let mesh = sq.mesh();
    let (origin, l) = (mesh.origin(), mesh.perimeter());
    let deformed = (0..samples)
        .map(|i| {
            let u = mesh.elements() as f64 * i as f64 / samples as f64;
            let (d, _) = mesh.displacement(&check.solution.dofs, u);
            origin + l * (mesh.jet(u).position + d)
        })
        .collect();
    Ok(NonlinearSqueeze {
        support,
        elements,
        force,
        check,
        deformed,
        seconds: t.elapsed().as_secs_f64(),
    })
}

/// A nonlinear grasp found near a placement.
#[derive(Debug, Clone)]
pub struct NonlinearRoot {
    /// Arc length of p (m).
    pub s_p: f64,
    /// The check there.
    pub check: GraspCheck,
    /// Nonlinear solves used.
    pub solves: usize,
}

/// Largest number of secant steps of [`nonlinear_root`].
const ROOT_STEPS: usize = 12;

/// Keeps q and moves p along the curve until p̃ is on the line pq under `force` (secant on the
/// signed offset, starting from `s_p` and `s_p` + L/1000).
///
/// # Errors
/// The nonlinear layer's error, or [`XtaskError::Missing`] if the secant does not settle.
pub fn nonlinear_root(
    fx: &Fixture,
    support: Support,
    elements: usize,
    s_q: f64,
    s_p: f64,
    force: f64,
) -> Result<NonlinearRoot, XtaskError> {
    let model = NonlinearModel::new(fx.contour.clone(), fx.material, elements, support)?;
    let params = GraspParams {
        newton: newton(),
        ..GraspParams::new(fx.friction)
    };
    let eval = |s: f64| -> Result<GraspCheck, XtaskError> {
        Ok(model.squeeze(s_q, s)?.check_grasp(force, &params)?)
    };
    let l = fx.contour.perimeter();
    let (mut a, mut b) = (s_p, s_p + 1e-3 * l);
    let mut ca = eval(a)?;
    for step in 0..ROOT_STEPS {
        let cb = eval(b)?;
        let solves = step + 2;
        if cb.g2_offset.abs() <= params.g2_tolerance {
            return Ok(NonlinearRoot {
                s_p: b,
                check: cb,
                solves,
            });
        }
        let next = b - cb.g2_offset * (b - a) / (cb.g2_offset - ca.g2_offset);
        if !next.is_finite() || arc_distance(next, s_p, l) > 0.05 * l {
            break;
        }
        (a, ca, b) = (b, cb, next);
    }
    Err(XtaskError::Missing(format!(
        "no nonlinear grasp within 5% of L of s_p = {s_p} m"
    )))
}

/// Ring radius of the validation (m): a 25 mm loop like the Table I shapes.
pub const RING_RADIUS: f64 = 4e-3;

/// The ring of the validation, with the fixtures' material.
///
/// # Errors
/// Never for the constants used; typed for form.
pub fn ring(material: Material) -> Result<Fixture, XtaskError> {
    Ok(Fixture {
        file: "ring".into(),
        name: "ring".into(),
        contour: Contour::new(Circle::new(Vec2::zeros(), RING_RADIUS)?)?,
        material,
        friction: 1.0,
        unit: 1e-3,
        unit_symbol: "mm",
    })
}

/// Closed forms of the thin ring squeezed across a diameter by P (Timoshenko; Roark), per unit
/// P: (loaded diameter shortening incl. the axial term πR/4EA, other diameter lengthening,
/// inextensible).
pub fn ring_closed_form(m: &Material) -> (f64, f64) {
    let (r, ei, ea) = (RING_RADIUS, m.bending_stiffness(), m.axial_stiffness());
    (
        (PI / 4.0 - 2.0 / PI) * r.powi(3) / ei + PI / 4.0 * r / ea,
        (2.0 / PI - 0.5) * r.powi(3) / ei,
    )
}

/// Ring compliances by an engine, per unit P: (shortening of the loaded diameter, lengthening of
/// the other). q at s = 0, p at the antipode, the side points at L/4 and 3L/4.
///
/// # Errors
/// The linear layer's error.
pub fn ring_response(
    engine: &dyn LinearEngine,
    exact: Option<&ExactEngine>,
) -> Result<(f64, f64), XtaskError> {
    let l = engine.contour().perimeter();
    let c = engine.compliance(0.0, 0.5 * l)?;
    let u = c.direction();
    let shortening = (c.matrix * u).dot(&u);
    let lengthening = match exact {
        Some(e) => {
            let sol = e.solve(0.0, 0.5 * l, 1.0)?;
            let a = sol.displacement_at(0.25 * l)?;
            let b = sol.displacement_at(0.75 * l)?;
            let side = (e.contour().point(0.25 * l) - e.contour().point(0.75 * l)).normalize();
            (a - b).dot(&side)
        }
        None => f64::NAN,
    };
    Ok((shortening, lengthening))
}

/// The planar elastica of the ring under P, by shooting on a quarter (inextensible, tangent
/// horizontal at the load point and vertical at the side, internal force P/2): the shortening
/// of the loaded diameter. Written from the equations, independently of the FEM.
pub fn elastica_shortening(r: f64, ei: f64, p: f64) -> Option<f64> {
    // State (x, y, θ) along the quarter from the load point, clockwise: θ' = −1/R + M/EI with
    // M = M0 − (P/2) x. Find M0 with θ(πR/2) = −π/2.
    let quarter = 0.5 * PI * r;
    let steps = 4000;
    let shoot = |m0: f64| -> (f64, f64) {
        let h = quarter / steps as f64;
        let f = |s: [f64; 3]| -> [f64; 3] {
            [
                s[2].cos(),
                s[2].sin(),
                -1.0 / r + (m0 - 0.5 * p * s[0]) / ei,
            ]
        };
        let mut s = [0.0, 0.0, 0.0];
        for _ in 0..steps {
            let k1 = f(s);
            let k2 = f(add(s, k1, 0.5 * h));
            let k3 = f(add(s, k2, 0.5 * h));
            let k4 = f(add(s, k3, h));
            for i in 0..3 {
                s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        (s[2] + 0.5 * PI, -s[1])
    };
    // Secant on M0 from the linear value P R (1/2 − 1/π).
    let (mut a, mut b) = (
        p * r * (0.5 - 1.0 / PI),
        p * r * (0.5 - 1.0 / PI) * 1.01 + 1e-30,
    );
    let (mut fa, _) = shoot(a);
    for _ in 0..60 {
        let (fb, drop) = shoot(b);
        if fb.abs() < 1e-13 {
            return Some(2.0 * (r - drop));
        }
        let next = b - fb * (b - a) / (fb - fa);
        if !next.is_finite() {
            return None;
        }
        (a, fa, b) = (b, fb, next);
    }
    None
}

fn add(s: [f64; 3], k: [f64; 3], h: f64) -> [f64; 3] {
    [s[0] + h * k[0], s[1] + h * k[1], s[2] + h * k[2]]
}

/// Relative error of the FEM compliance (contact knots) against the exact engine at one pair.
///
/// # Errors
/// The linear layer's error.
pub fn fem_error(
    fx: &Fixture,
    model: ContactModel,
    n: usize,
    s_q: f64,
    s_p: f64,
) -> Result<(f64, f64), XtaskError> {
    let exact = ExactEngine::new(fx.contour.clone(), fx.material, model)?;
    let fem = FemEngine::with_space(
        fx.contour.clone(),
        fx.material,
        model,
        n,
        SweepSpace::Spline,
    )?;
    let e = exact.compliance(s_q, s_p)?;
    let knots = fem.compliance(s_q, s_p)?;
    let uniform = fem.fixed_finger(s_q)?.compliance(s_p)?;
    let rel = (knots.matrix - e.matrix).norm() / e.matrix.norm();
    let g2 = (uniform.g2_sine() - e.g2_sine()).abs();
    Ok((rel, g2))
}
