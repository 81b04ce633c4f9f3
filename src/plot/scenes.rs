//! What each picture shows, in plain coordinates of the shape file's units.

use super::Point;

/// One finger contact to draw: position, friction cone edges and label.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactMark {
    /// Position.
    pub position: Point,
    /// Unit edge directions of the friction cone.
    pub cone_edges: (Point, Point),
    /// Label (`p`, `q`).
    pub label: String,
}

/// The shape on its own: outline, the arc-length origin (black dot) and marked points.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeScene {
    /// Title line.
    pub title: String,
    /// The closed curve, sampled.
    pub outline: Vec<Point>,
    /// σ(0).
    pub origin: Point,
    /// An arrow beside σ(0) showing the direction of increasing s: (tail, head).
    pub direction: (Point, Point),
    /// Inflection points.
    pub inflections: Vec<Point>,
    /// Curvature extremes: where, and their label (`κ max 0.25 1/mm`).
    pub extremes: Vec<(Point, String)>,
    /// Lines under the title (fit error, SVG choices).
    pub notes: Vec<String>,
}

/// A squeeze: undeformed shape with cones at p and q, p → p̃ and the deformed shape dashed.
#[derive(Debug, Clone, PartialEq)]
pub struct DeformScene {
    /// Title line.
    pub title: String,
    /// Undeformed curve.
    pub outline: Vec<Point>,
    /// σ(0).
    pub origin: Point,
    /// Deformed curve, if known.
    pub deformed: Option<Vec<Point>>,
    /// The still finger q.
    pub q: ContactMark,
    /// The squeezing finger p.
    pub p: ContactMark,
    /// Where p moves to.
    pub p_displaced: Point,
}

/// One pair of graspable segments and its branch of the chart.
///
/// Pairs with the same `group` are the same two segments with the fingers swapped (in the
/// clamped model G(p, q) is a grasp iff G(q, p) is): they share a colour and a number, and
/// their arcs are drawn once.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentPairScene {
    /// Colour and number group (numbers are `group + 1`).
    pub group: usize,
    /// The arc swept by q, sampled.
    pub q_arc: Vec<Point>,
    /// The arc swept by p, sampled.
    pub p_arc: Vec<Point>,
    /// The branch in the chart, as (s_p, s_q) points.
    pub chart: Vec<Point>,
}

/// The atlas: segment pairs on the shape (left) and the (s_p, s_q) chart (right).
#[derive(Debug, Clone, PartialEq)]
pub struct AtlasScene {
    /// Title line.
    pub title: String,
    /// Unit symbol for the axes.
    pub units: String,
    /// Perimeter L (the chart covers [0, L]²).
    pub perimeter: f64,
    /// The closed curve, sampled.
    pub outline: Vec<Point>,
    /// σ(0).
    pub origin: Point,
    /// Segment pairs, numbered from 1 in this order.
    pub pairs: Vec<SegmentPairScene>,
    /// Isolated roots (s_p, s_q) not on any traced segment.
    pub isolated: Vec<Point>,
    /// Rows of graspable regions as polylines in the chart, (s_p, s_q).
    pub regions: Vec<Vec<Point>>,
    /// Spacing of region rows in s_q (L / N), so the rows are drawn as a filled band.
    pub row_spacing: f64,
}
