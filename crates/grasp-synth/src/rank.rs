//! The grasp to pick: every linear grasp of an atlas scored by its robustness
//! (`docs/mechanics.md`, section 8.3).
//!
//! Five terms, each made dimensionless and in [0, 1]: strength F* over the best F*, friction
//! margin over atan μ, placement tolerance over the best, squeeze stiffness over the best, and
//! resistance to a third finger's push over the best. The score is their geometric mean, so a
//! grasp weak in any one term ranks low.

use grasp_fem_linear::exact::ExactEngine;
use grasp_fem_linear::{ContactModel, FemError, Material};
use grasp_fem_nonlinear::NonlinearModel;
use grasp_geom::{Contour, Vec2};
use nalgebra::Matrix2;
use rayon::prelude::*;

use crate::strength::{Strength, StrengthError, StrengthLimit, StrengthParams, strength};
use crate::{Grasp, GraspAtlas};

/// Parameters of [`rank`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RankParams {
    /// How each strength is computed.
    pub strength: StrengthParams,
    /// The force (N) the grasp must hold: grasps with F* below it score 0, and the placement
    /// tolerance is measured at it. `None`: no grasp is excluded and the tolerance is measured
    /// at the median F* of the grasps (a force half of them hold). Default `None`.
    pub force: Option<f64>,
    /// Tolerance on the (G2) offset |cross(u, p̃ − p)| / |pq| that defines the placement
    /// tolerance. Default 1e-3 (as the fixed placement's in [`StrengthParams`]).
    pub offset_tolerance: f64,
    /// Size d of the third finger's push, as a fraction of L. Default 1e-3.
    pub push: f64,
    /// Boundary points (evenly spaced in arc length) at which the push is tried. Default 128.
    pub push_samples: usize,
}

impl Default for RankParams {
    fn default() -> Self {
        Self {
            strength: StrengthParams::default(),
            force: None,
            offset_tolerance: 1e-3,
            push: 1e-3,
            push_samples: 128,
        }
    }
}

impl RankParams {
    /// Checks every field.
    ///
    /// # Errors
    /// [`StrengthError::InvalidParameter`] naming the first bad one.
    pub fn validate(&self) -> Result<(), StrengthError> {
        self.strength.validate()?;
        let bad = |name, value: f64| Err(StrengthError::InvalidParameter { name, value });
        if let Some(f) = self.force {
            if !(f.is_finite() && f > 0.0) {
                return bad("force", f);
            }
        }
        if !(self.offset_tolerance.is_finite() && self.offset_tolerance > 0.0) {
            return bad("offset_tolerance", self.offset_tolerance);
        }
        if !(self.push.is_finite() && self.push > 0.0 && self.push < 1.0) {
            return bad("push", self.push);
        }
        if self.push_samples < 8 {
            return bad("push_samples", self.push_samples as f64);
        }
        Ok(())
    }
}

/// The worst push of a third finger on a held grasp.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Resistance {
    /// Work (J) the two fingers do in resisting a push of size d along the inward normal at
    /// the weakest boundary point: d² / (2 c_max).
    pub work: f64,
    /// Arc length of that point.
    pub s: f64,
    /// Its compliance c = n·C n (m/N) with both contacts held.
    pub compliance: f64,
}

/// One grasp of the ranking, with every term.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RankedGrasp {
    /// Index into the atlas's grasps.
    pub grasp: usize,
    /// Arc length of q.
    pub s_q: f64,
    /// Arc length of p.
    pub s_p: f64,
    /// q.
    pub q: Vec2,
    /// p.
    pub p: Vec2,
    /// Its strength.
    pub strength: Strength,
    /// Smaller of the two (G1) friction margins (rad).
    pub friction_margin: f64,
    /// How far (arc length) p can be misplaced before the offset at the ranking force exceeds
    /// the tolerance (linear theory; capped at L / 2).
    pub placement_tolerance: f64,
    /// Squeeze stiffness f / |δ_p| (N/m).
    pub stiffness: f64,
    /// Resistance to a third finger's push.
    pub resistance: Resistance,
    /// The five terms in [0, 1]: strength, friction, placement, stiffness, resistance.
    pub terms: [f64; 5],
    /// Geometric mean of the terms (0 for a grasp that does not hold the ranking force).
    pub score: f64,
}

/// Every grasp of an atlas, best first.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Ranking {
    /// The force (N) at which the placement tolerance is measured.
    pub force: f64,
    /// Whether grasps below that force were scored 0 (a `force` was given).
    pub force_required: bool,
    /// Size of the push (m).
    pub push: f64,
    /// The grasps, by decreasing score (ties by atlas index).
    pub grasps: Vec<RankedGrasp>,
}

/// The compliance at boundary points r of a loop whose contacts q and p are both held in
/// place, q's tangent held too (the `Point` model of the still finger): the push of a third
/// finger is resisted by the two contact forces. With G(a, b) the 2×2 Green's function of the
/// loop held at q alone, C(r) = G(r, r) − G(r, p) G(p, p)⁻¹ G(p, r).
///
/// ```
/// use grasp_fem_linear::exact::ExactEngine;
/// use grasp_fem_linear::{ContactModel, LinearEngine, Material};
/// use grasp_geom::{Contour, Ellipse, Vec2};
/// use grasp_synth::HeldGrasp;
/// let oval = Contour::new(Ellipse::new(Vec2::zeros(), 6e-3, 4e-3)?)?;
/// let l = oval.perimeter();
/// let engine = ExactEngine::new(oval, Material::new(1e6, 1e-4, 1e-4)?, ContactModel::Point)?;
/// let (s_q, s_p) = (0.0, 0.5 * l);
/// let held = HeldGrasp::new(&engine, s_q, s_p)?;
/// // Where p is held nothing moves; elsewhere holding p can only stiffen the loop.
/// let at_p = held.compliance(s_p)?;
/// let free_p = engine.compliance(s_q, s_p)?.matrix;
/// assert!(at_p.norm() < 1e-9 * free_p.norm());
/// let s_r = 0.25 * l;
/// let (c, free) = (held.compliance(s_r)?, engine.compliance(s_q, s_r)?.matrix);
/// let n = engine.contour().at(s_r).normal;
/// assert!(n.dot(&(c * n)) > 0.0 && n.dot(&(c * n)) < n.dot(&(free * n)));
/// # Ok::<(), grasp_fem_linear::FemError>(())
/// ```
pub struct HeldGrasp<'a> {
    engine: &'a ExactEngine,
    s_q: f64,
    g_pp_inv: Matrix2<f64>,
    columns: [grasp_fem_linear::exact::ExactSolution<'a>; 2],
}

impl<'a> HeldGrasp<'a> {
    /// Both contacts held. `engine` must be in the `Point` model.
    ///
    /// # Errors
    /// The engine's errors (coincident contacts, non-finite arc lengths).
    pub fn new(engine: &'a ExactEngine, s_q: f64, s_p: f64) -> Result<Self, FemError> {
        use grasp_fem_linear::LinearEngine as _;
        let g_pp = engine.compliance(s_q, s_p)?.matrix;
        let g_pp_inv = g_pp.try_inverse().ok_or(FemError::NonFinite {
            name: "compliance at p",
            value: g_pp.determinant(),
        })?;
        let columns = [
            engine.solve_with_load(s_q, s_p, Vec2::new(1.0, 0.0))?,
            engine.solve_with_load(s_q, s_p, Vec2::new(0.0, 1.0))?,
        ];
        Ok(Self {
            engine,
            s_q,
            g_pp_inv,
            columns,
        })
    }

    /// C(r) (m/N) at arc length `s_r`.
    ///
    /// # Errors
    /// The engine's errors; [`FemError::CoincidentContacts`] at q.
    pub fn compliance(&self, s_r: f64) -> Result<Matrix2<f64>, FemError> {
        use grasp_fem_linear::LinearEngine as _;
        let g_rr = self.engine.compliance(self.s_q, s_r)?.matrix;
        let a = self.columns[0].displacement_at(s_r)?;
        let b = self.columns[1].displacement_at(s_r)?;
        // Column j of G(r, p): displacement at r under a unit force e_j at p.
        let g_rp = Matrix2::new(a.x, b.x, a.y, b.y);
        Ok(g_rr - g_rp * self.g_pp_inv * g_rp.transpose())
    }
}

/// The weakest push over `samples` boundary points for the grasp (s_q, s_p).
///
/// # Errors
/// The engine's errors at the contacts.
pub fn resistance(
    engine: &ExactEngine,
    s_q: f64,
    s_p: f64,
    push: f64,
    samples: usize,
) -> Result<Resistance, FemError> {
    let held = HeldGrasp::new(engine, s_q, s_p)?;
    let contour = engine.contour();
    let l = contour.perimeter();
    let mut worst = Resistance {
        work: f64::INFINITY,
        s: s_q,
        compliance: 0.0,
    };
    for k in 0..samples {
        let s = (s_q + (k as f64 + 0.5) * l / samples as f64) % l;
        let Ok(c) = held.compliance(s) else { continue };
        let n = contour.at(s).normal;
        let c_n = n.dot(&(c * n));
        if c_n.is_finite() && c_n > worst.compliance {
            worst = Resistance {
                work: push * push / (2.0 * c_n),
                s,
                compliance: c_n,
            };
        }
    }
    if !worst.work.is_finite() {
        worst.work = 0.0;
    }
    Ok(worst)
}

/// How far p can move along the boundary before the linear (G2) offset at `force` exceeds
/// `tolerance`: Δs = tol / (f |d(cross(u, B u) / |pq|)/ds|), the slope by a central difference
/// (step 1e-6 L) of `engine` (the grasp's contact model), capped at L / 2.
///
/// # Errors
/// The engine's errors at the shifted placements.
pub fn placement_tolerance(
    engine: &ExactEngine,
    g: &Grasp,
    force: f64,
    tolerance: f64,
) -> Result<f64, FemError> {
    use grasp_fem_linear::LinearEngine as _;
    let l = engine.contour().perimeter();
    let h = 1e-6 * l;
    let offset = |s: f64| -> Result<f64, FemError> {
        let b = engine.compliance(g.s_q, s)?;
        let u = b.direction();
        Ok(grasp_geom::cross(&u, &(b.matrix * u)) / (b.q - b.p).norm())
    };
    let rate = force * ((offset(g.s_p + h)? - offset(g.s_p - h)?) / (2.0 * h)).abs();
    let ds = tolerance / rate;
    Ok(if ds.is_finite() {
        ds.min(0.5 * l)
    } else {
        0.5 * l
    })
}

/// Scores every grasp of `atlas` (computed for `model`'s shape; its friction coefficient is the
/// one used for the strengths and the friction term) and orders them. `progress`
/// is called once per grasp done (from any thread); the result does not depend on the number
/// of threads.
///
/// # Errors
/// [`StrengthError::InvalidParameter`]; the first failure in atlas order.
///
/// ```
/// use grasp_fem_linear::{ContactModel, Material};
/// use grasp_fem_nonlinear::{NonlinearModel, Support};
/// use grasp_geom::{Circle, Contour, Vec2};
/// use grasp_synth::{AtlasParams, GraspAtlas, RankParams, StrengthParams, rank};
/// let ring = Contour::new(Circle::new(Vec2::zeros(), 4e-3)?)?;
/// let material = Material::new(1e6, 1e-4, 1e-4)?;
/// let atlas = GraspAtlas::compute(&ring, &material, 1.0, ContactModel::Point,
///     &AtlasParams::with_fingers(8))?;
/// let model = NonlinearModel::new(ring, material, 32, Support::Point)?;
/// let params = RankParams {
///     strength: StrengthParams { steps: 3, force_accuracy: 5e-2, ..Default::default() },
///     push_samples: 16,
///     ..Default::default()
/// };
/// let ranking = rank(&model, &atlas, &params, &|| ())?;
/// // Every grasp is ranked once, best first, each score in [0, 1].
/// assert_eq!(ranking.grasps.len(), atlas.grasps.len());
/// assert!(ranking.grasps.windows(2).all(|w| w[0].score >= w[1].score));
/// assert!(ranking.grasps.iter().all(|g| (0.0..=1.0).contains(&g.score)));
/// // The ring is symmetric under rotation: all its diametral grasps hold the same force.
/// let f0 = ranking.grasps[0].strength.force;
/// assert!(ranking.grasps.iter().all(|g| (g.strength.force / f0 - 1.0).abs() < 5e-2));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn rank(
    model: &NonlinearModel,
    atlas: &GraspAtlas,
    params: &RankParams,
    progress: &(dyn Fn() + Sync),
) -> Result<Ranking, StrengthError> {
    params.validate()?;
    let contour: &Contour = model.contour();
    let material: &Material = model.material();
    let l = contour.perimeter();
    let engine = ExactEngine::new(contour.clone(), *material, ContactModel::Point)
        .map_err(crate::SynthError::from)?;
    let push = params.push * l;
    let raw: Vec<Result<RankedGrasp, StrengthError>> = atlas
        .grasps
        .par_iter()
        .enumerate()
        .map(|(i, g)| {
            let st = strength(model, g.s_q, g.s_p, atlas.friction, &params.strength)?;
            let res = resistance(&engine, g.s_q, g.s_p, push, params.push_samples)
                .map_err(crate::SynthError::from)?;
            progress();
            Ok(RankedGrasp {
                grasp: i,
                s_q: g.s_q,
                s_p: g.s_p,
                q: g.q,
                p: g.p,
                strength: st,
                friction_margin: g.margin_p.min(g.margin_q),
                placement_tolerance: 0.0,
                stiffness: 1.0 / g.compliance,
                resistance: res,
                terms: [0.0; 5],
                score: 0.0,
            })
        })
        .collect();
    let mut grasps: Vec<RankedGrasp> = raw.into_iter().collect::<Result<_, _>>()?;
    let force = match params.force {
        Some(f) => f,
        None => {
            let mut f: Vec<f64> = grasps
                .iter()
                .map(|g| g.strength.force)
                .filter(|f| *f > 0.0)
                .collect();
            f.sort_by(f64::total_cmp);
            f.get(f.len() / 2)
                .copied()
                .unwrap_or(material.bending_stiffness() / (l * l))
        }
    };
    let own = ExactEngine::new(contour.clone(), *material, atlas.model)
        .map_err(crate::SynthError::from)?;
    for g in &mut grasps {
        g.placement_tolerance =
            placement_tolerance(&own, &atlas.grasps[g.grasp], force, params.offset_tolerance)
                .map_err(crate::SynthError::from)?;
    }
    let best = |f: &dyn Fn(&RankedGrasp) -> f64| grasps.iter().map(f).fold(0.0f64, f64::max);
    let max_strength = best(&|g| g.strength.force);
    let max_tol = best(&|g| g.placement_tolerance);
    let max_stiff = best(&|g| g.stiffness);
    let max_res = best(&|g| g.resistance.work);
    let cone = atlas.friction.atan();
    let ratio = |v: f64, m: f64| {
        if m > 0.0 && v.is_finite() {
            (v / m).clamp(0.0, 1.0)
        } else {
            0.0
        }
    };
    for g in &mut grasps {
        g.terms = [
            ratio(g.strength.force, max_strength),
            ratio(g.friction_margin, cone),
            ratio(g.placement_tolerance, max_tol),
            ratio(g.stiffness, max_stiff),
            ratio(g.resistance.work, max_res),
        ];
        let holds = g.strength.limited_by != StrengthLimit::ForceClosure
            && params.force.is_none_or(|f| g.strength.force >= f);
        g.score = if holds {
            g.terms.iter().product::<f64>().powf(0.2)
        } else {
            0.0
        };
    }
    grasps.sort_by(|a, b| b.score.total_cmp(&a.score).then(a.grasp.cmp(&b.grasp)));
    Ok(Ranking {
        force,
        force_required: params.force.is_some(),
        push,
        grasps,
    })
}
