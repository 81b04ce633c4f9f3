//! Colours, strokes and fills, text anchors and fonts of the pictures.

use std::fmt::Write as _;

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

    pub(super) fn attributes(&self) -> String {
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
    pub(super) fn name(self) -> &'static str {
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
pub(super) fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
