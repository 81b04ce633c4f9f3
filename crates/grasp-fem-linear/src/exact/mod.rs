//! The exact curved-beam engine: the unit-load (complementary energy) solution of the paper's
//! linear rod, with no mesh and no discretisation error; see `docs/mechanics.md`, section 3.
//!
//! The loop is cut at the still contact q into two arcs, q → p and p → q, each a curved
//! cantilever clamped at q. Each arc's 3 × 3 flexibility at p (couple and force) is made of the
//! arc integrals of 1, x, y, x², xy, y² (bending, over EI) and t_x², t_x t_y, t_y² (stretching,
//! over EA); the two arcs act in parallel at p. The integrals come from per-piece
//! Gauss–Legendre quadrature (accurate to rounding) held as double-double prefix sums, so any
//! pair of arc lengths costs O(1) and a short arc keeps full relative precision.
//!
//! - [`ExactEngine`]: the shape, material and contact model; implements [`LinearEngine`];
//!   [`ExactEngine::solve`] gives the whole displacement field ([`ExactSolution`]).
//! - [`ExactGrid`]: a table at N evenly spaced arc lengths; compliance of a grid pair in O(1)
//!   with no curve evaluation, and the (G2) residual of all N² pairs at a few ns each.

mod dd;
mod grid;
mod moments;
mod solution;

use grasp_geom::quadrature::gauss_legendre_on;
use grasp_geom::{Contour, CurvePoint, ParametricCurve, Vec2};
use nalgebra::Matrix2;

use crate::{Compliance, ContactModel, EngineKind, FemError, FixedFinger, LinearEngine, Material};
use moments::{DdMoments, Moments, Sym3};

pub use grid::ExactGrid;
pub use solution::ExactSolution;

pub use crate::MIN_SEPARATION;

/// Relative rounding error (in units of f64 ε) assumed for B by [`ExactEngine::g2_sine_error_bound`];
/// see `docs/mechanics.md`, section 3.6.
const B_ERROR_ULPS: f64 = 512.0;

/// The exact linear engine for one shape, material and contact model.
///
/// The engine owns its [`Contour`] (pass a clone if the caller keeps one); arc lengths in every
/// method refer to it. Construction integrates the curve once (O(number of pieces)); each pair
/// then costs two partial-piece quadratures and a few dozen flops.
///
/// ```
/// use grasp_fem_linear::exact::ExactEngine;
/// use grasp_fem_linear::{ContactModel, LinearEngine, Material};
/// use grasp_geom::{Circle, Contour, Vec2};
/// let r = 0.01;
/// let contour = Contour::new(Circle::new(Vec2::zeros(), r)?)?;
/// let material = Material::new(1e6, 1e-3, 1e-4)?;
/// let engine = ExactEngine::new(contour, material, ContactModel::Clamped)?;
/// // Squeeze a ring across a diameter: δ = (π/4 − 2/π) P R³/EI + (π/4) P R/EA.
/// let c = engine.compliance(0.0, std::f64::consts::PI * r)?;
/// let (ei, ea) = (material.bending_stiffness(), material.axial_stiffness());
/// let pi = std::f64::consts::PI;
/// let want = (pi / 4.0 - 2.0 / pi) * r.powi(3) / ei + pi / 4.0 * r / ea;
/// let u = c.direction();
/// assert!(((c.matrix * u).dot(&u) / want - 1.0).abs() < 1e-12);
/// assert!(c.g2_sine().abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct ExactEngine {
    contour: Contour,
    material: Material,
    model: ContactModel,
    /// EI (N m²).
    bending: f64,
    /// λ = EI/EA = h²/12 (m²).
    lambda: f64,
    /// prefix[k]: moments of pieces 0..k about the origin; `pieces + 1` entries.
    prefix: Vec<DdMoments>,
    /// Length-weighted centroid of the loop.
    centroid: Vec2,
    /// Inverse of EI times the loop's flexibility about the centroid.
    g_inv: Sym3,
}

/// A point of the curve located once: arc length, parameter, piece, position, tangent.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Located {
    pub(crate) s: f64,
    pub(crate) u: f64,
    pub(crate) piece: usize,
    pub(crate) position: Vec2,
    pub(crate) tangent: Vec2,
    /// The whole frame, exactly as [`Contour::at`] gives it at `s`.
    pub(crate) point: CurvePoint,
}

impl ExactEngine {
    /// The engine for `contour` (taken by value, see [`ExactEngine::contour`]), `material` and
    /// `model`.
    ///
    /// # Errors
    /// [`FemError::InvalidMaterial`] for a bad material; [`FemError::Singular`] if the loop's
    /// flexibility is not positive definite (impossible for a valid contour, kept as a guard).
    pub fn new(
        contour: Contour,
        material: Material,
        model: ContactModel,
    ) -> Result<Self, FemError> {
        material.validate()?;
        let bending = material.bending_stiffness();
        let lambda = bending / material.axial_stiffness();
        if !(bending.is_finite() && bending > 0.0 && lambda.is_finite() && lambda > 0.0) {
            return Err(FemError::InvalidMaterial {
                name: "height",
                value: material.height,
            });
        }
        let mut engine = Self {
            contour,
            material,
            model,
            bending,
            lambda,
            prefix: Vec::new(),
            centroid: Vec2::zeros(),
            g_inv: [0.0; 6],
        };
        let pieces = engine.contour.pieces().to_vec();
        let mut prefix = Vec::with_capacity(pieces.len() + 1);
        let mut acc = DdMoments::default();
        prefix.push(acc);
        for p in &pieces {
            acc = acc.add(&engine.segment(p.u0, p.u1));
            prefix.push(acc);
        }
        engine.prefix = prefix;
        let total = engine.total();
        let centroid = total.first_moment() / total.length();
        let about_g = total.about(centroid).flexibility(lambda);
        engine.g_inv = moments::spd_inverse(&about_g).ok_or(FemError::Singular {
            what: "loop flexibility",
        })?;
        engine.centroid = centroid;
        Ok(engine)
    }

    /// The contour (arc lengths refer to it).
    pub fn contour(&self) -> &Contour {
        &self.contour
    }

    /// The material.
    pub fn material(&self) -> &Material {
        &self.material
    }

    /// The contact model.
    pub fn contact_model(&self) -> ContactModel {
        self.model
    }

    /// Moments of the whole loop about the origin.
    fn total(&self) -> DdMoments {
        *self.prefix.last().expect("prefix has pieces + 1 entries")
    }

    /// Moments of the parameter interval `[ua, ub]` (inside one piece) about the origin.
    pub(crate) fn segment(&self, ua: f64, ub: f64) -> DdMoments {
        let curve = self.contour.curve();
        if ub <= ua {
            return DdMoments::default();
        }
        // Centre on the interval's start so that the double sums carry only the arc's own size.
        // Position and σ' only: the same sums as the jet's (`position_velocity`), bit for bit.
        let c = curve.position_velocity(ua).0;
        let mut m = Moments::default();
        for (u, w) in gauss_legendre_on(ua, ub) {
            let (position, d1) = curve.position_velocity(u);
            let v = d1.norm();
            m.accumulate(w * v, position - c, d1 / v);
        }
        DdMoments::from_about(&m, c)
    }

    /// Locates arc length `s` (wrapped into [0, L)).
    ///
    /// # Errors
    /// [`FemError::NonFinite`] naming `name`.
    pub(crate) fn locate(&self, name: &'static str, s: f64) -> Result<Located, FemError> {
        if !s.is_finite() {
            return Err(FemError::NonFinite { name, value: s });
        }
        let s = self.contour.wrap(s);
        let u = self.contour.param_at(s);
        let piece = self.piece_of(s, u);
        let point = self
            .contour
            .point_from_jet(s, u, &self.contour.curve().jet(u));
        Ok(Located {
            s,
            u,
            piece,
            position: point.position,
            tangent: point.tangent,
            point,
        })
    }

    /// The [`Located`] of a point of this contour as [`Contour::at`] gave it (no inversion of
    /// arc length: the same values as [`Self::locate`] at `point.s`).
    fn located_from(&self, point: &CurvePoint) -> Located {
        Located {
            s: point.s,
            u: point.u,
            piece: self.piece_of(point.s, point.u),
            position: point.position,
            tangent: point.tangent,
            point: *point,
        }
    }

    /// [`LinearEngine::fixed_finger`] for a still contact q already located on this engine's
    /// contour (`q` as [`Contour::at`], or [`ExactGrid::point`], gives it): the same finger,
    /// without inverting arc length again. A point of another curve gives that point's
    /// answers on this one, so pass only points of [`Self::contour`].
    ///
    /// ```
    /// use grasp_fem_linear::exact::ExactEngine;
    /// use grasp_fem_linear::{ContactModel, FixedFinger, LinearEngine, Material};
    /// use grasp_geom::{Contour, Ellipse, Vec2};
    /// let oval = Contour::new(Ellipse::new(Vec2::zeros(), 6e-3, 4e-3)?)?;
    /// let engine = ExactEngine::new(oval, Material::new(1e6, 1e-4, 1e-4)?, ContactModel::Clamped)?;
    /// let l = engine.contour().perimeter();
    /// let q = engine.contour().at(0.1 * l);
    /// let (a, b) = (engine.finger_at(&q), engine.fixed_finger(0.1 * l)?);
    /// assert_eq!(a.compliance(0.6 * l)?, b.compliance(0.6 * l)?);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn finger_at(&self, q: &CurvePoint) -> ExactFinger<'_> {
        ExactFinger {
            engine: self,
            q: self.located_from(q),
            parts: QParts::default(),
        }
    }

    /// The piece holding parameter `u` near arc length `s` (agrees with `u`, which decides).
    fn piece_of(&self, s: f64, u: f64) -> usize {
        let pieces = self.contour.pieces();
        let mut k = self.contour.piece_index_at_arc_length(s);
        while k > 0 && u < pieces[k].u0 {
            k -= 1;
        }
        while k + 1 < pieces.len() && u > pieces[k].u1 {
            k += 1;
        }
        k
    }

    /// Moments about the origin of the forward arc from `a` to `b` (empty when they coincide).
    pub(crate) fn arc(&self, a: &Located, b: &Located) -> DdMoments {
        self.arc_with(a, b, || self.tail(a), || self.head(b))
    }

    /// Moments of the rest of `a`'s piece after it (the first partial piece of an arc from a).
    fn tail(&self, a: &Located) -> DdMoments {
        self.segment(a.u, self.contour.pieces()[a.piece].u1)
    }

    /// Moments of `b`'s piece before it (the last partial piece of an arc to b).
    fn head(&self, b: &Located) -> DdMoments {
        self.segment(self.contour.pieces()[b.piece].u0, b.u)
    }

    /// [`Self::arc`] with `a`'s tail and `b`'s head supplied (asked only if the arc leaves
    /// a's piece), so that a fixed end's partial piece is integrated once, not per pair.
    fn arc_with(
        &self,
        a: &Located,
        b: &Located,
        tail: impl FnOnce() -> DdMoments,
        head: impl FnOnce() -> DdMoments,
    ) -> DdMoments {
        if a.piece == b.piece && b.u >= a.u {
            return self.segment(a.u, b.u);
        }
        let tail = tail();
        let head = head();
        let middle = if b.piece > a.piece {
            self.prefix[b.piece].sub(&self.prefix[a.piece + 1])
        } else {
            // Wraps through s = 0 (or goes all the way round inside one piece).
            self.total()
                .sub(&self.prefix[a.piece + 1])
                .add(&self.prefix[b.piece])
        };
        tail.add(&middle).add(&head)
    }

    /// Forward arc length from `a` to `b`, in [0, L).
    pub(crate) fn forward_length(&self, a: &Located, b: &Located) -> f64 {
        self.contour.wrap(b.s - a.s)
    }

    /// Inverse of EI × the loop's flexibility about `p`.
    pub(crate) fn loop_inverse(&self, p: Vec2) -> Sym3 {
        moments::loop_inverse_at(&self.g_inv, self.centroid - p)
    }

    /// EI × the flexibility (about p) of the shorter of the two arcs between q and p, and
    /// whether that arc is q → p ("arc A").
    pub(crate) fn shorter_arc(&self, q: &Located, p: &Located) -> (Sym3, bool) {
        self.shorter_arc_with(q, p, None)
    }

    /// [`Self::shorter_arc`] with q's tail and head ([`Self::tail`], [`Self::head`]) given,
    /// if known: the same values, so the same result bit for bit.
    fn shorter_arc_with(&self, q: &Located, p: &Located, q_parts: Option<&QParts>) -> (Sym3, bool) {
        let len_a = self.forward_length(q, p);
        let a_is_shorter = len_a <= 0.5 * self.contour.perimeter();
        let dd = match (a_is_shorter, q_parts) {
            (true, Some(parts)) => self.arc_with(q, p, || parts.tail(self, q), || self.head(p)),
            (false, Some(parts)) => self.arc_with(p, q, || self.tail(p), || parts.head(self, q)),
            (true, None) => self.arc(q, p),
            (false, None) => self.arc(p, q),
        };
        (dd.about(p.position).flexibility(self.lambda), a_is_shorter)
    }

    /// Checks that two located contacts are distinct.
    pub(crate) fn check_distinct(&self, q: &Located, p: &Located) -> Result<(), FemError> {
        let l = self.contour.perimeter();
        let gap = self.forward_length(q, p);
        if gap.min(l - gap) <= MIN_SEPARATION * l || q.position == p.position {
            return Err(FemError::CoincidentContacts { s_q: q.s, s_p: p.s });
        }
        Ok(())
    }

    /// EI × the full 3 × 3 compliance at p in (C, F_x, F_y), with the shorter arc's data.
    pub(crate) fn full_compliance(&self, q: &Located, p: &Located) -> (Sym3, Sym3, bool, Sym3) {
        let (d, a_short) = self.shorter_arc(q, p);
        let z = self.loop_inverse(p.position);
        (moments::parallel(&d, &z), d, a_short, z)
    }

    /// Compliance of the located pair.
    pub(crate) fn compliance_located(
        &self,
        q: &Located,
        p: &Located,
    ) -> Result<Compliance, FemError> {
        self.check_distinct(q, p)?;
        let (s, _, _, _) = self.full_compliance(q, p);
        build_compliance(
            q.s,
            p.s,
            q.position,
            p.position,
            &s,
            self.model,
            self.bending,
        )
    }

    /// The full linear solution for the squeeze of magnitude `force` along u = (q − p)/|q − p|.
    ///
    /// # Errors
    /// [`FemError::NonFinite`] for a bad arc length, [`FemError::InvalidForce`] unless `force` is
    /// finite and positive, [`FemError::CoincidentContacts`] when p = q.
    ///
    /// ```
    /// use grasp_fem_linear::exact::ExactEngine;
    /// use grasp_fem_linear::{ContactModel, Material};
    /// use grasp_geom::{Contour, Ellipse, Vec2};
    /// let contour = Contour::new(Ellipse::new(Vec2::zeros(), 0.03, 0.02)?)?;
    /// let engine = ExactEngine::new(contour, Material::new(1e6, 1e-3, 1e-4)?, ContactModel::Point)?;
    /// let l = engine.contour().perimeter();
    /// let sol = engine.solve(0.25 * l, 0.75 * l, 1e-4)?;
    /// // Clapeyron: the strain energy is half the work of the load on its own displacement.
    /// let work = 0.5 * sol.load().dot(&sol.displacement_p());
    /// assert!((sol.strain_energy() / work - 1.0).abs() < 1e-12);
    /// // q does not move; p moves toward q.
    /// assert!(sol.displacement_at(0.25 * l)?.norm() < 1e-15);
    /// assert!(sol.displacement_p().dot(&sol.load()) > 0.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn solve(&self, s_q: f64, s_p: f64, force: f64) -> Result<ExactSolution<'_>, FemError> {
        if !(force.is_finite() && force > 0.0) {
            return Err(FemError::InvalidForce { value: force });
        }
        let q = self.locate("s_q", s_q)?;
        let p = self.locate("s_p", s_p)?;
        self.check_distinct(&q, &p)?;
        let u = (q.position - p.position).normalize();
        ExactSolution::new(self, q, p, force * u)
    }

    /// As [`ExactEngine::solve`] with an arbitrary force vector `load` (N) at p and −`load` at q.
    ///
    /// # Errors
    /// As [`ExactEngine::solve`]; [`FemError::NonFinite`] for a non-finite load component.
    ///
    /// ```
    /// use grasp_fem_linear::exact::ExactEngine;
    /// use grasp_fem_linear::{ContactModel, Material};
    /// use grasp_geom::{Contour, Ellipse, Vec2};
    /// let oval = Contour::new(Ellipse::new(Vec2::zeros(), 6e-3, 4e-3)?)?;
    /// let engine = ExactEngine::new(oval, Material::new(1e6, 1e-4, 1e-4)?, ContactModel::Point)?;
    /// let l = engine.contour().perimeter();
    /// let (s_q, s_p, s_r) = (0.1 * l, 0.6 * l, 0.3 * l);
    /// // Linear elasticity: the response to a sum of loads is the sum of the responses.
    /// let at = |load: Vec2| engine.solve_with_load(s_q, s_p, load)?.displacement_at(s_r);
    /// let (x, y) = (at(Vec2::new(1e-3, 0.0))?, at(Vec2::new(0.0, 2e-3))?);
    /// let both = at(Vec2::new(1e-3, 2e-3))?;
    /// assert!((both - (x + y)).norm() <= 1e-12 * both.norm());
    /// assert!(engine.solve_with_load(s_q, s_p, Vec2::new(f64::NAN, 0.0)).is_err());
    /// # Ok::<(), grasp_fem_linear::FemError>(())
    /// ```
    pub fn solve_with_load(
        &self,
        s_q: f64,
        s_p: f64,
        load: Vec2,
    ) -> Result<ExactSolution<'_>, FemError> {
        for (name, value) in [("load.x", load.x), ("load.y", load.y)] {
            if !value.is_finite() {
                return Err(FemError::NonFinite { name, value });
            }
        }
        let q = self.locate("s_q", s_q)?;
        let p = self.locate("s_p", s_p)?;
        self.check_distinct(&q, &p)?;
        ExactSolution::new(self, q, p, load)
    }

    /// A table at `n` evenly spaced arc lengths s_i = i L / n for O(1) grid pairs and the chart.
    ///
    /// # Errors
    /// [`FemError::TooFewElements`] for `n < 2`.
    ///
    /// ```
    /// use grasp_fem_linear::exact::ExactEngine;
    /// use grasp_fem_linear::{ContactModel, LinearEngine, Material};
    /// use grasp_geom::{Contour, Ellipse, Vec2};
    /// let oval = Contour::new(Ellipse::new(Vec2::zeros(), 6e-3, 4e-3)?)?;
    /// let engine = ExactEngine::new(oval, Material::new(1e6, 1e-4, 1e-4)?, ContactModel::Clamped)?;
    /// let grid = engine.grid(40)?;
    /// // A grid pair answers as the general query at the same arc lengths, from tables alone.
    /// for (i_q, i_p) in [(0, 20), (3, 17), (39, 11)] {
    ///     let a = grid.compliance(i_q, i_p)?.matrix;
    ///     let b = engine.compliance(grid.arc_length(i_q), grid.arc_length(i_p))?.matrix;
    ///     assert!((a - b).norm() <= 1e-10 * b.norm(), "{a} {b}");
    /// }
    /// assert!(grid.compliance(5, 45).is_err()); // the same point, modulo n
    /// # Ok::<(), grasp_fem_linear::FemError>(())
    /// ```
    pub fn grid(&self, n: usize) -> Result<ExactGrid, FemError> {
        ExactGrid::new(self, n)
    }

    /// Error bound of [`Compliance::g2_sine`] for one computed compliance: the relative rounding
    /// error assumed for B (512 ε) times ‖B‖_F / |B u| (`docs/mechanics.md`, section 3.6).
    pub fn g2_sine_error_estimate(&self, c: &Compliance) -> f64 {
        let bu = (c.matrix * c.direction()).norm();
        let ratio = c.matrix.norm() / bu;
        let bound = B_ERROR_ULPS * f64::EPSILON * ratio;
        if bound.is_finite() { bound } else { 1.0 }
    }

    pub(crate) fn bending(&self) -> f64 {
        self.bending
    }

    pub(crate) fn lambda(&self) -> f64 {
        self.lambda
    }
}

/// Assembles a [`Compliance`] from EI × the 3 × 3 compliance at p.
pub(crate) fn build_compliance(
    s_q: f64,
    s_p: f64,
    q: Vec2,
    p: Vec2,
    s: &Sym3,
    model: ContactModel,
    bending: f64,
) -> Result<Compliance, FemError> {
    let (b, cp) = moments::reduce(s, model).ok_or(FemError::Singular {
        what: "rotation at p",
    })?;
    let matrix = Matrix2::new(b[0], b[1], b[1], b[2]) / bending;
    let couple_p = Vec2::new(cp[0], cp[1]);
    // Moment balance about q: (p − q) × F + C_p + C_q = 0.
    let d = p - q;
    let couple_q = -couple_p + Vec2::new(d.y, -d.x);
    let finite = matrix.iter().all(|v| v.is_finite()) && couple_p.iter().all(|v| v.is_finite());
    if !finite {
        return Err(FemError::Singular {
            what: "pair compliance",
        });
    }
    Ok(Compliance {
        s_q,
        s_p,
        q,
        p,
        matrix,
        couple_q,
        couple_p,
    })
}

impl LinearEngine for ExactEngine {
    fn contour(&self) -> &Contour {
        &self.contour
    }

    fn material(&self) -> &Material {
        &self.material
    }

    fn contact_model(&self) -> ContactModel {
        self.model
    }

    fn kind(&self) -> EngineKind {
        EngineKind::Exact
    }

    /// 512 ε × 64: [`ExactEngine::g2_sine_error_estimate`] for every pair whose squeeze
    /// compliance |B u| is at least 1/64 of ‖B‖_F (every pair with u within the friction cone of a
    /// thin loop in practice; see `docs/mechanics.md`, section 3.6).
    fn g2_sine_error_bound(&self) -> f64 {
        B_ERROR_ULPS * f64::EPSILON * 64.0
    }

    fn fixed_finger(&self, s_q: f64) -> Result<Box<dyn FixedFinger + '_>, FemError> {
        Ok(Box::new(ExactFinger {
            engine: self,
            q: self.locate("s_q", s_q)?,
            parts: QParts::default(),
        }))
    }

    fn compliance(&self, s_q: f64, s_p: f64) -> Result<Compliance, FemError> {
        let q = self.locate("s_q", s_q)?;
        let p = self.locate("s_p", s_p)?;
        self.compliance_located(&q, &p)
    }
}

/// q's partial piece on either side, integrated on first use and kept for every p.
#[derive(Debug, Clone, Default)]
struct QParts {
    tail: std::sync::OnceLock<DdMoments>,
    head: std::sync::OnceLock<DdMoments>,
}

impl QParts {
    fn tail(&self, engine: &ExactEngine, q: &Located) -> DdMoments {
        *self.tail.get_or_init(|| engine.tail(q))
    }

    fn head(&self, engine: &ExactEngine, q: &Located) -> DdMoments {
        *self.head.get_or_init(|| engine.head(q))
    }
}

/// [`ExactEngine`] prepared for one still contact q (q is located once, and the partial
/// pieces next to it are integrated once).
#[derive(Debug, Clone)]
pub struct ExactFinger<'a> {
    engine: &'a ExactEngine,
    q: Located,
    parts: QParts,
}

impl ExactFinger<'_> {
    /// q's frame, as [`Contour::at`] gives it at s_q.
    pub fn q_point(&self) -> &CurvePoint {
        &self.q.point
    }

    /// [`FixedFinger::compliance`] and p's frame (as [`Contour::at`] gives it at `s_p`), which
    /// locating p computes anyway.
    ///
    /// # Errors
    /// As [`FixedFinger::compliance`].
    pub fn compliance_with_point(&self, s_p: f64) -> Result<(Compliance, CurvePoint), FemError> {
        let p = self.engine.locate("s_p", s_p)?;
        Ok((self.compliance_located(&p)?, p.point))
    }

    fn compliance_located(&self, p: &Located) -> Result<Compliance, FemError> {
        let (engine, q) = (self.engine, &self.q);
        engine.check_distinct(q, p)?;
        // As `ExactEngine::compliance_located`, with q's partial pieces kept.
        let (d, _) = engine.shorter_arc_with(q, p, Some(&self.parts));
        let s = moments::parallel(&d, &engine.loop_inverse(p.position));
        build_compliance(
            q.s,
            p.s,
            q.position,
            p.position,
            &s,
            engine.model,
            engine.bending,
        )
    }
}

impl FixedFinger for ExactFinger<'_> {
    fn s_q(&self) -> f64 {
        self.q.s
    }

    fn compliance(&self, s_p: f64) -> Result<Compliance, FemError> {
        let p = self.engine.locate("s_p", s_p)?;
        self.compliance_located(&p)
    }
}
