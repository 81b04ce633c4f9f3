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

use grasp_geom::{ArcInterval, wrap_arc_length as wrap};

use crate::{ChartPoint, Grasp, GraspRegion, RegionRow, SegmentPair};

/// The sign convention of the zero set: a sample counts as positive iff r ≥ 0, so an exact zero
/// is positive and every crossing edge joins a negative sample to a non-negative one.
pub(crate) fn non_negative(r: f64) -> bool {
    r >= 0.0
}

/// Consecutive residual samples of one still finger.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct SampleRun {
    /// Fine-grid index of the first sample, unwrapped (taken modulo M).
    pub first: usize,
    /// The residual at each sample; NaN marks a sample of a degenerate region, which no curve
    /// passes.
    pub values: Vec<f64>,
}

/// An edge of one still finger's samples, between k = `edge` and k + 1 (mod M), where the
/// residual changes sign (under [`non_negative`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Crossing {
    /// Index k (in `[0, M)`) of the edge's first sample.
    pub edge: usize,
    /// Index of the grasp refined in the edge, or `None` if its root was rejected (friction or
    /// displacement): a curve stops at such an edge.
    pub grasp: Option<usize>,
}

/// What the tracer needs of one still finger's sweep: its samples and its crossing edges.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct FingerSamples {
    /// Runs of samples, disjoint modulo M.
    pub runs: Vec<SampleRun>,
    /// Every crossing edge of the runs, sorted by `edge`.
    pub crossings: Vec<Crossing>,
}

impl FingerSamples {
    /// Writes the samples into `row` (length M, NaN elsewhere).
    fn fill(&self, row: &mut [f64]) {
        let m = row.len();
        for run in &self.runs {
            for (t, &v) in run.values.iter().enumerate() {
                row[(run.first + t) % m] = v;
            }
        }
    }

    fn crossing_at(&self, edge: usize) -> Option<usize> {
        self.crossings.binary_search_by_key(&edge, |c| c.edge).ok()
    }
}

/// A side of a cell: its corners are, counter-clockwise from the bottom left, (i, k),
/// (i, k + 1), (i + 1, k + 1), (i + 1, k), with fingers as rows and samples as columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    Bottom,
    Right,
    Top,
    Left,
}

/// Where the zero curve that enters a cell through `entry` leaves it; `None` if a corner is
/// missing (NaN) or `entry` is not a crossing. A saddle (four crossings) is resolved by the
/// mean of the corners: the two corners whose sign it shares are connected through the cell.
fn cell_exit(corners: [f64; 4], entry: Side) -> Option<Side> {
    if corners.iter().any(|c| c.is_nan()) {
        return None;
    }
    let p = corners.map(non_negative);
    let crosses = |s: Side| match s {
        Side::Bottom => p[0] != p[1],
        Side::Right => p[1] != p[2],
        Side::Top => p[3] != p[2],
        Side::Left => p[0] != p[3],
    };
    if !crosses(entry) {
        return None;
    }
    let sides = [Side::Bottom, Side::Right, Side::Top, Side::Left];
    if sides.iter().filter(|&&s| crosses(s)).count() == 2 {
        return sides.into_iter().find(|&s| s != entry && crosses(s));
    }
    let mean = corners.iter().map(|c| 0.25 * c).sum::<f64>();
    let first_with_third = non_negative(mean) == p[0];
    Some(match (first_with_third, entry) {
        // Corners 0 and 2 connected: the curves cut off corner 1 (bottom, right) and corner 3.
        (true, Side::Bottom) => Side::Right,
        (true, Side::Right) => Side::Bottom,
        (true, Side::Top) => Side::Left,
        (true, Side::Left) => Side::Top,
        // Corners 1 and 3 connected: the curves cut off corner 0 (bottom, left) and corner 2.
        (false, Side::Bottom) => Side::Left,
        (false, Side::Left) => Side::Bottom,
        (false, Side::Top) => Side::Right,
        (false, Side::Right) => Side::Top,
    })
}

/// Where a curve followed through a strip of cells comes out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct StripExit {
    /// Through the upper finger's row (else back through the lower one).
    top: bool,
    /// The crossing edge it leaves through.
    edge: usize,
    /// Net cells moved in s_p on the way.
    shift: i64,
}

/// Follows the zero curve from crossing edge `edge` of the `lower` row (entering upwards) or
/// of the `upper` row (downwards) through the strip of cells between the two rows.
fn follow_strip(lower: &[f64], upper: &[f64], edge: usize, from_top: bool) -> Option<StripExit> {
    let m = lower.len();
    let (mut k, mut shift) = (edge, 0i64);
    let mut entry = if from_top { Side::Top } else { Side::Bottom };
    for _ in 0..m {
        let k1 = (k + 1) % m;
        let corners = [lower[k], lower[k1], upper[k1], upper[k]];
        match cell_exit(corners, entry)? {
            Side::Top => {
                return Some(StripExit {
                    top: true,
                    edge: k,
                    shift,
                });
            }
            Side::Bottom => {
                return Some(StripExit {
                    top: false,
                    edge: k,
                    shift,
                });
            }
            Side::Right => {
                (k, shift, entry) = (k1, shift + 1, Side::Left);
            }
            Side::Left => {
                (k, shift, entry) = ((k + m - 1) % m, shift - 1, Side::Right);
            }
        }
    }
    None
}

/// A link of the curve from one crossing to the next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Link {
    /// The crossing reached (node index).
    node: usize,
    /// Finger step: +1 up, −1 down, 0 a fold (back to the same finger).
    step: i64,
    /// Cells moved in s_p.
    shift: i64,
}

impl Link {
    /// The slot (0 below, 1 above) of the reached node through which the link arrives, given
    /// the slot it left from.
    fn arrival_slot(&self, from_slot: usize) -> usize {
        if self.step == 0 {
            from_slot
        } else {
            1 - from_slot
        }
    }
}

/// A link found in one strip, naming the crossing reached by finger and position in that
/// finger's crossings (the global node numbering needs every finger's count).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct LocalLink {
    finger: usize,
    crossing: usize,
    step: i64,
    shift: i64,
}

/// The links found in one strip: up from each crossing of its lower finger, down from each of
/// its upper finger.
pub(crate) type StripLinks = (Vec<Option<LocalLink>>, Vec<Option<LocalLink>>);

/// Follows every crossing of fingers `i` (`lower`) and `j` (`upper`, the next finger mod n)
/// through the strip of cells between them. Needs only those two fingers' samples, so a sweep
/// can compute strips as it goes and keep O(N) samples per finger in flight.
pub(crate) fn strip_links(
    (i, lower): (usize, &FingerSamples),
    (j, upper): (usize, &FingerSamples),
    m: usize,
) -> StripLinks {
    let (mut lo, mut hi) = (vec![f64::NAN; m], vec![f64::NAN; m]);
    lower.fill(&mut lo);
    upper.fill(&mut hi);
    let resolve = |exit: StripExit, from_top: bool| -> Option<LocalLink> {
        let (finger, samples) = if exit.top { (j, upper) } else { (i, lower) };
        let crossing = samples.crossing_at(exit.edge)?;
        let step = match (from_top, exit.top) {
            (false, true) => 1,
            (true, false) => -1,
            _ => 0,
        };
        Some(LocalLink {
            finger,
            crossing,
            step,
            shift: exit.shift,
        })
    };
    let up = lower
        .crossings
        .iter()
        .map(|c| follow_strip(&lo, &hi, c.edge, false).and_then(|e| resolve(e, false)))
        .collect();
    let down = upper
        .crossings
        .iter()
        .map(|c| follow_strip(&lo, &hi, c.edge, true).and_then(|e| resolve(e, true)))
        .collect();
    (up, down)
}

/// One connected zero curve: its crossings in order and the links between them (one more link,
/// back to the first, when closed).
#[derive(Debug, Clone, PartialEq, Eq)]
struct Curve {
    nodes: Vec<usize>,
    links: Vec<(i64, i64)>,
    closed: bool,
}

impl Curve {
    fn first_step(&self) -> i64 {
        self.links
            .iter()
            .map(|l| l.0)
            .find(|&s| s != 0)
            .unwrap_or(0)
    }

    fn reversed(&self) -> Self {
        let mut nodes = self.nodes.clone();
        let mut links: Vec<(i64, i64)> = self.links.iter().map(|&(s, d)| (-s, -d)).collect();
        if self.closed {
            // Keep the first node first: n0, n_{k−1}, …, n1, with the closing link last.
            nodes[1..].reverse();
            links.reverse();
        } else {
            nodes.reverse();
            links.reverse();
        }
        Self {
            nodes,
            links,
            closed: self.closed,
        }
    }
}

/// The graph of crossings: node `base[i] + j` is crossing j of finger i; each has a link below
/// (slot 0, the strip between fingers i − 1 and i) and above (slot 1).
struct CrossingGraph<'a> {
    samples: &'a [FingerSamples],
    /// Samples per finger row.
    m: usize,
    base: Vec<usize>,
    links: Vec<[Option<Link>; 2]>,
}

impl<'a> CrossingGraph<'a> {
    /// The graph from every finger's crossings and the links of every strip (`strips[i]` is
    /// the strip between fingers i and i + 1 mod n); the samples' runs are not read.
    fn new(samples: &'a [FingerSamples], m: usize, strips: Vec<StripLinks>) -> Self {
        let n = samples.len();
        let mut base = Vec::with_capacity(n + 1);
        base.push(0);
        for f in samples {
            base.push(base[base.len() - 1] + f.crossings.len());
        }
        let global = |l: LocalLink| Link {
            node: base[l.finger] + l.crossing,
            step: l.step,
            shift: l.shift,
        };
        let mut links = vec![[None, None]; base[n]];
        for (i, (up, down)) in strips.into_iter().enumerate() {
            let j = (i + 1) % n;
            for (c, link) in up.into_iter().enumerate() {
                links[base[i] + c][1] = link.map(global);
            }
            for (c, link) in down.into_iter().enumerate() {
                links[base[j] + c][0] = link.map(global);
            }
        }
        Self {
            samples,
            m,
            base,
            links,
        }
    }

    fn finger_of(&self, node: usize) -> usize {
        self.base.partition_point(|&b| b <= node) - 1
    }

    fn grasp(&self, node: usize) -> Option<usize> {
        let i = self.finger_of(node);
        self.samples[i].crossings[node - self.base[i]].grasp
    }

    /// The link leaving `node` through `slot`, if the curve continues there: both crossings
    /// carry a grasp and the strip agrees from both sides.
    fn usable(&self, node: usize, slot: usize) -> Option<Link> {
        let link = self.links[node][slot]?;
        self.grasp(node)?;
        self.grasp(link.node)?;
        let back = self.links[link.node][link.arrival_slot(slot)]?;
        (back.node == node && back.step == -link.step && back.shift == -link.shift).then_some(link)
    }

    /// Walks from `start` out through `slot`: the crossings met, the links taken and whether
    /// the walk came back to `start`.
    fn walk(&self, start: usize, slot: usize) -> (Vec<usize>, Vec<(i64, i64)>, bool) {
        let (mut nodes, mut links) = (Vec::new(), Vec::new());
        let (mut node, mut slot) = (start, slot);
        for _ in 0..self.links.len() {
            let Some(link) = self.usable(node, slot) else {
                break;
            };
            links.push((link.step, link.shift));
            if link.node == start {
                return (nodes, links, true);
            }
            nodes.push(link.node);
            slot = 1 - link.arrival_slot(slot);
            node = link.node;
        }
        (nodes, links, false)
    }

    /// The curve through `start`, oriented so that its first step between fingers goes up
    /// (increasing s_q). An open curve whose both ends step down (or that only folds) starts at
    /// the end with the lower grasp index; a closed curve starts at `start` and leaves it
    /// through the strip above when both directions first step up.
    fn curve(&self, start: usize) -> Curve {
        let (fwd, fwd_links, closed) = self.walk(start, 1);
        let curve = if closed {
            let mut nodes = vec![start];
            nodes.extend(fwd);
            Curve {
                nodes,
                links: fwd_links,
                closed,
            }
        } else {
            let (bwd, bwd_links, _) = self.walk(start, 0);
            let mut nodes: Vec<usize> = bwd.into_iter().rev().collect();
            nodes.push(start);
            nodes.extend(fwd);
            let mut links: Vec<(i64, i64)> =
                bwd_links.into_iter().rev().map(|(s, d)| (-s, -d)).collect();
            links.extend(fwd_links);
            Curve {
                nodes,
                links,
                closed,
            }
        };
        let reverse = if curve.closed {
            curve.first_step() < 0
        } else {
            // The reversed curve's first step is minus this one's last.
            let last_step = curve
                .links
                .iter()
                .rev()
                .map(|l| l.0)
                .find(|&s| s != 0)
                .unwrap_or(0);
            match (curve.first_step(), -last_step) {
                (1, _) => false,
                (_, 1) => true,
                // Both ends step down (or only folds): start at the end with the lower grasp.
                _ => self.grasp(curve.nodes[curve.nodes.len() - 1]) < self.grasp(curve.nodes[0]),
            }
        };
        if reverse { curve.reversed() } else { curve }
    }
}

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

fn single_point(g: &Grasp, k: usize) -> SegmentPair {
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
fn segment_from_curve(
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

/// Groups region rows of consecutive still fingers whose p-arcs overlap into regions.
pub(crate) fn merge_regions(rows: &[RegionRow], fingers: usize, l: f64) -> Vec<GraspRegion> {
    let mut parent: Vec<usize> = (0..rows.len()).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    let mut by_finger: Vec<Vec<usize>> = vec![Vec::new(); fingers];
    for (k, r) in rows.iter().enumerate() {
        by_finger[r.finger].push(k);
    }
    for i in 0..fingers {
        let j = (i + 1) % fingers;
        for &a in &by_finger[i] {
            for &b in &by_finger[j] {
                if rows[a].p_arc.overlaps(&rows[b].p_arc, l) {
                    let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
                    if ra != rb {
                        // The smaller index is the root, so the grouping is deterministic.
                        parent[ra.max(rb)] = ra.min(rb);
                    }
                }
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = vec![Vec::new(); rows.len()];
    for k in 0..rows.len() {
        let root = find(&mut parent, k);
        groups[root].push(k);
    }
    let h = l / fingers as f64;
    groups
        .into_iter()
        .filter(|g| !g.is_empty())
        .map(|g| {
            let members: Vec<RegionRow> = g.iter().map(|&k| rows[k]).collect();
            let mut fingers_hit: Vec<usize> = members.iter().map(|r| r.finger).collect();
            fingers_hit.dedup();
            let q_arc = if fingers_hit.len() == fingers {
                ArcInterval {
                    start: 0.0,
                    length: l,
                }
            } else {
                let points: Vec<ArcInterval> = fingers_hit
                    .iter()
                    .map(|&i| ArcInterval {
                        start: i as f64 * h,
                        length: 0.0,
                    })
                    .collect();
                ArcInterval::hull(&points, l)
            };
            let p_arcs: Vec<ArcInterval> = members.iter().map(|r| r.p_arc).collect();
            GraspRegion {
                q_arc,
                p_arc: ArcInterval::hull(&p_arcs, l),
                rows: members,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_fem_linear::ContactModel;
    use grasp_geom::Vec2;
    use std::f64::consts::TAU;

    /// A synthetic sweep on the unit torus (L = 1): n still fingers at q = i / n, m samples at
    /// p = k / m; finger i has samples where `defined(i, k)` (as one run per contiguous block),
    /// value `f(q, p)`. Every crossing edge gets a grasp at the linear-interpolation root unless
    /// `reject(i, k)`. Returns the grasps (by finger, then s_p) and the samples, as the atlas
    /// hands them to the tracer.
    struct Synthetic {
        grasps: Vec<Grasp>,
        samples: Vec<FingerSamples>,
        m: usize,
    }

    fn grasp(finger: usize, s_q: f64, s_p: f64) -> Grasp {
        Grasp {
            finger,
            s_q,
            s_p,
            q: Vec2::zeros(),
            p: Vec2::zeros(),
            direction: Vec2::x(),
            compliance: 1.0,
            displacement: Vec2::zeros(),
            margin_p: 0.1,
            margin_q: 0.1,
            residual_slope: 1.0,
            model: ContactModel::Point,
        }
    }

    fn synthetic(
        n: usize,
        m: usize,
        f: impl Fn(f64, f64) -> f64,
        defined: impl Fn(usize, usize) -> bool,
        reject: impl Fn(usize, usize) -> bool,
    ) -> Synthetic {
        let (mut grasps, mut samples) = (Vec::new(), Vec::new());
        for i in 0..n {
            let q = i as f64 / n as f64;
            let mut fs = FingerSamples::default();
            let mut local: Vec<(f64, usize)> = Vec::new();
            // Runs start after an undefined sample, so that one may wrap past k = M − 1 (its
            // indices are then unwrapped, as in the sweep).
            let k0 = (0..m).find(|&k| !defined(i, k)).unwrap_or(0);
            let mut t = 0;
            while t < m {
                if !defined(i, (k0 + t) % m) {
                    t += 1;
                    continue;
                }
                let first = k0 + t;
                let mut values = Vec::new();
                while t < m && defined(i, (k0 + t) % m) {
                    values.push(f(q, ((k0 + t) % m) as f64 / m as f64));
                    t += 1;
                }
                for j in 0..values.len().saturating_sub(1) {
                    let (a, b) = (values[j], values[j + 1]);
                    if non_negative(a) == non_negative(b) {
                        continue;
                    }
                    let e = (first + j) % m;
                    let grasp = (!reject(i, e)).then(|| {
                        let root = (e as f64 + a / (a - b)) / m as f64;
                        local.push((root.rem_euclid(1.0), fs.crossings.len()));
                        local.len() - 1
                    });
                    fs.crossings.push(Crossing { edge: e, grasp });
                }
                fs.runs.push(SampleRun { first, values });
            }
            fs.crossings.sort_by_key(|c| c.edge);
            // Grasps by s_p, crossings renumbered to the atlas's global indices.
            let mut order: Vec<usize> = (0..local.len()).collect();
            order.sort_by(|&x, &y| local[x].0.total_cmp(&local[y].0));
            let mut position = vec![0; order.len()];
            for (new, &old) in order.iter().enumerate() {
                position[old] = grasps.len() + new;
            }
            for &o in &order {
                grasps.push(grasp(i, q, local[o].0));
            }
            for c in &mut fs.crossings {
                c.grasp = c.grasp.map(|g| position[g]);
            }
            samples.push(fs);
        }
        Synthetic { grasps, samples, m }
    }

    impl Synthetic {
        fn trace(&self) -> Vec<SegmentPair> {
            trace_segments(&self.grasps, &self.samples, self.m, 1.0)
        }
    }

    /// Every grasp lies on exactly one segment.
    fn assert_partition(segments: &[SegmentPair], grasps: usize) {
        let mut count = vec![0; grasps];
        for s in segments {
            assert_eq!(s.grasps.len(), s.omega.len());
            for &g in &s.grasps {
                count[g] += 1;
            }
        }
        assert!(count.iter().all(|&c| c == 1), "{count:?}");
    }

    /// The curve p = 0.2 + 7.3 cells per finger step over fingers 10..=15: one segment
    /// (the old nearest-root window of 4 cells broke it into single points).
    fn steep(reject: impl Fn(usize, usize) -> bool) -> Synthetic {
        let (n, m) = (40, 80);
        let line = move |q: f64| 0.2 + 7.3 * (q * n as f64 - 10.0) / m as f64;
        synthetic(
            n,
            m,
            move |q, p| p - line(q),
            |i, k| (10..=15).contains(&i) && (4..76).contains(&k),
            reject,
        )
    }

    #[test]
    fn a_steep_curve_is_one_segment() {
        let syn = steep(|_, _| false);
        assert_eq!(syn.grasps.len(), 6);
        let segments = syn.trace();
        assert_eq!(segments.len(), 1, "{segments:?}");
        let seg = &segments[0];
        assert_eq!(seg.grasps, vec![0, 1, 2, 3, 4, 5]);
        assert!(!seg.closed && seg.folds == 0);
        assert!((seg.q_arc.start - 0.25).abs() < 1e-15 && (seg.q_arc.length - 0.125).abs() < 1e-15);
        let (p0, p1) = (0.2, 0.2 + 5.0 * 7.3 / 80.0);
        assert!((seg.p_arc.start - p0).abs() < 1e-12, "{:?}", seg.p_arc);
        assert!(
            (seg.p_arc.length - (p1 - p0)).abs() < 1e-12,
            "{:?}",
            seg.p_arc
        );
    }

    #[test]
    fn a_curve_ends_at_a_rejected_root() {
        // The root of finger 13 was rejected: the curve stops on both sides of it instead of
        // jumping over it (fingers 10..=12 and 14..=15).
        let syn = steep(|i, _| i == 13);
        assert_eq!(syn.grasps.len(), 5);
        let segments = syn.trace();
        assert_partition(&segments, 5);
        assert_eq!(segments.len(), 2, "{segments:?}");
        let fingers: Vec<Vec<usize>> = segments
            .iter()
            .map(|s| s.grasps.iter().map(|&g| syn.grasps[g].finger).collect())
            .collect();
        assert_eq!(fingers, vec![vec![10, 11, 12], vec![14, 15]]);
    }

    #[test]
    fn a_curve_ends_at_a_missing_sample_and_at_a_region() {
        // A hole in finger 12's samples just where the curve passes between it and finger 13,
        // and a region sample (NaN) in finger 14's run: three pieces.
        let mut syn = steep(|_, _| false);
        let k13 = syn.samples[13].crossings[0].edge;
        let k12 = syn.samples[12].crossings[0].edge;
        // Remove the samples of finger 12 past its crossing (the strip towards 13 needs them).
        let run = &mut syn.samples[12].runs[0];
        let keep = k12 + 2 - run.first;
        run.values.truncate(keep);
        assert!(k13 > k12 + 2);
        let k14 = syn.samples[14].crossings[0].edge;
        let run = &mut syn.samples[14].runs[0];
        run.values[k14 + 2 - run.first] = f64::NAN;
        let segments = syn.trace();
        assert_partition(&segments, 6);
        let fingers: Vec<Vec<usize>> = segments
            .iter()
            .map(|s| s.grasps.iter().map(|&g| syn.grasps[g].finger).collect())
            .collect();
        assert_eq!(fingers, vec![vec![10, 11, 12], vec![13, 14], vec![15]]);
    }

    #[test]
    fn a_steep_curve_winding_around_q_is_closed() {
        // p = q + 0.5 + 0.1 sin(6π q): up to 5.8 cells per finger step, defined on the band
        // 0.2 ≤ p − q ≤ 0.8 (like (G1) arcs, which never reach q).
        let (n, m) = (32, 64);
        let syn = synthetic(
            n,
            m,
            |q, p| (TAU * (p - q - 0.5 - 0.1 * (3.0 * TAU * q).sin())).sin(),
            |i, k| {
                let d = (k as f64 / m as f64 - i as f64 / n as f64).rem_euclid(1.0);
                (0.2..=0.8).contains(&d)
            },
            |_, _| false,
        );
        assert_eq!(syn.grasps.len(), n);
        let segments = syn.trace();
        assert_eq!(segments.len(), 1, "{segments:?}");
        let seg = &segments[0];
        assert!(seg.closed && seg.folds == 0);
        assert_eq!(seg.grasps, (0..n).collect::<Vec<_>>());
        assert_eq!(seg.q_arc.length, 1.0);
        assert_eq!(seg.p_arc.length, 1.0);
    }

    /// An oval in (s_q, s_p), tilted so that it is steep on one side.
    fn oval(n: usize, m: usize) -> Synthetic {
        synthetic(
            n,
            m,
            |q, p| {
                let (u, v) = ((q - 0.505) / 0.2, (p - 0.45 - 0.8 * (q - 0.505)) / 0.1);
                u * u + v * v - 1.0
            },
            |_, _| true,
            |_, _| false,
        )
    }

    #[test]
    fn an_oval_is_one_closed_curve_with_two_folds() {
        let syn = oval(50, 100);
        let segments = syn.trace();
        assert_partition(&segments, syn.grasps.len());
        assert_eq!(segments.len(), 1, "{segments:?}");
        let seg = &segments[0];
        assert!(seg.closed && seg.folds == 2, "{seg:?}");
        // Both branches of every finger inside the oval: q from 0.32 to 0.70.
        assert_eq!(seg.grasps.len(), 2 * 20);
        assert!((seg.q_arc.start - 0.32).abs() < 1e-12 && (seg.q_arc.length - 0.38).abs() < 1e-12);
        // Starts at the lowest grasp, steps up in s_q first, and moves one finger (or folds)
        // at a time along the curve.
        assert_eq!(seg.grasps[0], 0);
        assert!(seg.omega[1].s_q > seg.omega[0].s_q);
        let h = 1.0 / 50.0;
        let mut turns = 0;
        for w in seg.omega.windows(2) {
            let d = w[1].s_q - w[0].s_q;
            assert!(d.abs() < 1.5 * h, "{w:?}");
            turns += usize::from(d.abs() < 0.5 * h);
        }
        // One fold inside the list, the other on the closing link.
        assert_eq!(turns, 1);
    }

    #[test]
    fn a_fold_at_the_end_of_the_domain_is_an_open_curve_with_one_fold() {
        // The left part of the oval only (fingers up to q = 0.5): one open curve, one fold.
        let full = oval(50, 100);
        let syn = synthetic(
            50,
            100,
            |q, p| {
                let (u, v) = ((q - 0.505) / 0.2, (p - 0.45 - 0.8 * (q - 0.505)) / 0.1);
                u * u + v * v - 1.0
            },
            |i, _| i <= 25,
            |_, _| false,
        );
        assert!(syn.grasps.len() < full.grasps.len());
        let segments = syn.trace();
        assert_eq!(segments.len(), 1, "{segments:?}");
        assert!(!segments[0].closed && segments[0].folds == 1);
        // Both ends are at q = 0.5 and step down: it starts at the end with the lower grasp
        // (the lower branch).
        let omega = &segments[0].omega;
        assert!(
            (omega[0].s_q - 0.5).abs() < 1e-12 && (omega[omega.len() - 1].s_q - 0.5).abs() < 1e-12
        );
        assert!(omega[0].s_p < omega[omega.len() - 1].s_p);
    }

    #[test]
    fn a_saddle_is_resolved_by_the_mean_of_its_corners() {
        // F = (u − 3v)(u + v/2) + ε around the centre (u, v) = (p − p0, q − q0) of cell
        // (20, 20): a steep and a shallow line crossing in one saddle cell whose corners are
        // −0.75, 0.5, −0.75, 0.5 (in cell² units), mean −0.125 + ε. With ε = +0.2 the mean is
        // positive: the two curves are the hyperbola branches left and right of q0, each with
        // one fold. With ε = −0.2 they are the branches above and below p0, without folds.
        let (n, m) = (40, 40);
        let h = 1.0 / 40.0;
        let (q0, p0) = (20.5 * h, 20.5 * h);
        for (eps, folds, sides) in [(0.2, 1, true), (-0.2, 0, false)] {
            let syn = synthetic(
                n,
                m,
                move |q, p| {
                    let (u, v) = ((p - p0) / h, (q - q0) / h);
                    (u - 3.0 * v) * (u + 0.5 * v) + eps
                },
                |i, k| (8..=32).contains(&i) && (2..=38).contains(&k),
                |_, _| false,
            );
            let segments = syn.trace();
            assert_partition(&segments, syn.grasps.len());
            let long: Vec<_> = segments.iter().filter(|s| s.grasps.len() > 2).collect();
            assert_eq!(long.len(), 2, "ε = {eps}: {segments:?}");
            for s in long {
                assert_eq!(s.folds, folds, "ε = {eps}: {s:?}");
                let left = s.omega.iter().filter(|c| c.s_q < q0).count();
                let one_side = left == 0 || left == s.omega.len();
                assert_eq!(one_side, sides, "ε = {eps}: {s:?}");
            }
        }
    }

    #[test]
    fn cell_exit_pairs_edges_and_saddles() {
        use Side::*;
        // One negative corner (0): the curve cuts it off, between bottom and left.
        let c = [-1.0, 1.0, 1.0, 1.0];
        assert_eq!(cell_exit(c, Bottom), Some(Left));
        assert_eq!(cell_exit(c, Left), Some(Bottom));
        assert_eq!(cell_exit(c, Top), None);
        // An exact zero counts as positive.
        assert_eq!(cell_exit([0.0, -1.0, -1.0, -1.0], Bottom), Some(Left));
        assert_eq!(cell_exit([0.0, 0.0, 0.0, 0.0], Bottom), None);
        // Saddles: corners 0 and 2 positive; the mean decides which pairs are connected.
        let pos = [1.0, -0.5, 1.0, -0.5];
        assert_eq!(cell_exit(pos, Bottom), Some(Right));
        assert_eq!(cell_exit(pos, Top), Some(Left));
        let neg = [0.5, -1.0, 0.5, -1.0];
        assert_eq!(cell_exit(neg, Bottom), Some(Left));
        assert_eq!(cell_exit(neg, Top), Some(Right));
        assert_eq!(cell_exit([f64::NAN, 1.0, -1.0, 1.0], Bottom), None);
    }

    #[test]
    fn a_grasp_on_no_crossing_is_a_segment_of_its_own() {
        let syn = steep(|_, _| false);
        let mut grasps = syn.grasps.clone();
        grasps.push(grasp(30, 0.75, 0.5));
        let segments = trace_segments(&grasps, &syn.samples, syn.m, 1.0);
        assert_eq!(segments.len(), 2);
        assert_eq!(segments[1].grasps, vec![6]);
        assert_eq!(segments[1].q_arc.length, 0.0);
    }

    #[test]
    fn cyclic_hull_handles_wrap_and_full_cover() {
        let l = 10.0;
        let a = [
            ArcInterval {
                start: 9.0,
                length: 2.0,
            },
            ArcInterval {
                start: 0.5,
                length: 1.0,
            },
        ];
        let h = ArcInterval::hull(&a, l);
        assert!(
            (h.start - 9.0).abs() < 1e-15 && (h.length - 2.5).abs() < 1e-12,
            "{h:?}"
        );
        let b = [
            ArcInterval {
                start: 0.0,
                length: 6.0,
            },
            ArcInterval {
                start: 5.0,
                length: 5.5,
            },
        ];
        assert_eq!(ArcInterval::hull(&b, l).length, l);
        let pts = [
            ArcInterval {
                start: 1.0,
                length: 0.0,
            },
            ArcInterval {
                start: 3.0,
                length: 0.0,
            },
        ];
        let h = ArcInterval::hull(&pts, l);
        assert!(
            (h.start - 1.0).abs() < 1e-15 && (h.length - 2.0).abs() < 1e-12,
            "{h:?}"
        );
    }

    #[test]
    fn overlap_is_cyclic() {
        let l = 1.0;
        let a = ArcInterval {
            start: 0.9,
            length: 0.2,
        };
        assert!(a.overlaps(
            &ArcInterval {
                start: 0.05,
                length: 0.1
            },
            l
        ));
        assert!(!a.overlaps(
            &ArcInterval {
                start: 0.2,
                length: 0.1
            },
            l
        ));
    }
}
