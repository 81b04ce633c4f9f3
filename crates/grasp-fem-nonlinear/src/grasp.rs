//! Is a placement G(p, q) a grasp at a given force? (G1), (G2) and the deformed friction cones.

use grasp_geom::{FrictionCone, Vec2, cross};

use crate::error::NonlinearError;
use crate::newton::NewtonParams;
use crate::solution::Solution;
use crate::squeeze::{Squeeze, deformed_jet};

/// The (G2) offset, one definition for every model: the linear layer's
/// [`grasp_fem_linear::g2_offset`], cross(u, p̃ − p) / |pq|.
pub use grasp_fem_linear::g2_offset;

/// cross(u, d) for a unit u.
pub(crate) fn g2_offset_raw(u: Vec2, d: Vec2) -> f64 {
    cross(&u, &d)
}

/// Parameters of the grasp check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspParams {
    /// Friction coefficient μ at both contacts: the object's, given to [`GraspParams::new`].
    pub friction: f64,
    /// Largest distance of p̃ from the line pq, relative to |pq|, that still counts as "on the
    /// segment" for (G2). Default 1e-6 (a root of the (G2) residual is never exact in floating
    /// point; placements that are grasps by symmetry meet it to rounding).
    pub g2_tolerance: f64,
    /// The Newton solver used at each force.
    pub newton: NewtonParams,
}

impl GraspParams {
    /// The check for an object whose contacts have friction coefficient `friction` (μ is the
    /// object's, so it has no default), with the default (G2) tolerance and Newton solver.
    ///
    /// ```
    /// let params = grasp_fem_nonlinear::GraspParams::new(0.8);
    /// assert_eq!(params.friction, 0.8);
    /// assert_eq!(params.g2_tolerance, 1e-6);
    /// ```
    pub fn new(friction: f64) -> Self {
        Self {
            friction,
            g2_tolerance: 1e-6,
            newton: NewtonParams::default(),
        }
    }
}

/// The verdict and margins of one placement at one force. Angles in radians; a margin is
/// `atan μ` minus the angle between the inward normal and the force line, so it is ≥ 0 inside
/// the cone.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspCheck {
    /// (G1) margin at p on the undeformed shape.
    pub g1_margin_p: f64,
    /// (G1) margin at q on the undeformed shape.
    pub g1_margin_q: f64,
    /// The (G2) offset [`g2_offset`]: signed distance of p̃ from the line pq over |pq|
    /// ((G2) needs ≈ 0).
    pub g2_offset: f64,
    /// (p̃ − p)·u / |pq|: where p̃ sits along the segment ((G2) needs it in [0, 1)).
    pub g2_along: f64,
    /// Margin of segment p̃q in the friction cone at p̃ of the deformed shape.
    pub deformed_margin_p: f64,
    /// Margin of segment qp̃ in the friction cone at q of the deformed shape.
    pub deformed_margin_q: f64,
    /// Whether every condition holds.
    pub is_grasp: bool,
    /// The deformed equilibrium.
    pub solution: Solution,
}

/// What ends a placement's range of grasping forces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GraspLimit {
    /// Still a grasp at the largest force asked for.
    None,
    /// (G1) fails on the undeformed shape: not a grasp at any force.
    ForceClosure,
    /// p̃ leaves the line pq.
    OffSegment,
    /// p̃ reaches q.
    PastQ,
    /// Segment p̃q leaves a friction cone of the deformed shape.
    DeformedCone,
    /// The equilibrium path reaches a limit point.
    Stability,
}

/// The largest force up to which a placement stays a grasp.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceLimit {
    /// The force (N), to the bisection accuracy requested.
    pub force: f64,
    /// What fails just above it.
    pub limited_by: GraspLimit,
}

/// Margin of `dir` in the friction cone with axis `inward` (grasp_geom's cone; μ is validated
/// before any solve, and a degenerate normal counts as far outside).
fn cone_margin(mu: f64, inward: Vec2, dir: Vec2) -> f64 {
    match FrictionCone::new(Vec2::zeros(), inward, mu) {
        Ok(cone) => cone.margin(&dir),
        Err(_) => -std::f64::consts::PI,
    }
}

impl Squeeze {
    /// Solves at `force` (N) and checks the placement.
    ///
    /// # Errors
    /// [`NonlinearError::InvalidParameter`] for a bad friction coefficient or tolerance; the
    /// solver's errors.
    ///
    /// ```
    /// use grasp_fem_linear::Material;
    /// use grasp_fem_nonlinear::{GraspParams, NonlinearModel, Support};
    /// use grasp_geom::{Ellipse, Contour, Vec2};
    /// let oval = Contour::new(Ellipse::new(Vec2::zeros(), 6e-3, 4e-3)?)?;
    /// let material = Material::new(1e6, 1e-4, 1e-4)?;
    /// let model = NonlinearModel::new(oval, material, 96, Support::Point)?;
    /// let l = model.contour().perimeter();
    /// let params = GraspParams::new(0.5);
    /// let force = 0.5 * material.bending_stiffness() / (6e-3f64).powi(2);
    /// // The major axis is a grasp (mirror symmetry) ...
    /// assert!(model.squeeze(0.0, 0.5 * l)?.check_grasp(force, &params)?.is_grasp);
    /// // ... the chord from its end to an end of the minor axis is not: it leaves the cones.
    /// let check = model.squeeze(0.0, 0.25 * l)?.check_grasp(force, &params)?;
    /// assert!(!check.is_grasp && check.g1_margin_p.min(check.g1_margin_q) < 0.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn check_grasp(
        &self,
        force: f64,
        params: &GraspParams,
    ) -> Result<GraspCheck, NonlinearError> {
        validate(params)?;
        let sol = self.solve(force, &params.newton)?;
        Ok(self.grasp_of(sol, params))
    }

    /// Whether the deformed loop of `solution` passes through a finger, which the model does
    /// not prevent (it has no contact but at p and q) and a real finger would: the loop crosses
    /// the still finger's body (the ray from q along u) or the pushing finger's (the ray from
    /// p̃ along −u) away from the contacts themselves. Such a state is not physical.
    pub fn loop_crosses_fingers(&self, solution: &Solution) -> bool {
        let m = self.mesh.elements();
        let samples = 8 * m;
        let pts: Vec<(f64, Vec2)> = (0..=samples)
            .map(|k| {
                let u = k as f64 * m as f64 / samples as f64;
                (u, deformed_jet(self, &solution.dofs, u % m as f64).0)
            })
            .collect();
        let (q, _) = deformed_jet(self, &solution.dofs, self.u_q);
        let (p, _) = deformed_jet(self, &solution.dofs, self.u_p);
        let u = self.direction;
        let near = |a: f64, b: f64| {
            let d = (a - b).rem_euclid(m as f64);
            d.min(m as f64 - d) < 1.5
        };
        // A crossing of the ray o + t d (t > 0) by the segment a–b.
        let crosses = |o: Vec2, d: Vec2, a: Vec2, b: Vec2| {
            let (sa, sb) = (cross(&d, &(a - o)), cross(&d, &(b - o)));
            if (sa > 0.0) == (sb > 0.0) || sa == sb {
                return false;
            }
            let t = sa / (sa - sb);
            (a + t * (b - a) - o).dot(&d) > 0.0
        };
        pts.windows(2).any(|w| {
            let ((ua, a), (ub, b)) = (w[0], w[1]);
            (!near(ua, self.u_q) && !near(ub, self.u_q) && crosses(q, u, a, b))
                || (!near(ua, self.u_p) && !near(ub, self.u_p) && crosses(p, -u, a, b))
        })
    }

    /// Checks the placement on an equilibrium `sol` of this squeeze (from [`Squeeze::solve`],
    /// [`Squeeze::solve_from`] or [`Squeeze::solve_near`]): (G1) at rest and on the deformed
    /// contact tangents, the (G2) offset against `params.g2_tolerance`, and where p̃ sits
    /// along pq. `params.newton` is not used.
    pub fn grasp_of(&self, sol: Solution, params: &GraspParams) -> GraspCheck {
        let mu = params.friction;
        let o = self.mesh.orientation();
        let inward = |ru: Vec2| o * Vec2::new(-ru.y, ru.x);
        let u = self.direction;
        let rp0 = self.mesh.jet(self.u_p).d1;
        let rq0 = self.mesh.jet(self.u_q).d1;
        let g1_margin_p = cone_margin(mu, inward(rp0), u);
        let g1_margin_q = cone_margin(mu, inward(rq0), -u);
        let (p_def, rp) = deformed_jet(self, &sol.dofs, self.u_p);
        let (q_def, rq) = deformed_jet(self, &sol.dofs, self.u_q);
        let pq = (self.q_hat - self.p_hat).norm();
        let g2_offset = g2_offset(self.p_hat, self.q_hat, p_def);
        let g2_along = (p_def - self.p_hat).dot(&u) / pq;
        let seg = q_def - p_def;
        let deformed_margin_p = cone_margin(mu, inward(rp), seg);
        let deformed_margin_q = cone_margin(mu, inward(rq), -seg);
        let is_grasp = g1_margin_p >= 0.0
            && g1_margin_q >= 0.0
            && g2_offset.abs() <= params.g2_tolerance
            && (0.0..1.0).contains(&g2_along)
            && deformed_margin_p >= 0.0
            && deformed_margin_q >= 0.0;
        GraspCheck {
            g1_margin_p,
            g1_margin_q,
            g2_offset,
            g2_along,
            deformed_margin_p,
            deformed_margin_q,
            is_grasp,
            solution: sol,
        }
    }

    /// The largest force in (0, `f_max`] up to which the placement stays a grasp, by
    /// continuation in f over `steps` equal increments, then `bisections` halvings of the first
    /// failing increment.
    ///
    /// # Errors
    /// [`NonlinearError::InvalidForce`] for a bad `f_max`, [`NonlinearError::InvalidParameter`];
    /// solver failures other than a limit point (which ends the range instead).
    pub fn max_grasp_force(
        &self,
        f_max: f64,
        steps: usize,
        bisections: usize,
        params: &GraspParams,
    ) -> Result<ForceLimit, NonlinearError> {
        validate(params)?;
        if !(f_max.is_finite() && f_max > 0.0) {
            return Err(NonlinearError::InvalidForce { value: f_max });
        }
        if steps == 0 {
            return Err(NonlinearError::InvalidParameter {
                name: "steps",
                value: 0.0,
            });
        }
        let rest = self.rest_solution();
        let first = self.grasp_of(rest.clone(), params);
        if first.g1_margin_p < 0.0 || first.g1_margin_q < 0.0 {
            return Ok(ForceLimit {
                force: 0.0,
                limited_by: GraspLimit::ForceClosure,
            });
        }
        let verdict = |c: &GraspCheck| -> GraspLimit {
            if c.g2_offset.abs() > params.g2_tolerance {
                GraspLimit::OffSegment
            } else if !(0.0..1.0).contains(&c.g2_along) {
                GraspLimit::PastQ
            } else if c.deformed_margin_p < 0.0 || c.deformed_margin_q < 0.0 {
                GraspLimit::DeformedCone
            } else {
                GraspLimit::None
            }
        };
        let attempt = |from: &Solution, f: f64| -> Result<Option<GraspCheck>, NonlinearError> {
            match self.solve_from(from, f, &params.newton) {
                Ok(s) => Ok(Some(self.grasp_of(s, params))),
                Err(NonlinearError::LimitPoint { .. }) => Ok(None),
                Err(e) => Err(e),
            }
        };
        let mut good = rest;
        for k in 1..=steps {
            let f = f_max * k as f64 / steps as f64;
            let (fail, check) = match attempt(&good, f)? {
                Some(c) => (verdict(&c), Some(c)),
                None => (GraspLimit::Stability, None),
            };
            if fail == GraspLimit::None {
                good = check.map(|c| c.solution).unwrap_or(good);
                continue;
            }
            // Bisect between the last good force and f.
            let (mut lo, mut hi, mut why) = (good.force, f, fail);
            for _ in 0..bisections {
                let mid = 0.5 * (lo + hi);
                match attempt(&good, mid)? {
                    Some(c) if verdict(&c) == GraspLimit::None => {
                        lo = mid;
                        good = c.solution;
                    }
                    Some(c) => {
                        hi = mid;
                        why = verdict(&c);
                    }
                    None => {
                        hi = mid;
                        why = GraspLimit::Stability;
                    }
                }
            }
            return Ok(ForceLimit {
                force: lo,
                limited_by: why,
            });
        }
        Ok(ForceLimit {
            force: f_max,
            limited_by: GraspLimit::None,
        })
    }
}

/// The placement nearest to a given p at which (G2) holds exactly at a given force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearestGrasp {
    /// Arc length of the root p (wrapped into `[0, L)`).
    pub s_p: f64,
    /// Its shift from the given p along the curve (signed, in arc length).
    pub shift: f64,
    /// The (G2) offset at the root (≈ 0: the secant's last value).
    pub offset: f64,
    /// Solves used.
    pub solves: usize,
}

impl crate::NonlinearModel {
    /// Tracks the root in s_p of the (G2) offset at `force`, from the placement (s_q, s_p), by
    /// the secant method (each evaluation is a full nonlinear solve along the path). `None`
    /// when it leaves `max_shift` (arc length) or does not converge in 20 solves; a solver
    /// failure at a trial placement is returned as the error.
    ///
    /// # Errors
    /// As [`crate::NonlinearModel::squeeze`] and [`Squeeze::solve`].
    pub fn nearest_grasp(
        &self,
        s_q: f64,
        s_p: f64,
        force: f64,
        params: &GraspParams,
        max_shift: f64,
    ) -> Result<Option<NearestGrasp>, NonlinearError> {
        let l = self.contour().perimeter();
        let mut solves = 0;
        let mut offset = |s: f64| -> Result<f64, NonlinearError> {
            solves += 1;
            let sq = self.squeeze(s_q, s)?;
            let sol = sq.solve(force, &params.newton)?;
            Ok(g2_offset(sol.p, sol.q, sol.p_tilde))
        };
        let (mut a, mut fa) = (s_p, offset(s_p)?);
        let mut b = s_p + 0.25 * l / self.elements() as f64;
        let mut fb = offset(b)?;
        for _ in 0..18 {
            if fb == 0.0 || (b - a).abs() <= 1e-12 * l {
                break;
            }
            if fb == fa {
                return Ok(None);
            }
            let c = b - fb * (b - a) / (fb - fa);
            if !c.is_finite() || (c - s_p).abs() > max_shift {
                return Ok(None);
            }
            (a, fa) = (b, fb);
            b = c;
            fb = offset(b)?;
        }
        if (b - a).abs() > 1e-9 * l && fb != 0.0 {
            return Ok(None);
        }
        Ok(Some(NearestGrasp {
            s_p: self.contour().wrap(b),
            shift: b - s_p,
            offset: fb,
            solves,
        }))
    }
}

pub(crate) fn validate(params: &GraspParams) -> Result<(), NonlinearError> {
    if !(params.friction.is_finite() && params.friction >= 0.0) {
        return Err(NonlinearError::InvalidParameter {
            name: "friction",
            value: params.friction,
        });
    }
    if !(params.g2_tolerance.is_finite() && params.g2_tolerance >= 0.0) {
        return Err(NonlinearError::InvalidParameter {
            name: "g2_tolerance",
            value: params.g2_tolerance,
        });
    }
    params.newton.validate()
}
