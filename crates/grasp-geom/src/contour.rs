//! Arc-length parametrisation of a closed curve: σ(s), t(s), n(s), κ(s), κ'(s).

use crate::curve::Curve;
use crate::parametric::{CurveJet, ParametricCurve, RigidMotion, cross};
use crate::quadrature::gauss_legendre_on;
use crate::{GeomError, Vec2};

/// Direction in which a closed curve runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Orientation {
    /// Positive signed area.
    CounterClockwise,
    /// Negative signed area.
    Clockwise,
}

impl Orientation {
    /// +1 for counter-clockwise, −1 for clockwise.
    pub fn sign(self) -> f64 {
        match self {
            Orientation::CounterClockwise => 1.0,
            Orientation::Clockwise => -1.0,
        }
    }
}

/// A parameter interval on which the 8-point Gauss–Legendre rule integrates the speed (and any
/// other smooth arc integrand of the curve) to rounding error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    /// Parameter at the start.
    pub u0: f64,
    /// Parameter at the end.
    pub u1: f64,
    /// Arc length at the start.
    pub s0: f64,
    /// Arc length at the end.
    pub s1: f64,
}

/// Everything the mechanics needs at one point of the curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// Arc length, in `[0, L)`.
    pub s: f64,
    /// Curve parameter.
    pub u: f64,
    /// σ(s).
    pub position: Vec2,
    /// Unit tangent dσ/ds.
    pub tangent: Vec2,
    /// Unit inward normal.
    pub normal: Vec2,
    /// Curvature κ with dt/ds = κ n (positive where the curve is locally convex).
    pub curvature: f64,
    /// dκ/ds.
    pub curvature_rate: f64,
    /// Parametric speed ds/du.
    pub speed: f64,
}

/// A closed curve together with its arc-length parametrisation.
///
/// Arc length s starts at parameter u = 0 and increases with u, whatever the orientation; the
/// normal always points into the enclosed region. Construction validates the curve (finite,
/// regular, non-zero length, not self-intersecting).
///
/// ```
/// use grasp_geom::{Contour, CubicBSpline, GeomError, Vec2};
/// // A loop through eight points of your own (periodic cubic interpolation).
/// let points: Vec<Vec2> = (0..8)
///     .map(|k| {
///         let t = std::f64::consts::TAU * k as f64 / 8.0;
///         Vec2::new(2.0 * t.cos(), t.sin())
///     })
///     .collect();
/// let c = Contour::new(CubicBSpline::interpolating(&points)?)?;
/// let l = c.perimeter();
/// // s = 0 is the first point; the normal points inward whatever the orientation.
/// let start = c.at(0.0);
/// assert!((start.position - Vec2::new(2.0, 0.0)).norm() < 1e-12);
/// assert!(start.normal.x < -0.99);
/// assert!((c.wrap(l + 0.25) - 0.25).abs() < 1e-12);
/// // Two coincident points are refused with their indices.
/// let bad = [Vec2::zeros(), Vec2::zeros(), Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0)];
/// assert!(matches!(
///     CubicBSpline::interpolating(&bad).and_then(Contour::new),
///     Err(GeomError::RepeatedPoint { index: 0, next: 1 })
/// ));
/// # Ok::<(), GeomError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Contour {
    curve: Curve,
    orientation: Orientation,
    pieces: Vec<Piece>,
    perimeter: f64,
    signed_area: f64,
    /// ∫ |κ| ds over each piece.
    piece_turning: Vec<f64>,
}

/// Relative accuracy to which each piece's length must be resolved before it is accepted.
const PIECE_TOLERANCE: f64 = 1e-13;
/// Regularity samples per span in [`Contour::new`].
const SPEED_SAMPLES: usize = 4;
/// Deepest adaptive subdivision of one span.
const MAX_DEPTH: u32 = 24;

impl Contour {
    /// Builds the arc-length parametrisation of `curve` and validates it.
    ///
    /// # Errors
    /// [`GeomError::Degenerate`] where the parametric speed vanishes, [`GeomError::ZeroLength`],
    /// [`GeomError::SelfIntersecting`].
    ///
    /// ```
    /// use grasp_geom::{Circle, Contour, Vec2};
    /// let c = Contour::new(Circle::new(Vec2::zeros(), 2.0)?)?;
    /// assert!((c.perimeter() - 4.0 * std::f64::consts::PI).abs() < 1e-13);
    /// assert!((c.at(1.0).curvature - 0.5).abs() < 1e-14);
    /// # Ok::<(), grasp_geom::GeomError>(())
    /// ```
    pub fn new(curve: impl Into<Curve>) -> Result<Self, GeomError> {
        let curve = curve.into();
        let contour = Self::build(curve)?;
        if let Some((s_a, s_b)) = crate::intersect::first_self_intersection(&contour) {
            return Err(GeomError::SelfIntersecting { s_a, s_b });
        }
        Ok(contour)
    }

    /// Arc-length table and orientation, without the self-intersection check.
    pub(crate) fn build(curve: Curve) -> Result<Self, GeomError> {
        let period = curve.period();
        let spans = curve.span_count();
        let du = period / spans as f64;
        // Regularity: finite jets and a speed bounded away from zero on a sample that includes
        // every span end (where a B-spline's speed vanishes when its control polygon doubles
        // back); the quadrature below sees 16 more points per span.
        let mut speeds = Vec::with_capacity(spans * SPEED_SAMPLES);
        for k in 0..spans * SPEED_SAMPLES {
            let u = k as f64 * du / SPEED_SAMPLES as f64;
            let j = curve.jet(u);
            let finite = [j.position, j.d1, j.d2, j.d3]
                .iter()
                .all(|v| v.x.is_finite() && v.y.is_finite());
            if !finite {
                return Err(GeomError::Degenerate { u });
            }
            speeds.push((u, j.speed()));
        }
        let max_speed = speeds.iter().map(|&(_, v)| v).fold(0.0, f64::max);
        if !(max_speed > 0.0 && max_speed.is_finite()) {
            return Err(GeomError::ZeroLength { length: 0.0 });
        }
        if let Some(&(u, _)) = speeds.iter().find(|&&(_, v)| v <= 1e-9 * max_speed) {
            return Err(GeomError::Degenerate { u });
        }

        let origin = curve.jet(0.0).position;
        let mut raw = Vec::new();
        for i in 0..spans {
            let u0 = i as f64 * du;
            let u1 = if i + 1 == spans {
                period
            } else {
                (i + 1) as f64 * du
            };
            let whole = integrals(&curve, u0, u1, &origin).length;
            subdivide(&curve, u0, u1, whole, &origin, 0, &mut raw);
        }
        let mut pieces = Vec::with_capacity(raw.len());
        let mut piece_turning = Vec::with_capacity(raw.len());
        let mut s = 0.0;
        let mut area = 0.0;
        for (u0, u1, piece) in raw {
            pieces.push(Piece {
                u0,
                u1,
                s0: s,
                s1: s + piece.length,
            });
            piece_turning.push(piece.abs_turning);
            s += piece.length;
            area += piece.area;
        }
        let perimeter = s;
        if !(perimeter.is_finite() && perimeter > 0.0) {
            return Err(GeomError::ZeroLength { length: perimeter });
        }
        let orientation = if area >= 0.0 {
            Orientation::CounterClockwise
        } else {
            Orientation::Clockwise
        };
        Ok(Self {
            curve,
            orientation,
            pieces,
            perimeter,
            signed_area: area,
            piece_turning,
        })
    }

    /// ∫ |κ| ds over each piece (same order as [`Contour::pieces`]).
    pub(crate) fn piece_turning(&self) -> &[f64] {
        &self.piece_turning
    }

    /// The underlying parametric curve.
    pub fn curve(&self) -> &Curve {
        &self.curve
    }

    /// Total length L.
    ///
    /// ```
    /// use grasp_geom::{Contour, Ellipse, Vec2};
    /// // The perimeter of an ellipse against Ramanujan's second approximation, whose relative
    /// // error is below 1e-9 for an axis ratio of 1.25.
    /// let (a, b) = (1.25, 1.0);
    /// let c = Contour::new(Ellipse::new(Vec2::zeros(), a, b)?)?;
    /// let h = ((a - b) / (a + b)).powi(2);
    /// let ramanujan = std::f64::consts::PI * (a + b) * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()));
    /// assert!((c.perimeter() - ramanujan).abs() < 1e-9 * ramanujan);
    /// # Ok::<(), grasp_geom::GeomError>(())
    /// ```
    pub fn perimeter(&self) -> f64 {
        self.perimeter
    }

    /// Orientation of the curve.
    ///
    /// ```
    /// use grasp_geom::{Circle, Contour, Orientation, Vec2};
    /// let ccw = Contour::new(Circle::new(Vec2::zeros(), 1.0)?)?;
    /// assert_eq!(ccw.orientation(), Orientation::CounterClockwise);
    /// assert!((ccw.signed_area() - std::f64::consts::PI).abs() < 1e-12);
    /// // Reversed, the same circle runs clockwise and its signed area changes sign.
    /// let cw = ccw.reversed()?;
    /// assert_eq!(cw.orientation(), Orientation::Clockwise);
    /// assert!((cw.signed_area() + std::f64::consts::PI).abs() < 1e-12);
    /// # Ok::<(), grasp_geom::GeomError>(())
    /// ```
    pub fn orientation(&self) -> Orientation {
        self.orientation
    }

    /// Signed enclosed area (positive for counter-clockwise curves).
    pub fn signed_area(&self) -> f64 {
        self.signed_area
    }

    /// The quadrature pieces, in order of increasing u (and s); they tile `[0, period)`.
    pub fn pieces(&self) -> &[Piece] {
        &self.pieces
    }

    /// `s` reduced into `[0, L)`.
    ///
    /// ```
    /// use grasp_geom::{Circle, Contour, Vec2};
    /// let c = Contour::new(Circle::new(Vec2::zeros(), 1.0)?)?;
    /// let l = c.perimeter();
    /// assert!((c.wrap(l + 0.5) - 0.5).abs() < 1e-14);
    /// assert!((c.wrap(-0.5) - (l - 0.5)).abs() < 1e-14);
    /// assert_eq!(c.wrap(l), 0.0);
    /// # Ok::<(), grasp_geom::GeomError>(())
    /// ```
    #[inline]
    pub fn wrap(&self, s: f64) -> f64 {
        // Within one period of [0, L) the remainder is exact (|s| < L: fmod gives s itself),
        // so these are the general formula's values without its libm call.
        let l = self.perimeter;
        if (0.0..l).contains(&s) {
            return s;
        }
        if s < 0.0 && s > -l {
            let w = s + l;
            return if w >= l { 0.0 } else { w };
        }
        let w = s.rem_euclid(self.perimeter);
        if w >= self.perimeter { 0.0 } else { w }
    }

    /// Index of the piece containing arc length `s` (already wrapped).
    pub fn piece_index_at_arc_length(&self, s: f64) -> usize {
        self.pieces.partition_point(|p| p.s0 <= s).saturating_sub(1)
    }

    /// Arc length of the curve from u = 0 to `u` (u reduced modulo the period).
    ///
    /// ```
    /// use grasp_geom::{Contour, Ellipse, Vec2};
    /// let c = Contour::new(Ellipse::new(Vec2::zeros(), 3.0, 1.0)?)?;
    /// // Arc length and parameter are inverse maps of each other.
    /// for k in 0..10 {
    ///     let s = k as f64 * c.perimeter() / 10.0;
    ///     let u = c.param_at(s);
    ///     assert!((c.arc_length_at(u) - s).abs() < 1e-12 * c.perimeter());
    /// }
    /// # Ok::<(), grasp_geom::GeomError>(())
    /// ```
    pub fn arc_length_at(&self, u: f64) -> f64 {
        let period = self.curve.period();
        let u = u.rem_euclid(period);
        let k = self.pieces.partition_point(|p| p.u0 <= u).saturating_sub(1);
        let p = &self.pieces[k];
        p.s0 + self.partial_length(p.u0, u)
    }

    /// Length of the curve between parameters `a ≤ b` inside one piece.
    fn partial_length(&self, a: f64, b: f64) -> f64 {
        if b <= a {
            return 0.0;
        }
        gauss_legendre_on(a, b)
            .iter()
            .map(|&(u, w)| w * self.curve.velocity(u).norm())
            .sum()
    }

    /// Curve parameter u at arc length `s` (wrapped into `[0, L)`), to about 1e-15 relative.
    ///
    /// # Panics
    /// If `s` is not finite; use [`Contour::try_param_at`] for untrusted input.
    ///
    /// ```
    /// use grasp_geom::{Circle, Contour, Vec2};
    /// // A circle runs at constant speed over the parameter period 2π, so u = s / r.
    /// let r = 2.0;
    /// let c = Contour::new(Circle::new(Vec2::zeros(), r)?)?;
    /// assert!((c.param_at(1.0) - 1.0 / r).abs() < 1e-14);
    /// // Arc length wraps: s and s + L are the same point.
    /// assert!((c.param_at(1.0 + c.perimeter()) - 1.0 / r).abs() < 1e-13);
    /// # Ok::<(), grasp_geom::GeomError>(())
    /// ```
    pub fn param_at(&self, s: f64) -> f64 {
        assert!(s.is_finite(), "arc length must be finite, got {s}");
        let s = self.wrap(s);
        let p = self.pieces[self.piece_index_at_arc_length(s)];
        let target = s - p.s0;
        let span = p.u1 - p.u0;
        let mut u = p.u0 + span * (target / (p.s1 - p.s0)).clamp(0.0, 1.0);
        for _ in 0..50 {
            let g = self.partial_length(p.u0, u) - target;
            let v = self.curve.velocity(u).norm();
            let next = (u - g / v).clamp(p.u0, p.u1);
            let step = (next - u).abs();
            u = next;
            if step <= 1e-15 * span.max(1.0) {
                break;
            }
        }
        u
    }

    /// [`Contour::param_at`] for untrusted input.
    ///
    /// # Errors
    /// [`GeomError::NonFiniteArgument`] when `s` is NaN or infinite.
    ///
    /// ```
    /// use grasp_geom::{Circle, Contour, GeomError, Vec2};
    /// let c = Contour::new(Circle::new(Vec2::zeros(), 1.0)?)?;
    /// assert!(matches!(c.try_param_at(f64::NAN), Err(GeomError::NonFiniteArgument { .. })));
    /// assert!(c.try_param_at(0.25).is_ok());
    /// # Ok::<(), grasp_geom::GeomError>(())
    /// ```
    pub fn try_param_at(&self, s: f64) -> Result<f64, GeomError> {
        if s.is_finite() {
            Ok(self.param_at(s))
        } else {
            Err(GeomError::NonFiniteArgument { value: s })
        }
    }

    /// Position, frame and curvature at arc length `s`.
    ///
    /// # Panics
    /// If `s` is not finite; use [`Contour::try_at`] for untrusted input.
    ///
    /// ```
    /// use grasp_geom::{Circle, Contour, Vec2};
    /// let r = 0.5;
    /// let c = Contour::new(Circle::new(Vec2::zeros(), r)?)?;
    /// // A quarter of the way round, counter-clockwise from (r, 0).
    /// let p = c.at(c.perimeter() / 4.0);
    /// assert!((p.position - Vec2::new(0.0, r)).norm() < 1e-14);
    /// assert!((p.tangent - Vec2::new(-1.0, 0.0)).norm() < 1e-14);
    /// // The normal points inwards and κ = 1 / r; on a circle κ is constant.
    /// assert!((p.normal - Vec2::new(0.0, -1.0)).norm() < 1e-14);
    /// assert!((p.curvature - 1.0 / r).abs() < 1e-12);
    /// assert!(p.curvature_rate.abs() < 1e-10);
    /// # Ok::<(), grasp_geom::GeomError>(())
    /// ```
    pub fn at(&self, s: f64) -> CurvePoint {
        let s = self.wrap(s);
        let u = self.param_at(s);
        self.point_from_jet(s, u, &self.curve.jet(u))
    }

    /// [`Contour::at`] for untrusted input.
    ///
    /// # Errors
    /// [`GeomError::NonFiniteArgument`] when `s` is NaN or infinite.
    ///
    /// ```
    /// use grasp_geom::{Circle, Contour, GeomError, Vec2};
    /// let c = Contour::new(Circle::new(Vec2::zeros(), 1.0)?)?;
    /// assert!(matches!(c.try_at(f64::INFINITY), Err(GeomError::NonFiniteArgument { .. })));
    /// assert!((c.try_at(0.0)?.position - Vec2::new(1.0, 0.0)).norm() < 1e-15);
    /// # Ok::<(), grasp_geom::GeomError>(())
    /// ```
    pub fn try_at(&self, s: f64) -> Result<CurvePoint, GeomError> {
        if s.is_finite() {
            Ok(self.at(s))
        } else {
            Err(GeomError::NonFiniteArgument { value: s })
        }
    }

    /// Position, frame and curvature at curve parameter `u`.
    pub fn at_param(&self, u: f64) -> CurvePoint {
        let s = self.arc_length_at(u);
        let u = u.rem_euclid(self.curve.period());
        self.point_from_jet(s, u, &self.curve.jet(u))
    }

    /// Frame quantities from a jet (`s` and `u` are passed through).
    pub fn point_from_jet(&self, s: f64, u: f64, j: &CurveJet) -> CurvePoint {
        let o = self.orientation.sign();
        let speed = j.speed();
        let tangent = j.d1 / speed;
        let left = Vec2::new(-tangent.y, tangent.x);
        CurvePoint {
            s,
            u,
            position: j.position,
            tangent,
            normal: o * left,
            curvature: o * j.signed_curvature(),
            curvature_rate: o * j.signed_curvature_rate(),
            speed,
        }
    }

    /// σ(s).
    pub fn point(&self, s: f64) -> Vec2 {
        self.curve.jet(self.param_at(s)).position
    }

    /// `n` points evenly spaced in arc length, the first at s = 0.
    ///
    /// ```
    /// use grasp_geom::{Circle, Contour, Vec2};
    /// let c = Contour::new(Circle::new(Vec2::zeros(), 1.0)?)?;
    /// let pts = c.sample(8);
    /// assert_eq!(pts.len(), 8);
    /// // Evenly spaced in arc length: on a circle, at every eighth of a turn from (1, 0).
    /// for (k, p) in pts.iter().enumerate() {
    ///     let a = k as f64 * std::f64::consts::TAU / 8.0;
    ///     assert!((p - Vec2::new(a.cos(), a.sin())).norm() < 1e-13);
    /// }
    /// # Ok::<(), grasp_geom::GeomError>(())
    /// ```
    pub fn sample(&self, n: usize) -> Vec<Vec2> {
        (0..n)
            .map(|k| self.point(k as f64 * self.perimeter / n as f64))
            .collect()
    }

    /// The same contour moved rigidly (κ, t, n and every arc length are unchanged).
    ///
    /// # Errors
    /// Only if the moved curve is rejected by [`Contour::new`], which can happen only through
    /// rounding on a nearly self-touching curve.
    pub fn transformed(&self, motion: &RigidMotion) -> Result<Self, GeomError> {
        Self::new(self.curve.transformed(motion))
    }

    /// The same curve traversed the other way (see [`Curve::reversed`]).
    ///
    /// The arc-length origin is the same point, σ(0); the point at arc length s of `self` is at
    /// (L − s) mod L of the result, its tangent is negated, and its inward normal and curvature
    /// are unchanged.
    ///
    /// # Errors
    /// None in practice: the reversed curve has the same point set and speed; the result is
    /// rebuilt (arc-length table) and would only fail where [`Contour::new`] fails.
    ///
    /// ```
    /// use grasp_geom::{Contour, Ellipse, Vec2};
    /// let e = Contour::new(Ellipse::new(Vec2::zeros(), 2.0, 1.0)?)?;
    /// let r = e.reversed()?;
    /// let (s, l) = (1.3, e.perimeter());
    /// assert!((e.at(s).position - r.at(l - s).position).norm() < 1e-12);
    /// assert!((e.at(s).curvature - r.at(l - s).curvature).abs() < 1e-12);
    /// # Ok::<(), grasp_geom::GeomError>(())
    /// ```
    pub fn reversed(&self) -> Result<Self, GeomError> {
        Self::build(self.curve.reversed())
    }
}

/// Arc integrals of one piece by the 8-point rule.
#[derive(Debug, Clone, Copy)]
struct PieceIntegrals {
    /// ∫ ds.
    length: f64,
    /// ∫ (σ − origin) × dσ / 2, the piece's share of the signed area.
    area: f64,
    /// ∫ |κ| ds.
    abs_turning: f64,
}

fn integrals(curve: &Curve, a: f64, b: f64, origin: &Vec2) -> PieceIntegrals {
    let mut out = PieceIntegrals {
        length: 0.0,
        area: 0.0,
        abs_turning: 0.0,
    };
    for (u, w) in gauss_legendre_on(a, b) {
        let j = curve.jet(u);
        let v2 = j.d1.norm_squared();
        out.length += w * v2.sqrt();
        out.area += 0.5 * w * cross(&(j.position - origin), &j.d1);
        out.abs_turning += w * cross(&j.d1, &j.d2).abs() / v2;
    }
    out
}

/// Splits `[u0, u1]` (of length `whole` by the 8-point rule) until the rule resolves the
/// length; pushes the accepted halves with their integrals.
fn subdivide(
    curve: &Curve,
    u0: f64,
    u1: f64,
    whole: f64,
    origin: &Vec2,
    depth: u32,
    out: &mut Vec<(f64, f64, PieceIntegrals)>,
) {
    let mid = 0.5 * (u0 + u1);
    let left = integrals(curve, u0, mid, origin);
    let right = integrals(curve, mid, u1, origin);
    if (whole - (left.length + right.length)).abs() <= PIECE_TOLERANCE * whole || depth >= MAX_DEPTH
    {
        out.push((u0, mid, left));
        out.push((mid, u1, right));
    } else {
        subdivide(curve, u0, mid, left.length, origin, depth + 1, out);
        subdivide(curve, mid, u1, right.length, origin, depth + 1, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Circle, CubicBSpline, Ellipse};
    use std::f64::consts::PI;

    fn blob() -> Contour {
        let pts = [
            (0.0, 0.0),
            (3.0, 0.5),
            (4.0, 3.0),
            (1.0, 2.0),
            (-1.0, 2.5),
            (-1.5, 1.0),
        ];
        let pts: Vec<Vec2> = pts.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
        Contour::new(CubicBSpline::new(pts).unwrap()).unwrap()
    }

    #[test]
    fn wrap_equals_the_euclidean_remainder_bit_for_bit() {
        // The fast path for s already in [0, L) against the general remainder, and the ends.
        let c = blob();
        let l = c.perimeter();
        let reference = |s: f64| {
            let w = s.rem_euclid(l);
            if w >= l { 0.0 } else { w }
        };
        let mut xs: Vec<f64> = (0..=300).map(|k| -l + k as f64 * l / 100.0).collect();
        let (lb, zb) = (l.to_bits(), 1e-300f64.to_bits());
        xs.extend([lb - 1, lb, lb + 1, zb].map(f64::from_bits));
        xs.extend([lb - 1, lb, lb + 1].map(|b| -f64::from_bits(b)));
        xs.extend([0.0, -0.0, -1e-300, 2.0 * l, f64::NAN, f64::INFINITY]);
        for s in xs {
            assert_eq!(c.wrap(s).to_bits(), reference(s).to_bits(), "s = {s}");
        }
    }

    #[test]
    fn circle_perimeter_and_curvature() {
        let r = 4e-3;
        let c = Contour::new(Circle::new(Vec2::new(0.3, -0.2), r).unwrap()).unwrap();
        assert!((c.perimeter() / (2.0 * PI * r) - 1.0).abs() < 1e-13);
        for k in 0..37 {
            let s = k as f64 * c.perimeter() / 37.0;
            let p = c.at(s);
            assert!((p.curvature * r - 1.0).abs() < 1e-12);
            assert!(p.curvature_rate.abs() * r * r < 1e-10);
            // Inward normal points to the centre.
            let to_c = (Vec2::new(0.3, -0.2) - p.position) / r;
            assert!((p.normal - to_c).norm() < 1e-12);
            // Arc length is the polar angle times R.
            assert!((p.u * r - s).abs() < 1e-12 * c.perimeter());
        }
    }

    #[test]
    fn ellipse_perimeter_matches_ramanujan_series() {
        // Gauss–Kummer series: L = π(a+b) Σ (binom(1/2, n))² h^n.
        let (a, b) = (3.0, 1.0);
        let c = Contour::new(Ellipse::new(Vec2::zeros(), a, b).unwrap()).unwrap();
        let h = ((a - b) / (a + b)).powi(2);
        let mut sum = 0.0;
        let mut coef: f64 = 1.0; // binom(1/2, n)
        for n in 0..200 {
            sum += coef * coef * h.powi(n);
            let nf = n as f64;
            coef *= (0.5 - nf) / (nf + 1.0);
        }
        let reference = PI * (a + b) * sum;
        assert!(
            (c.perimeter() / reference - 1.0).abs() < 1e-13,
            "{} vs {reference}",
            c.perimeter()
        );
    }

    #[test]
    fn arc_length_inverse_round_trips() {
        let c = blob();
        let l = c.perimeter();
        for k in 0..200 {
            let s = l * (k as f64 + 0.37) / 200.0;
            let u = c.param_at(s);
            assert!((c.arc_length_at(u) - s).abs() <= 1e-12 * l);
        }
        assert!(c.at(-0.25 * l).s - 0.75 * l < 1e-12 * l);
    }

    #[test]
    fn clockwise_curve_keeps_inward_normal_and_positive_convex_curvature() {
        let r = 2.0;
        let pts: Vec<Vec2> = (0..12)
            .map(|k| {
                let a = -(k as f64) * 2.0 * PI / 12.0;
                Vec2::new(r * a.cos(), r * a.sin())
            })
            .collect();
        let c = Contour::new(CubicBSpline::interpolating(&pts).unwrap()).unwrap();
        assert_eq!(c.orientation(), Orientation::Clockwise);
        for k in 0..24 {
            let p = c.at(k as f64 * c.perimeter() / 24.0);
            assert!(p.curvature > 0.0);
            assert!(p.normal.dot(&(-p.position)) > 0.0);
        }
    }

    #[test]
    fn curvature_rate_matches_finite_difference() {
        let c = blob();
        let h = 1e-5 * c.perimeter();
        for k in 0..50 {
            let s = c.perimeter() * (k as f64 + 0.5) / 50.0;
            let fd = (c.at(s + h).curvature - c.at(s - h).curvature) / (2.0 * h);
            let k_scale = 1.0 / c.perimeter();
            assert!((fd - c.at(s).curvature_rate).abs() < 1e-5 * k_scale / c.perimeter() * 100.0);
            // Tangent derivative is κ n.
            let dt = (c.at(s + h).tangent - c.at(s - h).tangent) / (2.0 * h);
            let p = c.at(s);
            assert!((dt - p.curvature * p.normal).norm() < 1e-6 * k_scale * 100.0);
        }
    }
}
