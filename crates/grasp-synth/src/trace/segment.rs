//! Segment assembly: one connected zero curve becomes one maximal pair of graspable segments.

use grasp_geom::{ArcInterval, wrap_arc_length as wrap};

use super::graph::{CrossingGraph, Curve};
use crate::grasps::{ChartPoint, Grasp, SegmentPair};

pub(super) fn single_point(g: &Grasp, k: usize) -> SegmentPair {
    SegmentPair {
        q_arc: ArcInterval {
            start: g.s_q,
            length: 0.0,
        },
        p_arc: ArcInterval {
            start: g.s_p,
            length: 0.0,
        },
        omega: vec![ChartPoint {
            s_q: g.s_q,
            s_p: g.s_p,
        }],
        grasps: vec![k],
        closed: false,
        folds: 0,
    }
}

/// The segment pair of one curve: its grasps in order (each grasp once, in the first curve that
/// meets it), the arcs it covers (unwrapped along the curve) and its folds.
pub(super) fn segment_from_curve(
    graph: &CrossingGraph<'_>,
    grasps: &[Grasp],
    curve: &Curve,
    fingers: usize,
    l: f64,
    assigned: &mut [bool],
) -> Option<SegmentPair> {
    let first = graph.grasp(curve.nodes[0])?;
    let h_q = l / fingers as f64;
    // Unwrapped finger index and s_p along the curve.
    let (mut fq, mut sp) = (grasps[first].finger as i64, grasps[first].s_p);
    let (mut q_lo, mut q_hi, mut p_lo, mut p_hi) = (fq, fq, sp, sp);
    let mut ids = Vec::with_capacity(curve.nodes.len());
    let mut push = |k: usize, ids: &mut Vec<usize>| {
        if !assigned[k] {
            assigned[k] = true;
            ids.push(k);
        }
    };
    push(first, &mut ids);
    let h_p = l / graph.m as f64;
    let advance = |sp: f64, next: f64, shift: i64| {
        let mut d = next - sp;
        let expected = shift as f64 * h_p;
        d += l * ((expected - d) / l).round();
        sp + d
    };
    let mut folds = 0;
    for (w, &(step, shift)) in curve.nodes.windows(2).zip(&curve.links) {
        let g = graph.grasp(w[1])?;
        fq += step;
        sp = advance(sp, grasps[g].s_p, shift);
        folds += usize::from(step == 0);
        q_lo = q_lo.min(fq);
        q_hi = q_hi.max(fq);
        p_lo = p_lo.min(sp);
        p_hi = p_hi.max(sp);
        push(g, &mut ids);
    }
    let (mut q_winds, mut p_winds) = (false, false);
    if curve.closed {
        let &(step, shift) = curve.links.last()?;
        folds += usize::from(step == 0);
        fq += step;
        sp = advance(sp, grasps[first].s_p, shift);
        q_winds = fq != grasps[first].finger as i64;
        p_winds = (sp - grasps[first].s_p).abs() > 0.5 * l;
    }
    if ids.is_empty() {
        return None;
    }
    let q_arc = if q_winds || q_hi - q_lo >= fingers as i64 {
        ArcInterval {
            start: grasps[first].s_q,
            length: l,
        }
    } else {
        // As the sweep computes s_q = i L / N, so that the arc starts exactly at its finger.
        ArcInterval {
            start: q_lo.rem_euclid(fingers as i64) as f64 * l / fingers as f64,
            length: (q_hi - q_lo) as f64 * h_q,
        }
    };
    let p_arc = if p_winds || p_hi - p_lo >= l {
        ArcInterval {
            start: 0.0,
            length: l,
        }
    } else {
        ArcInterval {
            start: wrap(p_lo, l),
            length: p_hi - p_lo,
        }
    };
    let omega = ids
        .iter()
        .map(|&k| ChartPoint {
            s_q: grasps[k].s_q,
            s_p: grasps[k].s_p,
        })
        .collect();
    Some(SegmentPair {
        q_arc,
        p_arc,
        omega,
        grasps: ids,
        closed: curve.closed,
        folds,
    })
}
