//! The graph of crossings, whose links the strips found, and the connected zero curves in it.

use super::marching::{LocalLink, StripLinks};
use super::samples::FingerSamples;

/// A link of the curve from one crossing to the next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Link {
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

/// One connected zero curve: its crossings in order and the links between them (one more link,
/// back to the first, when closed).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct Curve {
    pub(super) nodes: Vec<usize>,
    pub(super) links: Vec<(i64, i64)>,
    pub(super) closed: bool,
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
pub(super) struct CrossingGraph<'a> {
    samples: &'a [FingerSamples],
    /// Samples per finger row.
    pub(super) m: usize,
    base: Vec<usize>,
    pub(super) links: Vec<[Option<Link>; 2]>,
}

impl<'a> CrossingGraph<'a> {
    /// The graph from every finger's crossings and the links of every strip (`strips[i]` is
    /// the strip between fingers i and i + 1 mod n); the samples' runs are not read.
    pub(super) fn new(samples: &'a [FingerSamples], m: usize, strips: Vec<StripLinks>) -> Self {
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

    pub(super) fn grasp(&self, node: usize) -> Option<usize> {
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
    pub(super) fn curve(&self, start: usize) -> Curve {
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
