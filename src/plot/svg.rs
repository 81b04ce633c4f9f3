//! The SVG writer: world bounds, panels with their own world-to-pixel map, and the figure.

use std::fmt::Write as _;

use super::Point;
use super::style::{Anchor, Font, Style, escape};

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
    pub(super) texts: Vec<String>,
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
}
