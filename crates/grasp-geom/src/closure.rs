//! Force closure (G1) of a two-finger placement, and the arcs of p that close with a fixed q.
//!
//! # The test
//! G(p, q) satisfies (G1) when the segment pq lies in both friction cones: the direction q − p
//! in the cone at p and p − q in the cone at q (Nguyen's two-finger condition). Each cone is
//! measured by its angular margin (half-angle atan μ minus the angle between the direction and
//! the inward normal, see [`FrictionCone::margin`](crate::FrictionCone::margin)); (G1) holds iff
//! g = min(margin_p, margin_q) ≥ 0. A margin vanishes exactly when the segment lies on a cone
//! edge, i.e. on a root of the paper's (q − p) × e(p) = 0 (or the same at q), so the end points
//! of the (G1) arcs are the roots of g.
//!
//! # Finding every arc for a fixed q (paper, Section IV-A)
//! p runs over the curve as s = s_q + τ, τ ∈ (0, L). As p → q the chord becomes tangent and
//! g → atan μ − π/2 < 0, so q is never in an arc and no arc wraps over it. The curve is first
//! split at its inflections into monotone pieces, and these into grid intervals on which the
//! tangent turns by at most [`MAX_GRID_TURN`] (measured by quadrature of κ ds, which also fixes
//! the 2π ambiguity of the tangent angle). On such an interval the absolute turning between two
//! points is exactly the difference of their tangent angles. Then:
//!
//! * **No root pair is missed.** If g has the same sign at both ends of [a, b] and has roots
//!   inside, g must travel to zero and back, so its total variation on [a, b] is at least
//!   |g(a)| + |g(b)|. With θ_p the angle between n(p) and q − p, |dθ_p/ds| ≤ |κ| + |dφ/ds|,
//!   where φ is the direction of q − p and |dφ/ds| = |sin∠(t(p), q − p)| / |q − p| ≤ D with
//!   D = 1/d_min (d_min ≥ (|q − p(a)| + |q − p(b)| − (b − a))/2, since |q − p(s)| is
//!   1-Lipschitz), or, near q, D = tan β / τ_min, β being the absolute turning between p and q
//!   (the chord is a positive combination of tangents within β of t(p), so it makes an angle of
//!   at most β with ±t(p) and is at least τ cos β long). The margin at q varies only through φ.
//!   Hence TV(g) ≤ turning(a, b) + 2 (b − a) D. Intervals where this bound is below
//!   |g(a)| + |g(b)| are certified root-free; the others are bisected.
//! * **Near q** g ≤ atan μ − π/2 + β < 0 while β < π/2 − atan μ, which certifies the
//!   neighbourhood of q directly (the D bound alone would force ever finer intervals there).
//! * **Roots.** An interval with a sign change is bisected (its same-sign half is certified as
//!   above) down to [`ROOT_TOLERANCE`] × L; the root is its midpoint.
//!
//! So every part of (0, L) is either certified or lies within a final interval of width
//! 2e-13 L: the only arcs or gaps that can be missed are shorter than that (for instance a
//! tangential touch of g to zero, which has no length). Rounding in g (about 1e-16 rad) is the
//! only other error.

use std::f64::consts::{FRAC_PI_2, PI};

use crate::GeomError;
use crate::arc::ArcInterval;
use crate::cone::{angular_margin, half_angle_of};
use crate::contour::{Contour, CurvePoint};
use crate::inflection::inflections;
use crate::parametric::ParametricCurve;
use crate::parametric::cross;
use crate::quadrature::gauss_legendre_on;

/// Width, relative to the perimeter, of the final bracket of every arc end point (the end point
/// is its midpoint, so it is accurate to half of this).
pub const ROOT_TOLERANCE: f64 = 2e-13;

/// Largest tangent turning (radians) of one scan grid interval. Any value below π keeps the
/// tangent-angle difference unambiguous; a small one keeps the variation bound tight.
pub const MAX_GRID_TURN: f64 = 0.25;

/// Longest scan grid interval, as a fraction of the perimeter.
const MAX_GRID_LENGTH: f64 = 1.0 / 32.0;

/// Result of the force-closure test (G1) for one placement G(p, q).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ForceClosure {
    /// Whether (G1) holds: both margins are non-negative.
    pub holds: bool,
    /// Angular margin (radians) of the direction p → q in the friction cone at p.
    pub margin_p: f64,
    /// Angular margin (radians) of the direction q → p in the friction cone at q.
    pub margin_q: f64,
}

impl ForceClosure {
    /// The smaller margin; (G1) holds iff it is non-negative.
    pub fn margin(&self) -> f64 {
        self.margin_p.min(self.margin_q)
    }
}

/// The force-closure test (G1) for the still finger q at arc length `s_q` and the squeezing
/// finger p at `s_p` (the order of every pair function: q first, as in `compliance(s_q, s_p)`).
///
/// When p and q coincide the chord has no direction; the margins are then their limit as p → q,
/// atan μ − π/2 (the chord becomes tangent), and (G1) does not hold.
///
/// # Errors
/// [`GeomError::InvalidFriction`] for a negative or non-finite `mu`;
/// [`GeomError::NonFiniteArgument`] for a non-finite arc length.
///
/// ```
/// use grasp_geom::{Circle, Contour, Vec2, force_closure_at};
/// let c = Contour::new(Circle::new(Vec2::zeros(), 1.0)?)?;
/// let l = c.perimeter();
/// // Antipodal points of a circle: the chord is along both normals.
/// let fc = force_closure_at(&c, 0.5 * l, 0.0, 0.2)?;
/// assert!(fc.holds && (fc.margin_p - 0.2f64.atan()).abs() < 1e-12);
/// assert!(!force_closure_at(&c, 0.1 * l, 0.0, 0.2)?.holds);
/// # Ok::<(), grasp_geom::GeomError>(())
/// ```
pub fn force_closure_at(
    contour: &Contour,
    s_q: f64,
    s_p: f64,
    mu: f64,
) -> Result<ForceClosure, GeomError> {
    let alpha = half_angle_of(mu)?;
    let p = contour.try_at(s_p)?;
    let q = contour.try_at(s_q)?;
    Ok(closure_of(&p, &q, alpha, contour.perimeter()))
}

/// [`force_closure_at`] for two points already located on `contour` (each as [`Contour::at`]
/// gives it at s_q and s_p): the same result bit for bit, without locating them again.
///
/// # Errors
/// [`GeomError::InvalidFriction`] for a negative or non-finite `mu`.
///
/// ```
/// use grasp_geom::{Circle, Contour, Vec2, force_closure_at, force_closure_of};
/// let c = Contour::new(Circle::new(Vec2::zeros(), 1.0)?)?;
/// let (s_q, s_p) = (0.3, 0.3 + std::f64::consts::PI);
/// let located = force_closure_of(&c, &c.at(s_q), &c.at(s_p), 0.5)?;
/// assert_eq!(located, force_closure_at(&c, s_q, s_p, 0.5)?);
/// assert!(located.holds);
/// # Ok::<(), grasp_geom::GeomError>(())
/// ```
pub fn force_closure_of(
    contour: &Contour,
    q: &CurvePoint,
    p: &CurvePoint,
    mu: f64,
) -> Result<ForceClosure, GeomError> {
    let alpha = half_angle_of(mu)?;
    Ok(closure_of(p, q, alpha, contour.perimeter()))
}

/// [`force_closure_at`] with the two arc lengths in the other order, `(s_p, s_q)`.
///
/// # Errors
/// As [`force_closure_at`].
#[deprecated(
    since = "0.1.0",
    note = "takes (s_p, s_q); use force_closure_at(contour, s_q, s_p, mu), the order of every \
            other pair function"
)]
pub fn force_closure(
    contour: &Contour,
    s_p: f64,
    s_q: f64,
    mu: f64,
) -> Result<ForceClosure, GeomError> {
    force_closure_at(contour, s_q, s_p, mu)
}

/// (G1) margins of two curve points for cone half-angle `alpha`.
fn closure_of(p: &CurvePoint, q: &CurvePoint, alpha: f64, perimeter: f64) -> ForceClosure {
    let d = q.position - p.position;
    if d.norm() <= f64::EPSILON * perimeter {
        let m = alpha - FRAC_PI_2;
        return ForceClosure {
            holds: false,
            margin_p: m,
            margin_q: m,
        };
    }
    let margin_p = angular_margin(&p.normal, &d, alpha);
    let margin_q = angular_margin(&q.normal, &(-d), alpha);
    ForceClosure {
        holds: margin_p >= 0.0 && margin_q >= 0.0,
        margin_p,
        margin_q,
    }
}

/// Every maximal arc of p such that G(p, q) satisfies (G1), for q at arc length `s_q`.
///
/// The arcs are sorted by start, never contain q, and their end points are roots of the
/// cone-edge conditions refined to [`ROOT_TOLERANCE`] × L (see the module documentation for why
/// no arc is missed). Convex and non-convex curves alike. With μ = 0 the cones are rays and the
/// (G1) set has no interior: the result is empty. For many q on one curve, build a
/// [`G1Solver`] once.
///
/// # Errors
/// [`GeomError::InvalidFriction`] for a negative or non-finite `mu`;
/// [`GeomError::NonFiniteArgument`] for a non-finite `s_q`.
///
/// ```
/// use grasp_geom::{Circle, Contour, Vec2, g1_arcs};
/// let r = 0.01;
/// let c = Contour::new(Circle::new(Vec2::zeros(), r)?)?;
/// let mu: f64 = 0.3;
/// let arcs = g1_arcs(&c, 0.0, mu)?;
/// // On a circle, p must be within 2 atan μ of the antipode of q (central angle).
/// assert_eq!(arcs.len(), 1);
/// assert!((arcs[0].start - r * (std::f64::consts::PI - 2.0 * mu.atan())).abs() < 1e-14);
/// assert!((arcs[0].length - r * 4.0 * mu.atan()).abs() < 1e-14);
/// # Ok::<(), grasp_geom::GeomError>(())
/// ```
pub fn g1_arcs(contour: &Contour, s_q: f64, mu: f64) -> Result<Vec<ArcInterval>, GeomError> {
    G1Solver::new(contour, mu)?.arcs(s_q)
}

/// The (G1) arc finder of [`g1_arcs`] with the q-independent work (inflections, scan grid,
/// frames at the grid points) done once per curve and friction coefficient.
///
/// ```
/// use grasp_geom::{Circle, Contour, G1Solver, Vec2};
/// let c = Contour::new(Circle::new(Vec2::zeros(), 1.0)?)?;
/// let solver = G1Solver::new(&c, 0.5)?;
/// // The same arcs for every q on a circle, centred on the antipode.
/// for s_q in [0.0, 1.0, 4.0] {
///     let arcs = solver.arcs(s_q)?;
///     assert_eq!(arcs.len(), 1);
///     let antipode = c.wrap(s_q + std::f64::consts::PI);
///     assert!(arcs[0].contains(antipode, c.perimeter()));
/// }
/// # Ok::<(), grasp_geom::GeomError>(())
/// ```
#[derive(Debug, Clone)]
pub struct G1Solver<'a> {
    contour: &'a Contour,
    alpha: f64,
    grid: Vec<GridNode>,
}

#[derive(Debug, Clone, Copy)]
struct GridNode {
    point: CurvePoint,
    angle: f64,
}

/// One evaluation of g along the scan, at s = s_q + tau.
#[derive(Debug, Clone, Copy)]
struct Sample {
    tau: f64,
    g: f64,
    dist: f64,
    angle: f64,
    /// Absolute tangent turning from q to this point in the direction of increasing s.
    front: f64,
}

impl<'a> G1Solver<'a> {
    /// Prepares the scan grid of `contour` for coefficient `mu`.
    ///
    /// # Errors
    /// [`GeomError::InvalidFriction`] for a negative or non-finite `mu`.
    ///
    /// ```
    /// use grasp_geom::{Contour, Ellipse, G1Solver, Vec2, g1_arcs};
    /// let c = Contour::new(Ellipse::new(Vec2::zeros(), 2.0, 1.0)?)?;
    /// let solver = G1Solver::new(&c, 0.3)?;
    /// // One solver, many still fingers: the same arcs as the one-off function.
    /// for k in 0..4 {
    ///     let s_q = k as f64 * c.perimeter() / 4.0;
    ///     assert_eq!(solver.arcs(s_q)?, g1_arcs(&c, s_q, 0.3)?);
    /// }
    /// assert!(G1Solver::new(&c, -0.1).is_err());
    /// # Ok::<(), grasp_geom::GeomError>(())
    /// ```
    pub fn new(contour: &'a Contour, mu: f64) -> Result<Self, GeomError> {
        let alpha = half_angle_of(mu)?;
        let grid = scan_grid(contour)
            .into_iter()
            .map(|s| {
                let point = contour.at(s);
                GridNode {
                    point,
                    angle: point.tangent.y.atan2(point.tangent.x),
                }
            })
            .collect();
        Ok(Self {
            contour,
            alpha,
            grid,
        })
    }

    /// The (G1) arcs for q at arc length `s_q`, as [`g1_arcs`].
    ///
    /// # Errors
    /// [`GeomError::NonFiniteArgument`] for a non-finite `s_q`.
    pub fn arcs(&self, s_q: f64) -> Result<Vec<ArcInterval>, GeomError> {
        let q = self.contour.try_at(s_q)?;
        if self.alpha == 0.0 {
            return Ok(Vec::new());
        }
        let l = self.contour.perimeter();
        let s_q = q.s;
        let q_angle = q.tangent.y.atan2(q.tangent.x);
        // Grid nodes in the order met from q forwards, with τ ∈ (0, L).
        let n = self.grid.len();
        let first = self.grid.partition_point(|node| node.point.s <= s_q) % n;
        let mut samples = Vec::with_capacity(n + 2);
        let start = Sample {
            tau: 0.0,
            g: self.alpha - FRAC_PI_2,
            dist: 0.0,
            angle: q_angle,
            front: 0.0,
        };
        samples.push(start);
        let mut prev = start;
        for j in 0..n {
            let node = &self.grid[(first + j) % n];
            let tau = (node.point.s - s_q).rem_euclid(l);
            if tau <= 0.0 || tau >= l || tau <= prev.tau {
                continue;
            }
            let fc = closure_of(&node.point, &q, self.alpha, l);
            let front = prev.front + angle_between(prev.angle, node.angle);
            let dist = (node.point.position - q.position).norm();
            prev = Sample {
                tau,
                g: fc.margin(),
                dist,
                angle: node.angle,
                front,
            };
            samples.push(prev);
        }
        let total = prev.front + angle_between(prev.angle, q_angle);
        samples.push(Sample {
            tau: l,
            g: start.g,
            dist: 0.0,
            angle: q_angle,
            front: total,
        });

        let scan = Scan {
            solver: self,
            q,
            total,
            tol: ROOT_TOLERANCE * l,
        };
        let mut events = Vec::new();
        for w in samples.windows(2) {
            scan.bracket(&w[0], &w[1], &mut events);
        }
        let mut arcs = Vec::new();
        let mut open = None;
        for (tau, entering) in events {
            if entering {
                open = Some(tau);
            } else if let Some(t0) = open.take() {
                arcs.push(ArcInterval {
                    start: self.contour.wrap(s_q + t0),
                    length: tau - t0,
                });
            }
        }
        arcs.sort_by(|a, b| a.start.total_cmp(&b.start));
        Ok(arcs)
    }
}

struct Scan<'s, 'a> {
    solver: &'s G1Solver<'a>,
    q: CurvePoint,
    total: f64,
    tol: f64,
}

impl Scan<'_, '_> {
    /// Records the roots of g in `[a, b]` (inside one grid interval) as (τ, entering the set).
    fn bracket(&self, a: &Sample, b: &Sample, out: &mut Vec<(f64, bool)>) {
        let (in_a, in_b) = (a.g >= 0.0, b.g >= 0.0);
        let width = b.tau - a.tau;
        if in_a != in_b {
            if width <= self.tol {
                out.push((0.5 * (a.tau + b.tau), in_b));
                return;
            }
        } else if width <= self.tol || self.certified(a, b) {
            return;
        }
        let m = self.sample(a, 0.5 * (a.tau + b.tau));
        self.bracket(a, &m, out);
        self.bracket(&m, b, out);
    }

    /// g at τ between `a` and a later sample of the same grid interval.
    fn sample(&self, a: &Sample, tau: f64) -> Sample {
        let c = self.solver.contour;
        let p = c.at(self.q.s + tau);
        let angle = p.tangent.y.atan2(p.tangent.x);
        let fc = closure_of(&p, &self.q, self.solver.alpha, c.perimeter());
        Sample {
            tau,
            g: fc.margin(),
            dist: (p.position - self.q.position).norm(),
            angle,
            front: a.front + angle_between(a.angle, angle),
        }
    }

    /// Whether g provably keeps its sign on `[a, b]` (see the module documentation).
    fn certified(&self, a: &Sample, b: &Sample) -> bool {
        let l = self.solver.contour.perimeter();
        let alpha = self.solver.alpha;
        let front_max = b.front;
        let back_max = self.total - a.front;
        if front_max < FRAC_PI_2 - alpha || back_max < FRAC_PI_2 - alpha {
            return true;
        }
        let width = b.tau - a.tau;
        let mut rate = f64::INFINITY;
        let d_min = 0.5 * (a.dist + b.dist - width);
        if d_min > 0.0 {
            rate = rate.min(1.0 / d_min);
        }
        if front_max < FRAC_PI_2 && a.tau > 0.0 {
            rate = rate.min(front_max.tan() / a.tau);
        }
        let back_len = l - b.tau;
        if back_max < FRAC_PI_2 && back_len > 0.0 {
            rate = rate.min(back_max.tan() / back_len);
        }
        if !rate.is_finite() {
            return false;
        }
        let variation = (b.front - a.front) + 2.0 * width * rate;
        // A relative safety factor covers rounding in the angles.
        variation * (1.0 + 1e-9) + 1e-15 < a.g.abs() + b.g.abs()
    }
}

/// |a − b| reduced to `[0, π]`: the turning between two tangent angles on a short interval.
fn angle_between(a: f64, b: f64) -> f64 {
    let d = (b - a).rem_euclid(2.0 * PI);
    d.min(2.0 * PI - d)
}

/// Arc lengths in `[0, L)`, sorted, starting at 0: the inflections, and enough points between
/// them that each interval turns by at most [`MAX_GRID_TURN`] and is at most
/// `MAX_GRID_LENGTH` × L long.
fn scan_grid(contour: &Contour) -> Vec<f64> {
    let l = contour.perimeter();
    let mut breaks = inflections(contour);
    breaks.push(0.0);
    breaks.sort_by(f64::total_cmp);
    breaks.dedup_by(|b, a| *b - *a <= 1e-14 * l);
    let table = TurningTable::new(contour);
    let mut grid = Vec::new();
    for (k, &s0) in breaks.iter().enumerate() {
        let s1 = if k + 1 == breaks.len() {
            l
        } else {
            breaks[k + 1]
        };
        let turn = (table.at(contour, s1) - table.at(contour, s0)).abs();
        let pieces = ((turn / MAX_GRID_TURN).ceil() as usize)
            .max(((s1 - s0) / (MAX_GRID_LENGTH * l)).ceil() as usize)
            .max(1);
        let h = (s1 - s0) / pieces as f64;
        let mut prev = s0;
        let mut t_prev = table.at(contour, s0);
        for i in 1..=pieces {
            let s = if i == pieces { s1 } else { s0 + i as f64 * h };
            refine_turning(contour, &table, prev, t_prev, s, &mut grid);
            prev = s;
            t_prev = table.at(contour, s);
        }
    }
    grid.retain(|&s| s < l);
    grid.dedup();
    grid
}

/// Pushes `s0` and as many points in `(s0, s1)` as needed for turning ≤ [`MAX_GRID_TURN`].
fn refine_turning(
    contour: &Contour,
    table: &TurningTable,
    s0: f64,
    t0: f64,
    s1: f64,
    out: &mut Vec<f64>,
) {
    let t1 = table.at(contour, s1);
    if (t1 - t0).abs() > MAX_GRID_TURN && s1 - s0 > 1e-12 * contour.perimeter() {
        let m = 0.5 * (s0 + s1);
        let tm = table.at(contour, m);
        refine_turning(contour, table, s0, t0, m, out);
        refine_turning(contour, table, m, tm, s1, out);
    } else {
        out.push(s0);
    }
}

/// Cumulative signed tangent turning ∫ κ ds from s = 0, by Gauss–Legendre on the contour pieces
/// (which resolve every smooth arc integrand of the curve).
struct TurningTable {
    at_piece_start: Vec<f64>,
}

impl TurningTable {
    fn new(contour: &Contour) -> Self {
        let mut acc = 0.0;
        let mut at_piece_start = Vec::with_capacity(contour.pieces().len());
        for p in contour.pieces() {
            at_piece_start.push(acc);
            acc += turning_between(contour, p.u0, p.u1);
        }
        Self { at_piece_start }
    }

    fn at(&self, contour: &Contour, s: f64) -> f64 {
        let l = contour.perimeter();
        if s >= l {
            return self.at(contour, s - l) + self.total(contour);
        }
        let k = contour.piece_index_at_arc_length(s);
        let p = contour.pieces()[k];
        self.at_piece_start[k] + turning_between(contour, p.u0, contour.param_at(s).max(p.u0))
    }

    fn total(&self, contour: &Contour) -> f64 {
        let last = contour.pieces().len() - 1;
        let p = contour.pieces()[last];
        self.at_piece_start[last] + turning_between(contour, p.u0, p.u1)
    }
}

/// ∫ (σ' × σ'') / |σ'|² du over `[u0, u1]` (the signed turning of the tangent).
fn turning_between(contour: &Contour, u0: f64, u1: f64) -> f64 {
    if u1 <= u0 {
        return 0.0;
    }
    let curve = contour.curve();
    gauss_legendre_on(u0, u1)
        .iter()
        .map(|&(u, w)| {
            let j = curve.jet(u);
            w * cross(&j.d1, &j.d2) / j.d1.norm_squared()
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Circle, CubicBSpline, Ellipse, Vec2};
    use std::f64::consts::TAU;

    fn circle(r: f64) -> Contour {
        Contour::new(Circle::new(Vec2::new(0.2, -0.1), r).unwrap()).unwrap()
    }

    #[test]
    fn circle_arcs_have_the_closed_form_end_points() {
        // Chord of central angle Δ meets both radii at (π − Δ)/2, so (G1) ⇔ Δ ≥ π − 2 atan μ:
        // p lies within central angle 2 atan μ of the antipode of q.
        let r = 0.015;
        let c = circle(r);
        let l = c.perimeter();
        for &mu in &[0.05, 0.3, 1.0, 4.0] {
            let alpha = f64::atan(mu);
            let solver = G1Solver::new(&c, mu).unwrap();
            for k in 0..7 {
                let s_q = l * (k as f64 + 0.13) / 7.0;
                let arcs = solver.arcs(s_q).unwrap();
                assert_eq!(arcs.len(), 1, "mu {mu} s_q {s_q}: {arcs:?}");
                let want_start = (s_q + r * (PI - 2.0 * alpha)).rem_euclid(l);
                let d = (arcs[0].start - want_start).abs();
                assert!(
                    d.min(l - d) < 2e-13 * l,
                    "start {} vs {want_start}",
                    arcs[0].start
                );
                assert!((arcs[0].length - 4.0 * alpha * r).abs() < 2e-13 * l);
            }
        }
    }

    #[test]
    fn zero_friction_gives_no_arcs_and_bad_mu_is_rejected() {
        let c = circle(1.0);
        assert!(g1_arcs(&c, 0.3, 0.0).unwrap().is_empty());
        for mu in [-1.0, f64::NAN, f64::NEG_INFINITY] {
            assert!(matches!(
                g1_arcs(&c, 0.0, mu),
                Err(GeomError::InvalidFriction { .. })
            ));
            assert!(matches!(
                force_closure_at(&c, 1.0, 0.0, mu),
                Err(GeomError::InvalidFriction { .. })
            ));
        }
        assert!(matches!(
            g1_arcs(&c, f64::NAN, 0.5),
            Err(GeomError::NonFiniteArgument { .. })
        ));
        assert!(matches!(
            force_closure_at(&c, 0.0, f64::INFINITY, 0.5),
            Err(GeomError::NonFiniteArgument { .. })
        ));
    }

    #[test]
    fn coincident_fingers_take_the_tangent_limit() {
        let c = circle(1.0);
        let fc = force_closure_at(&c, 1.0, 1.0, 0.5).unwrap();
        assert!(!fc.holds);
        let near = force_closure_at(&c, 1.0 + 1e-7, 1.0, 0.5).unwrap();
        assert!((fc.margin_p - near.margin_p).abs() < 1e-6);
        assert!((fc.margin_q - near.margin_q).abs() < 1e-6);
    }

    #[test]
    fn ellipse_arc_ends_are_on_cone_edges() {
        let c =
            Contour::new(Ellipse::rotated(Vec2::new(1.0, 2.0), 3.0, 1.2, 0.4).unwrap()).unwrap();
        let l = c.perimeter();
        let mu = 0.4;
        for k in 0..5 {
            let s_q = l * k as f64 / 5.0 + 0.01;
            let arcs = g1_arcs(&c, s_q, mu).unwrap();
            assert!(!arcs.is_empty());
            for a in &arcs {
                for s in [a.start, a.end()] {
                    let fc = force_closure_at(&c, s_q, s, mu).unwrap();
                    // At an end point the active margin is zero: one of the paper's
                    // (q − p) × e(p) = 0 (or the same at q).
                    assert!(fc.margin().abs() < 1e-11, "margin {}", fc.margin());
                }
                let mid = force_closure_at(&c, s_q, a.midpoint(l), mu).unwrap();
                assert!(mid.holds);
            }
        }
    }

    #[test]
    fn dense_grid_agrees_on_a_non_convex_spline() {
        let pts: Vec<Vec2> = (0..40)
            .map(|i| {
                let th = TAU * i as f64 / 40.0;
                let r = 1.0 + 0.25 * (3.0 * th).cos() + 0.05 * (2.0 * th + 1.0).sin();
                Vec2::new(r * th.cos(), r * th.sin())
            })
            .collect();
        let c = Contour::new(CubicBSpline::interpolating(&pts).unwrap()).unwrap();
        let l = c.perimeter();
        for &mu in &[0.2, 0.7] {
            let solver = G1Solver::new(&c, mu).unwrap();
            for k in 0..6 {
                let s_q = l * (k as f64 + 0.4) / 6.0;
                let arcs = solver.arcs(s_q).unwrap();
                for i in 0..2000 {
                    let s = l * (i as f64 + 0.5) / 2000.0;
                    let fc = force_closure_at(&c, s_q, s, mu).unwrap();
                    let inside = arcs.iter().any(|a| a.contains(s, l));
                    let near_end = arcs.iter().any(|a| {
                        let d0 = (s - a.start).rem_euclid(l);
                        let d1 = (s - a.end()).rem_euclid(l);
                        d0.min(l - d0) < 1e-9 * l || d1.min(l - d1) < 1e-9 * l
                    });
                    if !near_end {
                        assert_eq!(fc.holds, inside, "mu {mu} s_q {s_q} s {s}: {arcs:?}");
                    }
                }
            }
        }
    }
}
