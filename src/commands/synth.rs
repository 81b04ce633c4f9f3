//! `grasp synth`: the grasp atlas of a shape under linear elasticity.

use grasp_fem_linear::{ContactModel, EngineKind};
use grasp_synth::{ArcInterval, AtlasParams, GraspAtlas, MIN_FINGERS};
use serde::Serialize;

use super::outline;
use crate::error::Error;
use crate::format::Shape;
use crate::plot::{self, Point};

/// Most still-finger placements accepted with the exact engine: the sweep costs O(N²) time and
/// O(N) memory (20 000 placements take about 6 s and 110 MB on two cores).
pub const MAX_FINGERS: usize = 20_000;
/// Most placements (and elements) with the FEM engine, whose sweep grows faster than N²
/// (1000 take about 0.2 s on two cores, 1500 about 0.5 s).
pub const MAX_FEM_FINGERS: usize = 1_500;

/// What to compute.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SynthRequest {
    /// N, the number of still-finger positions (`--fingers`).
    pub fingers: usize,
    /// M, the finite elements of the mesh with [`EngineKind::Fem`] (`--elements`; default N).
    pub elements: Option<usize>,
    /// Contact model.
    pub contact: ContactModel,
    /// Linear engine.
    pub engine: EngineKind,
}

/// One grasp, in file units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GraspOut {
    /// p̃ − p under the atlas force.
    pub displacement: [f64; 2],
    /// Index i of the still finger, s_q = i L / N.
    pub finger: usize,
    /// Friction margins (rad) at p and q.
    pub margins: [f64; 2],
    /// p.
    pub p: [f64; 2],
    /// q.
    pub q: [f64; 2],
    /// Arc length of p.
    pub s_p: f64,
    /// Arc length of q.
    pub s_q: f64,
}

/// An arc of the curve: `[start, end]` with `start` in [0, L) and `end = start + length`; an
/// `end` beyond L means the arc passes s = 0.
pub type Range = [f64; 2];

/// One row of a region: every p in `p_range` forms a grasp with q at `s_q`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegionRowOut {
    /// Range of p.
    pub p_range: Range,
    /// Arc length of q.
    pub s_q: f64,
}

/// A degenerate graspable region.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegionOut {
    /// Range of p.
    pub p_range: Range,
    /// Range of q.
    pub q_range: Range,
    /// Its rows.
    pub rows: Vec<RegionRowOut>,
}

/// A pair of graspable segments.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SegmentOut {
    /// Whether the curve of the chart closes on itself.
    pub closed: bool,
    /// Turning points of the curve in s_q (0: s_p is a function of s_q along it).
    pub folds: usize,
    /// Segment of p.
    pub p_range: Range,
    /// Number of the pair in pictures (from 1); a pair and its twin with the fingers swapped
    /// share it.
    pub pair: usize,
    /// Segment of q.
    pub q_range: Range,
    /// [s_q, s_p] along the curve (in order of s_q when it has no folds).
    pub samples: Vec<[f64; 2]>,
}

/// Counters of the synthesis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct InfoOut {
    /// Still fingers with at least one (G1) arc.
    pub fingers_with_arcs: usize,
    /// Roots rejected because p would pass q at the atlas force.
    pub rejected_displacement: usize,
    /// Residual samples.
    pub samples: usize,
    /// Sign changes refined.
    pub sign_changes: usize,
}

/// Output of `grasp synth`. Fields are declared in sorted order, the order in which the
/// document has always listed them (`grasp::json` writes them as declared).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AtlasReport {
    /// `clamped` or `point`.
    pub contact: &'static str,
    /// M, the finite elements of the FEM mesh (absent with the exact engine).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elements: Option<usize>,
    /// `exact` or `fem` (the nonlinear model of the atlas at a force is a FEM).
    pub engine: &'static str,
    /// The force (N) at which displacements are reported (in the linear model grasps do not
    /// depend on it; in the nonlinear model they are the grasps at this force).
    pub force: f64,
    /// μ.
    pub friction: f64,
    /// Every isolated grasp, by still finger then s_p.
    pub grasps: Vec<GraspOut>,
    /// Counters.
    pub info: InfoOut,
    /// `linear` (grasps independent of the force) or `nonlinear` (the grasps at `force`).
    pub model: &'static str,
    /// Shape name.
    pub name: String,
    /// N, the number of still-finger positions (`--fingers`).
    pub nodes: usize,
    /// Perimeter L.
    pub perimeter: f64,
    /// Degenerate graspable regions.
    pub regions: Vec<RegionOut>,
    /// Graspable segment pairs.
    pub segments: Vec<SegmentOut>,
    /// Units of every length here.
    pub units: &'static str,
    /// Limits on the accuracy of this atlas (e.g. a FEM mesh past its accurate range), each
    /// stated in words; empty when there are none.
    pub warnings: Vec<String>,
}

pub(crate) fn synth_atlas(shape: &Shape, req: &SynthRequest) -> Result<GraspAtlas, Error> {
    if req.fingers < MIN_FINGERS {
        return Err(Error::request(
            "fingers",
            format!(
                "{} placements requested, at least {MIN_FINGERS} are needed",
                req.fingers
            ),
        ));
    }
    let max = match req.engine {
        EngineKind::Exact => MAX_FINGERS,
        EngineKind::Fem => MAX_FEM_FINGERS,
    };
    if req.fingers > max {
        return Err(Error::request(
            "fingers",
            format!(
                "{} is more than the {max} placements supported by the {} engine (a limit that \
                 keeps the sweep within about 10 s)",
                req.fingers,
                req.engine.name()
            ),
        ));
    }
    if let Some(m) = req.elements {
        if req.engine != EngineKind::Fem {
            return Err(Error::request(
                "elements",
                "only the fem engine uses a mesh",
            ));
        }
        if !(MIN_FINGERS..=MAX_FEM_FINGERS).contains(&m) {
            return Err(Error::request(
                "elements",
                format!(
                    "{m} elements requested; the FEM atlas takes {MIN_FINGERS} to {MAX_FEM_FINGERS}"
                ),
            ));
        }
    }
    let params = AtlasParams {
        engine: req.engine,
        elements: req.elements,
        ..AtlasParams::with_fingers(req.fingers)
    };
    GraspAtlas::compute(
        &shape.contour,
        &shape.material,
        shape.friction,
        req.contact,
        &params,
    )
    .map_err(Error::from)
}

/// Computes the atlas and its report.
///
/// # Errors
/// [`Error::Request`] for N or M out of range, [`Error::Synth`] when the synthesis fails.
///
/// ```
/// use std::path::Path;
/// use grasp::commands::synth::{SynthRequest, atlas};
/// use grasp::fem_linear::EngineKind;
/// use grasp::{ContactModel, Shape};
/// let ring = Shape::from_bytes(br#"{"units": "mm", "curve": {"type": "circle", "radius": 4},
///     "material": {"youngs_modulus": 1e6, "width": 0.1, "height": 0.1}, "friction": 0.8}"#,
///     Path::new("ring.json"))?;
/// let req = SynthRequest {
///     fingers: 16,
///     elements: None,
///     contact: ContactModel::Point,
///     engine: EngineKind::Exact,
/// };
/// let (atlas, report) = atlas(&ring, &req)?;
/// // Point contacts on a ring: one diametral grasp per still finger, reported in millimetres.
/// assert_eq!(report.grasps.len(), 16);
/// assert_eq!(atlas.grasps.len(), 16);
/// let l = report.perimeter;
/// assert!((l - 8.0 * std::f64::consts::PI).abs() < 1e-12);
/// for g in &report.grasps {
///     assert!(((g.s_p - g.s_q).rem_euclid(l) - 0.5 * l).abs() < 1e-8 * l);
/// }
/// // μ comes from the shape, never from a default.
/// assert_eq!(report.friction, 0.8);
/// # Ok::<(), grasp::Error>(())
/// ```
pub fn atlas(shape: &Shape, req: &SynthRequest) -> Result<(GraspAtlas, AtlasReport), Error> {
    let atlas = synth_atlas(shape, req)?;
    let report = report(shape, req, &atlas);
    Ok((atlas, report))
}

fn range(shape: &Shape, a: &ArcInterval) -> Range {
    [shape.len_out(a.start), shape.len_out(a.start + a.length)]
}

/// The report of an atlas, in file units.
pub fn report(shape: &Shape, req: &SynthRequest, atlas: &GraspAtlas) -> AtlasReport {
    let u = shape.units;
    let mut r = AtlasReport {
        name: shape.name.clone(),
        units: u.symbol(),
        perimeter: u.from_si(atlas.perimeter),
        nodes: req.fingers,
        elements: match atlas.engine {
            EngineKind::Exact => None,
            EngineKind::Fem => Some(atlas.params.elements.unwrap_or(atlas.params.fingers)),
        },
        contact: atlas.model.name(),
        engine: atlas.engine.name(),
        model: "linear",
        friction: atlas.friction,
        force: atlas.force,
        grasps: atlas
            .grasps
            .iter()
            .map(|g| GraspOut {
                finger: g.finger,
                s_q: u.from_si(g.s_q),
                s_p: u.from_si(g.s_p),
                q: shape.point_out(g.q),
                p: shape.point_out(g.p),
                displacement: u.point_from_si(g.displacement),
                margins: [g.margin_p, g.margin_q],
            })
            .collect(),
        regions: atlas
            .regions
            .iter()
            .map(|r| RegionOut {
                q_range: range(shape, &r.q_arc),
                p_range: range(shape, &r.p_arc),
                rows: r
                    .rows
                    .iter()
                    .map(|row| RegionRowOut {
                        s_q: u.from_si(row.s_q),
                        p_range: range(shape, &row.p_arc),
                    })
                    .collect(),
            })
            .collect(),
        segments: atlas
            .segments
            .iter()
            .map(|s| SegmentOut {
                q_range: range(shape, &s.q_arc),
                p_range: range(shape, &s.p_arc),
                pair: 0,
                closed: s.closed,
                folds: s.folds,
                samples: s
                    .omega
                    .iter()
                    .map(|c| [u.from_si(c.s_q), u.from_si(c.s_p)])
                    .collect(),
            })
            .collect(),
        info: InfoOut {
            fingers_with_arcs: atlas.info.fingers_with_arcs,
            samples: atlas.info.samples,
            sign_changes: atlas.info.sign_changes,
            rejected_displacement: atlas.info.rejected_displacement,
        },
        warnings: atlas.warnings.iter().map(ToString::to_string).collect(),
    };
    for (seg, g) in r.segments.iter_mut().zip(atlas.mirror_groups()) {
        seg.pair = g + 1;
    }
    r
}

/// Points of the arc `[a, b]` (file units, b ≥ a, possibly past L) on the curve.
fn arc_points(shape: &Shape, r: Range) -> Vec<Point> {
    let l = shape.contour.perimeter();
    let (a, b) = (shape.units.to_si(r[0]), shape.units.to_si(r[1]));
    let n = (((b - a) / l) * super::OUTLINE_POINTS as f64)
        .ceil()
        .max(2.0) as usize;
    (0..=n)
        .map(|k| shape.point_out(shape.contour.point(a + (b - a) * k as f64 / n as f64)))
        .collect()
}

/// The picture of `grasp synth`: segment pairs on the shape and the (s_p, s_q) chart.
pub fn atlas_scene(shape: &Shape, r: &AtlasReport) -> plot::AtlasScene {
    let l = r.perimeter;
    let wrap = |s: f64| s.rem_euclid(l);
    let mut in_segment = vec![false; r.grasps.len()];
    let groups: Vec<usize> = r
        .segments
        .iter()
        .map(|s| s.pair.saturating_sub(1))
        .collect();
    let pairs = r
        .segments
        .iter()
        .zip(&groups)
        .map(|(s, &group)| plot::SegmentPairScene {
            group,
            q_arc: arc_points(shape, s.q_range),
            p_arc: arc_points(shape, s.p_range),
            chart: s
                .samples
                .iter()
                .map(|&[sq, sp]| [wrap(sp), wrap(sq)])
                .collect(),
        })
        .collect();
    // Grasps that belong to a traced segment are drawn with it; the rest as dots.
    for s in &r.segments {
        for sample in &s.samples {
            if let Some(i) = r
                .grasps
                .iter()
                .position(|g| g.s_q == sample[0] && g.s_p == sample[1])
            {
                in_segment[i] = true;
            }
        }
    }
    let isolated = r
        .grasps
        .iter()
        .zip(&in_segment)
        .filter(|(_, used)| !**used)
        .map(|(g, _)| [wrap(g.s_p), wrap(g.s_q)])
        .collect();
    let mut regions = Vec::new();
    for region in &r.regions {
        for row in &region.rows {
            let (a, b) = (row.p_range[0], row.p_range[1]);
            let y = wrap(row.s_q);
            if b <= l {
                regions.push(vec![[a, y], [b, y]]);
            } else {
                regions.push(vec![[a, y], [l, y]]);
                regions.push(vec![[0.0, y], [b - l, y]]);
            }
        }
    }
    plot::AtlasScene {
        title: format!(
            "{}: {} grasps, {} segment pairs, {} regions (N = {}, {} contact, {} engine)",
            r.name,
            r.grasps.len(),
            groups.iter().max().map_or(0, |g| g + 1),
            r.regions.len(),
            r.nodes,
            r.contact,
            r.engine
        ),
        units: r.units.to_string(),
        perimeter: l,
        outline: outline(shape),
        origin: shape.point_out(shape.contour.at(0.0).position),
        pairs,
        isolated,
        regions,
        row_spacing: l / r.nodes.max(1) as f64,
    }
}

/// An arc `[start, end]` of the report (its end past the perimeter `l` when it runs through
/// s = 0) as text in units `un`, both ends on the loop: `[27.15, 1.65] mm through s = 0`.
fn range_text(r: Range, l: f64, un: &str) -> String {
    let sig = |v: f64| crate::numfmt::sig_n(v, 5);
    if r[1] > l {
        format!("[{}, {}] {un} through s = 0", sig(r[0]), sig(r[1] - l))
    } else {
        format!("[{}, {}] {un}", sig(r[0]), sig(r[1]))
    }
}

/// A human-readable summary.
pub fn atlas_text(r: &AtlasReport) -> String {
    let un = r.units;
    let mut s = format!(
        "{}: perimeter {} {un}, N = {}, {} contact, {} engine\n  {} grasps, {} regions, {} segment pairs ({} up to the q <-> p mirror, as numbered in the picture)\n",
        r.name,
        crate::numfmt::sig(r.perimeter),
        r.nodes,
        r.contact,
        r.engine,
        r.grasps.len(),
        r.regions.len(),
        r.segments.len(),
        r.segments.iter().map(|s| s.pair).max().unwrap_or(0)
    );
    for w in &r.warnings {
        s.push_str(&format!("  warning: {w}\n"));
    }
    for (i, seg) in r.segments.iter().enumerate() {
        s.push_str(&format!(
            "  segment {} (pair {}): q in {}, p in {}, {} samples\n",
            i + 1,
            seg.pair,
            range_text(seg.q_range, r.perimeter, un),
            range_text(seg.p_range, r.perimeter, un),
            seg.samples.len()
        ));
    }
    s
}

/// Most still-finger placements (and elements) accepted by the atlas at a force, whose every
/// sample is a nonlinear solve (its cost grows like N² M; see `docs/performance.md`).
pub const MAX_FORCE_FINGERS: usize = 1_000;
/// Most forces in one `synth --model nonlinear` run.
pub const MAX_FORCES: usize = 8;

/// What to compute for `grasp synth --model nonlinear`: the atlas at each force.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceRequest {
    /// N, the number of still-finger positions (`--fingers`).
    pub fingers: usize,
    /// Elements of the nonlinear mesh (`--elements`; default 200).
    pub elements: Option<usize>,
    /// Contact model.
    pub contact: ContactModel,
    /// The squeezing forces (N), each giving one atlas (`--force F1,F2,..`).
    pub forces: Vec<f64>,
}

/// Default elements of the nonlinear mesh of `synth --model nonlinear`.
pub const DEFAULT_FORCE_ELEMENTS: usize = 200;

/// Output of `grasp synth --model nonlinear` with several forces: one atlas report per force.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ForceSeriesReport {
    /// The atlas at each force (same form as `grasp synth`, model `nonlinear`).
    pub atlases: Vec<AtlasReport>,
    /// The forces (N), in the order asked.
    pub forces: Vec<f64>,
    /// Always `nonlinear`.
    pub model: &'static str,
    /// Shape name.
    pub name: String,
    /// Units of every length here.
    pub units: &'static str,
}

/// The atlas at each requested force under the nonlinear model, and their reports.
///
/// # Errors
/// [`Error::Request`] for N, M or a force out of range, [`Error::Synth`] when the synthesis
/// fails.
pub fn atlas_at_forces(
    shape: &Shape,
    req: &ForceRequest,
) -> Result<(Vec<grasp_synth::ForceAtlas>, Vec<AtlasReport>), Error> {
    if !(MIN_FINGERS..=MAX_FORCE_FINGERS).contains(&req.fingers) {
        return Err(Error::request(
            "fingers",
            format!(
                "{} placements requested; the atlas at a force takes {MIN_FINGERS} to \
                 {MAX_FORCE_FINGERS}",
                req.fingers
            ),
        ));
    }
    let elements = req.elements.unwrap_or(DEFAULT_FORCE_ELEMENTS);
    if !(MIN_FINGERS..=MAX_FORCE_FINGERS).contains(&elements) {
        return Err(Error::request(
            "elements",
            format!(
                "{elements} elements requested; the atlas at a force takes {MIN_FINGERS} to \
                 {MAX_FORCE_FINGERS}"
            ),
        ));
    }
    if req.forces.is_empty() || req.forces.len() > MAX_FORCES {
        return Err(Error::request(
            "force",
            format!(
                "{} forces given; --model nonlinear takes 1 to {MAX_FORCES}",
                req.forces.len()
            ),
        ));
    }
    if let Some(f) = req.forces.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
        return Err(Error::request(
            "force",
            format!("{f} N: each force must be finite and positive"),
        ));
    }
    let mut atlases = Vec::new();
    let mut reports = Vec::new();
    for &force in &req.forces {
        let mut params = grasp_synth::ForceParams::new(force, req.fingers);
        params.elements = elements;
        let atlas = grasp_synth::ForceAtlas::compute(
            &shape.contour,
            &shape.material,
            shape.friction,
            req.contact,
            &params,
        )
        .map_err(|e| match e {
            grasp_synth::SynthError::InvalidParameter {
                name: "force",
                value,
                reason,
            } => Error::request("force", format!("{value:e} N: must be {reason}")),
            other => Error::Synth(other),
        })?;
        let lin_req = SynthRequest {
            fingers: req.fingers,
            elements: Some(elements),
            contact: req.contact,
            engine: EngineKind::Fem,
        };
        let mut r = report(shape, &lin_req, &atlas.atlas);
        r.model = "nonlinear";
        reports.push(r);
        atlases.push(atlas);
    }
    Ok((atlases, reports))
}

/// The picture of `synth --model nonlinear` with several forces: every force's segment pairs
/// and chart in one figure, coloured by force (pair k = the k-th force).
pub fn force_series_scene(shape: &Shape, r: &ForceSeriesReport) -> plot::AtlasScene {
    let mut scenes: Vec<plot::AtlasScene> =
        r.atlases.iter().map(|a| atlas_scene(shape, a)).collect();
    let mut base = scenes.remove(0);
    for p in &mut base.pairs {
        p.group = 0;
    }
    for (k, s) in scenes.into_iter().enumerate() {
        base.pairs.extend(s.pairs.into_iter().map(|mut p| {
            p.group = k + 1;
            p
        }));
        base.isolated.extend(s.isolated);
        base.regions.extend(s.regions);
    }
    let forces: Vec<String> = r
        .forces
        .iter()
        .enumerate()
        .map(|(k, f)| format!("{}: {} N", k + 1, crate::numfmt::sig(*f)))
        .collect();
    base.title = format!(
        "{}: grasps at forces {} (nonlinear, {} contact); colour = force",
        r.name,
        forces.join(", "),
        r.atlases.first().map_or("", |a| a.contact)
    );
    base
}

/// A human-readable summary of several atlases at a force.
pub fn force_series_text(r: &ForceSeriesReport) -> String {
    r.atlases
        .iter()
        .zip(&r.forces)
        .map(|(a, f)| format!("at {} N:\n{}", crate::numfmt::sig(*f), atlas_text(a)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::range_text;

    #[test]
    fn an_arc_through_the_origin_is_printed_with_both_ends_on_the_loop() {
        assert_eq!(range_text([2.25, 12.45], 30.0, "mm"), "[2.25, 12.45] mm");
        assert_eq!(
            range_text([27.15, 31.65], 30.0, "mm"),
            "[27.15, 1.65] mm through s = 0"
        );
    }
}
