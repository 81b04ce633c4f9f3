//! Pictures in the style of the paper's figures (Section VI): a small SVG writer of our own
//! and PNG rendering of the same SVG.
//!
//! Everything here takes plain coordinates in the shape file's units, so tick labels and
//! titles read in those units. World coordinates have y pointing up; the writer flips them.
//! Output is deterministic: coordinates are printed with fixed precision.

use std::fmt::Write as _;

use crate::error::Error;

/// A point in world (file) units.
pub type Point = [f64; 2];

/// Colours of segment pairs, in order (a colour-blind-friendly qualitative palette).
pub const PALETTE: [&str; 10] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
    "#bcbd22", "#7f7f7f",
];

/// Colour of the `i`-th segment pair.
pub fn pair_colour(i: usize) -> &'static str {
    PALETTE[i % PALETTE.len()]
}

/// Stroke and fill of one drawn item.
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    /// Stroke colour, or none.
    pub stroke: Option<String>,
    /// Stroke width in pixels.
    pub width: f64,
    /// Dash pattern in pixels, or solid.
    pub dash: Option<(f64, f64)>,
    /// Fill colour, or none.
    pub fill: Option<String>,
    /// Fill opacity in [0, 1].
    pub fill_opacity: f64,
}

impl Style {
    /// A solid stroke.
    pub fn stroke(colour: &str, width: f64) -> Self {
        Self {
            stroke: Some(colour.into()),
            width,
            dash: None,
            fill: None,
            fill_opacity: 1.0,
        }
    }

    /// A dashed stroke.
    pub fn dashed(colour: &str, width: f64, on: f64, off: f64) -> Self {
        Self {
            dash: Some((on, off)),
            ..Self::stroke(colour, width)
        }
    }

    /// A fill with an outline.
    pub fn filled(fill: &str, opacity: f64, stroke: &str, width: f64) -> Self {
        Self {
            fill: Some(fill.into()),
            fill_opacity: opacity,
            ..Self::stroke(stroke, width)
        }
    }

    fn attributes(&self) -> String {
        let mut a = String::new();
        match &self.stroke {
            Some(c) => {
                let _ = write!(a, r#" stroke="{c}" stroke-width="{:.2}""#, self.width);
                a.push_str(r#" stroke-linejoin="round" stroke-linecap="round""#);
            }
            None => a.push_str(r#" stroke="none""#),
        }
        if let Some((on, off)) = self.dash {
            let _ = write!(a, r#" stroke-dasharray="{on:.1} {off:.1}""#);
        }
        match &self.fill {
            Some(c) => {
                let _ = write!(a, r#" fill="{c}""#);
                if self.fill_opacity < 1.0 {
                    let _ = write!(a, r#" fill-opacity="{:.2}""#, self.fill_opacity);
                }
            }
            None => a.push_str(r#" fill="none""#),
        }
        a
    }
}

/// Horizontal anchoring of a text label.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// Text starts at the point.
    Start,
    /// Text is centred on the point.
    Middle,
    /// Text ends at the point.
    End,
}

impl Anchor {
    fn name(self) -> &'static str {
        match self {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        }
    }
}

/// Size (px), colour and anchoring of a text label.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Font<'a> {
    /// Font size in pixels.
    pub size: f64,
    /// Fill colour.
    pub colour: &'a str,
    /// Horizontal anchoring.
    pub anchor: Anchor,
}

impl<'a> Font<'a> {
    /// A font.
    pub fn new(size: f64, colour: &'a str, anchor: Anchor) -> Self {
        Self {
            size,
            colour,
            anchor,
        }
    }
}

/// Escapes text for SVG.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Axis-aligned bounds of world points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Lower-left corner.
    pub min: Point,
    /// Upper-right corner.
    pub max: Point,
}

impl Bounds {
    /// Bounds of the finite points (a unit box about the origin when there are none).
    pub fn of<'a>(points: impl IntoIterator<Item = &'a Point>) -> Self {
        let mut min = [f64::INFINITY; 2];
        let mut max = [f64::NEG_INFINITY; 2];
        for p in points {
            if p[0].is_finite() && p[1].is_finite() {
                for k in 0..2 {
                    min[k] = min[k].min(p[k]);
                    max[k] = max[k].max(p[k]);
                }
            }
        }
        if min[0] > max[0] {
            return Self {
                min: [-1.0, -1.0],
                max: [1.0, 1.0],
            };
        }
        Self { min, max }
    }

    /// The larger side.
    pub fn size(&self) -> f64 {
        (self.max[0] - self.min[0]).max(self.max[1] - self.min[1])
    }

    /// The union with more points.
    pub fn with<'a>(self, points: impl IntoIterator<Item = &'a Point>) -> Self {
        let other = Self::of(points);
        Self {
            min: [self.min[0].min(other.min[0]), self.min[1].min(other.min[1])],
            max: [self.max[0].max(other.max[0]), self.max[1].max(other.max[1])],
        }
    }
}

/// A rectangle of the picture with its own world-to-pixel map.
#[derive(Debug, Clone)]
pub struct Panel {
    scale: [f64; 2],
    offset: [f64; 2],
    items: Vec<String>,
}

impl Panel {
    /// A panel at pixel rectangle (`x`, `y`, `w`, `h`) showing `bounds` with equal scales on
    /// both axes, centred, leaving `margin` pixels free on every side.
    pub fn fit(bounds: Bounds, x: f64, y: f64, w: f64, h: f64, margin: f64) -> Self {
        let bw = (bounds.max[0] - bounds.min[0]).max(1e-300);
        let bh = (bounds.max[1] - bounds.min[1]).max(1e-300);
        let scale = ((w - 2.0 * margin) / bw).min((h - 2.0 * margin) / bh);
        let scale = if scale.is_finite() && scale > 0.0 {
            scale
        } else {
            1.0
        };
        let cx = 0.5 * (bounds.min[0] + bounds.max[0]);
        let cy = 0.5 * (bounds.min[1] + bounds.max[1]);
        Self {
            scale: [scale, -scale],
            offset: [x + 0.5 * w - scale * cx, y + 0.5 * h + scale * cy],
            items: Vec::new(),
        }
    }

    /// A panel mapping `bounds` onto the pixel rectangle exactly (scales may differ).
    pub fn stretch(bounds: Bounds, x: f64, y: f64, w: f64, h: f64) -> Self {
        let bw = (bounds.max[0] - bounds.min[0]).max(1e-300);
        let bh = (bounds.max[1] - bounds.min[1]).max(1e-300);
        let (sx, sy) = (w / bw, h / bh);
        Self {
            scale: [sx, -sy],
            offset: [x - sx * bounds.min[0], y + h + sy * bounds.min[1]],
            items: Vec::new(),
        }
    }

    /// Pixel position of a world point.
    pub fn px(&self, p: Point) -> [f64; 2] {
        [
            self.offset[0] + self.scale[0] * p[0],
            self.offset[1] + self.scale[1] * p[1],
        ]
    }

    /// Pixels per world unit (x).
    pub fn pixels_per_unit(&self) -> f64 {
        self.scale[0]
    }

    fn path_data(&self, pts: &[Point], closed: bool) -> String {
        let mut d = String::new();
        let mut first = true;
        for p in pts {
            if !(p[0].is_finite() && p[1].is_finite()) {
                continue;
            }
            let [x, y] = self.px(*p);
            let _ = write!(d, "{}{x:.2},{y:.2}", if first { "M" } else { " L" });
            first = false;
        }
        if closed && !first {
            d.push_str(" Z");
        }
        d
    }

    /// A polyline through world points (skipping any that are not finite).
    pub fn polyline(&mut self, pts: &[Point], closed: bool, style: &Style) {
        let d = self.path_data(pts, closed);
        if !d.is_empty() {
            self.items
                .push(format!(r#"<path d="{d}"{}/>"#, style.attributes()));
        }
    }

    /// A straight segment.
    pub fn line(&mut self, a: Point, b: Point, style: &Style) {
        self.polyline(&[a, b], false, style);
    }

    /// A line from `a` to `b` with an arrowhead at `b` (head size in pixels).
    pub fn arrow(&mut self, a: Point, b: Point, colour: &str, width: f64, head: f64) {
        let (pa, pb) = (self.px(a), self.px(b));
        let (dx, dy) = (pb[0] - pa[0], pb[1] - pa[1]);
        let len = (dx * dx + dy * dy).sqrt();
        if !(len.is_finite() && len > 1e-9) {
            return;
        }
        let (ux, uy) = (dx / len, dy / len);
        let head = head.min(0.6 * len);
        let base = [pb[0] - head * ux, pb[1] - head * uy];
        let half = 0.45 * head;
        self.items.push(format!(
            r#"<path d="M{:.2},{:.2} L{:.2},{:.2}" stroke="{colour}" stroke-width="{width:.2}" fill="none" stroke-linecap="round"/>"#,
            pa[0], pa[1], base[0], base[1]
        ));
        self.items.push(format!(
            r#"<path d="M{:.2},{:.2} L{:.2},{:.2} L{:.2},{:.2} Z" fill="{colour}" stroke="none"/>"#,
            pb[0],
            pb[1],
            base[0] - half * uy,
            base[1] + half * ux,
            base[0] + half * uy,
            base[1] - half * ux
        ));
    }

    /// A filled disc of `radius` pixels.
    pub fn dot(&mut self, p: Point, radius: f64, style: &Style) {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return;
        }
        let [x, y] = self.px(p);
        self.items.push(format!(
            r#"<circle cx="{x:.2}" cy="{y:.2}" r="{radius:.2}"{}/>"#,
            style.attributes()
        ));
    }

    /// Text at a world point, shifted by `shift` pixels (y down).
    pub fn text(&mut self, p: Point, shift: [f64; 2], text: &str, font: Font<'_>) {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return;
        }
        let [x, y] = self.px(p);
        let (dx, dy) = (shift[0], shift[1]);
        self.items.push(text_element(
            x + dx,
            y + dy,
            text,
            font.size,
            font.colour,
            font.anchor,
        ));
    }

    /// A friction cone at `apex` between unit edge directions, drawn `length` world units long.
    pub fn cone(&mut self, apex: Point, edges: (Point, Point), length: f64, colour: &str) {
        let (r, l) = edges;
        let a = [apex[0] + length * r[0], apex[1] + length * r[1]];
        let b = [apex[0] + length * l[0], apex[1] + length * l[1]];
        self.polyline(
            &[apex, a, b],
            true,
            &Style::filled(colour, 0.18, colour, 1.0),
        );
    }
}

fn text_element(x: f64, y: f64, text: &str, size: f64, colour: &str, anchor: Anchor) -> String {
    format!(
        r#"<text x="{x:.2}" y="{y:.2}" font-family="sans-serif" font-size="{size:.1}" fill="{colour}" text-anchor="{}">{}</text>"#,
        anchor.name(),
        escape(text)
    )
}

/// A whole picture: panels and free-standing text, on a white background.
#[derive(Debug, Clone)]
pub struct Figure {
    width: u32,
    height: u32,
    panels: Vec<Panel>,
    texts: Vec<String>,
}

impl Figure {
    /// An empty picture of `width` × `height` pixels.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            panels: Vec::new(),
            texts: Vec::new(),
        }
    }

    /// Adds a panel.
    pub fn push(&mut self, panel: Panel) {
        self.panels.push(panel);
    }

    /// Adds text at a pixel position.
    pub fn text(&mut self, x: f64, y: f64, text: &str, size: f64, anchor: Anchor) {
        self.texts
            .push(text_element(x, y, text, size, "#000000", anchor));
    }

    /// The SVG document.
    pub fn to_svg(&self) -> String {
        let (w, h) = (self.width, self.height);
        let mut s = format!(
            r##"<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}">
<rect x="0" y="0" width="{w}" height="{h}" fill="#ffffff"/>
"##
        );
        for p in &self.panels {
            s.push_str("<g>\n");
            for item in &p.items {
                s.push_str(item);
                s.push('\n');
            }
            s.push_str("</g>\n");
        }
        for t in &self.texts {
            s.push_str(t);
            s.push('\n');
        }
        s.push_str("</svg>\n");
        s
    }

    /// The picture rendered to PNG (text drawn with a system sans-serif font when one exists;
    /// without any font the text is left out and everything else is drawn).
    ///
    /// # Errors
    /// [`Error::Render`] if the renderer rejects the document (it never should).
    pub fn to_png(&self) -> Result<Vec<u8>, Error> {
        svg_to_png(&self.to_svg())
    }
}

/// Renders an SVG document to PNG at its own pixel size.
///
/// # Errors
/// [`Error::Render`] if the document cannot be parsed or rendered.
pub fn svg_to_png(svg: &str) -> Result<Vec<u8>, Error> {
    use resvg::{tiny_skia, usvg};
    let mut opt = usvg::Options::default();
    {
        let db = opt.fontdb_mut();
        db.load_system_fonts();
        let preferred = [
            "DejaVu Sans",
            "Liberation Sans",
            "Noto Sans",
            "Arial",
            "Helvetica",
        ];
        let family = preferred
            .iter()
            .find(|f| {
                db.faces()
                    .any(|face| face.families.iter().any(|(n, _)| n == *f))
            })
            .map(|f| f.to_string())
            .or_else(|| {
                db.faces()
                    .next()
                    .and_then(|f| f.families.first().map(|(n, _)| n.clone()))
            });
        if let Some(family) = family {
            db.set_sans_serif_family(family.clone());
            opt.font_family = family;
        }
    }
    let tree = usvg::Tree::from_str(svg, &opt).map_err(|e| Error::Render {
        message: e.to_string(),
    })?;
    let size = tree.size().to_int_size();
    let mut pixmap =
        tiny_skia::Pixmap::new(size.width(), size.height()).ok_or_else(|| Error::Render {
            message: "the picture has zero size".into(),
        })?;
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(|e| Error::Render {
        message: format!("cannot encode PNG: {e}"),
    })
}

/// Tick positions: about `target` "nice" values (1, 2, 5 × 10^k) covering `[lo, hi]`.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) || target == 0 {
        return vec![lo];
    }
    let raw = span / target as f64;
    let mag = 10f64.powf(raw.log10().floor());
    // The nice step whose tick count is closest to the target.
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .min_by(|a, b| {
            let da = (span / a - target as f64).abs();
            let db = (span / b - target as f64).abs();
            da.total_cmp(&db)
        })
        .unwrap_or(mag);
    let first = (lo / step).ceil();
    let mut ticks = Vec::new();
    let mut k = first;
    while k * step <= hi + 1e-9 * step {
        ticks.push(k * step);
        k += 1.0;
        if ticks.len() > 100 {
            break;
        }
    }
    ticks
}

/// A tick label in significant digits, without trailing zeros (`0.0002`, not `0`).
pub fn tick_label(v: f64) -> String {
    let s = crate::numfmt::sig(v);
    if s == "-0" { "0".into() } else { s }
}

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
fn split_wraps(pts: &[Point], perimeter: f64) -> Vec<Vec<Point>> {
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
    let l = if scene.perimeter.is_finite() && scene.perimeter > 0.0 {
        scene.perimeter
    } else {
        1.0
    };
    let (cx, cy, cw, ch) = (620.0, 50.0, 430.0, 430.0);
    let square = Bounds {
        min: [0.0, 0.0],
        max: [l, l],
    };
    let mut chart = Panel::stretch(square, cx, cy, cw, ch);
    let frame = [[0.0, 0.0], [l, 0.0], [l, l], [0.0, l]];
    chart.polyline(&frame, true, &Style::stroke("#000000", 1.2));
    let ticks = nice_ticks(0.0, l, 6);
    let tick_len = 6.0 / chart.pixels_per_unit();
    for &t in &ticks {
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
    let u = &scene.units;
    fig.text(
        cx + cw / 2.0,
        cy + ch + 45.0,
        &format!("s_p ({u})"),
        LABEL_SIZE,
        Anchor::Middle,
    );
    fig.texts.push(format!(
        r##"<text x="0" y="0" transform="translate({:.2},{:.2}) rotate(-90)" font-family="sans-serif" font-size="{LABEL_SIZE:.1}" fill="#000000" text-anchor="middle">s_q ({})</text>"##,
        cx - 48.0,
        cy + ch / 2.0,
        escape(u)
    ));
    fig.text(
        w as f64 / 2.0,
        26.0,
        &scene.title,
        TITLE_SIZE,
        Anchor::Middle,
    );
    fig
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn circle_points(r: f64, n: usize) -> Vec<Point> {
        (0..n)
            .map(|k| {
                let a = 2.0 * PI * k as f64 / n as f64;
                [r * a.cos(), r * a.sin()]
            })
            .collect()
    }

    #[test]
    fn ticks_are_nice_and_cover_the_range() {
        assert_eq!(
            nice_ticks(0.0, 10.0, 5),
            vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
        );
        let t = nice_ticks(0.0, 31.4159, 6);
        assert_eq!(t.first(), Some(&0.0));
        assert!(t.windows(2).all(|w| (w[1] - w[0] - 5.0).abs() < 1e-12));
        assert_eq!(tick_label(2.5), "2.5");
        assert_eq!(tick_label(10.0), "10");
        // A 0.2 mm part in metres: ticks keep their digits.
        assert_eq!(tick_label(0.0002), "0.0002");
        assert_eq!(tick_label(5e-5), "5e-5");
        assert_eq!(tick_label(-0.0), "0");
    }

    #[test]
    fn svg_is_deterministic_and_renders_to_png() {
        let scene = ShapeScene {
            title: "circle <r = 1>".into(),
            outline: circle_points(1.0, 64),
            origin: [1.0, 0.0],
            direction: ([0.9, 0.0], [0.9, 0.3]),
            inflections: vec![],
            extremes: vec![([1.0, 0.0], "κ max 1 1/m".into())],
            notes: vec!["fit: max error 1e-3 m".into()],
        };
        let a = shape_figure(&scene).to_svg();
        assert_eq!(a, shape_figure(&scene).to_svg());
        assert!(a.contains("&lt;r = 1&gt;"));
        let png = shape_figure(&scene).to_png().unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }

    #[test]
    fn wrapped_branches_are_split() {
        let pts = [[9.0, 1.0], [9.9, 1.1], [0.1, 1.2], [1.0, 1.3]];
        assert_eq!(split_wraps(&pts, 10.0).len(), 2);
    }
}
