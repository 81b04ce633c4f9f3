//! `grasp rank`: the grasps of a shape ordered by robustness — where a robot should grasp it.

use grasp_fem_linear::{ContactModel, EngineKind};
use grasp_synth::{RankParams, Ranking, StrengthLimit};
use serde::Serialize;

use super::outline;
use super::strength::{nonlinear_model, params as strength_params, strength_error};
use super::synth::{self, SynthRequest};
use crate::error::Error;
use crate::format::Shape;
use crate::numfmt::sig;
use crate::plot::{Anchor, Bounds, CHART_FRAME, Figure, Font, Panel, Point, Style, chart_panel};

/// Still-finger placements of the linear atlas when none are given: the ranking's cost is one
/// strength (tens of nonlinear solves) per grasp, and 40 placements keep the Fig. 4 shape
/// within 10 s on two cores.
pub const DEFAULT_FINGERS: usize = 40;
/// Elements of the nonlinear mesh when none are given.
pub const DEFAULT_ELEMENTS: usize = 48;
/// Largest dimensionless force searched by default.
pub const DEFAULT_MAX_LOAD: f64 = 1e4;

/// What to compute.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RankRequest {
    /// Still-finger placements of the linear atlas.
    pub fingers: usize,
    /// Elements of the nonlinear mesh.
    pub elements: usize,
    /// Contact model.
    pub contact: ContactModel,
    /// The force (N) the grasp must hold, if any.
    pub force: Option<f64>,
    /// Grasps listed in the text and drawn.
    pub top: usize,
    /// Largest dimensionless force searched.
    pub max_load: f64,
}

/// The score's terms of one grasp, each in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TermsOut {
    /// F* over the best F*.
    pub strength: f64,
    /// Friction margin over atan μ.
    pub friction: f64,
    /// Placement tolerance over the best.
    pub placement: f64,
    /// Squeeze stiffness over the best.
    pub stiffness: f64,
    /// Resistance to a push over the best.
    pub resistance: f64,
}

/// One ranked grasp, in file units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RankedOut {
    /// Place in the ranking (1 = best).
    pub rank: usize,
    /// Arc length of q.
    pub s_q: f64,
    /// Arc length of p.
    pub s_p: f64,
    /// q.
    pub q: Point,
    /// p.
    pub p: Point,
    /// The score (geometric mean of the terms).
    pub score: f64,
    /// The terms.
    pub terms: TermsOut,
    /// F* (N).
    pub strength: f64,
    /// What ends it.
    pub limited_by: &'static str,
    /// True when F* is only a lower bound (`solver_failure`: the solver gave up first).
    pub lower_bound: bool,
    /// Root p at F*.
    pub s_p_at_limit: f64,
    /// Smaller (G1) friction margin (rad).
    pub friction_margin: f64,
    /// How far p can be misplaced along the boundary at the ranking force (arc length).
    pub placement_tolerance: f64,
    /// Squeeze stiffness f / |δ_p| (N/m).
    pub stiffness: f64,
    /// Work (J) of the fingers resisting the weakest push.
    pub resistance: f64,
    /// Arc length of the weakest push point.
    pub weakest_push_at: f64,
}

/// The report of `grasp rank`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RankReport {
    /// Shape name.
    pub name: String,
    /// Units of every length.
    pub units: &'static str,
    /// Contact model.
    pub contact: &'static str,
    /// Perimeter.
    pub perimeter: f64,
    /// Still-finger placements of the linear atlas.
    pub fingers: usize,
    /// Elements of the nonlinear mesh.
    pub elements: usize,
    /// Friction coefficient.
    pub friction: f64,
    /// The force (N) at which the placement tolerance is measured.
    pub force: f64,
    /// Whether grasps weaker than `force` score 0.
    pub force_required: bool,
    /// Size of the third finger's push (file units).
    pub push: f64,
    /// Tolerance on the (G2) offset defining the placement tolerance.
    pub offset_tolerance: f64,
    /// Every grasp, best first.
    pub grasps: Vec<RankedOut>,
    /// Grasps listed in the text and drawn.
    pub top: usize,
}

/// Ranks every grasp of the shape. `progress(done, total)` is called as grasps finish (from
/// any thread).
///
/// # Errors
/// [`Error::Request`] for bad sizes or force; the layers' errors when one fails.
pub fn rank(
    shape: &Shape,
    req: &RankRequest,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<RankReport, Error> {
    if req.top == 0 {
        return Err(Error::request("top", "must be at least 1"));
    }
    if let Some(f) = req.force
        && !(f.is_finite() && f > 0.0)
    {
        return Err(Error::request(
            "force",
            format!("must be finite and positive, got {f}"),
        ));
    }
    let model = nonlinear_model(shape, req.contact, req.elements)?;
    let strength = strength_params(req.max_load)?;
    let (atlas, _) = synth::atlas(
        shape,
        &SynthRequest {
            fingers: req.fingers,
            elements: None,
            contact: req.contact,
            engine: EngineKind::Exact,
        },
    )?;
    let params = RankParams {
        strength,
        force: req.force,
        ..RankParams::default()
    };
    let total = atlas.grasps.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    progress(0, total);
    let tick = || {
        let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        progress(k, total);
    };
    let ranking = grasp_synth::rank(&model, &atlas, &params, &tick).map_err(strength_error)?;
    Ok(report(shape, req, &params, &ranking))
}

fn report(shape: &Shape, req: &RankRequest, params: &RankParams, r: &Ranking) -> RankReport {
    let u = shape.units;
    let l = shape.contour.perimeter();
    RankReport {
        name: shape.name.clone(),
        units: u.symbol(),
        contact: req.contact.name(),
        perimeter: u.from_si(l),
        fingers: req.fingers,
        elements: req.elements,
        friction: shape.friction,
        force: r.force,
        force_required: r.force_required,
        push: u.from_si(r.push),
        offset_tolerance: params.offset_tolerance,
        grasps: r
            .grasps
            .iter()
            .enumerate()
            .map(|(i, g)| RankedOut {
                rank: i + 1,
                s_q: u.from_si(g.s_q),
                s_p: u.from_si(g.s_p),
                q: shape.point_out(g.q),
                p: shape.point_out(g.p),
                score: g.score,
                terms: TermsOut {
                    strength: g.terms[0],
                    friction: g.terms[1],
                    placement: g.terms[2],
                    stiffness: g.terms[3],
                    resistance: g.terms[4],
                },
                strength: g.strength.force,
                limited_by: g.strength.limited_by.name(),
                lower_bound: g.strength.limited_by == StrengthLimit::SolverFailure,
                s_p_at_limit: u.from_si(g.strength.s_p_at_limit),
                friction_margin: g.friction_margin,
                placement_tolerance: u.from_si(g.placement_tolerance),
                stiffness: g.stiffness,
                resistance: g.resistance.work,
                weakest_push_at: u.from_si(g.resistance.s),
            })
            .collect(),
        top: req.top,
    }
}

/// Plain text: the top K grasps.
pub fn rank_text(r: &RankReport) -> String {
    let u = r.units;
    let mut s = format!(
        "{}: {} grasps ranked ({} contacts, {} still-finger placements, {} nonlinear \
         elements, mu = {}){}\n",
        r.name,
        r.grasps.len(),
        r.contact,
        r.fingers,
        r.elements,
        sig(r.friction),
        if r.force_required {
            format!("; grasps must hold {} N", sig(r.force))
        } else {
            String::new()
        }
    );
    if r.grasps.is_empty() {
        s += "no grasp to rank\n";
        return s;
    }
    s += &format!(
        "rank  score  s_q ({u})  s_p ({u})  F* (N)  limit  margin (rad)  tolerance ({u})  \
         stiffness (N/m)  resistance (J)\n"
    );
    for g in r.grasps.iter().take(r.top) {
        s += &format!(
            "{:>4}  {:.3}  {}  {}  {}  {}  {}  {}  {}  {}\n",
            g.rank,
            g.score,
            sig(g.s_q),
            sig(g.s_p),
            if g.lower_bound {
                format!(">={}", sig(g.strength))
            } else {
                sig(g.strength)
            },
            g.limited_by,
            sig(g.friction_margin),
            sig(g.placement_tolerance),
            sig(g.stiffness),
            sig(g.resistance)
        );
    }
    if r.grasps.iter().take(r.top).any(|g| g.lower_bound) {
        s += "F* >=: a lower bound, the solver gave up before any verdict (solver_failure)\n";
    }
    s
}

/// A colour bar with its top left corner at `at` (pixels): `title` on the first line, then
/// the ramp from blue to red between the two ends of `range`. It takes about 210 × 30 pixels.
fn legend_bar(fig: &mut Figure, at: (f64, f64), title: &str, range: (f64, f64)) {
    let (x, y) = at;
    let (w, h, steps) = (80.0, 8.0, 16);
    let font = 11.0;
    fig.text(x, y + font, title, font, Anchor::Start);
    let row = y + font + 6.0;
    let bounds = Bounds {
        min: [0.0, 0.0],
        max: [1.0, 1.0],
    };
    let mut bar = Panel::stretch(bounds, x + 64.0, row, w, h);
    for i in 0..steps {
        let (a, b) = (i as f64 / steps as f64, (i + 1) as f64 / steps as f64);
        bar.polyline(
            &[[a, 0.0], [b, 0.0], [b, 1.0], [a, 1.0]],
            true,
            &Style::filled(&ramp(0.5 * (a + b)), 1.0, &ramp(0.5 * (a + b)), 0.5),
        );
    }
    fig.push(bar);
    fig.text(x + 60.0, row + h, &sig(range.0), font, Anchor::End);
    fig.text(x + 68.0 + w, row + h, &sig(range.1), font, Anchor::Start);
}

/// A colour from blue (0) to red (1).
fn ramp(t: f64) -> String {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (r, g, b) = (
        (40.0 + 200.0 * t) as u8,
        (90.0 + 60.0 * (1.0 - (2.0 * t - 1.0).abs())) as u8,
        (220.0 - 190.0 * t) as u8,
    );
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// The picture: the top K chords on the shape coloured by score (blue the lowest drawn, red
/// the best), and every grasp on the (s_p, s_q) chart of the atlas pictures coloured by its
/// strength F* (blue the weakest, red the strongest), each with its colour bar.
pub fn rank_figure(shape: &Shape, r: &RankReport) -> Figure {
    let mut fig = Figure::new(1100, 560);
    fig.text(
        550.0,
        26.0,
        &format!(
            "{}: top {} grasps by score (left), strength F* over the chart (right)",
            r.name,
            r.top.min(r.grasps.len())
        ),
        16.0,
        Anchor::Middle,
    );
    let out = outline(shape);
    let mut left = Panel::fit(Bounds::of(&out), 0.0, 40.0, 520.0, 500.0, 45.0);
    left.polyline(&out, true, &Style::stroke("#9a9a9a", 1.5));
    let best = r.grasps.first().map(|g| g.score).unwrap_or(1.0);
    // Chord colours run over the scores of the chords drawn, so that they differ.
    let top_low = r
        .grasps
        .iter()
        .take(r.top)
        .map(|g| g.score)
        .fold(best, f64::min);
    for g in r.grasps.iter().take(r.top).rev() {
        let c = ramp((g.score - top_low) / (best - top_low).max(1e-300));
        left.line(g.q, g.p, &Style::stroke(&c, 2.5));
        left.dot(g.q, 3.5, &Style::filled(&c, 1.0, &c, 1.0));
        left.dot(g.p, 3.5, &Style::filled(&c, 1.0, &c, 1.0));
        left.text(
            g.p,
            [6.0, -6.0],
            &g.rank.to_string(),
            Font::new(12.0, "#222222", Anchor::Start),
        );
    }
    fig.push(left);
    legend_bar(
        &mut fig,
        (40.0, 516.0),
        "chord colour: score",
        (top_low, best),
    );
    let mut chart = chart_panel(&mut fig, r.perimeter, r.units);
    let (weakest, strongest) = r
        .grasps
        .iter()
        .map(|g| g.strength)
        .filter(|f| f.is_finite())
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), f| {
            (lo.min(f), hi.max(f))
        });
    let span = (strongest - weakest).max(1e-300);
    for g in &r.grasps {
        let c = ramp((g.strength - weakest) / span);
        chart.dot([g.s_p, g.s_q], 3.0, &Style::filled(&c, 1.0, &c, 0.5));
    }
    let (cx, _, cw, _) = CHART_FRAME;
    legend_bar(
        &mut fig,
        (cx + cw - 200.0, 22.0),
        "dot colour: F* (N)",
        (weakest.min(strongest), strongest),
    );
    fig.push(chart);
    fig
}
