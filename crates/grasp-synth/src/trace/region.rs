//! Degenerate regions: rows of consecutive fingers whose p-arcs overlap, grouped by union-find.

use grasp_geom::ArcInterval;

use crate::grasps::{GraspRegion, RegionRow};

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
