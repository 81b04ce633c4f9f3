//! Scenes laid out as figures in the style of the paper's Section VI.

use super::Point;
use super::scenes::{AtlasScene, DeformScene, ShapeScene};
use super::style::{Anchor, Font, Style, escape, pair_colour};
use super::svg::{Bounds, Figure, Panel};
use super::ticks::{nice_ticks, tick_label};

const TITLE_SIZE: f64 = 16.0;
const LABEL_SIZE: f64 = 14.0;

fn draw_origin(panel: &mut Panel, origin: Point) {
    panel.dot(origin, 4.5, &Style::filled("#000000", 1.0, "#000000", 0.5));
}

/// Draws the shape on its own.
pub fn shape_figure(scene: &ShapeScene) -> Figure {
    let (w, h) = (600u32, 600u32);
    let mut fig = Figure::new(w, h);
    let bounds = Bounds::of(&scene.outline);
    let mut panel = Panel::fit(bounds, 0.0, 30.0, w as f64, h as f64 - 30.0, 40.0);
    panel.polyline(&scene.outline, true, &Style::stroke("#000000", 2.0));
    draw_origin(&mut panel, scene.origin);
    panel.arrow(scene.direction.0, scene.direction.1, "#000000", 1.5, 10.0);
    // "s = 0" inside the curve, on the side of the arrow, so it never leaves the picture.
    let (o, t) = (panel.px(scene.origin), panel.px(scene.direction.0));
    let (vx, vy) = (t[0] - o[0], t[1] - o[1]);
    let n = vx.hypot(vy).max(1e-300);
    let h = panel.px(scene.direction.1);
    let (ax, ay) = (h[0] - t[0], h[1] - t[1]);
    let m = ax.hypot(ay).max(1e-300);
    let shift = [
        vx / n * 62.0 - ax / m * 6.0,
        vy / n * 62.0 - ay / m * 6.0 + 5.0,
    ];
    let font = Font::new(LABEL_SIZE, "#000000", Anchor::Middle);
    panel.text(scene.origin, shift, "s = 0", font);
    for p in &scene.inflections {
        panel.dot(*p, 4.0, &Style::filled("#ffffff", 1.0, "#d62728", 1.8));
    }
    for (p, label) in &scene.extremes {
        panel.dot(*p, 3.5, &Style::filled("#1f77b4", 1.0, "#1f77b4", 1.0));
        panel.text(
            *p,
            [0.0, -9.0],
            label,
            Font::new(11.0, "#1f77b4", Anchor::Middle),
        );
    }
    fig.push(panel);
    fig.text(
        w as f64 / 2.0,
        24.0,
        &scene.title,
        TITLE_SIZE,
        Anchor::Middle,
    );
    for (k, note) in scene.notes.iter().enumerate() {
        fig.text(
            w as f64 / 2.0,
            600.0 - 8.0 - 14.0 * (scene.notes.len() - 1 - k) as f64,
            note,
            11.0,
            Anchor::Middle,
        );
    }
    fig
}

/// Draws a squeeze in the style of the paper's Fig. 4 and Fig. 6.
pub fn deform_figure(scene: &DeformScene) -> Figure {
    let (w, h) = (640u32, 640u32);
    let mut fig = Figure::new(w, h);
    let mut bounds = Bounds::of(&scene.outline);
    if let Some(d) = &scene.deformed {
        bounds = bounds.with(d);
    }
    let cone_len = 0.18 * bounds.size();
    let mut panel = Panel::fit(bounds, 0.0, 30.0, w as f64, h as f64 - 30.0, 50.0);
    for c in [&scene.q, &scene.p] {
        panel.cone(c.position, c.cone_edges, cone_len, "#2ca02c");
    }
    panel.line(
        scene.q.position,
        scene.p.position,
        &Style::dashed("#7f7f7f", 1.0, 4.0, 3.0),
    );
    panel.polyline(&scene.outline, true, &Style::stroke("#000000", 2.0));
    if let Some(d) = &scene.deformed {
        panel.polyline(d, true, &Style::dashed("#1f77b4", 2.0, 7.0, 5.0));
    }
    draw_origin(&mut panel, scene.origin);
    panel.arrow(scene.p.position, scene.p_displaced, "#d62728", 2.0, 11.0);
    let finger = Style::filled("#ffffff", 1.0, "#000000", 1.8);
    panel.dot(scene.q.position, 5.0, &finger);
    panel.dot(scene.p.position, 5.0, &finger);
    panel.dot(
        scene.p_displaced,
        4.0,
        &Style::filled("#d62728", 1.0, "#d62728", 1.0),
    );
    // Labels sit on the outside of the curve, away from the cone.
    for (c, colour) in [(&scene.q, "#000000"), (&scene.p, "#000000")] {
        let axis = [
            c.cone_edges.0[0] + c.cone_edges.1[0],
            c.cone_edges.0[1] + c.cone_edges.1[1],
        ];
        let n = (axis[0] * axis[0] + axis[1] * axis[1]).sqrt().max(1e-300);
        let (dx, dy) = (-axis[0] / n * 16.0, axis[1] / n * 16.0);
        panel.text(
            c.position,
            [dx, dy + 5.0],
            &c.label,
            Font::new(LABEL_SIZE + 2.0, colour, Anchor::Middle),
        );
    }
    panel.text(
        scene.p_displaced,
        [10.0, -8.0],
        "p\u{303}",
        Font::new(LABEL_SIZE + 2.0, "#d62728", Anchor::Start),
    );
    fig.push(panel);
    fig.text(
        w as f64 / 2.0,
        24.0,
        &scene.title,
        TITLE_SIZE,
        Anchor::Middle,
    );
    fig
}

/// Splits a chart branch where it wraps around the perimeter, so no line crosses the chart.
pub(super) fn split_wraps(pts: &[Point], perimeter: f64) -> Vec<Vec<Point>> {
    let mut out: Vec<Vec<Point>> = Vec::new();
    let mut cur: Vec<Point> = Vec::new();
    for p in pts {
        if let Some(last) = cur.last()
            && ((p[0] - last[0]).abs() > 0.5 * perimeter
                || (p[1] - last[1]).abs() > 0.5 * perimeter)
        {
            out.push(std::mem::take(&mut cur));
        }
        cur.push(*p);
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Point at the middle (by index) of a polyline.
fn middle(pts: &[Point]) -> Option<Point> {
    pts.get(pts.len() / 2).copied()
}

/// Draws the atlas: numbered, coloured segment pairs on the shape and the (s_p, s_q) chart.
pub fn atlas_figure(scene: &AtlasScene) -> Figure {
    let (w, h) = (1100u32, 560u32);
    let mut fig = Figure::new(w, h);
    // Left: the shape.
    let bounds = Bounds::of(&scene.outline);
    let mut shape = Panel::fit(bounds, 0.0, 40.0, 520.0, 500.0, 45.0);
    shape.polyline(&scene.outline, true, &Style::stroke("#9a9a9a", 1.5));
    let centroid = {
        let n = scene.outline.len().max(1) as f64;
        let sx: f64 = scene.outline.iter().map(|p| p[0]).sum();
        let sy: f64 = scene.outline.iter().map(|p| p[1]).sum();
        [sx / n, sy / n]
    };
    let mut drawn = Vec::new();
    let mut placed: Vec<[f64; 2]> = Vec::new();
    for pair in &scene.pairs {
        if drawn.contains(&pair.group) {
            continue;
        }
        drawn.push(pair.group);
        let colour = pair_colour(pair.group);
        let label = format!("{}", pair.group + 1);
        for arc in [&pair.q_arc, &pair.p_arc] {
            shape.polyline(arc, false, &Style::stroke(colour, 4.0));
            if let Some(m) = middle(arc) {
                // Number outside the curve, along the direction from the centroid.
                let v = [m[0] - centroid[0], m[1] - centroid[1]];
                let n = (v[0] * v[0] + v[1] * v[1]).sqrt().max(1e-300);
                let (ux, uy) = (v[0] / n, -v[1] / n);
                let base = shape.px(m);
                // Step outward until the label clears the labels already placed.
                let mut r = 16.0;
                let mut at = [base[0] + ux * r, base[1] + uy * r];
                while r < 120.0
                    && placed
                        .iter()
                        .any(|q| (q[0] - at[0]).abs() < 16.0 && (q[1] - at[1]).abs() < 14.0)
                {
                    r += 12.0;
                    at = [base[0] + ux * r, base[1] + uy * r];
                }
                placed.push(at);
                shape.text(
                    m,
                    [ux * r, uy * r + 5.0],
                    &label,
                    Font::new(LABEL_SIZE, colour, Anchor::Middle),
                );
            }
        }
    }
    draw_origin(&mut shape, scene.origin);
    fig.push(shape);

    // Right: the chart.
    let mut chart = chart_panel(&mut fig, scene.perimeter, &scene.units);
    let l = chart_side(scene.perimeter);
    let row_px = (scene.row_spacing * chart.pixels_per_unit()).clamp(1.0, 12.0);
    for region in &scene.regions {
        chart.polyline(region, false, &Style::stroke("#b0b0b0", row_px));
    }
    for pair in &scene.pairs {
        let colour = pair_colour(pair.group);
        for piece in split_wraps(&pair.chart, l) {
            if piece.len() == 1 {
                chart.dot(piece[0], 2.0, &Style::filled(colour, 1.0, colour, 0.5));
            } else {
                chart.polyline(&piece, false, &Style::stroke(colour, 2.2));
            }
        }
        if let Some(m) = middle(&pair.chart) {
            chart.text(
                m,
                [8.0, -6.0],
                &format!("{}", pair.group + 1),
                Font::new(LABEL_SIZE, colour, Anchor::Start),
            );
        }
    }
    for p in &scene.isolated {
        chart.dot(*p, 2.0, &Style::filled("#000000", 1.0, "#000000", 0.5));
    }
    fig.push(chart);
    fig.text(
        w as f64 / 2.0,
        26.0,
        &scene.title,
        TITLE_SIZE,
        Anchor::Middle,
    );
    fig
}

/// Where the (s_p, s_q) chart sits in a 1100 × 560 figure: left, top, width, height (pixels).
pub const CHART_FRAME: (f64, f64, f64, f64) = (620.0, 50.0, 430.0, 430.0);

/// The side of the chart: the perimeter, or 1 where it is not a positive number.
fn chart_side(perimeter: f64) -> f64 {
    if perimeter.is_finite() && perimeter > 0.0 {
        perimeter
    } else {
        1.0
    }
}

/// The (s_p, s_q) chart of the atlas pictures at [`CHART_FRAME`]: s_p across, s_q up, both
/// from 0 to the perimeter, with its frame, ticks, grid and the two axis titles (in `units`)
/// already drawn on `fig`. Every picture with a chart uses it, so that all read alike.
pub fn chart_panel(fig: &mut Figure, perimeter: f64, units: &str) -> Panel {
    let l = chart_side(perimeter);
    let (cx, cy, cw, ch) = CHART_FRAME;
    let square = Bounds {
        min: [0.0, 0.0],
        max: [l, l],
    };
    let mut chart = Panel::stretch(square, cx, cy, cw, ch);
    let frame = [[0.0, 0.0], [l, 0.0], [l, l], [0.0, l]];
    chart.polyline(&frame, true, &Style::stroke("#000000", 1.2));
    let tick_len = 6.0 / chart.pixels_per_unit();
    for t in nice_ticks(0.0, l, 6) {
        chart.line([t, 0.0], [t, tick_len], &Style::stroke("#000000", 1.0));
        chart.line([0.0, t], [tick_len, t], &Style::stroke("#000000", 1.0));
        chart.line([t, 0.0], [t, l], &Style::dashed("#dddddd", 0.7, 2.0, 3.0));
        chart.line([0.0, t], [l, t], &Style::dashed("#dddddd", 0.7, 2.0, 3.0));
        chart.text(
            [t, 0.0],
            [0.0, 18.0],
            &tick_label(t),
            Font::new(12.0, "#000000", Anchor::Middle),
        );
        chart.text(
            [0.0, t],
            [-8.0, 4.0],
            &tick_label(t),
            Font::new(12.0, "#000000", Anchor::End),
        );
    }
    fig.text(
        cx + cw / 2.0,
        cy + ch + 45.0,
        &format!("s_p ({units})"),
        LABEL_SIZE,
        Anchor::Middle,
    );
    fig.texts.push(format!(
        r##"<text x="0" y="0" transform="translate({:.2},{:.2}) rotate(-90)" font-family="sans-serif" font-size="{LABEL_SIZE:.1}" fill="#000000" text-anchor="middle">s_q ({})</text>"##,
        cx - 48.0,
        cy + ch / 2.0,
        escape(units)
    ));
    chart
}
