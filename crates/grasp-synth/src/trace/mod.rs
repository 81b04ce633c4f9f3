//! Section IV-B: graspable segments, traced along the zero set of the (G2) residual.
//!
//! The sweep leaves, for every still finger i, its residual samples r(i, k) on the fine grid
//! s_k = k L / M and the edges (k, k + 1) where r changes sign, each carrying the grasp refined
//! in it (or none, if the root was rejected). On the torus of (finger i, sample k) the zero set
//! of F(s_q, s_p) = r is followed through the cells between consecutive fingers by marching
//! squares: inside the strip of cells between fingers i and i + 1, a curve that enters through
//! a crossing of finger i leaves through a crossing of finger i + 1 (however many cells it moves
//! in s_p on the way) or back through another crossing of finger i (a fold). Connected curves
//! become segment pairs. See `docs/mechanics.md`, section 5.4.
//!
//! The tracer is split along its steps: `samples` holds what the sweep hands over (residual
//! runs and crossing edges), `marching` follows the zero curve through the cells of one strip
//! between consecutive fingers (marching squares), `graph` joins the strips' links into
//! connected curves, `segment` turns a curve into a segment pair, and `region` groups the rows
//! of a degenerate region by union-find.

mod graph;
mod marching;
mod region;
mod samples;
mod segment;
#[cfg(test)]
mod tests;

use crate::grasps::{Grasp, SegmentPair};

use graph::CrossingGraph;
pub(crate) use marching::{StripLinks, strip_links};
pub(crate) use region::merge_regions;
pub(crate) use samples::{Crossing, FingerSamples, SampleRun, non_negative};
use segment::{segment_from_curve, single_point};

/// Links the grasps (sorted by finger, then s_p) into maximal graspable segment pairs, one per
/// connected zero curve of the residual. `samples[i]` holds finger i's samples on the fine grid
/// of `m` points; crossing grasp indices refer to `grasps`. A grasp on no crossing edge (an
/// exact zero whose neighbours are both positive) is a segment of its own.
#[cfg(test)]
pub(crate) fn trace_segments(
    grasps: &[Grasp],
    samples: &[FingerSamples],
    m: usize,
    l: f64,
) -> Vec<SegmentPair> {
    use rayon::prelude::*;
    let n = samples.len();
    let strips = (0..n)
        .into_par_iter()
        .map(|i| {
            let j = (i + 1) % n;
            strip_links((i, &samples[i]), (j, &samples[j]), m)
        })
        .collect();
    trace_with_strips(grasps, samples, strips, m, l)
}

/// As [`trace_segments`], with the strips' links already computed ([`strip_links`]); the
/// samples' runs may have been dropped.
pub(crate) fn trace_with_strips(
    grasps: &[Grasp],
    samples: &[FingerSamples],
    strips: Vec<StripLinks>,
    m: usize,
    l: f64,
) -> Vec<SegmentPair> {
    let n = samples.len();
    let mut assigned = vec![false; grasps.len()];
    let mut segments = Vec::new();
    if n > 0 && m > 0 {
        let graph = CrossingGraph::new(samples, m, strips);
        let mut seen = vec![false; graph.links.len()];
        // Start each curve at its crossing with the lowest grasp index (first in finger order),
        // so the result does not depend on where a walk began.
        let mut order: Vec<(usize, usize)> = (0..graph.links.len())
            .filter_map(|node| graph.grasp(node).map(|g| (g, node)))
            .collect();
        order.sort_unstable();
        for &(_, node) in &order {
            if seen[node] {
                continue;
            }
            let curve = graph.curve(node);
            for &k in &curve.nodes {
                seen[k] = true;
            }
            if let Some(seg) = segment_from_curve(&graph, grasps, &curve, n, l, &mut assigned) {
                segments.push(seg);
            }
        }
    }
    for (k, g) in grasps.iter().enumerate() {
        if !assigned[k] {
            segments.push(single_point(g, k));
        }
    }
    segments.sort_by_key(|s| s.grasps.iter().copied().min().unwrap_or(usize::MAX));
    segments
}
