//! The atlas at a force: every grasp of a shape under the nonlinear (large-deformation) model
//! at one squeezing force F.
//!
//! For each still finger q on the grid s_q = i L / N the (G2) offset cross(u, p̃ − p) / |pq| of
//! the equilibrium at F is sampled on a grid of p over the (G1) arcs of the rest shape, every
//! sign change is refined by Brent's method in continuous arc length (each evaluation a
//! nonlinear solve), and a root is a grasp when the equilibrium that the load path from rest
//! reaches there is stable, p̃ lies on the segment pq before q, the segment lies in both friction
//! cones of the *deformed* contacts (they turn with the tangents), and the loop does not pass
//! through a finger. The samples and crossings are traced into segment pairs and the chart with
//! the tracer of the linear atlas. See `docs/mechanics.md`, section "Grasps at a force".
//!
//! Speed: a sample is solved by Newton from the neighbouring sample's converged state at the
//! same force ([`Squeeze::solve_near`]), not along the whole load path; the full path
//! ([`Squeeze::solve`]) is the fall-back when that fails or lands on an unstable state, and it
//! decides every accepted root. A warm sample that the two samples before it do not explain (the
//! chain may have moved onto another equilibrium branch) is solved again along its load path.

use std::cell::RefCell;

use grasp_fem_linear::{ContactModel, Material};
use grasp_fem_nonlinear::{
    GraspParams, NewtonParams, NonlinearError, NonlinearModel, Solution, Squeeze, g2_offset,
};
use grasp_geom::{Contour, Vec2};
use rayon::prelude::*;

use crate::root::{RootFailure, brent};
use crate::sweep::{GridFrames, HIDDEN_ROOT_SAFETY, cell_curvature, hidden_brackets, order_by_s_p};
use crate::trace::{
    Crossing, FingerSamples, SampleRun, merge_regions, non_negative, strip_links, trace_with_strips,
};
use crate::{AtlasParams, EngineKind, Grasp, GraspAtlas, MIN_FINGERS, RegionRow, SynthError};

/// Parameters of [`ForceAtlas::compute`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceParams {
    /// The squeezing force F (N): finite and positive.
    pub force: f64,
    /// N: the still finger is placed at s_q = i L / N, i = 0..N−1. Default 200. At least 8.
    pub fingers: usize,
    /// Elements of the nonlinear FEM mesh. Default 200. At least 8.
    pub elements: usize,
    /// Samples of p around the loop (s_p = k L / M); `None` uses M = min(N,
    /// [`DEFAULT_P_SAMPLES`]). Sign changes between
    /// samples are refined in continuous arc length, so M sets which close pairs of roots are
    /// resolved, not the accuracy of a root. At least 8.
    pub p_samples: Option<usize>,
    /// Roots are refined in arc length to this fraction of L. Default 1e-9.
    pub root_tolerance: f64,
    /// Iteration cap of the refinement of one root (Brent's method). Default 100.
    pub max_root_iterations: usize,
    /// Warm-start each sample from its neighbour's converged state (the full load path is the
    /// fall-back). Default true; false solves every sample along its whole path (slow; for
    /// checking).
    pub warm_start: bool,
    /// Solve every second p sample of a run first, and the samples between two of them only
    /// where a root, a degenerate region, a gap or a change of branch may lie between them
    /// (the same bound on the offset's curvature as the search for hidden pairs of roots,
    /// taken over the two cells; `docs/mechanics.md`, "Grasps at a force"). Used only on p
    /// grids of at least 96 samples (coarser grids' chains would step too far). Default true;
    /// false solves every sample (for checking).
    pub coarse_scan: bool,
    /// The Newton solver of the full load path. Default [`NewtonParams::default`] with
    /// `fail_stalled_steps` (a placement with no equilibrium reachable to the tolerance, such as
    /// p so close to q that the loop cannot carry F, is given up in tens of iterations instead
    /// of hundreds; it is a gap in the samples either way) and `strict_iteration_budget` (such
    /// a placement's path also gives up after its 400 iterations when it passes critical
    /// points, where it could spend thousands; the load paths that reach an equilibrium take
    /// at most a few tens).
    pub newton: NewtonParams,
}

impl Default for ForceParams {
    fn default() -> Self {
        Self {
            force: 0.1,
            fingers: 200,
            elements: 200,
            p_samples: None,
            root_tolerance: 1e-9,
            max_root_iterations: 100,
            warm_start: true,
            coarse_scan: true,
            newton: NewtonParams {
                fail_stalled_steps: true,
                strict_iteration_budget: true,
                ..NewtonParams::default()
            },
        }
    }
}

impl ForceParams {
    /// Default parameters at `force` (N) with `fingers` still-finger placements.
    pub fn new(force: f64, fingers: usize) -> Self {
        Self {
            force,
            fingers,
            ..Self::default()
        }
    }

    /// M, the number of p samples around the loop.
    pub fn p_grid(&self) -> usize {
        self.p_samples
            .unwrap_or(self.fingers.min(DEFAULT_P_SAMPLES))
    }

    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`SynthError::InvalidParameter`] naming the first bad field;
    /// [`SynthError::Nonlinear`] for bad Newton parameters.
    ///
    /// ```
    /// let mut p = grasp_synth::ForceParams::new(0.1, 64);
    /// assert!(p.validate().is_ok());
    /// p.force = f64::NAN;
    /// assert!(p.validate().is_err());
    /// ```
    pub fn validate(&self) -> Result<(), SynthError> {
        let bad = |name, value, reason| {
            Err(SynthError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        if !(self.force.is_finite() && self.force > 0.0) {
            return bad("force", self.force, "finite and positive (N)");
        }
        if self.fingers < MIN_FINGERS {
            return bad("fingers", self.fingers as f64, "at least 8 placements");
        }
        if self.elements < MIN_FINGERS {
            return bad("elements", self.elements as f64, "at least 8 elements");
        }
        if self.p_grid() < MIN_FINGERS {
            return bad("p_samples", self.p_grid() as f64, "at least 8 samples");
        }
        if !(self.root_tolerance.is_finite() && self.root_tolerance > 0.0) {
            return bad("root_tolerance", self.root_tolerance, "finite and positive");
        }
        if self.root_tolerance > 1.0 / self.p_grid() as f64 {
            return bad(
                "root_tolerance",
                self.root_tolerance,
                "not coarser than the p grid 1/M",
            );
        }
        if self.max_root_iterations == 0 {
            return bad("max_root_iterations", 0.0, "at least 1");
        }
        self.newton.validate()?;
        Ok(())
    }
}

/// What the nonlinear model says about one grasp of a [`ForceAtlas`] (parallel to its
/// `atlas.grasps`). Angles in radians; a margin is ≥ 0 inside the cone.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ForceGrasp {
    /// (G1) margin at p on the rest shape.
    pub rest_margin_p: f64,
    /// (G1) margin at q on the rest shape.
    pub rest_margin_q: f64,
    /// Margin of the segment p̃q in the friction cone of the deformed contact p̃.
    pub deformed_margin_p: f64,
    /// Margin of the segment qp̃ in the friction cone of the deformed contact q.
    pub deformed_margin_q: f64,
    /// (p̃ − p) · u / |pq|: how far along the segment p̃ sits (in (0, 1)).
    pub along: f64,
    /// The (G2) offset of the load path's equilibrium at the root (≈ 0).
    pub offset: f64,
    /// Critical points (bifurcations, folds) the load path from rest passed.
    pub path_events: usize,
    /// Largest fibre strain of the equilibrium.
    pub max_strain: f64,
}

/// Counters of an atlas at a force.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ForceInfo {
    /// Offset samples (grid points of p on (G1) arcs).
    pub samples: usize,
    /// Samples and refinement points solved from a neighbour's state.
    pub warm_solves: usize,
    /// Solves along the whole load path (first sample of a run, fall-backs, roots).
    pub path_solves: usize,
    /// Samples without a stable equilibrium reachable from rest (a gap in the samples).
    pub failed_samples: usize,
    /// Sign changes refined.
    pub sign_changes: usize,
    /// Solves spent refining roots and searching cells for hidden pairs of roots.
    pub refine_solves: usize,
    /// Of those, solves spent searching cells for hidden pairs of roots.
    pub hidden_solves: usize,
    /// Roots outside the rest (G1) arcs.
    pub rejected_friction: usize,
    /// Roots where a deformed friction cone does not hold the segment.
    pub rejected_deformed_cone: usize,
    /// Roots where p̃ is not between p and q.
    pub rejected_past_q: usize,
    /// Roots whose deformed loop passes through a finger.
    pub rejected_crossing: usize,
    /// Roots where the load path from rest has no stable equilibrium, or reaches one whose
    /// offset is not zero (another branch than the warm-started samples followed).
    pub rejected_path: usize,
    /// Warm-started samples whose offset or position along u the neighbouring samples do not
    /// explain (the chain of warm starts may have moved onto another equilibrium), solved
    /// again along their own load path from rest.
    pub branch_checks: usize,
    /// Of those, samples where the load path reached another equilibrium than the warm start
    /// (the chain had changed branch; the load path's is kept).
    pub branch_changes: usize,
    /// Grid samples that the coarse scan passed over without a solve: both solved samples
    /// around them (`COARSE_STRIDE` cells apart) have offsets of one sign, far from zero
    /// against the offset's curvature, so no root lies between them (counted in `samples`).
    pub skipped_samples: usize,
}

/// Every squeeze grasp of one shape at one force under the nonlinear model.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ForceAtlas {
    /// The squeezing force F (N).
    pub force: f64,
    /// Elements of the nonlinear mesh.
    pub elements: usize,
    /// p samples around the loop.
    pub p_samples: usize,
    /// The grasps, regions and segment pairs, in the linear atlas's form: engine
    /// `"nonlinear"`, `force` = F, `params.load` = F L² / EI; each grasp's `displacement` is
    /// p̃ − p at F, `compliance` the secant (p̃ − p) · u / F, `direction` u, and its margins
    /// are those of the deformed contacts.
    pub atlas: GraspAtlas,
    /// The nonlinear details of each grasp, parallel to `atlas.grasps`.
    pub details: Vec<ForceGrasp>,
    /// Counters.
    pub info: ForceInfo,
}

/// Newton tolerance (relative residual in the energy norm) of the warm-started grid samples:
/// only their signs and the brackets they make are used; roots are refined at the solver's own
/// tolerance.
const SAMPLE_TOLERANCE: f64 = 1e-7;
/// Default number of p samples around the loop (fewer when there are fewer fingers).
pub const DEFAULT_P_SAMPLES: usize = 96;
/// Consecutive samples whose offset stays within this fraction of the displacement along u
/// (an angle of δ_p from u below it) form a degenerate region, not roots.
const REGION_ANGLE: f64 = 1e-7;
/// Fewest consecutive such samples that make a region.
const MIN_REGION_SAMPLES: usize = 4;
/// At an accepted root, the load path's offset must be within this many root tolerances
/// (times the offset's slope) of zero: otherwise the path reached another equilibrium.
const PATH_ROOT_SLACK: f64 = 1e3;
/// ... plus this fraction of the displacement along u (the solver's own tolerance).
const PATH_OFFSET_FLOOR: f64 = 1e-6;

/// A warm-started sample is checked against its own load path from rest when its offset and
/// position along u miss the values extrapolated linearly from the two samples before it by
/// more than this many times their change over the last cell. On one equilibrium branch the
/// miss is of the order of the cell's second difference, well below the change itself; a
/// chain of warm starts that moved onto another equilibrium misses by the distance between the
/// branches (Fig. 4 shape at twice f₁: a miss of five times the change).
const BRANCH_JUMP: f64 = 2.0;
/// ... plus this much (absolute, dimensionless), so that rounding in a flat stretch is no jump.
const BRANCH_FLOOR: f64 = 1e-9;
/// The load path's equilibrium at a checked sample is another one than the warm start's when
/// their offsets or positions along u differ by more than this (dimensionless).
const BRANCH_SAME: f64 = 1e-6;

/// The coarse scan of a run solves every `COARSE_STRIDE`-th grid sample (and the run's last)
/// first; the samples between two of them are solved only where a root, a degenerate region,
/// a gap or a change of branch may lie between them (see [`Ctx::run_samples_coarse`]).
const COARSE_STRIDE: usize = 2;
/// The coarse scan runs only on p grids of at least this many samples: its chain then steps
/// at most 2 L / 96. Measured on the Fig. 4 shape at 5e-7 N, 200 elements: at M = 96 it saves
/// 28 % of all Newton iterations; at M = 40 the chain's steps of L / 20 fail and fall back to
/// load paths so often that it cost 8 % more instructions.
const COARSE_MIN_P_SAMPLES: usize = 96;

/// One solved sample: its offset, where p̃ sits along u, the state, and whether it came from
/// a warm start (not from the load path).
#[derive(Clone)]
struct Sample {
    offset: f64,
    along: f64,
    state: Solution,
    warm: bool,
}

impl Sample {
    /// Whether `self` (sample k) is not explained by the linear extrapolation of samples
    /// k − 2 and k − 1 (equally spaced), in offset and position along u.
    fn jumps_from(&self, a: &Sample, b: &Sample) -> bool {
        let miss = (self.offset - (2.0 * b.offset - a.offset)).abs()
            + (self.along - (2.0 * b.along - a.along)).abs();
        let change = (b.offset - a.offset).abs() + (b.along - a.along).abs();
        miss > BRANCH_JUMP * change + BRANCH_FLOOR
    }

    /// Whether `self`, a sample between `a` and `b` at the fraction `t` of the way, is not
    /// explained by the chord between them: it misses the chord by more than `BRANCH_JUMP`
    /// times their difference (on one branch the miss is of the order of the curvature over
    /// the cell, well below that).
    fn jumps_from_chord(&self, a: &Sample, b: &Sample, t: f64) -> bool {
        let miss = (self.offset - (a.offset + t * (b.offset - a.offset))).abs()
            + (self.along - (a.along + t * (b.along - a.along))).abs();
        let change = (b.offset - a.offset).abs() + (b.along - a.along).abs();
        miss > BRANCH_JUMP * change + BRANCH_FLOOR
    }

    /// Whether two solutions of one placement are different equilibria.
    fn differs_from(&self, other: &Sample) -> bool {
        (self.offset - other.offset).abs() > BRANCH_SAME
            || (self.along - other.along).abs() > BRANCH_SAME
    }
}

impl ForceAtlas {
    /// Every grasp of `contour` made of `material`, friction coefficient `friction` (μ) at both
    /// contacts, in contact model `model` at `params.force`.
    ///
    /// # Errors
    /// [`SynthError::InvalidParameter`] for bad parameters (also a negative or non-finite
    /// `friction`), [`SynthError::Fem`] for a bad
    /// material, [`SynthError::Nonlinear`] when the model cannot be built or a solve fails
    /// other than by having no stable equilibrium, [`SynthError::RootNotConverged`].
    ///
    /// ```
    /// use grasp_fem_linear::{ContactModel, Material};
    /// use grasp_geom::{Circle, Contour, Vec2};
    /// use grasp_synth::{ForceAtlas, ForceParams};
    /// let ring = Contour::new(Circle::new(Vec2::zeros(), 4e-3)?)?;
    /// let material = Material::new(1e6, 1e-4, 1e-4)?;
    /// // P R² / EI = 1: clearly nonlinear, still the antipodes (by symmetry).
    /// let force = material.bending_stiffness() / 16e-6;
    /// let mut params = ForceParams::new(force, 16);
    /// params.elements = 64;
    /// let atlas = ForceAtlas::compute(&ring, &material, 1.0, ContactModel::Point, &params)?;
    /// let l = ring.perimeter();
    /// assert_eq!(atlas.atlas.grasps.len(), 16);
    /// for g in &atlas.atlas.grasps {
    ///     assert!(((g.s_p - g.s_q).rem_euclid(l) - 0.5 * l).abs() < 1e-6 * l);
    /// }
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn compute(
        contour: &Contour,
        material: &Material,
        friction: f64,
        model: ContactModel,
        params: &ForceParams,
    ) -> Result<Self, SynthError> {
        params.validate()?;
        check_friction(friction)?;
        material.validate()?;
        check_force(params.force, material)?;
        let nl = NonlinearModel::new(contour.clone(), *material, params.elements, model.into())?;
        let n = params.fingers;
        let m = params.p_grid();
        let l = contour.perimeter();
        let frames = GridFrames::from_contour(contour, m, friction);
        let ctx = Ctx::new(contour, &nl, model, friction, params, &frames);
        let sweeps: Vec<Result<FingerResult, SynthError>> =
            (0..n).into_par_iter().map(|i| ctx.finger(i)).collect();
        let mut info = ForceInfo::default();
        let mut grasps: Vec<Grasp> = Vec::new();
        let mut details = Vec::new();
        let mut rows = Vec::new();
        let mut samples = Vec::with_capacity(n);
        for sweep in sweeps {
            let mut f = sweep?;
            let offset = grasps.len();
            for c in &mut f.samples.crossings {
                c.grasp = c.grasp.map(|g| g + offset);
            }
            grasps.extend(f.grasps);
            details.extend(f.details);
            rows.extend(f.rows);
            samples.push(f.samples);
            add(&mut info, &f.info);
        }
        let strips = (0..n)
            .into_par_iter()
            .map(|i| {
                let j = (i + 1) % n;
                strip_links((i, &samples[i]), (j, &samples[j]), m)
            })
            .collect();
        let segments = trace_with_strips(&grasps, &samples, strips, m, l);
        profile::report();
        let regions = merge_regions(&rows, n, l);
        let ei = material.bending_stiffness();
        let atlas = GraspAtlas {
            params: AtlasParams {
                fingers: n,
                load: params.force * l * l / ei,
                engine: EngineKind::Fem,
                elements: Some(params.elements),
                root_tolerance: params.root_tolerance,
                max_root_iterations: params.max_root_iterations,
                ..AtlasParams::default()
            },
            friction,
            engine: EngineKind::Fem,
            model,
            perimeter: l,
            force: params.force,
            zero_threshold: REGION_ANGLE,
            grasps,
            regions,
            segments,
            info: crate::SynthInfo {
                fingers_with_arcs: samples.iter().filter(|s| !s.runs.is_empty()).count(),
                samples: info.samples,
                sign_changes: info.sign_changes,
                refinement_evaluations: info.warm_solves + info.path_solves,
                rejected_displacement: info.rejected_past_q,
                rejected_friction: info.rejected_friction,
            },
            warnings: Vec::new(),
        };
        Ok(Self {
            force: params.force,
            elements: params.elements,
            p_samples: m,
            atlas,
            details,
            info,
        })
    }
}

impl ForceAtlas {
    /// The grasps of one still finger, s_q = `finger` L / N, as [`ForceAtlas::compute`] finds
    /// them (without tracing): each grasp with its nonlinear details, by s_p.
    ///
    /// # Errors
    /// As [`ForceAtlas::compute`]; [`SynthError::InvalidParameter`] for a finger index not
    /// below N.
    pub fn finger_grasps(
        contour: &Contour,
        material: &Material,
        friction: f64,
        model: ContactModel,
        params: &ForceParams,
        finger: usize,
    ) -> Result<Vec<(Grasp, ForceGrasp)>, SynthError> {
        params.validate()?;
        check_friction(friction)?;
        material.validate()?;
        check_force(params.force, material)?;
        if finger >= params.fingers {
            return Err(SynthError::InvalidParameter {
                name: "finger",
                value: finger as f64,
                reason: "below the number of fingers N",
            });
        }
        let nl = NonlinearModel::new(contour.clone(), *material, params.elements, model.into())?;
        let frames = GridFrames::from_contour(contour, params.p_grid(), friction);
        let ctx = Ctx::new(contour, &nl, model, friction, params, &frames);
        let f = ctx.finger(finger)?;
        Ok(f.grasps.into_iter().zip(f.details).collect())
    }
}

/// The model's strains are those of a thin rod: a force of the order of the axial stiffness EA
/// (which would halve the loop's length) is outside it.
fn check_force(force: f64, material: &Material) -> Result<(), SynthError> {
    let ea = material.axial_stiffness();
    if force >= ea {
        return Err(SynthError::InvalidParameter {
            name: "force",
            value: force,
            reason: "below the axial stiffness EA of the cross-section",
        });
    }
    Ok(())
}

/// A friction coefficient μ must be finite and non-negative.
fn check_friction(friction: f64) -> Result<(), SynthError> {
    if friction.is_finite() && friction >= 0.0 {
        Ok(())
    } else {
        Err(SynthError::InvalidParameter {
            name: "friction",
            value: friction,
            reason: "finite and non-negative",
        })
    }
}

fn add(a: &mut ForceInfo, b: &ForceInfo) {
    a.samples += b.samples;
    a.warm_solves += b.warm_solves;
    a.path_solves += b.path_solves;
    a.failed_samples += b.failed_samples;
    a.sign_changes += b.sign_changes;
    a.refine_solves += b.refine_solves;
    a.hidden_solves += b.hidden_solves;
    a.rejected_friction += b.rejected_friction;
    a.rejected_deformed_cone += b.rejected_deformed_cone;
    a.rejected_past_q += b.rejected_past_q;
    a.rejected_crossing += b.rejected_crossing;
    a.rejected_path += b.rejected_path;
    a.branch_checks += b.branch_checks;
    a.branch_changes += b.branch_changes;
    a.skipped_samples += b.skipped_samples;
}

/// Shared by every still finger.
struct Ctx<'a> {
    contour: &'a Contour,
    model: &'a NonlinearModel,
    contact: ContactModel,
    /// Friction coefficient μ at both contacts.
    friction: f64,
    params: &'a ForceParams,
    frames: &'a GridFrames,
    grasp: GraspParams,
    /// Newton at a fixed force from a neighbour's state: no load path, no branch switching.
    warm: NewtonParams,
    /// The same to the looser tolerance of grid samples, whose sign is all that is used.
    coarse: NewtonParams,
}

/// One still finger's grasps, region rows, samples and counters.
#[derive(Default)]
struct FingerResult {
    grasps: Vec<Grasp>,
    details: Vec<ForceGrasp>,
    rows: Vec<RegionRow>,
    samples: FingerSamples,
    info: ForceInfo,
}

/// Whether a solver error only means "no stable equilibrium reachable here" (the placement is
/// no grasp at this force), as opposed to bad input, which ends the atlas with the error.
fn no_equilibrium(e: &NonlinearError) -> bool {
    matches!(
        e,
        NonlinearError::LimitPoint { .. }
            | NonlinearError::NoStableEquilibrium { .. }
            | NonlinearError::NoConvergence { .. }
            | NonlinearError::SingularTangent { .. }
            | NonlinearError::ForceBeyondModel { .. }
            | NonlinearError::CoincidentContacts { .. }
    )
}

impl<'a> Ctx<'a> {
    fn new(
        contour: &'a Contour,
        model: &'a NonlinearModel,
        contact: ContactModel,
        friction: f64,
        params: &'a ForceParams,
        frames: &'a GridFrames,
    ) -> Self {
        Ctx {
            contour,
            model,
            contact,
            friction,
            params,
            frames,
            grasp: GraspParams {
                friction,
                g2_tolerance: f64::MAX,
                newton: params.newton,
            },
            warm: NewtonParams {
                switch_branches: false,
                initial_load_step: 1.0,
                min_load_step: 1.0,
                max_iterations: 12,
                max_total_iterations: 12,
                ..params.newton
            },
            coarse: NewtonParams {
                switch_branches: false,
                initial_load_step: 1.0,
                min_load_step: 1.0,
                max_iterations: 12,
                max_total_iterations: 12,
                tolerance: params.newton.tolerance.max(SAMPLE_TOLERANCE),
                ..params.newton
            },
        }
    }

    /// The squeeze at (s_q, s_p) and its equilibrium at F: from `near` (a neighbour's state)
    /// when warm starts are on and it lands on a stable state, else along the load path.
    /// `None` when no stable equilibrium is reachable.
    fn solve(
        &self,
        s_q: f64,
        s_p: f64,
        near: Option<&Solution>,
        coarse: bool,
        info: &mut ForceInfo,
    ) -> Result<Option<(Squeeze, Sample)>, SynthError> {
        self.solve_reusing(s_q, s_p, near, coarse, None, info)
    }

    /// As [`Ctx::solve`], moving p of `reuse` (a squeeze of the same q) instead of building
    /// the squeeze afresh (the same squeeze, bit for bit, for less work).
    fn solve_reusing(
        &self,
        s_q: f64,
        s_p: f64,
        near: Option<&Solution>,
        coarse: bool,
        reuse: Option<Squeeze>,
        info: &mut ForceInfo,
    ) -> Result<Option<(Squeeze, Sample)>, SynthError> {
        let t = profile::start();
        let built = match reuse {
            Some(mut sq) if sq.arc_lengths().0 == self.contour.wrap(s_q) => {
                sq.move_p(self.contour.wrap(s_p)).map(|()| sq)
            }
            _ => self.model.squeeze(s_q, self.contour.wrap(s_p)),
        };
        profile::record(profile::Kind::Build, t, 0, built.is_err());
        let sq = match built {
            Ok(sq) => sq,
            Err(e) if no_equilibrium(&e) => return Ok(None),
            Err(e) => return Err(e.into()),
        };
        let force = self.params.force;
        let warm = match near {
            Some(start) if self.params.warm_start && start.dofs.len() == sq.dof_count() => {
                info.warm_solves += 1;
                let params = if coarse { &self.coarse } else { &self.warm };
                let t = profile::start();
                let got = sq.solve_near(&start.dofs, force, params);
                profile::record(profile::Kind::Warm, t, solve_iterations(&got), got.is_err());
                match got {
                    Ok(s) => Some(s),
                    Err(e) if no_equilibrium(&e) => None,
                    Err(e) => return Err(e.into()),
                }
            }
            _ => None,
        };
        let sample = match warm {
            Some(s) => sample_of(s, true),
            None => match self.path_sample(&sq, info)? {
                Some(smp) => smp,
                None => return Ok(None),
            },
        };
        if !(sample.offset.is_finite() && sample.along.is_finite()) {
            return Err(SynthError::NonFiniteResidual { s_q, s_p });
        }
        Ok(Some((sq, sample)))
    }

    /// The equilibrium of `sq` that the load path from rest reaches at F (the definition of
    /// the grasp at a force); `None` when there is no stable one.
    fn path_sample(
        &self,
        sq: &Squeeze,
        info: &mut ForceInfo,
    ) -> Result<Option<Sample>, SynthError> {
        info.path_solves += 1;
        let t = profile::start();
        let got = sq.solve(self.params.force, &self.params.newton);
        profile::record(profile::Kind::Path, t, solve_iterations(&got), got.is_err());
        match got {
            Ok(s) => Ok(Some(sample_of(s, false))),
            Err(e) if no_equilibrium(&e) => Ok(None),
            Err(e) => Err(e.into()),
        }
    }

    /// The samples of one run of p, in order, each warm-started from the one before it. A
    /// warm-started sample that the two before it do not explain ([`Sample::jumps_from`]) is
    /// solved again along its load path from rest, and the chain goes on from the load path's
    /// equilibrium: a chain of warm starts can move onto another equilibrium branch (whose
    /// offset may not change sign where the load path's does), and the grasp at a force is by
    /// definition the load path's equilibrium. Where the chain had changed branch at the second
    /// sample (which has only one sample before it to be judged by), that one is solved again
    /// too.
    fn run_samples(
        &self,
        s_q: f64,
        s: &[f64],
        info: &mut ForceInfo,
    ) -> Result<Vec<Option<Sample>>, SynthError> {
        let mut states: Vec<Option<Sample>> = Vec::with_capacity(s.len());
        let mut last: Option<Squeeze> = None;
        for (k, &x) in s.iter().enumerate() {
            info.samples += 1;
            let near = states.last().and_then(|p| p.as_ref()).map(|p| &p.state);
            let mut got = self.solve_reusing(s_q, x, near, true, last.take(), info)?;
            if let Some((sq, smp)) = &mut got {
                let before = (k >= 2).then(|| (states[k - 2].as_ref(), states[k - 1].as_ref()));
                if let Some((Some(a), Some(b))) = before
                    && smp.warm
                    && smp.jumps_from(a, b)
                {
                    info.branch_checks += 1;
                    match profile::with(profile::Phase::Check, || self.path_sample(sq, info))? {
                        Some(path) => {
                            if path.differs_from(smp) {
                                info.branch_changes += 1;
                                *smp = path;
                                // The second sample was judged by nothing: check it too.
                                if k == 2 && b.warm {
                                    profile::with(profile::Phase::Check, || {
                                        self.recheck(s_q, s[1], &mut states[1], info)
                                    })?;
                                }
                            }
                        }
                        None => {
                            info.branch_changes += 1;
                            got = None;
                        }
                    }
                }
            }
            if got.is_none() {
                info.failed_samples += 1;
            }
            states.push(got.map(|(sq, smp)| {
                last = Some(sq);
                smp
            }));
        }
        Ok(states)
    }

    /// The samples of one run by the coarse scan: every `COARSE_STRIDE`-th sample and the last
    /// are solved as one chain ([`Ctx::run_samples`]); then each coarse cell between two of
    /// them is filled in (its samples solved in order, each warm-started from the one before
    /// it and checked against the cell's chord) unless both ends are solved, stable states of
    /// the warm chain, neither is small enough to be part of a degenerate region, their
    /// offsets have one sign, and the cell cannot hide a pair of roots: the smaller |offset|
    /// exceeds `HIDDEN_ROOT_SAFETY` × the coarse second difference / 8, the bound of
    /// [`hidden_brackets`] on how far a smooth offset dips below its chord, taken at the
    /// coarse cell's scale. Such a cell holds no root, so its inner samples are not solved:
    /// their offsets are returned (in the second vector) interpolated along the chord, which
    /// has the ends' sign; their states are `None`.
    #[allow(clippy::type_complexity)]
    fn run_samples_coarse(
        &self,
        s_q: f64,
        s: &[f64],
        info: &mut ForceInfo,
    ) -> Result<(Vec<Option<Sample>>, Vec<Option<f64>>), SynthError> {
        let n = s.len();
        if !self.params.coarse_scan
            || self.params.p_grid() < COARSE_MIN_P_SAMPLES
            || n < 2 * COARSE_STRIDE + 1
        {
            return Ok((self.run_samples(s_q, s, info)?, vec![None; n]));
        }
        let mut idx: Vec<usize> = (0..n).step_by(COARSE_STRIDE).collect();
        if idx.last() != Some(&(n - 1)) {
            idx.push(n - 1);
        }
        let cs: Vec<f64> = idx.iter().map(|&k| s[k]).collect();
        let coarse = self.run_samples(s_q, &cs, info)?;
        let rc: Vec<f64> = coarse
            .iter()
            .map(|st| st.as_ref().map_or(f64::NAN, |x| x.offset))
            .collect();
        let gap_c: Vec<bool> = rc.iter().map(|v| v.is_nan()).collect();
        let mut states: Vec<Option<Sample>> = vec![None; n];
        let mut skipped: Vec<Option<f64>> = vec![None; n];
        for (j, &k) in idx.iter().enumerate() {
            states[k] = coarse[j].clone();
        }
        for j in 0..idx.len() - 1 {
            let (ia, ib) = (idx[j], idx[j + 1]);
            if ib - ia < 2 {
                continue;
            }
            let settled = match (&coarse[j], &coarse[j + 1]) {
                (Some(a), Some(b)) => {
                    let usable = |c: usize| {
                        c >= 1 && c + 1 < rc.len() && !gap_c[c - 1] && !gap_c[c] && !gap_c[c + 1]
                    };
                    coarse_cell_settled(
                        (a, j == 0 || a.warm),
                        (b, b.warm),
                        (usable(j) || usable(j + 1)).then(|| cell_curvature(&rc, &gap_c, j)),
                    )
                }
                _ => false,
            };
            if settled {
                let (ra, rb) = (rc[j], rc[j + 1]);
                for (d, slot) in skipped[ia + 1..ib].iter_mut().enumerate() {
                    let t = (d + 1) as f64 / (ib - ia) as f64;
                    *slot = Some(ra + t * (rb - ra));
                    info.samples += 1;
                    info.skipped_samples += 1;
                }
                continue;
            }
            let mut last: Option<Squeeze> = None;
            for k in ia + 1..ib {
                info.samples += 1;
                let near = states[k - 1]
                    .as_ref()
                    .or(states[ib].as_ref())
                    .map(|p| p.state.clone());
                let mut got =
                    self.solve_reusing(s_q, s[k], near.as_ref(), true, last.take(), info)?;
                if let (Some((sq, smp)), Some(a), Some(b)) = (&mut got, &states[ia], &states[ib]) {
                    let t = (k - ia) as f64 / (ib - ia) as f64;
                    if smp.warm && smp.jumps_from_chord(a, b, t) {
                        info.branch_checks += 1;
                        let path =
                            profile::with(profile::Phase::Check, || self.path_sample(sq, info))?;
                        match path {
                            Some(path) => {
                                if path.differs_from(smp) {
                                    info.branch_changes += 1;
                                    *smp = path;
                                }
                            }
                            None => {
                                info.branch_changes += 1;
                                got = None;
                            }
                        }
                    }
                }
                if got.is_none() {
                    info.failed_samples += 1;
                }
                states[k] = got.map(|(sq, smp)| {
                    last = Some(sq);
                    smp
                });
            }
        }
        Ok((states, skipped))
    }

    /// Solves a warm-started sample again along its load path from rest, keeping the load
    /// path's equilibrium.
    fn recheck(
        &self,
        s_q: f64,
        s_p: f64,
        slot: &mut Option<Sample>,
        info: &mut ForceInfo,
    ) -> Result<(), SynthError> {
        let sq = match self.model.squeeze(s_q, self.contour.wrap(s_p)) {
            Ok(sq) => sq,
            Err(e) if no_equilibrium(&e) => return Ok(()),
            Err(e) => return Err(e.into()),
        };
        info.branch_checks += 1;
        let path = self.path_sample(&sq, info)?;
        let changed = match (&path, slot.as_ref()) {
            (Some(p), Some(w)) => p.differs_from(w),
            _ => true,
        };
        if changed {
            info.branch_changes += 1;
            if path.is_none() {
                info.failed_samples += 1;
            }
            *slot = path;
        }
        Ok(())
    }

    /// Still finger `i`: samples on the (G1) arcs, roots, grasps.
    fn finger(&self, i: usize) -> Result<FingerResult, SynthError> {
        let n = self.params.fingers;
        let m = self.params.p_grid();
        let l = self.contour.perimeter();
        let h = l / m as f64;
        let s_q = i as f64 * l / n as f64;
        let mut out = FingerResult::default();
        for (a, b) in self.g1_runs(s_q) {
            let s: Vec<f64> = (a..=b).map(|k| k as f64 * h).collect();
            let (states, skipped) = self.run_samples_coarse(s_q, &s, &mut out.info)?;
            let r: Vec<f64> = states
                .iter()
                .zip(&skipped)
                .map(|(st, sk)| sk.unwrap_or(st.as_ref().map_or(f64::NAN, |x| x.offset)))
                .collect();
            let gap: Vec<bool> = r.iter().map(|v| v.is_nan()).collect();
            let in_region = self.regions(i, s_q, &s, &states, &mut out.rows);
            let blocked: Vec<bool> = gap.iter().zip(&in_region).map(|(g, r)| *g || *r).collect();
            let cache = RefCell::new((ForceInfo::default(), Vec::<(f64, Solution)>::new()));
            for (k, st) in states.iter().enumerate() {
                if let Some(st) = st {
                    cache.borrow_mut().1.push((s[k], st.state.clone()));
                }
            }
            // Offset at any p of the run, warm-started from the nearest solved point: to the
            // grid samples' tolerance where only its sign and size are used (the search for
            // hidden pairs), to the solver's own for Brent's iterates.
            let eval_at = |x: f64, coarse: bool| -> Result<f64, SynthError> {
                let near = {
                    let c = cache.borrow();
                    c.1.iter()
                        .min_by(|a, b| (a.0 - x).abs().total_cmp(&(b.0 - x).abs()))
                        .map(|(_, st)| st.clone())
                };
                let mut c = cache.borrow_mut();
                c.0.refine_solves += 1;
                match self.solve(s_q, x, near.as_ref(), coarse, &mut c.0)? {
                    Some((_, smp)) => {
                        c.1.push((x, smp.state));
                        Ok(smp.offset)
                    }
                    None => Err(SynthError::NonFiniteResidual { s_q, s_p: x }),
                }
            };
            let eval = |x: f64| eval_at(x, false);
            // The grasp (if accepted) of an exact zero sample, shared by its two edges.
            let mut zero: Option<(usize, Option<usize>)> = None;
            for k in 0..s.len() {
                if blocked[k] {
                    continue;
                }
                if r[k] == 0.0 && !matches!(zero, Some((j, _)) if j == k) {
                    out.info.sign_changes += 1;
                    let g = self.accept(i, s_q, s[k], slope_at(&s, &r, k, l), &mut out)?;
                    zero = Some((k, g));
                }
                if k + 1 == s.len() || blocked[k + 1] {
                    continue;
                }
                if non_negative(r[k]) == non_negative(r[k + 1]) {
                    // A cell inside a coarse cell that the coarse scan settled holds no root.
                    let settled = skipped[k].is_some() || skipped[k + 1].is_some();
                    if r[k] != 0.0 && r[k + 1] != 0.0 && !settled {
                        let mut brackets = Vec::new();
                        let found = profile::with(profile::Phase::Hidden, || {
                            hidden_brackets(
                                // Solved to the roots' tolerance: a sample-tolerance scan sees
                                // its own rounding as dips that cross zero (16 antipodal grasps of
                                // a ring became 36).
                                &eval,
                                (s[k], r[k]),
                                (s[k + 1], r[k + 1]),
                                fine_curvature(&r, &blocked, &skipped, k),
                                self.params.root_tolerance * l,
                                &mut brackets,
                            )
                        });
                        match found {
                            Ok(spent) => out.info.hidden_solves += spent,
                            // A gap inside the cell: no hidden pair can be resolved there.
                            Err(SynthError::NonFiniteResidual { .. }) => brackets.clear(),
                            Err(e) => return Err(e),
                        }
                        // A smooth dip below zero inside the cell crosses it no steeper than
                        // the offset varies across the cell; a bracket's own secant is steeper
                        // only where the offset jumps (the samples changed branch), and must not
                        // widen the acceptance test there.
                        let cell_slope =
                            4.0 * l * r[k].abs().max(r[k + 1].abs()) / (s[k + 1] - s[k]);
                        for (lo, hi) in brackets {
                            out.info.sign_changes += 1;
                            if let Some(x) = self.refine(&eval, s_q, lo, hi)? {
                                let secant = l * (hi.1 - lo.1) / (hi.0 - lo.0);
                                let slope = secant.abs().min(cell_slope);
                                self.accept(i, s_q, x, slope, &mut out)?;
                            }
                        }
                    }
                    continue;
                }
                let grasp = if r[k] == 0.0 {
                    zero.and_then(|(_, g)| g)
                } else if r[k + 1] == 0.0 {
                    out.info.sign_changes += 1;
                    let g = self.accept(i, s_q, s[k + 1], slope_at(&s, &r, k + 1, l), &mut out)?;
                    zero = Some((k + 1, g));
                    g
                } else {
                    out.info.sign_changes += 1;
                    let slope = l * (r[k + 1] - r[k]) / (s[k + 1] - s[k]);
                    match self.refine(&eval, s_q, (s[k], r[k]), (s[k + 1], r[k + 1]))? {
                        Some(x) => self.accept(i, s_q, x, slope, &mut out)?,
                        None => None,
                    }
                };
                out.samples.crossings.push(Crossing {
                    edge: (a + k) % m,
                    grasp,
                });
            }
            add(&mut out.info, &cache.borrow().0);
            let values = r
                .iter()
                .zip(&in_region)
                .map(|(&v, &reg)| if reg { f64::NAN } else { v })
                .collect();
            out.samples.runs.push(SampleRun { first: a, values });
        }
        // Grasps by s_p; the crossings and the details follow their grasps.
        let order = order_by_s_p(&mut out.grasps, &mut out.samples.crossings);
        out.details = order.iter().map(|&k| out.details[k]).collect();
        Ok(out)
    }

    /// The runs of p samples that bracket every rest (G1) arc of p for q at `s_q` (see
    /// `GridFrames::g1_runs`; q need not be a sample).
    fn g1_runs(&self, s_q: f64) -> Vec<(usize, usize)> {
        let m = self.frames.positions.len();
        let h = self.contour.perimeter() / m as f64;
        let cq = self.contour.at(s_q);
        // The first sample strictly after q, and the last strictly before q + L.
        let k = s_q / h;
        let lo = k.floor() as usize + 1;
        let hi = if k.fract() == 0.0 {
            lo + m - 2
        } else {
            lo + m - 1
        };
        self.frames.g1_runs_about(cq.position, cq.normal, lo, hi)
    }

    /// Marks runs of at least `MIN_REGION_SAMPLES` samples whose offset vanishes to
    /// `REGION_ANGLE` of the displacement along u (a degenerate region, where every p is a
    /// grasp) and records them as region rows.
    fn regions(
        &self,
        finger: usize,
        s_q: f64,
        s: &[f64],
        states: &[Option<Sample>],
        rows: &mut Vec<RegionRow>,
    ) -> Vec<bool> {
        let small: Vec<bool> = states
            .iter()
            .map(|st| {
                st.as_ref()
                    .is_some_and(|x| x.offset.abs() <= REGION_ANGLE * x.along.abs())
            })
            .collect();
        let mut in_region = vec![false; s.len()];
        let mut k = 0;
        while k < s.len() {
            if !small[k] {
                k += 1;
                continue;
            }
            let first = k;
            while k < s.len() && small[k] {
                k += 1;
            }
            if k - first >= MIN_REGION_SAMPLES {
                in_region[first..k].iter_mut().for_each(|x| *x = true);
                rows.push(RegionRow {
                    finger,
                    s_q,
                    p_arc: crate::ArcSpan {
                        start: self.contour.wrap(s[first]),
                        length: s[k - 1] - s[first],
                    },
                });
            }
        }
        in_region
    }

    /// Brent's method on a bracket; `None` when a point inside has no stable equilibrium.
    fn refine(
        &self,
        eval: &dyn Fn(f64) -> Result<f64, SynthError>,
        s_q: f64,
        lo: (f64, f64),
        hi: (f64, f64),
    ) -> Result<Option<f64>, SynthError> {
        let l = self.contour.perimeter();
        match profile::with(profile::Phase::Brent, || {
            brent(
                eval,
                lo,
                hi,
                self.params.root_tolerance * l,
                self.params.max_root_iterations,
            )
        }) {
            Ok(root) => Ok(Some(root.x)),
            Err(RootFailure::Function(SynthError::NonFiniteResidual { .. })) => Ok(None),
            Err(RootFailure::Function(e)) => Err(e),
            Err(RootFailure::NotConverged {
                lower,
                upper,
                iterations,
                residual,
            }) => Err(SynthError::RootNotConverged {
                s_q,
                lower,
                upper,
                iterations,
                residual,
            }),
        }
    }

    /// Judges the root at `s_p` on the equilibrium of the load path from rest and records the
    /// grasp if it is one; returns its index in `out.grasps`.
    fn accept(
        &self,
        finger: usize,
        s_q: f64,
        s_p: f64,
        slope: f64,
        out: &mut FingerResult,
    ) -> Result<Option<usize>, SynthError> {
        let s_p = self.contour.wrap(s_p);
        let closure = grasp_geom::force_closure_at(self.contour, s_q, s_p, self.friction)?;
        if !closure.holds {
            out.info.rejected_friction += 1;
            return Ok(None);
        }
        let solved = profile::with(profile::Phase::Accept, || {
            self.solve(s_q, s_p, None, false, &mut out.info)
        })?;
        let Some((sq, smp)) = solved else {
            out.info.rejected_path += 1;
            return Ok(None);
        };
        // The path's equilibrium must have the root the samples had (same branch).
        let slack = PATH_ROOT_SLACK * self.params.root_tolerance * slope.abs()
            + PATH_OFFSET_FLOOR * smp.along.abs();
        if smp.offset.abs() > slack {
            out.info.rejected_path += 1;
            return Ok(None);
        }
        let check = sq.grasp_of(smp.state, &self.grasp);
        if !(check.g2_along > 0.0 && check.g2_along < 1.0) {
            out.info.rejected_past_q += 1;
            return Ok(None);
        }
        if check.deformed_margin_p < 0.0 || check.deformed_margin_q < 0.0 {
            out.info.rejected_deformed_cone += 1;
            return Ok(None);
        }
        if sq.loop_crosses_fingers(&check.solution) {
            out.info.rejected_crossing += 1;
            return Ok(None);
        }
        let sol = &check.solution;
        let u = sol.direction;
        let displacement = sol.p_tilde - sol.p;
        let force = self.params.force;
        // The curve points (not the mesh's, which differ by the discretisation error).
        let (q, p) = (self.contour.point(s_q), self.contour.point(s_p));
        out.grasps.push(Grasp {
            finger,
            s_q,
            s_p,
            q,
            p,
            direction: u,
            compliance: displacement.dot(&u) / force,
            displacement,
            margin_p: check.deformed_margin_p,
            margin_q: check.deformed_margin_q,
            residual_slope: slope,
            model: self.contact,
        });
        out.details.push(ForceGrasp {
            rest_margin_p: closure.margin_p,
            rest_margin_q: closure.margin_q,
            deformed_margin_p: check.deformed_margin_p,
            deformed_margin_q: check.deformed_margin_q,
            along: check.g2_along,
            offset: check.g2_offset,
            path_events: sol.info.events.len(),
            max_strain: sq.max_strain(sol)?,
        });
        Ok(Some(out.grasps.len() - 1))
    }
}

/// Newton iterations of a solve, also of one that failed (its last iterate's record).
fn solve_iterations(got: &Result<Solution, NonlinearError>) -> usize {
    match got {
        Ok(s) => s.info.iterations,
        Err(
            NonlinearError::NoConvergence { last, .. }
            | NonlinearError::SingularTangent { last, .. }
            | NonlinearError::LimitPoint { last, .. }
            | NonlinearError::NoStableEquilibrium { last, .. },
        ) => last.info.iterations,
        Err(_) => 0,
    }
}

fn sample_of(state: Solution, warm: bool) -> Sample {
    let pq = (state.q - state.p).norm();
    let u: Vec2 = state.direction;
    Sample {
        offset: g2_offset(state.p, state.q, state.p_tilde),
        along: (state.p_tilde - state.p).dot(&u) / pq,
        state,
        warm,
    }
}

/// Whether a coarse cell between two solved samples `a` and `b` (each with whether it may be
/// trusted as a state of the warm chain: not a fall-back or a changed branch) holds no root, so
/// that its inner samples need no solve: neither end is small enough to be part of a degenerate
/// region, the offsets are non-zero and of one sign, and the smaller exceeds the bound of
/// [`hidden_brackets`] on how far a smooth offset dips below its chord, `HIDDEN_ROOT_SAFETY` ×
/// `curvature` / 8, where `curvature` is the coarse samples' second difference (`None`: no
/// second difference is available, and nothing is settled).
fn coarse_cell_settled(
    (a, a_trusted): (&Sample, bool),
    (b, b_trusted): (&Sample, bool),
    curvature: Option<f64>,
) -> bool {
    let small = |x: &Sample| x.offset.abs() <= REGION_ANGLE * x.along.abs();
    let Some(curvature) = curvature else {
        return false;
    };
    a_trusted
        && b_trusted
        && !small(a)
        && !small(b)
        && a.offset != 0.0
        && b.offset != 0.0
        && non_negative(a.offset) == non_negative(b.offset)
        && a.offset.abs().min(b.offset.abs()) > HIDDEN_ROOT_SAFETY * curvature / 8.0
}

/// As [`cell_curvature`], where some samples were passed over by the coarse scan (their
/// interpolated offsets have no second difference to give): a second difference centred at
/// k or k + 1 whose neighbours were not both solved is replaced by the coarse one
/// (neighbours `COARSE_STRIDE` away) over `COARSE_STRIDE`², its value at the grid's scale
/// for a smooth offset. Next to a gap it is left out, as [`cell_curvature`] leaves it.
fn fine_curvature(r: &[f64], blocked: &[bool], skipped: &[Option<f64>], k: usize) -> f64 {
    let solved = |j: usize| j < r.len() && !blocked[j] && skipped[j].is_none();
    let w = COARSE_STRIDE;
    let mut d = 0.0f64;
    for c in [k, k + 1] {
        if !solved(c) {
            continue;
        }
        let passed_over = |j: usize| j < r.len() && skipped[j].is_some();
        if c >= 1 && solved(c - 1) && solved(c + 1) {
            d = d.max((r[c - 1] - 2.0 * r[c] + r[c + 1]).abs());
        } else if c >= 1
            && (passed_over(c - 1) || passed_over(c + 1))
            && c >= w
            && solved(c - w)
            && solved(c + w)
        {
            d = d.max((r[c - w] - 2.0 * r[c] + r[c + w]).abs() / (w * w) as f64);
        }
    }
    d
}

/// Dimensionless slope d(offset)/d(s/L) at sample k from its solved neighbours.
fn slope_at(s: &[f64], r: &[f64], k: usize, l: f64) -> f64 {
    let ok = |j: usize| j < r.len() && r[j].is_finite();
    let i = if k > 0 && ok(k - 1) { k - 1 } else { k };
    let j = if ok(k + 1) { k + 1 } else { k };
    if i == j {
        0.0
    } else {
        l * (r[j] - r[i]) / (s[j] - s[i])
    }
}

/// Where the atlas's solves go, for measurement only: with `GRASP_FORCE_PROFILE` set in the
/// environment, [`ForceAtlas::compute`] prints to stderr, per phase, the squeezes built, the
/// warm starts and load paths solved, their Newton iterations and their thread time. Nothing
/// else reads these counters, so the atlas is the same with or without them.
mod profile {
    use std::cell::Cell;
    use std::sync::OnceLock;
    use std::sync::atomic::{AtomicU64, Ordering};
    use std::time::Instant;

    /// What a solve is for.
    #[derive(Clone, Copy)]
    pub(super) enum Phase {
        /// Grid samples (warm starts and their load-path fall-backs).
        Sample = 0,
        /// Load paths of the branch check.
        Check = 1,
        /// Evaluations of the search for hidden pairs of roots.
        Hidden = 2,
        /// Brent's iterates.
        Brent = 3,
        /// The load path that judges a root.
        Accept = 4,
    }
    const PHASES: usize = 5;
    const NAMES: [&str; PHASES] = ["samples", "branch check", "hidden pairs", "brent", "accept"];

    /// What was done.
    #[derive(Clone, Copy)]
    pub(super) enum Kind {
        Build = 0,
        Warm = 1,
        Path = 2,
    }
    const KINDS: usize = 3;
    const KIND_NAMES: [&str; KINDS] = ["build", "warm", "path"];

    // [phase][kind][count, iterations, nanoseconds, failures]
    static TABLE: [[[AtomicU64; 4]; KINDS]; PHASES] =
        [const { [const { [const { AtomicU64::new(0) }; 4] }; KINDS] }; PHASES];

    thread_local! {
        static PHASE: Cell<Phase> = const { Cell::new(Phase::Sample) };
    }

    pub(super) fn enabled() -> bool {
        static ON: OnceLock<bool> = OnceLock::new();
        *ON.get_or_init(|| std::env::var_os("GRASP_FORCE_PROFILE").is_some())
    }

    /// Runs `f` with the current phase set to `phase`.
    pub(super) fn with<T>(phase: Phase, f: impl FnOnce() -> T) -> T {
        let old = PHASE.with(|p| p.replace(phase));
        let out = f();
        PHASE.with(|p| p.set(old));
        out
    }

    /// A timer for one solve of `kind` in the current phase.
    pub(super) fn start() -> Option<Instant> {
        enabled().then(Instant::now)
    }

    pub(super) fn record(kind: Kind, since: Option<Instant>, iterations: usize, failed: bool) {
        let Some(t) = since else { return };
        let phase = PHASE.with(Cell::get) as usize;
        let row = &TABLE[phase][kind as usize];
        row[0].fetch_add(1, Ordering::Relaxed);
        row[1].fetch_add(iterations as u64, Ordering::Relaxed);
        row[2].fetch_add(t.elapsed().as_nanos() as u64, Ordering::Relaxed);
        row[3].fetch_add(u64::from(failed), Ordering::Relaxed);
    }

    pub(super) fn report() {
        if !enabled() {
            return;
        }
        eprintln!("phase          kind   count  iterations  failed  thread-s");
        for (p, name) in NAMES.iter().enumerate() {
            for (k, kind) in KIND_NAMES.iter().enumerate() {
                let row = &TABLE[p][k];
                let get = |j: usize| row[j].load(Ordering::Relaxed);
                if get(0) > 0 {
                    eprintln!(
                        "{name:<14} {kind:<6} {:>5} {:>11} {:>7} {:>9.3}",
                        get(0),
                        get(1),
                        get(3),
                        get(2) as f64 * 1e-9
                    );
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(offset: f64, along: f64) -> Sample {
        let state = Solution {
            force: 0.0,
            q: Vec2::zeros(),
            p: Vec2::zeros(),
            p_tilde: Vec2::zeros(),
            direction: Vec2::new(1.0, 0.0),
            tangent_q: Vec2::zeros(),
            tangent_p: Vec2::zeros(),
            couple_q: None,
            couple_p: None,
            dofs: Vec::new(),
            info: grasp_fem_nonlinear::SolveInfo {
                method: grasp_fem_nonlinear::Method::Newton,
                iterations: 0,
                load_steps: 0,
                residual_history: Vec::new(),
                force_residual_history: Vec::new(),
                energy_history: Vec::new(),
                energy_step_starts: Vec::new(),
                relative_residual: 0.0,
                energy: 0.0,
                converged: true,
                events: Vec::new(),
            },
        };
        Sample {
            offset,
            along,
            state,
            warm: true,
        }
    }

    #[test]
    fn a_coarse_cell_is_settled_only_far_from_any_root() {
        let (a, b) = (sample(0.02, 0.1), sample(0.03, 0.1));
        // |offset| 0.02 against a dip of at most 4 × 0.01 / 8 = 0.005: no root.
        assert!(coarse_cell_settled((&a, true), (&b, true), Some(0.01)));
        // A dip of up to 4 × 0.05 / 8 = 0.025 may reach zero: a hidden pair is possible.
        assert!(!coarse_cell_settled((&a, true), (&b, true), Some(0.05)));
        // No second difference to bound the dip.
        assert!(!coarse_cell_settled((&a, true), (&b, true), None));
        // A sign change, an exact zero, a degenerate-region sample, an untrusted end.
        let neg = sample(-0.03, 0.1);
        assert!(!coarse_cell_settled((&a, true), (&neg, true), Some(0.0)));
        let zero = sample(0.0, 0.1);
        assert!(!coarse_cell_settled((&zero, true), (&b, true), Some(0.0)));
        let flat = sample(1e-9, 0.1);
        assert!(!coarse_cell_settled((&flat, true), (&b, true), Some(0.0)));
        assert!(!coarse_cell_settled((&a, false), (&b, true), Some(0.01)));
        assert!(!coarse_cell_settled((&a, true), (&b, false), Some(0.01)));
    }

    #[test]
    fn fine_curvature_takes_the_coarse_difference_next_to_passed_over_samples() {
        // r = x² on x = 0..6: second differences 2 at the grid's scale, 8 at twice it.
        let r: Vec<f64> = (0..7).map(|x| (x * x) as f64).collect();
        let blocked = vec![false; 7];
        let none = vec![None; 7];
        assert_eq!(fine_curvature(&r, &blocked, &none, 2), 2.0);
        assert_eq!(
            fine_curvature(&r, &blocked, &none, 2),
            cell_curvature(&r, &blocked, 2)
        );
        // Samples 1 and 5 passed over (their chord values): the cell (2, 3) has the fine
        // difference at 3 and the coarse one at 2, 8 / 4 = 2.
        let mut skipped = none.clone();
        skipped[1] = Some(2.0);
        skipped[5] = Some(26.0);
        let mut chord = r.clone();
        chord[1] = 2.0;
        chord[5] = 26.0;
        assert_eq!(fine_curvature(&chord, &blocked, &skipped, 2), 2.0);
        // A cell with a passed-over end has no difference of its own there.
        assert_eq!(fine_curvature(&chord, &blocked, &skipped, 0), 0.0);
    }

    /// Every way a load path can end without a stable equilibrium makes the placement a
    /// non-grasp; an input error does not. (A load path that passed a critical point with no
    /// stable branch beyond it used to end the whole atlas with its error.)
    #[test]
    fn a_placement_without_stable_equilibrium_is_no_grasp_not_an_error() {
        let ring = Contour::new(grasp_geom::Circle::new(Vec2::zeros(), 4e-3).unwrap()).unwrap();
        let material = grasp_fem_linear::Material::new(1e6, 1e-4, 1e-4).unwrap();
        let model =
            NonlinearModel::new(ring, material, 16, grasp_fem_nonlinear::Support::Point).unwrap();
        let last = || Box::new(model.squeeze(0.0, 0.0125).unwrap().rest_solution());
        for e in [
            NonlinearError::LimitPoint {
                force: 1.0,
                last: last(),
            },
            NonlinearError::NoStableEquilibrium {
                force: 1.0,
                last: last(),
            },
            NonlinearError::ForceBeyondModel {
                force: 1.0,
                limit: 0.5,
            },
        ] {
            assert!(no_equilibrium(&e), "{e}");
        }
        for e in [
            NonlinearError::InvalidParameter {
                name: "force",
                value: -1.0,
            },
            NonlinearError::NonFinite {
                name: "x",
                value: f64::NAN,
            },
        ] {
            assert!(!no_equilibrium(&e), "{e}");
        }
    }
}
