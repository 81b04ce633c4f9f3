//! Section IV-B: graspable segments, traced by marching the still finger and linking roots.
//!
//! The march t_i = t_0 + iτ uses τ = L / N, so every t_i is one of the still-finger placements
//! of the sweep, and the search for s_{i+1} in [s_i − ϱ, s_i + ϱ] is answered by the roots the
//! sweep already refined at t_{i+1} (found by the same sampling and Brent refinement the march
//! would run on that window). Among several, the one closest to the linear prediction
//! 2 s_i − s_{i−1} continues the segment. See `docs/mechanics.md`, section 5.

use crate::{ArcSpan, ChartPoint, Grasp, GraspRegion, RegionRow, SegmentPair};

/// Signed cyclic difference b − a in `(−L/2, L/2]`.
pub(crate) fn cyclic_diff(a: f64, b: f64, l: f64) -> f64 {
    let d = (b - a).rem_euclid(l);
    if d > 0.5 * l { d - l } else { d }
}

/// Links the grasps (sorted by finger, then s_p) into maximal graspable segment pairs.
pub(crate) fn trace_segments(
    grasps: &[Grasp],
    fingers: usize,
    l: f64,
    window: f64,
) -> Vec<SegmentPair> {
    let mut by_finger: Vec<Vec<usize>> = vec![Vec::new(); fingers];
    for (k, g) in grasps.iter().enumerate() {
        by_finger[g.finger].push(k);
    }
    let mut used = vec![false; grasps.len()];
    let mut segments = Vec::new();
    for start in 0..grasps.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let (forward, closed) = march(grasps, &by_finger, &mut used, start, 1, l, window);
        let mut chain = Vec::new();
        if !closed {
            let (backward, _) = march(grasps, &by_finger, &mut used, start, -1, l, window);
            chain.extend(backward.into_iter().rev());
        }
        chain.push(start);
        chain.extend(forward);
        segments.push(segment_from_chain(grasps, &chain, closed, fingers, l));
    }
    segments
}

/// Marches from `start` one finger at a time in direction `step` (±1) and returns the grasps
/// visited (excluding `start`) and whether the march came back to `start`.
fn march(
    grasps: &[Grasp],
    by_finger: &[Vec<usize>],
    used: &mut [bool],
    start: usize,
    step: i64,
    l: f64,
    window: f64,
) -> (Vec<usize>, bool) {
    let n = by_finger.len() as i64;
    let mut visited = Vec::new();
    let (mut current, mut previous) = (start, None::<usize>);
    for _ in 0..n {
        let next_finger = (grasps[current].finger as i64 + step).rem_euclid(n) as usize;
        let s_i = grasps[current].s_p;
        let predicted = match previous {
            Some(p) => s_i + cyclic_diff(grasps[p].s_p, s_i, l),
            None => s_i,
        };
        let best = by_finger[next_finger]
            .iter()
            .copied()
            .filter(|&k| k == start || !used[k])
            .filter(|&k| cyclic_diff(s_i, grasps[k].s_p, l).abs() <= window)
            .min_by(|&a, &b| {
                let da = cyclic_diff(predicted, grasps[a].s_p, l).abs();
                let db = cyclic_diff(predicted, grasps[b].s_p, l).abs();
                da.total_cmp(&db).then(a.cmp(&b))
            });
        match best {
            Some(k) if k == start => return (visited, true),
            Some(k) => {
                used[k] = true;
                visited.push(k);
                previous = Some(current);
                current = k;
            }
            None => break,
        }
    }
    (visited, false)
}

fn segment_from_chain(
    grasps: &[Grasp],
    chain: &[usize],
    closed: bool,
    fingers: usize,
    l: f64,
) -> SegmentPair {
    let first = &grasps[chain[0]];
    let last = &grasps[*chain.last().expect("a chain holds its start")];
    let h = l / fingers as f64;
    let q_arc = if closed {
        ArcSpan {
            start: first.s_q,
            length: l,
        }
    } else {
        let steps = (last.finger + fingers - first.finger) % fingers;
        ArcSpan {
            start: first.s_q,
            length: steps as f64 * h,
        }
    };
    // Unwrap s_p along the chain to get the hull of ω.
    let (mut lo, mut hi, mut acc) = (first.s_p, first.s_p, first.s_p);
    for w in chain.windows(2) {
        acc += cyclic_diff(grasps[w[0]].s_p, grasps[w[1]].s_p, l);
        lo = lo.min(acc);
        hi = hi.max(acc);
    }
    if closed {
        acc += cyclic_diff(last.s_p, first.s_p, l);
        lo = lo.min(acc);
        hi = hi.max(acc);
    }
    let p_arc = if hi - lo >= l - 1e-12 * l {
        ArcSpan {
            start: 0.0,
            length: l,
        }
    } else {
        ArcSpan {
            start: lo.rem_euclid(l),
            length: hi - lo,
        }
    };
    let omega = chain
        .iter()
        .map(|&k| ChartPoint {
            s_q: grasps[k].s_q,
            s_p: grasps[k].s_p,
        })
        .collect();
    SegmentPair {
        q_arc,
        p_arc,
        omega,
        grasps: chain.to_vec(),
        closed,
    }
}

/// Whether two cyclic arcs share a point.
fn arcs_overlap(a: &ArcSpan, b: &ArcSpan, l: f64) -> bool {
    let inside = |x: f64, arc: &ArcSpan| (x - arc.start).rem_euclid(l) <= arc.length;
    a.length >= l || b.length >= l || inside(a.start, b) || inside(b.start, a)
}

/// Smallest cyclic arc containing all the given arcs.
pub(crate) fn cyclic_hull(arcs: &[ArcSpan], l: f64) -> ArcSpan {
    if arcs.iter().any(|a| a.length >= l) {
        return ArcSpan {
            start: 0.0,
            length: l,
        };
    }
    // Split at s = 0, merge on [0, L), then the hull is the complement of the widest gap.
    let mut pieces: Vec<(f64, f64)> = Vec::new();
    for a in arcs {
        let (s, e) = (a.start, a.start + a.length);
        if e > l {
            pieces.push((s, l));
            pieces.push((0.0, e - l));
        } else {
            pieces.push((s, e));
        }
    }
    pieces.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut merged: Vec<(f64, f64)> = Vec::new();
    for (s, e) in pieces {
        match merged.last_mut() {
            Some(last) if s <= last.1 => last.1 = last.1.max(e),
            _ => merged.push((s, e)),
        }
    }
    let m = merged.len();
    let (mut gap, mut after) = (-1.0, 0);
    for k in 0..m {
        let end = merged[k].1;
        let next = if k + 1 == m {
            merged[0].0 + l
        } else {
            merged[k + 1].0
        };
        if next - end > gap {
            gap = next - end;
            after = (k + 1) % m;
        }
    }
    if gap <= 0.0 {
        return ArcSpan {
            start: 0.0,
            length: l,
        };
    }
    ArcSpan {
        start: merged[after].0,
        length: l - gap,
    }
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
                if arcs_overlap(&rows[a].p_arc, &rows[b].p_arc, l) {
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
                ArcSpan {
                    start: 0.0,
                    length: l,
                }
            } else {
                let points: Vec<ArcSpan> = fingers_hit
                    .iter()
                    .map(|&i| ArcSpan {
                        start: i as f64 * h,
                        length: 0.0,
                    })
                    .collect();
                cyclic_hull(&points, l)
            };
            let p_arcs: Vec<ArcSpan> = members.iter().map(|r| r.p_arc).collect();
            GraspRegion {
                q_arc,
                p_arc: cyclic_hull(&p_arcs, l),
                rows: members,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cyclic_hull_handles_wrap_and_full_cover() {
        let l = 10.0;
        let a = [
            ArcSpan {
                start: 9.0,
                length: 2.0,
            },
            ArcSpan {
                start: 0.5,
                length: 1.0,
            },
        ];
        let h = cyclic_hull(&a, l);
        assert!(
            (h.start - 9.0).abs() < 1e-15 && (h.length - 2.5).abs() < 1e-12,
            "{h:?}"
        );
        let b = [
            ArcSpan {
                start: 0.0,
                length: 6.0,
            },
            ArcSpan {
                start: 5.0,
                length: 5.5,
            },
        ];
        assert_eq!(cyclic_hull(&b, l).length, l);
        let pts = [
            ArcSpan {
                start: 1.0,
                length: 0.0,
            },
            ArcSpan {
                start: 3.0,
                length: 0.0,
            },
        ];
        let h = cyclic_hull(&pts, l);
        assert!(
            (h.start - 1.0).abs() < 1e-15 && (h.length - 2.0).abs() < 1e-12,
            "{h:?}"
        );
    }

    #[test]
    fn overlap_is_cyclic() {
        let l = 1.0;
        let a = ArcSpan {
            start: 0.9,
            length: 0.2,
        };
        assert!(arcs_overlap(
            &a,
            &ArcSpan {
                start: 0.05,
                length: 0.1
            },
            l
        ));
        assert!(!arcs_overlap(
            &a,
            &ArcSpan {
                start: 0.2,
                length: 0.1
            },
            l
        ));
    }
}
