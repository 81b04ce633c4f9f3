//! Scenes for the facade's plotting helpers (`grasp::plot`), in the fixture's units.

use grasp::fem_linear::Material;
use grasp::geom::{FrictionCone, Vec2};
use grasp::plot::{self, AtlasScene, ContactMark, DeformScene, Point, SegmentPairScene};
use grasp::synth::{ArcInterval, GraspAtlas};

use crate::XtaskError;
use crate::study::Fixture;

/// Samples of an outline.
pub const OUTLINE_SAMPLES: usize = 600;

fn out(fx: &Fixture, p: Vec2) -> Point {
    [p.x / fx.unit, p.y / fx.unit]
}

/// The outline of a fixture, in its units.
pub fn outline(fx: &Fixture) -> Vec<Point> {
    fx.contour
        .sample(OUTLINE_SAMPLES)
        .into_iter()
        .map(|p| out(fx, p))
        .collect()
}

fn arc_points(fx: &Fixture, arc: &ArcInterval) -> Vec<Point> {
    let k = 40;
    (0..=k)
        .map(|i| {
            out(
                fx,
                fx.contour
                    .point(arc.start + arc.length * i as f64 / k as f64),
            )
        })
        .collect()
}

/// Numbering of segment pairs: a pair and its mirror image (q and p swapped, which the
/// `Clamped` model makes a grasp too) share a colour and a number.
/// The library's [`GraspAtlas::mirror_groups`], which the `grasp synth` command uses too.
pub fn pair_groups(atlas: &GraspAtlas) -> Vec<usize> {
    atlas.mirror_groups()
}

/// Table I, rows 1–2, for one atlas.
pub fn atlas_svg(fx: &Fixture, atlas: &GraspAtlas, title: &str) -> String {
    let groups = pair_groups(atlas);
    let pairs = atlas
        .segments
        .iter()
        .zip(&groups)
        .map(|(s, &group)| SegmentPairScene {
            group,
            q_arc: arc_points(fx, &s.q_arc),
            p_arc: arc_points(fx, &s.p_arc),
            chart: s
                .omega
                .iter()
                .map(|c| [c.s_p / fx.unit, c.s_q / fx.unit])
                .collect(),
        })
        .collect();
    let on_segment: Vec<bool> = {
        let mut v = vec![false; atlas.grasps.len()];
        for s in &atlas.segments {
            for &i in &s.grasps {
                if let Some(f) = v.get_mut(i) {
                    *f = true;
                }
            }
        }
        v
    };
    let isolated = atlas
        .grasps
        .iter()
        .zip(&on_segment)
        .filter(|(_, on)| !**on)
        .map(|(g, _)| [g.s_p / fx.unit, g.s_q / fx.unit])
        .collect();
    let regions = atlas
        .regions
        .iter()
        .flat_map(|r| r.rows.iter())
        .map(|row| {
            vec![
                [row.p_arc.start / fx.unit, row.s_q / fx.unit],
                [
                    (row.p_arc.start + row.p_arc.length) / fx.unit,
                    row.s_q / fx.unit,
                ],
            ]
        })
        .collect();
    let scene = AtlasScene {
        title: title.to_string(),
        units: fx.unit_symbol.to_string(),
        perimeter: fx.perimeter_out(),
        outline: outline(fx),
        origin: out(fx, fx.contour.point(0.0)),
        pairs,
        isolated,
        regions,
        row_spacing: fx.perimeter_out() / atlas.params.fingers as f64,
    };
    plot::atlas_figure(&scene).to_svg()
}

fn contact(fx: &Fixture, s: f64, label: &str) -> Result<ContactMark, XtaskError> {
    let cp = fx.contour.at(s);
    let cone = FrictionCone::new(cp.position, cp.normal, fx.friction)?;
    let (a, b) = cone.edges();
    Ok(ContactMark {
        position: out(fx, cp.position),
        cone_edges: ([a.x, a.y], [b.x, b.y]),
        label: label.into(),
    })
}

/// A squeeze picture (Fig. 4, Fig. 6): `p_drawn` and `deformed` are already scaled as the
/// caption states.
pub fn deform_svg(
    fx: &Fixture,
    s_q: f64,
    s_p: f64,
    p_drawn: Vec2,
    deformed: Option<&[Vec2]>,
    title: &str,
) -> Result<String, XtaskError> {
    let scene = DeformScene {
        title: title.to_string(),
        outline: outline(fx),
        origin: out(fx, fx.contour.point(0.0)),
        deformed: deformed.map(|d| d.iter().map(|p| out(fx, *p)).collect()),
        q: contact(fx, s_q, "q")?,
        p: contact(fx, s_p, "p")?,
        p_displaced: out(fx, p_drawn),
    };
    Ok(plot::deform_figure(&scene).to_svg())
}

/// The material line of a caption.
pub fn material_line(m: &Material) -> String {
    format!(
        "E = {} Pa, w = h = {} mm, EI = {} N m²",
        crate::report::num(m.youngs_modulus, 3),
        crate::report::num(m.height * 1e3, 3),
        crate::report::num(m.bending_stiffness(), 3)
    )
}
