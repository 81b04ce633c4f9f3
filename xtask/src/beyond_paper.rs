//! Beyond the paper: the Fig. 4 shape's grasps at a force (nonlinear model) over its linear
//! chart.

use grasp::fem_linear::ContactModel;
use grasp::plot::{self, AtlasScene, Point, SegmentPairScene};
use grasp::synth::{ArcSpan, ForceAtlas, ForceParams, GraspAtlas};
use serde_json::{Value, json};

use crate::XtaskError;
use crate::figures;
use crate::report::{Section, num};
use crate::study::Fixture;

/// Still fingers (and p samples) of the atlases at a force: enough to show how the chart moves,
/// few enough to keep the reproduction's added time to seconds (`--quick`: fewer).
const FINGERS: [usize; 2] = [48, 16];
/// Elements of their nonlinear mesh (full, `--quick`).
const ELEMENTS: [usize; 2] = [120, 64];
/// The forces, as multiples of f₁.
const MULTIPLES: [f64; 3] = [1.0, 2.0, 5.0];

/// What the section adds to the report: the section, its picture (stem, SVG) and its numbers.
pub struct BeyondPaper {
    /// The report section (its figure is added by the caller once the picture is written).
    pub section: Section,
    /// File stem and SVG of the overlay of the charts.
    pub picture: (String, String),
    /// Numbers for `numbers.json`.
    pub numbers: Vec<(String, Value)>,
}

fn arc_points(fx: &Fixture, arc: &ArcSpan) -> Vec<Point> {
    let k = 40;
    (0..=k)
        .map(|i| {
            let p = fx
                .contour
                .point(arc.start + arc.length * i as f64 / k as f64);
            [p.x / fx.unit, p.y / fx.unit]
        })
        .collect()
}

fn pairs_of(fx: &Fixture, atlas: &GraspAtlas, group: usize) -> Vec<SegmentPairScene> {
    atlas
        .segments
        .iter()
        .map(|s| SegmentPairScene {
            group,
            q_arc: arc_points(fx, &s.q_arc),
            p_arc: arc_points(fx, &s.p_arc),
            chart: s
                .omega
                .iter()
                .map(|c| [c.s_p / fx.unit, c.s_q / fx.unit])
                .collect(),
        })
        .collect()
}

/// The Fig. 4 shape's atlas (`Clamped`) at f₁, 2 f₁ and 5 f₁ over the linear one of the same
/// grid; `f1` (N) is the force that moves the Fig. 4 placement's p by a tenth of |pq| in linear
/// theory.
///
/// # Errors
/// Synthesis failures.
pub fn section(fx: &Fixture, f1: f64, quick: bool) -> Result<BeyondPaper, XtaskError> {
    let fingers = FINGERS[usize::from(quick)];
    let elements = ELEMENTS[usize::from(quick)];
    let mut sec = Section::new(
        "beyond",
        "Beyond the paper: grasps at a force",
        "The paper's grasps do not depend on the force because its theory is linear; it names \
         large deformation as future work.",
    );
    let linear = GraspAtlas::compute(
        &fx.contour,
        &fx.material,
        fx.friction,
        ContactModel::Clamped,
        &grasp::synth::AtlasParams::with_fingers(fingers),
    )?;
    let mut pairs = pairs_of(fx, &linear, 0);
    let mut isolated = Vec::new();
    let mut numbers = vec![
        ("beyond.f1_N".to_string(), json!(f1)),
        ("beyond.fingers".to_string(), json!(fingers)),
        ("beyond.elements".to_string(), json!(elements)),
        (
            "beyond.linear_grasps".to_string(),
            json!(linear.grasps.len()),
        ),
    ];
    let mut rows = vec![vec![
        "linear".to_string(),
        "—".to_string(),
        linear.grasps.len().to_string(),
        linear.segments.len().to_string(),
        "—".to_string(),
        "—".to_string(),
    ]];
    for (k, &mult) in MULTIPLES.iter().enumerate() {
        let mut params = ForceParams::new(mult * f1, fingers);
        params.elements = elements;
        let at = ForceAtlas::compute(
            &fx.contour,
            &fx.material,
            fx.friction,
            ContactModel::Clamped,
            &params,
        )?;
        // How far the roots moved: for each grasp, the nearest linear grasp of its finger.
        let l = fx.contour.perimeter();
        let shift = at
            .atlas
            .grasps
            .iter()
            .filter_map(|g| {
                linear
                    .grasps
                    .iter()
                    .filter(|x| x.finger == g.finger)
                    .map(|x| {
                        let d = (x.s_p - g.s_p).rem_euclid(l);
                        d.min(l - d)
                    })
                    .min_by(f64::total_cmp)
            })
            .fold(0.0f64, f64::max);
        let along = at.details.iter().map(|d| d.along).fold(0.0f64, f64::max);
        let key = format!("beyond.{}f1", mult);
        numbers.push((format!("{key}.grasps"), json!(at.atlas.grasps.len())));
        numbers.push((format!("{key}.segments"), json!(at.atlas.segments.len())));
        numbers.push((
            format!("{key}.largest_root_shift_mm"),
            json!(shift / fx.unit),
        ));
        numbers.push((format!("{key}.largest_along"), json!(along)));
        numbers.push((format!("{key}.info"), json!(format!("{:?}", at.info))));
        rows.push(vec![
            format!("{} f₁", num(mult, 2)),
            num(mult * f1, 3),
            at.atlas.grasps.len().to_string(),
            at.atlas.segments.len().to_string(),
            num(shift / fx.unit, 3),
            num(along, 3),
        ]);
        pairs.extend(pairs_of(fx, &at.atlas, k + 1));
        let on: std::collections::HashSet<usize> = at
            .atlas
            .segments
            .iter()
            .flat_map(|s| s.grasps.iter().copied())
            .collect();
        isolated.extend(
            at.atlas
                .grasps
                .iter()
                .enumerate()
                .filter(|(i, _)| !on.contains(i))
                .map(|(_, g)| [g.s_p / fx.unit, g.s_q / fx.unit]),
        );
    }
    let scene = AtlasScene {
        title: format!(
            "Fig. 4 shape, Clamped, N = {fingers}: 1 linear, 2 f₁, 3 2f₁, 4 5f₁ (f₁ = {} N)",
            num(f1, 3)
        ),
        units: fx.unit_symbol.to_string(),
        perimeter: fx.perimeter_out(),
        outline: figures::outline(fx),
        origin: {
            let p = fx.contour.point(0.0);
            [p.x / fx.unit, p.y / fx.unit]
        },
        pairs,
        isolated,
        regions: Vec::new(),
        row_spacing: fx.perimeter_out() / fingers as f64,
    };
    let svg = plot::atlas_figure(&scene).to_svg();
    sec.text(format!(
        "A placement is a grasp at force F when the equilibrium its load path from rest reaches \
         is stable, p̃ lies on segment pq, and pq lies in the friction cones of the deformed \
         contacts (docs/mechanics.md, section 5.8). The Fig. 4 shape's atlas at f₁ = {} N (the \
         force that moves the Fig. 4 placement's p by a tenth of |pq| in linear theory), 2 f₁ \
         and 5 f₁, nonlinear model with {elements} elements, N = {fingers} still fingers, over \
         the linear (exact) atlas of the same grid. As the force grows the roots move away from \
         the linear chart; the table gives the largest move of a root from the nearest linear \
         root of its still finger, and the largest (p̃ − p)·u / |pq|.",
        num(f1, 3)
    ));
    sec.table(
        &[
            "force",
            "F (N)",
            "grasps",
            "segment pairs",
            "largest root shift (mm)",
            "largest along",
        ],
        rows,
    );
    Ok(BeyondPaper {
        section: sec,
        picture: ("beyond-force-charts".to_string(), svg),
        numbers,
    })
}
