//! SVG path data (`d` attribute) as vector editors write it, turned into one closed outline.
//!
//! The grammar is read by the `svgtypes` crate (the parser of the resvg renderer): every command
//! `M L H V C S Q T A Z`, absolute and relative, with SVG's implicit repetitions and compact
//! number forms (`1.5.5`, `1e-3`, flags without separators). Here the segments are made
//! absolute, the smooth forms `S` and `T` get their reflected control point (the current point
//! when the previous segment is not of the same kind), and elliptical arcs become cubic Béziers
//! (kurbo's conversion) to 1e-9 of the arc's radius.
//!
//! A path may hold several subpaths (an icon with a hole, a badge with two parts); each closed
//! subpath is a candidate outline, and [`SubpathChoice`] picks one: the largest by enclosed
//! area by default. SVG's y axis points down; [`YAxis::Down`] (the default) flips it so the
//! outline appears as drawn, in a y-up frame.
//!
//! Sharp corners (where the tangent direction jumps by more than [`CORNER_ANGLE_DEG`]) are not
//! a loop's middle curve: a spline through them rings, with curvature spikes and false
//! inflections. They are either rounded with a radius the user states (an exact circular
//! fillet for a corner between straight segments, a circular-weight conic blend otherwise) or
//! reported as an error that says where they are.

use grasp_geom::Vec2;

/// Turning angle (degrees) above which a joint between segments is a sharp corner.
pub const CORNER_ANGLE_DEG: f64 = 1.0;
/// Most segments of one path (after arcs become cubics).
pub const MAX_SEGMENTS: usize = 100_000;

/// Why a path string was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PathError {
    /// The path data does not follow the SVG grammar.
    #[error("bad path data: {message}")]
    Syntax {
        /// What the parser said (it includes the position).
        message: String,
    },
    /// The path does not start with a move-to.
    #[error("the path must start with M or m")]
    NoMoveTo,
    /// No subpath is closed.
    #[error("no subpath is closed: end the outline with Z")]
    NotClosed,
    /// The chosen subpath does not exist or is not closed.
    #[error("subpath {index} was chosen, but the path has {count} closed subpaths")]
    NoSuchSubpath {
        /// The index asked for.
        index: usize,
        /// Closed subpaths in the path.
        count: usize,
    },
    /// A number is not finite.
    #[error("a coordinate is not finite")]
    NonFinite,
    /// Too many segments.
    #[error("the path has more than {MAX_SEGMENTS} segments")]
    TooManySegments,
    /// The path has no length.
    #[error("the path has zero length")]
    ZeroLength,
    /// Sharp corners and no radius to round them with.
    #[error(
        "the outline has {count} sharp corner(s), the first at ({x}, {y}) turning {angle_deg:.1} \
         degrees: a spline through a corner has a curvature spike there; set \"corner_radius\" \
         to round them, or smooth the drawing"
    )]
    SharpCorners {
        /// How many.
        count: usize,
        /// Position of the first (path coordinates, y as written).
        x: f64,
        /// Position of the first.
        y: f64,
        /// Its turning angle.
        angle_deg: f64,
    },
    /// The corner radius is not usable.
    #[error("corner_radius must be finite and positive, got {0}")]
    BadRadius(f64),
}

/// Which closed subpath is the outline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SubpathChoice {
    /// The one enclosing the largest area.
    #[default]
    Largest,
    /// The closed subpath with this index (0-based, in the order of the path).
    Index(usize),
}

/// Direction of the path's y axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum YAxis {
    /// SVG's own convention: y grows downwards; flipped to y-up on reading.
    #[default]
    Down,
    /// y grows upwards (coordinates taken as written).
    Up,
}

/// How to read a path.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathOptions {
    /// Which subpath.
    pub subpath: SubpathChoice,
    /// Direction of y.
    pub y_axis: YAxis,
    /// Radius with which sharp corners are rounded; `None` makes them an error.
    pub corner_radius: Option<f64>,
}

/// One piece of the path.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Segment {
    Line(Vec2, Vec2),
    Quad(Vec2, Vec2, Vec2),
    Cubic(Vec2, Vec2, Vec2, Vec2),
    /// Rational quadratic with middle weight `w` (a circular arc when w = cos of half the
    /// turning angle).
    Conic(Vec2, Vec2, Vec2, f64),
}

impl Segment {
    fn point(&self, t: f64) -> Vec2 {
        let s = 1.0 - t;
        match *self {
            Segment::Line(a, b) => a * s + b * t,
            Segment::Quad(a, c, b) => a * (s * s) + c * (2.0 * s * t) + b * (t * t),
            Segment::Cubic(a, c, d, b) => {
                a * (s * s * s) + c * (3.0 * s * s * t) + d * (3.0 * s * t * t) + b * (t * t * t)
            }
            Segment::Conic(a, c, b, w) => {
                let (b0, b1, b2) = (s * s, 2.0 * w * s * t, t * t);
                (a * b0 + c * b1 + b * b2) / (b0 + b1 + b2)
            }
        }
    }

    fn derivative(&self, t: f64) -> Vec2 {
        let s = 1.0 - t;
        match *self {
            Segment::Line(a, b) => b - a,
            Segment::Quad(a, c, b) => (c - a) * (2.0 * s) + (b - c) * (2.0 * t),
            Segment::Cubic(a, c, d, b) => {
                (c - a) * (3.0 * s * s) + (d - c) * (6.0 * s * t) + (b - d) * (3.0 * t * t)
            }
            Segment::Conic(a, c, b, w) => {
                let (b0, b1, b2) = (s * s, 2.0 * w * s * t, t * t);
                let (d0, d1, d2) = (-2.0 * s, 2.0 * w * (s - t), 2.0 * t);
                let den = b0 + b1 + b2;
                let dden = d0 + d1 + d2;
                let num = a * b0 + c * b1 + b * b2;
                let dnum = a * d0 + c * d1 + b * d2;
                (dnum * den - num * dden) / (den * den)
            }
        }
    }

    fn start(&self) -> Vec2 {
        self.point(0.0)
    }

    fn end(&self) -> Vec2 {
        self.point(1.0)
    }

    /// Unit tangent leaving the start (the first control point distinct from the start).
    fn start_tangent(&self) -> Option<Vec2> {
        let pts: Vec<Vec2> = match *self {
            Segment::Line(a, b) => vec![a, b],
            Segment::Quad(a, c, b) | Segment::Conic(a, c, b, _) => vec![a, c, b],
            Segment::Cubic(a, c, d, b) => vec![a, c, d, b],
        };
        direction(&pts)
    }

    /// Unit tangent arriving at the end.
    fn end_tangent(&self) -> Option<Vec2> {
        let pts: Vec<Vec2> = match *self {
            Segment::Line(a, b) => vec![b, a],
            Segment::Quad(a, c, b) | Segment::Conic(a, c, b, _) => vec![b, c, a],
            Segment::Cubic(a, c, d, b) => vec![b, d, c, a],
        };
        direction(&pts).map(|v| -v)
    }

    /// The part of the segment for t in [t0, t1] (Béziers split exactly; a conic only ever
    /// comes from rounding and is never split).
    fn sub(&self, t0: f64, t1: f64) -> Segment {
        match *self {
            Segment::Line(..) => Segment::Line(self.point(t0), self.point(t1)),
            Segment::Quad(a, c, b) => {
                let blossom = |u: f64, v: f64| {
                    let l = |p: Vec2, q: Vec2, x: f64| p * (1.0 - x) + q * x;
                    l(l(a, c, u), l(c, b, u), v)
                };
                Segment::Quad(blossom(t0, t0), blossom(t0, t1), blossom(t1, t1))
            }
            Segment::Cubic(a, c, d, b) => {
                let blossom = |u: f64, v: f64, w: f64| {
                    let l = |p: Vec2, q: Vec2, x: f64| p * (1.0 - x) + q * x;
                    let (p1, p2, p3) = (l(a, c, u), l(c, d, u), l(d, b, u));
                    let (q1, q2) = (l(p1, p2, v), l(p2, p3, v));
                    l(q1, q2, w)
                };
                Segment::Cubic(
                    blossom(t0, t0, t0),
                    blossom(t0, t0, t1),
                    blossom(t0, t1, t1),
                    blossom(t1, t1, t1),
                )
            }
            Segment::Conic(..) => *self,
        }
    }
}

/// Direction from the first point to the first later point distinct from it.
fn direction(pts: &[Vec2]) -> Option<Vec2> {
    let scale = pts.iter().map(|p| p.amax()).fold(0.0, f64::max).max(1e-300);
    pts[1..]
        .iter()
        .map(|p| p - pts[0])
        .find(|v| v.norm() > 1e-12 * scale)
        .map(|v| v.normalize())
}

/// 5-point Gauss–Legendre nodes and weights on [−1, 1].
const GAUSS5: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683, 0.478_628_670_499_366_5),
    (0.538_469_310_105_683, 0.478_628_670_499_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

fn length_between(seg: &Segment, t0: f64, t1: f64) -> f64 {
    let (m, h) = (0.5 * (t0 + t1), 0.5 * (t1 - t0));
    GAUSS5
        .iter()
        .map(|&(x, w)| w * h * seg.derivative(m + h * x).norm())
        .sum()
}

/// Subintervals per segment in the length table.
const TABLE: usize = 64;

/// A sharp corner found in an outline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corner {
    /// Where (path coordinates after the y flip).
    pub position: Vec2,
    /// Turning angle, radians (0 for a smooth joint).
    pub angle: f64,
}

/// A closed outline: its segments and, per segment, a table of cumulative length.
#[derive(Debug, Clone)]
pub struct ClosedPath {
    segments: Vec<Segment>,
    /// For each segment, cumulative length at `t = k / TABLE` for k = 0..=TABLE.
    tables: Vec<Vec<f64>>,
    /// Cumulative length at the start of each segment (plus the total at the end).
    starts: Vec<f64>,
    /// Closed subpaths in the path data.
    pub subpaths: usize,
    /// Index of this one among them.
    pub chosen: usize,
    /// Corners rounded on the way in.
    pub rounded: Vec<Corner>,
}

impl ClosedPath {
    /// Parses `d` with the default options (largest subpath, y flipped, corners an error).
    ///
    /// # Errors
    /// A [`PathError`] saying what is wrong.
    ///
    /// ```
    /// use grasp::svg_path::{ClosedPath, PathOptions};
    /// let opts = PathOptions { corner_radius: Some(0.1), ..PathOptions::default() };
    /// let path = ClosedPath::parse_with("M0 0 H 2 V 1 H 0 Z", &opts)?;
    /// // Four quarter circles of radius 0.1 replace four corners of 0.2 of edge.
    /// let expected = 6.0 - 8.0 * 0.1 + std::f64::consts::TAU * 0.1;
    /// assert!((path.length() - expected).abs() < 1e-9);
    /// assert_eq!(path.rounded.len(), 4);
    /// # Ok::<(), grasp::svg_path::PathError>(())
    /// ```
    pub fn parse(d: &str) -> Result<Self, PathError> {
        Self::parse_with(d, &PathOptions::default())
    }

    /// Parses `d` with `options`.
    ///
    /// # Errors
    /// A [`PathError`] saying what is wrong.
    pub fn parse_with(d: &str, options: &PathOptions) -> Result<Self, PathError> {
        let mut subpaths = closed_subpaths(d)?;
        if options.y_axis == YAxis::Down {
            for sp in &mut subpaths {
                for seg in sp.iter_mut() {
                    *seg = flip(seg);
                }
            }
        }
        let count = subpaths.len();
        if count == 0 {
            return Err(PathError::NotClosed);
        }
        let chosen = match options.subpath {
            SubpathChoice::Index(i) if i < count => i,
            SubpathChoice::Index(index) => return Err(PathError::NoSuchSubpath { index, count }),
            SubpathChoice::Largest => (0..count)
                .max_by(|&a, &b| {
                    area(&subpaths[a])
                        .abs()
                        .total_cmp(&area(&subpaths[b]).abs())
                })
                .unwrap_or(0),
        };
        let mut segments = subpaths.swap_remove(chosen);
        let corners = corners(&segments);
        let mut rounded = Vec::new();
        if !corners.is_empty() {
            match options.corner_radius {
                None => {
                    let (_, c) = corners[0];
                    let y = if options.y_axis == YAxis::Down {
                        -c.position.y
                    } else {
                        c.position.y
                    };
                    return Err(PathError::SharpCorners {
                        count: corners.len(),
                        x: c.position.x,
                        y,
                        angle_deg: c.angle.to_degrees(),
                    });
                }
                Some(r) if !(r.is_finite() && r > 0.0) => return Err(PathError::BadRadius(r)),
                Some(r) => {
                    segments = round_corners(&segments, &corners, r);
                    rounded = corners.iter().map(|&(_, c)| c).collect();
                }
            }
        }
        let mut path = Self::from_segments(segments)?;
        path.subpaths = count;
        path.chosen = chosen;
        path.rounded = rounded;
        Ok(path)
    }

    fn from_segments(segments: Vec<Segment>) -> Result<Self, PathError> {
        let mut tables = Vec::with_capacity(segments.len());
        let mut starts = Vec::with_capacity(segments.len() + 1);
        let mut total = 0.0;
        for seg in &segments {
            starts.push(total);
            let mut table = Vec::with_capacity(TABLE + 1);
            let mut acc = 0.0;
            table.push(0.0);
            for k in 0..TABLE {
                acc += length_between(seg, k as f64 / TABLE as f64, (k + 1) as f64 / TABLE as f64);
                table.push(acc);
            }
            total += acc;
            tables.push(table);
        }
        starts.push(total);
        if !(total.is_finite() && total > 0.0) {
            return Err(PathError::ZeroLength);
        }
        Ok(Self {
            segments,
            tables,
            starts,
            subpaths: 1,
            chosen: 0,
            rounded: Vec::new(),
        })
    }

    /// Total length of the path.
    pub fn length(&self) -> f64 {
        self.starts.last().copied().unwrap_or(0.0)
    }

    /// The point at length `s` from the start (`0 ≤ s ≤ length`).
    pub fn point_at_length(&self, s: f64) -> Vec2 {
        let s = s.clamp(0.0, self.length());
        let i = self
            .starts
            .partition_point(|&a| a <= s)
            .saturating_sub(1)
            .min(self.segments.len() - 1);
        let (seg, t) = (&self.segments[i], self.param_at(i, s - self.starts[i]));
        seg.point(t)
    }

    /// Parameter of segment `i` at length `local` from its start.
    fn param_at(&self, i: usize, local: f64) -> f64 {
        let seg = &self.segments[i];
        let table = &self.tables[i];
        let k = table
            .partition_point(|&a| a <= local)
            .saturating_sub(1)
            .min(TABLE - 1);
        let (l0, l1) = (table[k], table[k + 1]);
        let t0 = k as f64 / TABLE as f64;
        let t1 = (k + 1) as f64 / TABLE as f64;
        if l1 <= l0 {
            return t0;
        }
        // Newton from the linear guess, kept inside the subinterval.
        let mut t = t0 + (t1 - t0) * (local - l0) / (l1 - l0);
        for _ in 0..4 {
            let g = l0 + length_between(seg, t0, t) - local;
            let v = seg.derivative(t).norm();
            if v <= 0.0 {
                break;
            }
            t = (t - g / v).clamp(t0, t1);
        }
        t
    }

    /// `n` points evenly spaced in length, the first at the path's starting point, in the
    /// direction of the path.
    pub fn sample(&self, n: usize) -> Vec<Vec2> {
        let l = self.length();
        (0..n)
            .map(|k| self.point_at_length(k as f64 * l / n as f64))
            .collect()
    }
}

fn flip(seg: &Segment) -> Segment {
    let f = |p: Vec2| Vec2::new(p.x, -p.y);
    match *seg {
        Segment::Line(a, b) => Segment::Line(f(a), f(b)),
        Segment::Quad(a, c, b) => Segment::Quad(f(a), f(c), f(b)),
        Segment::Cubic(a, c, d, b) => Segment::Cubic(f(a), f(c), f(d), f(b)),
        Segment::Conic(a, c, b, w) => Segment::Conic(f(a), f(c), f(b), w),
    }
}

/// Signed area of a subpath (from a fine polygon).
fn area(segs: &[Segment]) -> f64 {
    let mut pts = Vec::new();
    for s in segs {
        for k in 0..16 {
            pts.push(s.point(k as f64 / 16.0));
        }
    }
    let n = pts.len();
    (0..n)
        .map(|i| grasp_geom::cross(&pts[i], &pts[(i + 1) % n]))
        .sum::<f64>()
        * 0.5
}

/// The closed subpaths of `d`, as absolute segments (degenerate zero-length segments dropped).
fn closed_subpaths(d: &str) -> Result<Vec<Vec<Segment>>, PathError> {
    use svgtypes::PathSegment as P;
    let mut out = Vec::new();
    let mut current: Vec<Segment> = Vec::new();
    let mut start = Vec2::zeros();
    let mut pen = Vec2::zeros();
    let mut started = false;
    // Reflection sources for S and T: the last cubic's second control, the last quad's control.
    let mut last_cubic: Option<Vec2> = None;
    let mut last_quad: Option<Vec2> = None;
    let mut total = 0usize;
    let push = |cur: &mut Vec<Segment>, seg: Segment, total: &mut usize| {
        *total += 1;
        let (a, b) = (seg.start(), seg.end());
        let degenerate = match seg {
            Segment::Line(..) => a == b,
            Segment::Quad(p, c, q) => p == c && c == q,
            Segment::Cubic(p, c, e, q) => p == c && c == e && e == q,
            Segment::Conic(..) => false,
        };
        if !degenerate {
            cur.push(seg);
        }
    };
    let close = |cur: &mut Vec<Segment>, out: &mut Vec<Vec<Segment>>, start: Vec2, pen: Vec2| {
        if cur.is_empty() {
            return;
        }
        if pen != start {
            cur.push(Segment::Line(pen, start));
        }
        out.push(std::mem::take(cur));
    };
    for item in svgtypes::PathParser::from(d) {
        let seg = item.map_err(|e| PathError::Syntax {
            message: e.to_string(),
        })?;
        if total > MAX_SEGMENTS {
            return Err(PathError::TooManySegments);
        }
        if !started && !matches!(seg, P::MoveTo { .. }) {
            return Err(PathError::NoMoveTo);
        }
        let rel = |abs: bool, x: f64, y: f64, pen: Vec2| {
            if abs {
                Vec2::new(x, y)
            } else {
                pen + Vec2::new(x, y)
            }
        };
        let mut cubic_ctrl = None;
        let mut quad_ctrl = None;
        match seg {
            P::MoveTo { abs, x, y } => {
                // An open subpath ends here and is not a candidate.
                if !current.is_empty() && pen == start {
                    close(&mut current, &mut out, start, pen);
                }
                current.clear();
                pen = rel(abs, x, y, pen);
                start = pen;
                started = true;
            }
            P::LineTo { abs, x, y } => {
                let p = rel(abs, x, y, pen);
                push(&mut current, Segment::Line(pen, p), &mut total);
                pen = p;
            }
            P::HorizontalLineTo { abs, x } => {
                let p = Vec2::new(if abs { x } else { pen.x + x }, pen.y);
                push(&mut current, Segment::Line(pen, p), &mut total);
                pen = p;
            }
            P::VerticalLineTo { abs, y } => {
                let p = Vec2::new(pen.x, if abs { y } else { pen.y + y });
                push(&mut current, Segment::Line(pen, p), &mut total);
                pen = p;
            }
            P::CurveTo {
                abs,
                x1,
                y1,
                x2,
                y2,
                x,
                y,
            } => {
                let (c1, c2, p) = (
                    rel(abs, x1, y1, pen),
                    rel(abs, x2, y2, pen),
                    rel(abs, x, y, pen),
                );
                push(&mut current, Segment::Cubic(pen, c1, c2, p), &mut total);
                cubic_ctrl = Some(c2);
                pen = p;
            }
            P::SmoothCurveTo { abs, x2, y2, x, y } => {
                let c1 = last_cubic.map_or(pen, |c| 2.0 * pen - c);
                let (c2, p) = (rel(abs, x2, y2, pen), rel(abs, x, y, pen));
                push(&mut current, Segment::Cubic(pen, c1, c2, p), &mut total);
                cubic_ctrl = Some(c2);
                pen = p;
            }
            P::Quadratic { abs, x1, y1, x, y } => {
                let (c, p) = (rel(abs, x1, y1, pen), rel(abs, x, y, pen));
                push(&mut current, Segment::Quad(pen, c, p), &mut total);
                quad_ctrl = Some(c);
                pen = p;
            }
            P::SmoothQuadratic { abs, x, y } => {
                let c = last_quad.map_or(pen, |c| 2.0 * pen - c);
                let p = rel(abs, x, y, pen);
                push(&mut current, Segment::Quad(pen, c, p), &mut total);
                quad_ctrl = Some(c);
                pen = p;
            }
            P::EllipticalArc {
                abs,
                rx,
                ry,
                x_axis_rotation,
                large_arc,
                sweep,
                x,
                y,
            } => {
                let p = rel(abs, x, y, pen);
                let arc = kurbo::SvgArc {
                    from: kurbo::Point::new(pen.x, pen.y),
                    to: kurbo::Point::new(p.x, p.y),
                    radii: kurbo::Vec2::new(rx, ry),
                    x_rotation: x_axis_rotation.to_radians(),
                    large_arc,
                    sweep,
                };
                match kurbo::Arc::from_svg_arc(&arc) {
                    Some(arc) => {
                        let tol = 1e-9 * arc.radii.x.abs().max(arc.radii.y.abs());
                        let mut from = pen;
                        let v = |q: kurbo::Point| Vec2::new(q.x, q.y);
                        let mut segs = Vec::new();
                        arc.to_cubic_beziers(tol, |c1, c2, q| {
                            segs.push(Segment::Cubic(from, v(c1), v(c2), v(q)));
                            from = v(q);
                        });
                        if let Some(Segment::Cubic(a, b, c, _)) = segs.last().copied() {
                            // End exactly where the path says.
                            let n = segs.len();
                            segs[n - 1] = Segment::Cubic(a, b, c, p);
                        }
                        for s in segs {
                            push(&mut current, s, &mut total);
                        }
                    }
                    // Zero radius or coincident ends: a straight line (SVG's rule).
                    None => push(&mut current, Segment::Line(pen, p), &mut total),
                }
                pen = p;
            }
            P::ClosePath { .. } => {
                close(&mut current, &mut out, start, pen);
                pen = start;
            }
        }
        last_cubic = cubic_ctrl;
        last_quad = quad_ctrl;
        if !(pen.x.is_finite() && pen.y.is_finite()) {
            return Err(PathError::NonFinite);
        }
    }
    // A last subpath that ends where it started counts as closed.
    if !current.is_empty() && pen == start {
        close(&mut current, &mut out, start, pen);
    }
    if !started {
        return Err(PathError::NoMoveTo);
    }
    for sp in &out {
        for s in sp {
            let pts = match *s {
                Segment::Line(a, b) => vec![a, b],
                Segment::Quad(a, c, b) | Segment::Conic(a, c, b, _) => vec![a, c, b],
                Segment::Cubic(a, c, d, b) => vec![a, c, d, b],
            };
            if pts.iter().any(|p| !(p.x.is_finite() && p.y.is_finite())) {
                return Err(PathError::NonFinite);
            }
        }
    }
    Ok(out)
}

/// Joints (index of the segment that ends there) whose turning exceeds [`CORNER_ANGLE_DEG`].
fn corners(segs: &[Segment]) -> Vec<(usize, Corner)> {
    let n = segs.len();
    let limit = CORNER_ANGLE_DEG.to_radians();
    let mut out = Vec::new();
    for i in 0..n {
        let (a, b) = (&segs[i], &segs[(i + 1) % n]);
        let (Some(t0), Some(t1)) = (a.end_tangent(), b.start_tangent()) else {
            continue;
        };
        let angle = grasp_geom::cross(&t0, &t1).atan2(t0.dot(&t1)).abs();
        if angle > limit {
            out.push((
                i,
                Corner {
                    position: a.end(),
                    angle,
                },
            ));
        }
    }
    out
}

/// Rounds each corner with a fillet of radius `r`: each side is cut back by r·tan(θ/2) (at
/// most 45 % of the segment, so that neighbouring fillets never overlap), and the gap is closed
/// by a conic with the circular weight cos(θ/2); between straight sides it is the exact
/// circular arc of radius r.
fn round_corners(segs: &[Segment], corners: &[(usize, Corner)], r: f64) -> Vec<Segment> {
    let n = segs.len();
    let len = |s: &Segment| length_between(s, 0.0, 0.5) + length_between(s, 0.5, 1.0);
    let lengths: Vec<f64> = segs.iter().map(len).collect();
    // Cut-back length at the end of segment i (corner after it) and at the start of i + 1.
    let mut cut_end = vec![0.0; n];
    let mut cut_start = vec![0.0; n];
    for &(i, c) in corners {
        let j = (i + 1) % n;
        let want = r * (0.5 * c.angle).tan();
        let d = want.min(0.45 * lengths[i]).min(0.45 * lengths[j]);
        cut_end[i] = d;
        cut_start[j] = d;
    }
    // Parameter at a length from the start of one segment (bisection on its length).
    let param = |s: &Segment, target: f64| {
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if length_between(s, 0.0, mid) < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let trimmed: Vec<Segment> = (0..n)
        .map(|i| {
            let s = &segs[i];
            let t0 = if cut_start[i] > 0.0 {
                param(s, cut_start[i])
            } else {
                0.0
            };
            let t1 = if cut_end[i] > 0.0 {
                param(s, lengths[i] - cut_end[i])
            } else {
                1.0
            };
            if t0 == 0.0 && t1 == 1.0 {
                *s
            } else {
                s.sub(t0, t1)
            }
        })
        .collect();
    let mut out = Vec::with_capacity(n + corners.len());
    for i in 0..n {
        out.push(trimmed[i]);
        if let Some(&(_, c)) = corners.iter().find(|(k, _)| *k == i) {
            let j = (i + 1) % n;
            let (a, b) = (trimmed[i].end(), trimmed[j].start());
            let (Some(ta), Some(tb)) = (trimmed[i].end_tangent(), trimmed[j].start_tangent())
            else {
                out.push(Segment::Line(a, b));
                continue;
            };
            // The conic's middle control: where the two tangent lines meet.
            let den = grasp_geom::cross(&ta, &tb);
            let apex = if den.abs() > 1e-12 {
                a + ta * (grasp_geom::cross(&(b - a), &tb) / den)
            } else {
                0.5 * (a + b)
            };
            out.push(Segment::Conic(a, apex, b, (0.5 * c.angle).cos()));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn up(d: &str) -> Result<ClosedPath, PathError> {
        ClosedPath::parse_with(
            d,
            &PathOptions {
                y_axis: YAxis::Up,
                corner_radius: Some(1e-9),
                ..PathOptions::default()
            },
        )
    }

    #[test]
    fn square_in_absolute_and_relative_form_agree() {
        let a = up("M 0 0 L 2 0 L 2 2 L 0 2 Z").unwrap();
        let b = up("m0,0 l2,0 0,2 -2,0 z").unwrap();
        let c = up("M0 0H2V2H0Z").unwrap();
        for p in [&b, &c] {
            assert!((a.length() - p.length()).abs() < 1e-6);
            for k in 0..16 {
                let s = k as f64 * a.length() / 16.0;
                assert!((a.point_at_length(s) - p.point_at_length(s)).norm() < 1e-6);
            }
        }
    }

    #[test]
    fn arcs_make_a_circle_of_the_right_length() {
        // Two half arcs of radius 5, as drawing tools write a circle.
        let p = ClosedPath::parse("M 10 5 A 5 5 0 0 1 0 5 a 5 5 0 0 1 10 0 Z").unwrap();
        assert!((p.length() - std::f64::consts::TAU * 5.0).abs() < 1e-7);
        for q in p.sample(50) {
            assert!(
                ((q - Vec2::new(5.0, -5.0)).norm() - 5.0).abs() < 1e-7,
                "{q:?}"
            );
        }
    }

    #[test]
    fn smooth_cubics_reflect_the_previous_control() {
        // S reflects the previous C's second control point: the joint is smooth (no corner).
        let d = "M 0 0 C 0 -5 10 -5 10 0 S 0 5 0 0 Z";
        let p = ClosedPath::parse(d).unwrap();
        assert!(p.rounded.is_empty());
        // T after Q reflects the control point: Q 5 -5 10 0 T 20 0 passes through (15, 2.5).
        let p = up("M 0 0 Q 5 -5 10 0 T 20 0 L 20 10 L 0 10 Z").unwrap();
        let nearest = p
            .sample(20_000)
            .iter()
            .map(|q| (q - Vec2::new(15.0, 2.5)).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 5e-3, "{nearest}");
    }

    #[test]
    fn y_is_flipped_by_default_and_the_largest_subpath_is_chosen() {
        let d = "M 0 0 h 1 v 1 h -1 z M 10 10 h 4 v 4 h -4 z";
        let opts = PathOptions {
            corner_radius: Some(0.01),
            ..PathOptions::default()
        };
        let p = ClosedPath::parse_with(d, &opts).unwrap();
        assert_eq!((p.subpaths, p.chosen), (2, 1));
        let q = p.point_at_length(p.length() * 0.3);
        assert!(q.y <= -10.0 + 1e-9 && q.y >= -14.0 - 1e-9, "{q:?}");
        let first = ClosedPath::parse_with(
            d,
            &PathOptions {
                subpath: SubpathChoice::Index(0),
                ..opts
            },
        )
        .unwrap();
        assert!(first.length() < 4.0 + 1e-9);
        assert!(matches!(
            ClosedPath::parse_with(
                d,
                &PathOptions {
                    subpath: SubpathChoice::Index(2),
                    ..opts
                }
            ),
            Err(PathError::NoSuchSubpath { index: 2, count: 2 })
        ));
    }

    #[test]
    fn sharp_corners_are_an_error_unless_a_radius_is_given() {
        let e = ClosedPath::parse("M 0 0 L 4 0 L 0 3 Z").unwrap_err();
        match e {
            PathError::SharpCorners { count, .. } => assert_eq!(count, 3),
            other => panic!("{other:?}"),
        }
        let opts = PathOptions {
            corner_radius: Some(0.25),
            y_axis: YAxis::Up,
            ..PathOptions::default()
        };
        let p = ClosedPath::parse_with("M 0 0 L 4 0 L 4 4 L 0 4 Z", &opts).unwrap();
        // A rounded square: every sample within the square, corners cut.
        let exact = 16.0 - 8.0 * 0.25 + std::f64::consts::TAU * 0.25;
        assert!((p.length() - exact).abs() < 1e-9, "{}", p.length());
    }

    #[test]
    fn malformed_paths_are_typed_errors() {
        assert!(matches!(
            ClosedPath::parse("L 1 1 Z"),
            Err(PathError::NoMoveTo | PathError::Syntax { .. })
        ));
        assert!(matches!(
            ClosedPath::parse("M 0 0 L 1 0 L 1 1"),
            Err(PathError::NotClosed)
        ));
        assert!(matches!(
            ClosedPath::parse("M 0 0 L 1 x"),
            Err(PathError::Syntax { .. } | PathError::NotClosed)
        ));
        assert!(matches!(
            ClosedPath::parse("M 0 0 Z"),
            Err(PathError::NotClosed)
        ));
    }
}
