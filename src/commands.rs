//! What the `grasp` subcommands compute, as serialisable reports in the shape file's units.
//!
//! Each report is built from a validated [`Shape`] and converted back to the file's units
//! here, once. The binary only parses arguments, calls these and writes the results.

pub mod deform;
pub mod rank;
pub mod strength;
pub mod synth;

use grasp_geom::Contour;
use serde::Serialize;

use crate::format::Shape;
use crate::numfmt::{sig, sig_n};
use crate::plot::{self, Point};

/// A point of the curve with its arc length, in file units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CurveLocation {
    /// Arc length.
    pub s: f64,
    /// σ(s).
    pub point: [f64; 2],
}

/// A curvature extreme.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CurvatureExtreme {
    /// Arc length.
    pub s: f64,
    /// σ(s).
    pub point: [f64; 2],
    /// κ(s), in 1/unit (positive where the curve is locally convex).
    pub curvature: f64,
}

/// Curvature extremes of the curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CurvatureSummary {
    /// Smallest κ.
    pub min: CurvatureExtreme,
    /// Largest κ.
    pub max: CurvatureExtreme,
}

/// Output of `grasp shape`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShapeReport {
    /// Shape name.
    pub name: String,
    /// Units of every length here.
    pub units: &'static str,
    /// Perimeter L.
    pub perimeter: f64,
    /// Enclosed area (unit²).
    pub area: f64,
    /// `counter_clockwise` or `clockwise`.
    pub orientation: &'static str,
    /// σ(0), the arc-length origin.
    pub origin: [f64; 2],
    /// Bounding box `[[x_min, y_min], [x_max, y_max]]` of the curve.
    pub bounding_box: [[f64; 2]; 2],
    /// Curvature extremes.
    pub curvature: CurvatureSummary,
    /// Points where κ changes sign, in order of s.
    pub inflections: Vec<CurveLocation>,
    /// Friction coefficient.
    pub friction: f64,
    /// What the curve construction measured: fit error, SVG subpath and corners.
    pub notes: Vec<String>,
}

/// Samples of κ per curve piece used to locate extremes and sign changes.
const SAMPLES_PER_PIECE: usize = 8;
/// Fewest curvature samples on any curve.
const MIN_SAMPLES: usize = 720;

/// Arc lengths of an even sample of the contour, fine enough to separate features.
fn sample_arcs(contour: &Contour) -> Vec<f64> {
    let n = (contour.pieces().len() * SAMPLES_PER_PIECE).max(MIN_SAMPLES);
    (0..n)
        .map(|k| k as f64 * contour.perimeter() / n as f64)
        .collect()
}

/// Curvature extremes: the sampled extreme refined by golden-section search.
fn curvature_extremes(contour: &Contour, arcs: &[f64], kappa: &[f64]) -> (f64, f64) {
    let n = arcs.len();
    let ds = contour.perimeter() / n as f64;
    let refine = |i: usize, sign: f64| {
        // Maximise sign·κ on [s_i − ds, s_i + ds].
        let f = |s: f64| sign * contour.at(s).curvature;
        let (mut a, mut b) = (arcs[i] - ds, arcs[i] + ds);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
        let (mut fc, mut fd) = (f(c), f(d));
        for _ in 0..60 {
            if fc > fd {
                b = d;
                d = c;
                fd = fc;
                c = b - g * (b - a);
                fc = f(c);
            } else {
                a = c;
                c = d;
                fc = fd;
                d = a + g * (b - a);
                fd = f(d);
            }
        }
        let s = 0.5 * (a + b);
        // Never report worse than the sample itself.
        if f(s) >= sign * kappa[i] {
            contour.wrap(s)
        } else {
            arcs[i]
        }
    };
    let imin = (0..n).fold(0, |m, i| if kappa[i] < kappa[m] { i } else { m });
    let imax = (0..n).fold(0, |m, i| if kappa[i] > kappa[m] { i } else { m });
    (refine(imin, -1.0), refine(imax, 1.0))
}

/// Computes the `grasp shape` report.
pub fn shape_report(shape: &Shape) -> ShapeReport {
    let c = &shape.contour;
    let u = shape.units;
    let arcs = sample_arcs(c);
    let kappa: Vec<f64> = arcs.iter().map(|&s| c.at(s).curvature).collect();
    let (s_min, s_max) = curvature_extremes(c, &arcs, &kappa);
    let extreme = |s: f64| {
        let p = c.at(s);
        CurvatureExtreme {
            s: u.from_si(s),
            point: shape.point_out(p.position),
            curvature: p.curvature * u.metres(),
        }
    };
    let pts = c.sample(arcs.len());
    let file_pts: Vec<[f64; 2]> = pts.iter().map(|p| shape.point_out(*p)).collect();
    let bounds = plot::Bounds::of(&file_pts);
    ShapeReport {
        name: shape.name.clone(),
        units: u.symbol(),
        perimeter: u.from_si(c.perimeter()),
        area: c.signed_area().abs() / (u.metres() * u.metres()),
        orientation: match c.orientation() {
            grasp_geom::Orientation::CounterClockwise => "counter_clockwise",
            grasp_geom::Orientation::Clockwise => "clockwise",
        },
        origin: shape.point_out(c.at(0.0).position),
        bounding_box: [bounds.min, bounds.max],
        curvature: CurvatureSummary {
            min: extreme(s_min),
            max: extreme(s_max),
        },
        inflections: grasp_geom::inflections(c)
            .into_iter()
            .map(|s| CurveLocation {
                s: u.from_si(s),
                point: shape.point_out(c.at(s).position),
            })
            .collect(),
        friction: shape.friction,
        notes: shape.notes.clone(),
    }
}

/// Number of points used to draw a curve.
pub const OUTLINE_POINTS: usize = 600;

/// The curve sampled for drawing, in file units.
pub fn outline(shape: &Shape) -> Vec<Point> {
    shape
        .contour
        .sample(OUTLINE_POINTS)
        .into_iter()
        .map(|p| shape.point_out(p))
        .collect()
}

/// The picture of `grasp shape`.
pub fn shape_scene(shape: &Shape, report: &ShapeReport) -> plot::ShapeScene {
    let c = &shape.contour;
    plot::ShapeScene {
        title: format!(
            "{}: L = {} {}, {} inflection(s)",
            report.name,
            sig(report.perimeter),
            report.units,
            report.inflections.len()
        ),
        outline: outline(shape),
        origin: report.origin,
        direction: {
            // Just inside the curve at s = 0, along the tangent.
            let o = c.at(0.0);
            let size = c.perimeter() / std::f64::consts::PI;
            let tail = o.position + 0.06 * size * o.normal;
            let head = tail + 0.12 * size * o.tangent;
            (shape.point_out(tail), shape.point_out(head))
        },
        inflections: report.inflections.iter().map(|i| i.point).collect(),
        extremes: [
            ("min", &report.curvature.min),
            ("max", &report.curvature.max),
        ]
        .iter()
        .map(|(k, e)| {
            (
                e.point,
                format!("κ {k} {} 1/{}", sig_n(e.curvature, 4), report.units),
            )
        })
        .collect(),
        notes: report.notes.clone(),
    }
}

/// A number for a title, in significant digits.
pub fn short_number(v: f64) -> String {
    sig_n(v, 4)
}

/// A human-readable summary of a shape report.
pub fn shape_text(r: &ShapeReport) -> String {
    let u = r.units;
    let mut s = format!(
        "{}\n  perimeter  {} {u}\n  area       {} {u}^2\n  orientation {}\n",
        r.name,
        sig(r.perimeter),
        sig(r.area),
        r.orientation
    );
    s.push_str(&format!(
        "  curvature  min {} 1/{u} at s = {}, max {} 1/{u} at s = {}\n",
        sig(r.curvature.min.curvature),
        sig(r.curvature.min.s),
        sig(r.curvature.max.curvature),
        sig(r.curvature.max.s)
    ));
    if r.inflections.is_empty() {
        s.push_str("  inflections none\n");
    } else {
        let list: Vec<String> = r.inflections.iter().map(|i| sig(i.s)).collect();
        s.push_str(&format!(
            "  inflections {} at s = {}\n",
            r.inflections.len(),
            list.join(", ")
        ));
    }
    for note in &r.notes {
        s.push_str(&format!("  {note}\n"));
    }
    s
}
