//! Unit tests of the tracer on synthetic sweeps of the unit torus.

use super::marching::{Side, cell_exit};
use super::*;
use grasp_fem_linear::ContactModel;
use grasp_geom::ArcInterval;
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
    assert!((omega[0].s_q - 0.5).abs() < 1e-12 && (omega[omega.len() - 1].s_q - 0.5).abs() < 1e-12);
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
