//! Section IV-A: one still finger q, every squeezing finger p on its (G1) arcs.
//!
//! Along each arc the (G2) residual (the sine of the angle from u to B u) is sampled at least at
//! the grid resolution L / N. Runs of samples that vanish to within the engine's error bound
//! become a degenerate graspable region; every other sign change is refined by Brent's method
//! in continuous arc length. See `docs/mechanics.md`, section 5.

use grasp_fem_linear::{Compliance, ContactModel, EngineKind, FemError, FixedFinger};
use grasp_geom::{ArcInterval, Contour, CurvePoint, Vec2};
use rayon::prelude::*;

use crate::SynthError;
use crate::grasps::{Grasp, RegionRow};
use crate::root::{RootFailure, brent};
use crate::trace::{Crossing, FingerSamples, SampleRun, non_negative};

/// Everything a single still finger needs to know, shared by all of them.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SweepContext<'a> {
    pub contour: &'a Contour,
    pub fingers: usize,
    pub friction: f64,
    /// Squeezing force (N).
    pub force: f64,
    /// Root tolerance in arc length (absolute).
    pub tolerance: f64,
    pub max_iterations: usize,
    pub samples_per_cell: usize,
    /// |g2_sine| at or below this counts as zero.
    pub zero_threshold: f64,
    /// |residual of the confirming engine| at or below this counts as zero: a candidate region
    /// is declared only where the confirming (exact) engine's residual stays below it.
    pub confirm_threshold: f64,
    pub min_region_samples: usize,
    pub engine: EngineKind,
    pub model: ContactModel,
}

/// Compliance at p for one still finger. The sample index lets an engine answer grid points
/// from a table.
pub(crate) trait Probe {
    /// Compliance at arc length `s_p` (in `[0, L)`).
    fn compliance(&self, s_p: f64) -> Result<Compliance, FemError>;
    /// The (G2) residual at sample `index` of the fine grid, whose arc length is `s_p`.
    fn sample_residual(&self, _index: usize, s_p: f64) -> Result<f64, FemError> {
        Ok(self.compliance(s_p)?.g2_sine())
    }
    /// [`Probe::sample_residual`] of the unwrapped samples `a..=b` of a grid of `m`, at arc
    /// lengths `s` (one per sample, wrapped into `[0, L)`), appended to `out` in order; stops
    /// at the first error, with the values before it pushed.
    fn sample_residuals(
        &self,
        a: usize,
        m: usize,
        s: &[f64],
        out: &mut Vec<f64>,
    ) -> Result<(), FemError> {
        for (k, &x) in (a..).zip(s) {
            out.push(self.sample_residual(k % m, x)?);
        }
        Ok(())
    }
    /// The (G2) residual at `s_p` of the engine that confirms degenerate regions (the exact
    /// engine, whose error is rounding only); by default the probe's own.
    fn confirm_residual(&self, s_p: f64) -> Result<f64, FemError> {
        Ok(self.compliance(s_p)?.g2_sine())
    }
    /// [`Probe::compliance`] and, if the probe located p on the contour to compute it, p's
    /// frame (bit for bit `Contour::at(s_p)`), so that (G1) at a root needs no second location.
    fn compliance_with_point(
        &self,
        s_p: f64,
    ) -> Result<(Compliance, Option<CurvePoint>), FemError> {
        Ok((self.compliance(s_p)?, None))
    }
    /// p's frame at `s_p` if the probe already has it (bit for bit `Contour::at(s_p)`).
    fn known_point(&self, _s_p: f64) -> Option<CurvePoint> {
        None
    }
    /// q's frame (bit for bit `Contour::at(s_q)`), if the probe has it.
    fn q_point(&self) -> Option<CurvePoint> {
        None
    }
}

/// A fixed finger on a fine grid of `m` samples (its grid points go through
/// [`FixedFinger::grid_compliance`]).
pub(crate) struct FingerProbe<'a> {
    pub finger: Box<dyn FixedFinger + 'a>,
    pub m: usize,
    /// The exact engine's finger at the same q, which confirms candidate regions.
    pub oracle: Box<dyn FixedFinger + 'a>,
}

impl Probe for FingerProbe<'_> {
    fn compliance(&self, s_p: f64) -> Result<Compliance, FemError> {
        self.finger.compliance(s_p)
    }

    fn sample_residual(&self, index: usize, s_p: f64) -> Result<f64, FemError> {
        Ok(self.finger.grid_compliance(index, self.m, s_p)?.g2_sine())
    }

    fn confirm_residual(&self, s_p: f64) -> Result<f64, FemError> {
        Ok(self.oracle.compliance(s_p)?.g2_sine())
    }
}

/// A probe that remembers its last few continuous compliances, keyed by the exact arc length
/// asked: a grasp is built at the root Brent's method returns, which it has just evaluated,
/// and the second solve there was 6 % of an atlas's work. A hit returns the very value the
/// inner probe gave, so nothing else changes.
struct Recent<'a> {
    inner: &'a dyn Probe,
    memo: std::cell::RefCell<[Option<Remembered>; RECENT_COMPLIANCES]>,
    next: std::cell::Cell<usize>,
}

/// One continuous compliance a [`Recent`] keeps: the bits of its arc length, the compliance, and
/// p's frame if the probe gave it.
type Remembered = (u64, Compliance, Option<CurvePoint>);

/// Continuous compliances a [`Recent`] keeps (Brent's best iterate is one of its last few).
const RECENT_COMPLIANCES: usize = 4;

impl<'a> Recent<'a> {
    fn new(inner: &'a dyn Probe) -> Self {
        Self {
            inner,
            memo: std::cell::RefCell::new([None; RECENT_COMPLIANCES]),
            next: std::cell::Cell::new(0),
        }
    }
}

impl Probe for Recent<'_> {
    fn compliance(&self, s_p: f64) -> Result<Compliance, FemError> {
        let key = s_p.to_bits();
        if let Some((_, c, _)) = self.memo.borrow().iter().flatten().find(|m| m.0 == key) {
            return Ok(*c);
        }
        let (c, point) = self.inner.compliance_with_point(s_p)?;
        let slot = self.next.get();
        self.memo.borrow_mut()[slot] = Some((key, c, point));
        self.next.set((slot + 1) % RECENT_COMPLIANCES);
        Ok(c)
    }

    fn known_point(&self, s_p: f64) -> Option<CurvePoint> {
        let key = s_p.to_bits();
        let memo = self.memo.borrow();
        memo.iter().flatten().find(|m| m.0 == key).and_then(|m| m.2)
    }

    fn q_point(&self) -> Option<CurvePoint> {
        self.inner.q_point()
    }

    fn sample_residual(&self, index: usize, s_p: f64) -> Result<f64, FemError> {
        self.inner.sample_residual(index, s_p)
    }

    fn sample_residuals(
        &self,
        a: usize,
        m: usize,
        s: &[f64],
        out: &mut Vec<f64>,
    ) -> Result<(), FemError> {
        self.inner.sample_residuals(a, m, s, out)
    }

    fn confirm_residual(&self, s_p: f64) -> Result<f64, FemError> {
        self.inner.confirm_residual(s_p)
    }
}

/// Counters of one sweep.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Counters {
    pub samples: usize,
    pub sign_changes: usize,
    pub evaluations: usize,
    pub rejected_displacement: usize,
    pub rejected_friction: usize,
}

/// The grasps and region rows of one still finger, and its samples for tracing.
#[derive(Debug, Clone, Default)]
pub(crate) struct FingerSweep {
    /// Grasps, sorted by s_p.
    pub grasps: Vec<Grasp>,
    pub rows: Vec<RegionRow>,
    pub counters: Counters,
    /// The residual samples and crossing edges (grasp indices into `grasps`); the atlas drops
    /// them once segments are traced.
    pub samples: FingerSamples,
}

/// Positions, inward normals and curvature bounds at the sample grid s_k = k L / M, for the
/// (G1) test.
#[derive(Debug, Clone)]
pub(crate) struct GridFrames {
    pub positions: Vec<Vec2>,
    pub normals: Vec<Vec2>,
    /// For cell k (samples k and k + 1 mod M): a bound on |κ| over the cell.
    pub curvature_bound: Vec<f64>,
    /// The largest `curvature_bound` of each block of `SKIP_BLOCK` cells (the last block may be
    /// shorter), for skipping stretches of samples that cannot pass.
    pub block_curvature_bound: Vec<f64>,
    /// `block_span_max[l][b]`: the largest of `block_curvature_bound[b .. b + 2^l]` (a sparse
    /// table: the maximum over any span of blocks from two look-ups, see
    /// [`GridFrames::blocks_max`]).
    pub block_span_max: Vec<Vec<f64>>,
    /// Sample spacing L / M.
    pub spacing: f64,
    /// cos atan μ: a direction d is in a cone of axis n iff d · n ≥ |d| cos α.
    pub cos_alpha: f64,
}

/// How far below zero the bound on a skipped cell's (G1) screen sum must stay (g is of order 1,
/// so this is far above its rounding).
const SKIP_MARGIN: f64 = 1e-9;
/// Cells per block of the curvature bounds that the skip reads.
const SKIP_BLOCK: usize = 16;
/// Samples tested one by one after a failed skip before the next try.
const SKIP_RETRY: usize = 4;

/// Safety factor on the Taylor bound of |κ| over a cell (see [`GridFrames::from_contour`]).
const CURVATURE_SAFETY: f64 = 2.0;

impl GridFrames {
    /// Frames at `m` evenly spaced arc lengths of `contour`, friction coefficient `mu`. The
    /// curvature bound of a cell is `CURVATURE_SAFETY` × (max |κ| at its two samples + h/2 ×
    /// max |κ'| there): the first-order Taylor bound from the nearer end, doubled to cover the
    /// second-order term (κ'' h² / 8).
    pub(crate) fn from_contour(contour: &Contour, m: usize, mu: f64) -> Self {
        let l = contour.perimeter();
        let h = l / m as f64;
        let points: Vec<_> = (0..m)
            .into_par_iter()
            .map(|k| contour.at(k as f64 * h))
            .collect();
        let curvature_bound: Vec<f64> = (0..m)
            .map(|k| {
                let (a, b) = (&points[k], &points[(k + 1) % m]);
                let kappa = a.curvature.abs().max(b.curvature.abs());
                let rate = a.curvature_rate.abs().max(b.curvature_rate.abs());
                CURVATURE_SAFETY * (kappa + 0.5 * h * rate)
            })
            .collect();
        let block_curvature_bound: Vec<f64> = curvature_bound
            .chunks(SKIP_BLOCK)
            .map(|c| c.iter().copied().fold(0.0, f64::max))
            .collect();
        let mut block_span_max = vec![block_curvature_bound.clone()];
        let mut width = 1;
        while 2 * width <= block_curvature_bound.len() {
            let last = &block_span_max[block_span_max.len() - 1];
            let next = (0..=last.len() - width - 1)
                .map(|b| last[b].max(last[b + width]))
                .collect();
            block_span_max.push(next);
            width *= 2;
        }
        Self {
            block_curvature_bound,
            block_span_max,
            positions: points.iter().map(|p| p.position).collect(),
            normals: points.iter().map(|p| p.normal).collect(),
            curvature_bound,
            spacing: h,
            cos_alpha: 1.0 / mu.hypot(1.0),
        }
    }

    /// The largest curvature bound of blocks `a ..= b` (`a ≤ b`), and 0 if there is none
    /// larger: the value of folding `f64::max` over those blocks from 0, from two look-ups
    /// (the maximum picks one of its arguments, so overlapping spans give it exactly).
    #[inline]
    pub(crate) fn blocks_max(&self, a: usize, b: usize) -> f64 {
        let len = b - a + 1;
        let level = (usize::BITS - 1 - len.leading_zeros()) as usize;
        let t = &self.block_span_max[level];
        0.0f64.max(t[a]).max(t[b + 1 - (1 << level)])
    }

    /// The runs of sample indices that bracket every (G1) arc of p for q = sample `iq`.
    /// Indices are unwrapped: a run is `(a, b)` with `iq < a ≤ b < iq + M` (q itself is never
    /// sampled). A run holds
    /// - every sample where (G1) holds, widened by one sample at both ends (so that a root
    ///   between the last grid point inside an arc and the arc's true end is bracketed);
    /// - both samples of every cell where (G1) fails at both ends but an arc shorter than the
    ///   cell cannot be ruled out: with g_p = d̂ · n_p − cos α and g_q = −d̂ · n_q − cos α
    ///   (d = q − p; (G1) ⇔ both ≥ 0), |g_p'| ≤ |κ_p| + 1/|d| and |g_q'| ≤ 1/|d|, so on a cell
    ///   of length h each g stays below (g(k) + g(k + 1) + h · bound) / 2; a cell is ruled out
    ///   when that is negative for g_p or for g_q.
    pub(crate) fn g1_runs(&self, iq: usize) -> Vec<(usize, usize)> {
        let m = self.positions.len();
        if m < 3 {
            return Vec::new();
        }
        let (q, nq) = (self.positions[iq % m], self.normals[iq % m]);
        self.g1_runs_about(q, nq, iq + 1, iq + m - 1)
    }

    /// As [`GridFrames::g1_runs`] for a q at any point (position `q`, inward normal `nq`),
    /// over the unwrapped sample indices `lo..=hi` (those strictly between q and q + L).
    pub(crate) fn g1_runs_about(
        &self,
        q: Vec2,
        nq: Vec2,
        lo: usize,
        hi: usize,
    ) -> Vec<(usize, usize)> {
        let m = self.positions.len();
        if m < 3 || hi < lo {
            return Vec::new();
        }
        let h = self.spacing;
        let ca = self.cos_alpha;
        // g_p or g_q of a sample from its d · n and |d| (−1 where d = 0).
        let g = |dot: f64, len: f64| if len > 0.0 { dot / len - ca } else { -1.0 };
        // One sample: whether (G1) holds, d · n_p, −d · n_q, |d|, and g_p once it is needed.
        #[derive(Clone, Copy)]
        struct Sample {
            holds: bool,
            dp: f64,
            dq: f64,
            len: f64,
            gp: Option<f64>,
        }
        let test = |j: usize| {
            let d = q - self.positions[j];
            let len = d.norm();
            let (dp, dq) = (d.dot(&self.normals[j]), -d.dot(&nq));
            Sample {
                holds: dp >= len * ca && dq >= len * ca,
                dp,
                dq,
                len,
                gp: None,
            }
        };
        // The runs are merged as they are made: each sample that passes adds [k − 1, k + 1]
        // and each cell that cannot be ruled out adds [k − 1, k], in order of their start, and
        // touching intervals join (as adjacent samples of one run do).
        let mut runs: Vec<(usize, usize)> = Vec::new();
        let mut add = |a: usize, b: usize| match runs.last_mut() {
            Some(last) if a <= last.1 + 1 => last.1 = last.1.max(b),
            _ => runs.push((a, b)),
        };
        // A stretch of samples after a failing one can be passed over when a bound on how
        // fast g can grow shows that g stays so negative that no sample in it passes and no
        // cell in it survives the screen: with |g_p'| ≤ κ + 1/|d| (κ below the cells' bounds
        // that the screen itself relies on, |d| ≥ |d_0| − (t + 1) h) and |g_q'| ≤ 1/|d|, g
        // after t samples is at most g_0 + t h B. Over K samples every cell's sum is then at
        // most 2 (g_0 + K h B) + h B; the skip asks that to be below −SKIP_MARGIN, far above
        // rounding, so the runs are those of the sample-by-sample test.

        let skip = |s: &Sample, j: usize, room: usize| -> usize {
            if s.holds || s.len.is_nan() || s.len <= 0.0 || room < 2 {
                return 0;
            }
            // |d| ≥ |d_0| / 2 over the stretch: at most |d_0| / (2h) − 1 samples.
            // (`as` truncates, which is the floor for these non-negative values, without a
            // libm call per sample.)
            let reach = ((0.5 * s.len / h) as usize)
                .saturating_sub(1)
                .min(room)
                .min(m - 1);
            let d_low = 0.5 * s.len;
            // κ over the cells the stretch can reach (j … j + reach, cyclic), by blocks.
            let end = j + reach;
            let kappa = if end < m {
                self.blocks_max(j / SKIP_BLOCK, end / SKIP_BLOCK)
            } else {
                // Wraps past cell M − 1 (reach < M, so once).
                let last = self.block_curvature_bound.len() - 1;
                self.blocks_max(j / SKIP_BLOCK, last)
                    .max(self.blocks_max(0, (end - m) / SKIP_BLOCK))
            };
            let steps = |g0: f64, rate: f64| {
                let hb = h * rate;
                // The largest whole K strictly below the bound's limit.
                let limit = ((-SKIP_MARGIN - hb) / 2.0 - g0) / hb;
                if limit.is_finite() && limit >= 2.0 {
                    (limit as usize - 1).min(reach)
                } else {
                    0
                }
            };
            let by_p = steps(g(s.dp, s.len), kappa + 1.0 / d_low);
            let by_q = steps(g(s.dq, s.len), 1.0 / d_low);
            by_p.max(by_q)
        };
        // j = k mod M, advanced with the loop (no division per sample).
        let mut j = lo % m;
        let mut prev = test(j);
        let mut k = lo;
        // After a stretch that cannot be skipped, the next few samples are tested one by one
        // before trying again (where to try does not change the runs, only the work).
        let mut next_try = lo;
        while k <= hi {
            if k > lo && !prev.holds && k >= next_try {
                let j_prev = if j == 0 { m - 1 } else { j - 1 };
                let jump = skip(&prev, j_prev, hi - k + 1);
                next_try = k + SKIP_RETRY;
                // Samples k … k + jump − 1 fail and no cell up to there survives; the last of
                // them is computed as the next cell's left end (and, as a check of the bound,
                // must fail too, or the stretch is tested sample by sample after all).
                let land = (j + jump.max(1) - 1) % m;
                let last = if jump >= 2 { Some(test(land)) } else { None };
                if let Some(last) = last.filter(|s| !s.holds) {
                    prev = last;
                    k += jump;
                    j = if land + 1 == m { 0 } else { land + 1 };
                    continue;
                }
            }
            let mut cur = if k == lo { prev } else { test(j) };
            if cur.holds {
                add(k.saturating_sub(1).max(lo), (k + 1).min(hi));
            } else if k > lo && !prev.holds {
                let d_min = prev.len.max(cur.len) - h;
                let possible = d_min <= 0.0 || {
                    let j_prev = if j == 0 { m - 1 } else { j - 1 };
                    let bound_p = self.curvature_bound[j_prev] + 1.0 / d_min;
                    let bound_q = 1.0 / d_min;
                    let gp_prev = prev.gp.unwrap_or_else(|| g(prev.dp, prev.len));
                    let gp_cur = g(cur.dp, cur.len);
                    cur.gp = Some(gp_cur);
                    gp_prev + gp_cur + h * bound_p >= 0.0
                        && g(prev.dq, prev.len) + g(cur.dq, cur.len) + h * bound_q >= 0.0
                };
                if possible {
                    add(k - 1, k);
                }
            }
            prev = cur;
            j = if j + 1 == m { 0 } else { j + 1 };
            k += 1;
        }
        runs
    }
}

/// Runs Section IV-A for still finger `finger` at `s_q` on the given runs of samples (from
/// [`GridFrames::g1_runs`]). Every root is checked against (G1) exactly; region rows are
/// clipped to the exact (G1) arcs given by `exact_arcs` (asked only if a region is found). The
/// samples and crossing edges are kept for tracing.
///
/// Signs follow [`non_negative`] (an exact zero counts as positive): every edge between two
/// samples outside regions whose signs differ is a crossing and is refined (Brent returns the
/// zero end point if there is one). An exact zero sample gives one grasp, shared by the (up to
/// two) crossing edges next to it, or on no edge if both neighbours are positive.
#[allow(clippy::too_many_arguments)]
pub(crate) fn sweep_finger(
    ctx: &SweepContext<'_>,
    probe: &dyn Probe,
    finger: usize,
    s_q: f64,
    runs: &[(usize, usize)],
    exact_arcs: &dyn Fn() -> Result<Vec<ArcInterval>, SynthError>,
) -> Result<FingerSweep, SynthError> {
    let recent = Recent::new(probe);
    let probe: &dyn Probe = &recent;
    let l = ctx.contour.perimeter();
    let m = ctx.fingers * ctx.samples_per_cell;
    let h = l / m as f64;
    let mut out = FingerSweep::default();
    let residual = |s: f64, c: &Compliance| -> Result<f64, SynthError> {
        let r = c.g2_sine();
        if r.is_finite() {
            Ok(r)
        } else {
            Err(SynthError::NonFiniteResidual { s_q, s_p: s })
        }
    };
    let eval = |x: f64| -> Result<f64, SynthError> {
        let c = probe.compliance(ctx.contour.wrap(x))?;
        residual(x, &c)
    };
    for &(a, b) in runs {
        let s: Vec<f64> = (a..=b).map(|k| k as f64 * h).collect();
        let wrapped: Vec<f64> = s.iter().map(|&x| wrap_sample(ctx.contour, x)).collect();
        let mut r = Vec::with_capacity(s.len());
        // All samples of the run at once (one call, not two dynamic calls per sample); the
        // errors are those of the sample-by-sample loop: the first non-finite value before the
        // engine's first failure, else that failure.
        let filled = probe.sample_residuals(a, m, &wrapped, &mut r);
        if let Some(k) = r.iter().position(|v| !v.is_finite()) {
            return Err(SynthError::NonFiniteResidual { s_q, s_p: s[k] });
        }
        filled?;
        out.counters.samples += s.len();
        let in_region = regions_on_run(ctx, probe, finger, s_q, &s, &r, exact_arcs, &mut out)?;
        // The grasp (if accepted) of the last exact zero sample, so that both its edges share it.
        let mut zero: Option<(usize, Option<usize>)> = None;
        let mut zero_grasp = |k: usize,
                              out: &mut FingerSweep|
         -> Result<Option<usize>, SynthError> {
            match zero {
                Some((j, g)) if j == k => Ok(g),
                _ => {
                    out.counters.sign_changes += 1;
                    let g = push_grasp(ctx, probe, finger, s_q, s[k], slope(&s, &r, k, l), out)?;
                    zero = Some((k, g));
                    Ok(g)
                }
            }
        };
        // |second difference| at each sample, once per run (each cell's curvature estimate
        // takes two of them, and nearly every cell asks for it).
        let second = second_differences(&r, &in_region);
        for k in 0..s.len() {
            if in_region[k] {
                continue;
            }
            if r[k] == 0.0 {
                zero_grasp(k, &mut out)?;
            }
            if k + 1 == s.len() || in_region[k + 1] {
                continue;
            }
            if non_negative(r[k]) == non_negative(r[k + 1]) {
                if r[k] != 0.0 && r[k + 1] != 0.0 {
                    let curvature = cell_curvature_of(&second, k);
                    let mut brackets = Vec::new();
                    out.counters.evaluations += hidden_brackets(
                        &eval,
                        (s[k], r[k]),
                        (s[k + 1], r[k + 1]),
                        curvature,
                        ctx.tolerance,
                        &mut brackets,
                    )?;
                    for (lo, hi) in brackets {
                        out.counters.sign_changes += 1;
                        let root = refine(ctx, &eval, s_q, lo, hi)?;
                        out.counters.evaluations += root.iterations;
                        let slope = l * (hi.1 - lo.1) / (hi.0 - lo.0);
                        push_grasp(ctx, probe, finger, s_q, root.x, slope, &mut out)?;
                    }
                }
                continue;
            }
            let grasp = if r[k] == 0.0 {
                zero_grasp(k, &mut out)?
            } else if r[k + 1] == 0.0 {
                zero_grasp(k + 1, &mut out)?
            } else {
                out.counters.sign_changes += 1;
                let root = refine(ctx, &eval, s_q, (s[k], r[k]), (s[k + 1], r[k + 1]))?;
                out.counters.evaluations += root.iterations;
                let slope = l * (r[k + 1] - r[k]) / (s[k + 1] - s[k]);
                push_grasp(ctx, probe, finger, s_q, root.x, slope, &mut out)?
            };
            out.samples.crossings.push(Crossing {
                edge: (a + k) % m,
                grasp,
            });
        }
        let values = r
            .iter()
            .zip(&in_region)
            .map(|(&v, &region)| if region { f64::NAN } else { v })
            .collect();
        out.samples.runs.push(SampleRun { first: a, values });
    }
    order_by_s_p(&mut out.grasps, &mut out.samples.crossings);
    Ok(out)
}

/// [`Contour::wrap`] of a sample's arc length, which lies in [0, 2L): x or x − L, both exact
/// (x − L by Sterbenz's lemma), as the remainder is; the general remainder, a libm call, was
/// 4 % of an atlas's instructions when done per sample.
#[inline]
fn wrap_sample(contour: &Contour, x: f64) -> f64 {
    let l = contour.perimeter();
    if (0.0..l).contains(&x) {
        x
    } else if (l..2.0 * l).contains(&x) {
        x - l
    } else {
        contour.wrap(x)
    }
}

/// Puts one finger's grasps in order of s_p; the crossings follow their grasps to the new
/// positions and are put in order of their edge. Returns the order (new position → old
/// index), for anything else kept per grasp.
pub(crate) fn order_by_s_p(grasps: &mut Vec<Grasp>, crossings: &mut [Crossing]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..grasps.len()).collect();
    order.sort_by(|&i, &j| grasps[i].s_p.total_cmp(&grasps[j].s_p));
    let mut position = vec![0; order.len()];
    for (new, &old) in order.iter().enumerate() {
        position[old] = new;
    }
    let mut taken: Vec<Option<Grasp>> = grasps.drain(..).map(Some).collect();
    *grasps = order.iter().filter_map(|&k| taken[k].take()).collect();
    for c in crossings.iter_mut() {
        c.grasp = c.grasp.map(|g| position[g]);
    }
    crossings.sort_by_key(|c| c.edge);
    order
}

/// Brent's method on a sign-changing bracket, its failures as [`SynthError`].
fn refine(
    ctx: &SweepContext<'_>,
    eval: &dyn Fn(f64) -> Result<f64, SynthError>,
    s_q: f64,
    lo: (f64, f64),
    hi: (f64, f64),
) -> Result<crate::root::Root, SynthError> {
    brent(eval, lo, hi, ctx.tolerance, ctx.max_iterations).map_err(|e| match e {
        RootFailure::Function(e) => e,
        RootFailure::NotConverged {
            lower,
            upper,
            iterations,
            residual,
        } => SynthError::RootNotConverged {
            s_q,
            lower,
            upper,
            iterations,
            residual,
        },
    })
}

/// Two (arc length, residual) points whose residuals have opposite signs.
type Bracket = ((f64, f64), (f64, f64));

/// Safety factor on the curvature of the residual over a cell, estimated from second
/// differences of the samples (see [`hidden_brackets`]).
pub(crate) const HIDDEN_ROOT_SAFETY: f64 = 4.0;
/// A cell is quartered at most this many times in the search for a hidden pair of roots.
const HIDDEN_ROOT_LEVELS: usize = 12;
/// Residual evaluations allowed per grid cell in that search.
const HIDDEN_ROOT_BUDGET: usize = 384;

/// |second difference| of the samples around cell (k, k + 1): the larger of those centred at
/// k and at k + 1 that lie on the run outside regions (0 if neither does).
#[inline]
pub(crate) fn cell_curvature(r: &[f64], in_region: &[bool], k: usize) -> f64 {
    let usable = |j: usize| j < r.len() && !in_region[j];
    let mut d = 0.0f64;
    for c in [k, k + 1] {
        if c >= 1 && usable(c - 1) && usable(c) && usable(c + 1) {
            d = d.max((r[c - 1] - 2.0 * r[c] + r[c + 1]).abs());
        }
    }
    d
}

/// The |second differences| [`cell_curvature`] takes, one per sample: entry c is
/// |r[c − 1] − 2 r[c] + r[c + 1]| where samples c − 1, c and c + 1 lie on the run outside
/// regions, else 0 (which the larger-of-two never picks over a real one, as all are ≥ 0).
pub(crate) fn second_differences(r: &[f64], in_region: &[bool]) -> Vec<f64> {
    let n = r.len().min(in_region.len());
    let mut out = vec![0.0; r.len()];
    for c in 1..n.saturating_sub(1) {
        if !(in_region[c - 1] || in_region[c] || in_region[c + 1]) {
            out[c] = (r[c - 1] - 2.0 * r[c] + r[c + 1]).abs();
        }
    }
    out
}

/// [`cell_curvature`] of cell (k, k + 1) from [`second_differences`]: the same value bit for
/// bit (the larger of the same two numbers, 0 standing for an absent one), without looking
/// at four samples and six region flags per cell.
#[inline(always)]
pub(crate) fn cell_curvature_of(second: &[f64], k: usize) -> f64 {
    let at = |c: usize| second.get(c).copied().unwrap_or(0.0);
    0.0f64.max(at(k)).max(at(k + 1))
}

/// Brackets of the sign changes hidden inside a cell whose ends `a`, `b` have residuals of
/// the same sign (so an even number of roots, usually none, lie inside).
///
/// A function with |r''| ≤ M on a cell of length h stays within M h² / 8 of its chord, so it
/// cannot reach zero if min(|r(a)|, |r(b)|) exceeds that. M h² is taken as
/// `HIDDEN_ROOT_SAFETY` × `curvature` (the samples' second difference at the cell's scale).
/// Where the test cannot rule a root out, the cell is quartered, the second differences of
/// the five points give the sub-cells' own estimate (never below a sixteenth of the
/// parent's, which is what a smooth residual's would be), and each sub-cell is settled the
/// same way, down to the root tolerance or `HIDDEN_ROOT_LEVELS` levels. Returns the
/// evaluations spent.
#[inline]
pub(crate) fn hidden_brackets(
    eval: &dyn Fn(f64) -> Result<f64, SynthError>,
    a: (f64, f64),
    b: (f64, f64),
    curvature: f64,
    tolerance: f64,
    brackets: &mut Vec<Bracket>,
) -> Result<usize, SynthError> {
    // Nearly every cell is settled at once: that test is inlined into the sweep's loop, and
    // no stack is allocated for those cells.
    if hidden_settled(a, b, curvature, 0, 0, tolerance) {
        return Ok(0);
    }
    hidden_search(eval, a, b, curvature, tolerance, brackets)
}

/// Whether the search of [`hidden_brackets`] stops on a (sub-)cell.
#[inline(always)]
fn hidden_settled(
    a: (f64, f64),
    b: (f64, f64),
    curvature: f64,
    level: usize,
    spent: usize,
    tolerance: f64,
) -> bool {
    a.1.abs().min(b.1.abs()) > HIDDEN_ROOT_SAFETY * curvature / 8.0
        || level == HIDDEN_ROOT_LEVELS
        || b.0 - a.0 <= 4.0 * tolerance
        || spent + 3 > HIDDEN_ROOT_BUDGET
}

/// The search of [`hidden_brackets`] on a cell that its first test did not settle.
#[inline(never)]
fn hidden_search(
    eval: &dyn Fn(f64) -> Result<f64, SynthError>,
    a: (f64, f64),
    b: (f64, f64),
    curvature: f64,
    tolerance: f64,
    brackets: &mut Vec<Bracket>,
) -> Result<usize, SynthError> {
    let settled = |a: (f64, f64), b: (f64, f64), curvature: f64, level: usize, spent: usize| {
        hidden_settled(a, b, curvature, level, spent, tolerance)
    };
    let mut stack = vec![(a, b, curvature, 0usize)];
    let mut spent = 0;
    while let Some((a, b, curvature, level)) = stack.pop() {
        if settled(a, b, curvature, level, spent) {
            continue;
        }
        let h = 0.25 * (b.0 - a.0);
        let mut pts = [a; 5];
        pts[4] = b;
        for (j, p) in pts.iter_mut().enumerate().take(4).skip(1) {
            let x = a.0 + j as f64 * h;
            *p = (x, eval(x)?);
        }
        spent += 3;
        let mut local = curvature / 16.0;
        for j in 1..4 {
            local = local.max((pts[j - 1].1 - 2.0 * pts[j].1 + pts[j + 1].1).abs());
        }
        // Sub-cells in reverse order on the stack, so brackets come out by increasing s.
        for j in (0..4).rev() {
            let (lo, hi) = (pts[j], pts[j + 1]);
            if non_negative(lo.1) != non_negative(hi.1) {
                brackets.push((lo, hi));
            } else if lo.1 != 0.0 && hi.1 != 0.0 {
                stack.push((lo, hi, local, level + 1));
            }
        }
    }
    brackets.sort_by(|x, y| x.0.0.total_cmp(&y.0.0));
    // A sub-sample that is exactly zero ends two brackets; Brent returns it for both, so keep
    // one.
    brackets.dedup_by(|next, prev| prev.1 == next.0 && prev.1.1 == 0.0);
    Ok(spent)
}

/// Dimensionless slope d(g2_sine)/d(s/L) at sample k from its neighbours.
fn slope(s: &[f64], r: &[f64], k: usize, l: f64) -> f64 {
    let (i, j) = (k.saturating_sub(1), (k + 1).min(s.len() - 1));
    if i == j {
        0.0
    } else {
        l * (r[j] - r[i]) / (s[j] - s[i])
    }
}

/// Finds the runs of vanishing residual that form degenerate regions, records their rows
/// (clipped to the exact (G1) arcs) and returns which samples they cover.
#[allow(clippy::too_many_arguments)]
fn regions_on_run(
    ctx: &SweepContext<'_>,
    probe: &dyn Probe,
    finger: usize,
    s_q: f64,
    s: &[f64],
    r: &[f64],
    exact_arcs: &dyn Fn() -> Result<Vec<ArcInterval>, SynthError>,
    out: &mut FingerSweep,
) -> Result<Vec<bool>, SynthError> {
    let l = ctx.contour.perimeter();
    let small: Vec<bool> = r.iter().map(|x| x.abs() <= ctx.zero_threshold).collect();
    let mut in_region = vec![false; s.len()];
    let mut arcs: Option<Vec<ArcInterval>> = None;
    let mut k = 0;
    while k < s.len() {
        if !small[k] {
            k += 1;
            continue;
        }
        let first = k;
        while k < s.len() && small[k] {
            k += 1;
        }
        let last = k - 1;
        let count = k - first;
        let whole = first == 0 && last == s.len() - 1;
        if count < ctx.min_region_samples && !(whole && count >= 2) {
            continue;
        }
        // A simple root also leaves a run of small samples around it (of width 2T/slope), but
        // the residual trends through zero across it by about 2T; an identically vanishing
        // residual does not trend. The least-squares trend over the run tells them apart.
        if trend(&s[first..=last], &r[first..=last]) > 0.5 * ctx.zero_threshold {
            continue;
        }
        // Small is not zero: an engine's error bound can exceed a residual that changes sign
        // many times. A region is declared only on the samples where the confirming engine
        // (exact up to rounding) vanishes too, at every sample and at every midpoint between
        // them, so a residual that changes sign between samples fails the test.
        let zero = |x: f64| -> Result<bool, SynthError> {
            Ok(probe.confirm_residual(ctx.contour.wrap(x))?.abs() <= ctx.confirm_threshold)
        };
        let mut j = first;
        while j <= last {
            if !zero(s[j])? {
                j += 1;
                continue;
            }
            let start = j;
            while j < last && zero(0.5 * (s[j] + s[j + 1]))? && zero(s[j + 1])? {
                j += 1;
            }
            let end = j;
            j += 1;
            let count = end - start + 1;
            let whole = start == 0 && end == s.len() - 1;
            if count < ctx.min_region_samples && !(whole && count >= 2) {
                continue;
            }
            in_region[start..=end].iter_mut().for_each(|f| *f = true);
            let lo = if start == 0 {
                s[0]
            } else {
                boundary(zero, s[start - 1], s[start], ctx)?
            };
            let hi = if end == s.len() - 1 {
                s[end]
            } else {
                boundary(zero, s[end + 1], s[end], ctx)?
            };
            if arcs.is_none() {
                arcs = Some(exact_arcs()?);
            }
            for arc in arcs.iter().flatten() {
                let base = (lo / l).floor() * l;
                for shift in [-l, 0.0, l] {
                    let a = arc.start + base + shift;
                    let (x, y) = (lo.max(a), hi.min(a + arc.length));
                    if y > x {
                        out.rows.push(RegionRow {
                            finger,
                            s_q,
                            p_arc: ArcInterval {
                                start: ctx.contour.wrap(x),
                                length: y - x,
                            },
                        });
                    }
                }
            }
        }
    }
    Ok(in_region)
}

/// Change of the least-squares line through (s, r) across the samples' span.
fn trend(s: &[f64], r: &[f64]) -> f64 {
    let n = s.len() as f64;
    let (ms, mr) = (s.iter().sum::<f64>() / n, r.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (x, y) in s.iter().zip(r) {
        sxy += (x - ms) * (y - mr);
        sxx += (x - ms) * (x - ms);
    }
    if sxx > 0.0 {
        (sxy / sxx).abs() * (s[s.len() - 1] - s[0])
    } else {
        0.0
    }
}

/// Bisection for the edge of a region between `outside` (residual above the threshold) and
/// `inside`, to the root tolerance; returns the last point known to be inside.
fn boundary(
    is_small: impl Fn(f64) -> Result<bool, SynthError>,
    mut outside: f64,
    mut inside: f64,
    ctx: &SweepContext<'_>,
) -> Result<f64, SynthError> {
    for _ in 0..ctx.max_iterations {
        if (inside - outside).abs() <= ctx.tolerance {
            break;
        }
        let mid = 0.5 * (inside + outside);
        if is_small(mid)? {
            inside = mid;
        } else {
            outside = mid;
        }
    }
    Ok(inside)
}

/// Builds the grasp at a root, unless (G1) fails there or p would pass q (outside the linear
/// range); returns its index in `out.grasps`.
fn push_grasp(
    ctx: &SweepContext<'_>,
    probe: &dyn Probe,
    finger: usize,
    s_q: f64,
    s_p: f64,
    residual_slope: f64,
    out: &mut FingerSweep,
) -> Result<Option<usize>, SynthError> {
    let s_p = ctx.contour.wrap(s_p);
    // The frames of q and p as `force_closure_at` would locate them, taken from the probe
    // where it has them (p at a root found by refinement was just located there).
    let at = |known: Option<CurvePoint>, s: f64| known.map_or_else(|| ctx.contour.try_at(s), Ok);
    let q_frame = at(probe.q_point(), s_q)?;
    let p_frame = at(probe.known_point(s_p), s_p)?;
    let closure = grasp_geom::force_closure_of(ctx.contour, &q_frame, &p_frame, ctx.friction)?;
    if !closure.holds {
        out.counters.rejected_friction += 1;
        return Ok(None);
    }
    let c = probe.compliance(s_p)?;
    let u = c.direction();
    let displacement = c.displacement(ctx.force);
    if displacement.norm() >= (c.q - c.p).norm() || displacement.dot(&u) <= 0.0 {
        out.counters.rejected_displacement += 1;
        return Ok(None);
    }
    let (direction, compliance) = principal_direction(&c, &u);
    out.grasps.push(Grasp {
        finger,
        s_q,
        s_p,
        q: c.q,
        p: c.p,
        direction,
        compliance,
        displacement,
        margin_p: closure.margin_p,
        margin_q: closure.margin_q,
        residual_slope,
        model: ctx.model,
    });
    Ok(Some(out.grasps.len() - 1))
}

/// The unit eigenvector of the symmetric B closest to `u` (oriented along it) and its
/// eigenvalue.
pub(crate) fn principal_direction(c: &Compliance, u: &Vec2) -> (Vec2, f64) {
    let m = &c.matrix;
    let (a, b, d) = (m[(0, 0)], 0.5 * (m[(0, 1)] + m[(1, 0)]), m[(1, 1)]);
    let theta = 0.5 * (2.0 * b).atan2(a - d);
    let e1 = Vec2::new(theta.cos(), theta.sin());
    let e2 = Vec2::new(-e1.y, e1.x);
    let e = if e1.dot(u).abs() >= e2.dot(u).abs() {
        e1
    } else {
        e2
    };
    let e = if e.dot(u) < 0.0 { -e } else { e };
    let lambda = e.dot(&(m * e));
    (e, lambda)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_shapes::{bean, ellipse};
    use grasp_geom::Circle;
    use nalgebra::Matrix2;
    use std::f64::consts::PI;

    #[test]
    fn precomputed_cell_curvature_is_the_direct_one_bit_for_bit() {
        // Residual runs with regions at the ends, in the middle and everywhere, lengths 0 … 9,
        // values of both signs, exact zeros and large and tiny magnitudes; every cell of each.
        let values = [0.3, -1e-9, 0.0, 0.7, -0.2, 1e-300, -0.5, 0.25, 0.9];
        let mut checked = 0;
        for len in 0..=values.len() {
            let r: Vec<f64> = values[..len].iter().map(|v| v * 0.8).collect();
            for pattern in 0u32..(1 << len) {
                let in_region: Vec<bool> = (0..len).map(|j| pattern >> j & 1 == 1).collect();
                let second = second_differences(&r, &in_region);
                for k in 0..len.saturating_sub(1) {
                    let want = cell_curvature(&r, &in_region, k);
                    let got = cell_curvature_of(&second, k);
                    assert_eq!(got.to_bits(), want.to_bits(), "{len} {pattern:b} {k}");
                    checked += usize::from(want > 0.0);
                }
            }
        }
        // Not a comparison of zeros only.
        assert!(checked > 1000, "{checked}");
    }

    /// A probe on a circle whose B has principal axes turned from u by a chosen angle g(s_p):
    /// u is an eigenvector exactly where g vanishes (|g| < π/4), so the roots are known.
    struct TurnedProbe<'a> {
        contour: &'a Contour,
        s_q: f64,
        turn: &'a dyn Fn(f64) -> f64,
        /// Eigenvalues; equal ones make the residual vanish identically.
        lambda: (f64, f64),
    }

    impl Probe for TurnedProbe<'_> {
        fn compliance(&self, s_p: f64) -> Result<Compliance, FemError> {
            let q = self.contour.point(self.s_q);
            let p = self.contour.point(s_p);
            let u = (q - p).normalize();
            let psi = u.y.atan2(u.x) + (self.turn)(s_p);
            let (s, c) = psi.sin_cos();
            let r = Matrix2::new(c, -s, s, c);
            let matrix = r * Matrix2::new(self.lambda.0, 0.0, 0.0, self.lambda.1) * r.transpose();
            Ok(Compliance {
                s_q: self.s_q,
                s_p,
                q,
                p,
                matrix,
                couple_q: Vec2::zeros(),
                couple_p: Vec2::zeros(),
            })
        }
    }

    fn context(contour: &Contour, fingers: usize) -> SweepContext<'_> {
        SweepContext {
            contour,
            fingers,
            friction: 1.0,
            force: 1e-3,
            tolerance: 1e-9 * contour.perimeter(),
            max_iterations: 100,
            samples_per_cell: 1,
            zero_threshold: 8e-13,
            confirm_threshold: 8e-13,
            min_region_samples: 4,
            engine: EngineKind::Exact,
            model: ContactModel::Point,
        }
    }

    /// The sweep of still finger `finger` on an `n`-point grid with μ = 1.
    fn run(
        c: &Contour,
        n: usize,
        probe: &dyn Probe,
        finger: usize,
    ) -> Result<FingerSweep, SynthError> {
        let frames = GridFrames::from_contour(c, n, 1.0);
        let s_q = finger as f64 * c.perimeter() / n as f64;
        let exact =
            || -> Result<Vec<ArcInterval>, SynthError> { Ok(grasp_geom::g1_arcs(c, s_q, 1.0)?) };
        sweep_finger(
            &context(c, n),
            probe,
            finger,
            s_q,
            &frames.g1_runs(finger),
            &exact,
        )
    }

    fn unit_circle() -> Contour {
        Contour::new(Circle::new(Vec2::zeros(), 1.0).unwrap()).unwrap()
    }

    #[test]
    fn simple_roots_are_refined_to_the_tolerance() {
        let c = unit_circle();
        let l = c.perimeter();
        // Roots of g at s0 + m L / 10: five of them fall on the arc [L/4, 3L/4].
        let s0 = 0.0123 * l;
        let turn = move |s: f64| 0.3 * (2.0 * PI * 5.0 * (s - s0) / l).sin();
        let probe = TurnedProbe {
            contour: &c,
            s_q: 0.0,
            turn: &turn,
            lambda: (2.0, 1.0),
        };
        let arc = ArcInterval {
            start: 0.25 * l,
            length: 0.5 * l,
        };
        let out = run(&c, 200, &probe, 0).unwrap();
        let expected: Vec<f64> = (0..10)
            .map(|m| s0 + m as f64 * l / 10.0)
            .filter(|s| arc.contains(*s, l))
            .collect();
        assert_eq!(out.grasps.len(), expected.len(), "{:?}", out.grasps);
        for (g, e) in out.grasps.iter().zip(&expected) {
            assert!((g.s_p - e).abs() <= 1e-9 * l, "{} vs {e}", g.s_p);
            // The principal direction is u at a root.
            let u = (g.q - g.p).normalize();
            assert!((g.direction - u).norm() < 1e-8);
            // Slope of sin(2g)(λ1−λ2)/|Bu|-like residual is non-zero at a simple root.
            assert!(g.residual_slope.abs() > 1.0);
        }
        assert!(out.rows.is_empty());
    }

    #[test]
    fn isotropic_compliance_is_one_region_with_the_arc_bounds() {
        let c = unit_circle();
        let l = c.perimeter();
        let turn = |s: f64| 0.2 * s;
        let s_q = 3.0 * l / 100.0;
        let probe = TurnedProbe {
            contour: &c,
            s_q,
            turn: &turn,
            lambda: (1.5, 1.5),
        };
        let out = run(&c, 100, &probe, 3).unwrap();
        assert!(out.grasps.is_empty(), "{:?}", out.grasps);
        assert_eq!(out.rows.len(), 1);
        // The row is the exact (G1) arc: within π/2 of the antipode for μ = 1.
        let row = out.rows[0];
        assert!(
            (row.p_arc.start - (s_q + 0.25 * l)).abs() < 1e-12 * l,
            "{row:?}"
        );
        assert!((row.p_arc.length - 0.5 * l).abs() < 1e-12 * l, "{row:?}");
    }

    #[test]
    fn flat_zero_inside_an_arc_gives_region_bounds_not_roots() {
        let c = unit_circle();
        let l = c.perimeter();
        // g = k·sign(x)·max(|x| − w, 0), x = s − centre: zero on [centre − w, centre + w] and
        // of one sign on each side, so the only "root" is the flat part.
        let (centre, w, k) = (0.5 * l, 0.05 * l, 0.5);
        let turn = move |s: f64| {
            let x = s - centre;
            k * x.signum() * (x.abs() - w).max(0.0)
        };
        let probe = TurnedProbe {
            contour: &c,
            s_q: 0.0,
            turn: &turn,
            lambda: (2.0, 1.0),
        };
        let ctx = context(&c, 300);
        let out = run(&c, 300, &probe, 0).unwrap();
        assert!(out.grasps.is_empty(), "{:?}", out.grasps);
        assert_eq!(out.rows.len(), 1);
        let row = out.rows[0];
        // The edge is where |residual| reaches the threshold: with a residual slope of about
        // about k/2 = 0.25 per unit s, that is within threshold/0.25 of the kink.
        let slack = ctx.zero_threshold / 0.2 + ctx.tolerance;
        assert!((row.p_arc.start - (centre - w)).abs() <= slack, "{row:?}");
        assert!(
            (row.p_arc.start + row.p_arc.length - (centre + w)).abs() <= slack,
            "{row:?}"
        );
    }

    /// The (G1) runs by the first, plainly written scan (a flag per sample, then runs of
    /// flags), the reference for the merged single pass of [`GridFrames::g1_runs_about`].
    fn g1_runs_by_flags(
        f: &GridFrames,
        q: Vec2,
        nq: Vec2,
        lo: usize,
        hi: usize,
    ) -> Vec<(usize, usize)> {
        let m = f.positions.len();
        let test = |k: usize| {
            let j = k % m;
            let d = q - f.positions[j];
            let len = d.norm();
            let (dp, dq) = (d.dot(&f.normals[j]), -d.dot(&nq));
            let holds = dp >= len * f.cos_alpha && dq >= len * f.cos_alpha;
            let (gp, gq) = if len > 0.0 {
                (dp / len - f.cos_alpha, dq / len - f.cos_alpha)
            } else {
                (-1.0, -1.0)
            };
            (holds, gp, gq, len)
        };
        let mut take = vec![false; hi - lo + 1];
        for k in lo..=hi {
            let cur = test(k);
            if cur.0 {
                for t in k.saturating_sub(1).max(lo)..=(k + 1).min(hi) {
                    take[t - lo] = true;
                }
            } else if k > lo && !test(k - 1).0 {
                let prev = test(k - 1);
                let d_min = prev.3.max(cur.3) - f.spacing;
                let possible = d_min <= 0.0 || {
                    let bound_p = f.curvature_bound[(k - 1) % m] + 1.0 / d_min;
                    prev.1 + cur.1 + f.spacing * bound_p >= 0.0
                        && prev.2 + cur.2 + f.spacing * (1.0 / d_min) >= 0.0
                };
                if possible {
                    take[k - 1 - lo] = true;
                    take[k - lo] = true;
                }
            }
        }
        let mut runs = Vec::new();
        let mut k = 0;
        while k < take.len() {
            if take[k] {
                let a = k;
                while k < take.len() && take[k] {
                    k += 1;
                }
                runs.push((lo + a, lo + k - 1));
            } else {
                k += 1;
            }
        }
        runs
    }

    #[test]
    fn sample_wrap_is_the_contour_wrap() {
        let c = unit_circle();
        let l = c.perimeter();
        for m in [7usize, 100, 1000, 4096] {
            let h = l / m as f64;
            for k in 0..2 * m {
                let x = k as f64 * h;
                assert_eq!(wrap_sample(&c, x).to_bits(), c.wrap(x).to_bits(), "{m} {k}");
            }
        }
        for x in [-1e-300, -0.5 * l, 2.0 * l, 7.5 * l, l, 0.0, -0.0] {
            assert_eq!(wrap_sample(&c, x).to_bits(), c.wrap(x).to_bits(), "{x}");
        }
    }

    #[test]
    fn merged_g1_runs_equal_the_flag_scan() {
        let (bean, oval) = (bean(1.0), ellipse(2.0, 1.0));
        for (c, m) in [(&bean, 97), (&bean, 400), (&oval, 101)] {
            for mu in [0.02, 0.3, 1.0] {
                let f = GridFrames::from_contour(c, m, mu);
                for iq in 0..m {
                    let (q, nq) = (f.positions[iq], f.normals[iq]);
                    let want = g1_runs_by_flags(&f, q, nq, iq + 1, iq + m - 1);
                    assert_eq!(f.g1_runs(iq), want, "{m} {mu} {iq}");
                    // A still finger between samples, over every sample once (as the atlas at
                    // a force asks).
                    let at = c.at((iq as f64 + 0.37) * f.spacing);
                    let (lo, hi) = (iq + 1, iq + m);
                    let got = f.g1_runs_about(at.position, at.normal, lo, hi);
                    let want = g1_runs_by_flags(&f, at.position, at.normal, lo, hi);
                    assert_eq!(got, want, "{m} {mu} {iq} between samples");
                }
            }
        }
    }

    #[test]
    fn blocks_max_is_the_fold_over_the_span_bit_for_bit() {
        // Every span of blocks, on grids with 1 to 70 blocks (powers of two and between).
        let xy = [
            (5.0, 0.0),
            (3.5, 3.0),
            (0.0, 2.2),
            (-3.5, 3.2),
            (-5.5, 0.0),
            (0.0, -2.6),
        ];
        let bean = Contour::new(
            grasp_geom::CubicBSpline::new(xy.iter().map(|&(x, y)| Vec2::new(x, y)).collect())
                .unwrap(),
        )
        .unwrap();
        for m in [3, 16, 17, 64, 250, 1024, 1111] {
            let f = GridFrames::from_contour(&bean, m, 0.5);
            let blocks = &f.block_curvature_bound;
            assert_eq!(blocks.len(), m.div_ceil(SKIP_BLOCK));
            for a in 0..blocks.len() {
                for b in a..blocks.len() {
                    let fold = blocks[a..=b].iter().copied().fold(0.0, f64::max);
                    assert_eq!(f.blocks_max(a, b).to_bits(), fold.to_bits(), "{m} {a} {b}");
                }
            }
        }
    }

    #[test]
    fn g1_runs_of_a_circle_are_the_antipodal_quarter_arcs_widened() {
        let c = unit_circle();
        let frames = GridFrames::from_contour(&c, 100, 1.0);
        for iq in [0, 37, 99] {
            let runs = frames.g1_runs(iq);
            assert_eq!(runs.len(), 1, "{runs:?}");
            let (a, b) = runs[0];
            // (G1) holds exactly for central angles in [π/2, 3π/2], i.e. k − iq in [25, 75];
            // the ends are on the cone edges, so rounding decides them, and the screen of
            // the cells in between may add the next cell or two (|κ| h = 0.06 here).
            assert!(
                (21..=25).contains(&(a - iq)) && (75..=79).contains(&(b - iq)),
                "{runs:?}"
            );
        }
    }

    #[test]
    fn a_g1_arc_inside_one_cell_gets_a_bracketing_run() {
        // An ellipse (a = 2, b = 1) with μ = 0.02 and q at the vertex s = 0: the only (G1) arc
        // is about 0.023 long around the opposite vertex s = L/2, which lies halfway between
        // samples 50 and 51 of a grid of 101 (spacing 0.096). No sample satisfies (G1), so the
        // grid test alone finds no run; the screen must bracket the arc.
        let c = Contour::new(grasp_geom::Ellipse::new(Vec2::zeros(), 2.0, 1.0).unwrap()).unwrap();
        let (l, m, mu) = (c.perimeter(), 101, 0.02);
        let arcs = grasp_geom::g1_arcs(&c, 0.0, mu).unwrap();
        assert_eq!(arcs.len(), 1, "{arcs:?}");
        let (start, end) = (arcs[0].start, arcs[0].end());
        let h = l / m as f64;
        assert!(start > 50.0 * h && end < 51.0 * h, "{arcs:?}");
        let frames = GridFrames::from_contour(&c, m, mu);
        let runs = frames.g1_runs(0);
        assert!(
            runs.iter().any(|&(a, b)| a <= 50 && b >= 51),
            "{runs:?} misses the arc [{start}, {end}]"
        );
        // Everything else is ruled out: the runs stay near the arc.
        assert!(runs.iter().all(|&(a, b)| a >= 45 && b <= 56), "{runs:?}");
    }

    #[test]
    fn a_pair_of_roots_inside_one_cell_is_bracketed() {
        // r = (x − a)(x − b) on the cell [0, 1]: both ends positive, r'' = 2 (the second
        // difference at the cell's scale).
        let (a, b) = (0.61, 0.6137);
        let eval = move |x: f64| -> Result<f64, SynthError> { Ok((x - a) * (x - b)) };
        let mut brackets = Vec::new();
        let spent = hidden_brackets(
            &eval,
            (0.0, a * b),
            (1.0, (1.0 - a) * (1.0 - b)),
            2.0,
            1e-12,
            &mut brackets,
        )
        .unwrap();
        assert_eq!(brackets.len(), 2, "{brackets:?}");
        assert!(brackets[0].0.0 <= a && a <= brackets[0].1.0, "{brackets:?}");
        assert!(brackets[1].0.0 <= b && b <= brackets[1].1.0, "{brackets:?}");
        assert!(spent > 0 && spent <= HIDDEN_ROOT_BUDGET);
        // Far from zero against its curvature: ruled out with no evaluation.
        let far = |x: f64| -> Result<f64, SynthError> { Ok(x * x + 3.0) };
        let mut none = Vec::new();
        assert_eq!(
            hidden_brackets(&far, (0.0, 3.0), (1.0, 4.0), 2.0, 1e-12, &mut none).unwrap(),
            0
        );
        assert!(none.is_empty());
    }

    #[test]
    fn a_sub_sample_exactly_at_a_root_gives_one_bracket() {
        // −(x − 1/2)²: the middle sub-sample is exactly zero and ends two sign-changing
        // sub-cells.
        let eval = |x: f64| -> Result<f64, SynthError> { Ok(-(x - 0.5) * (x - 0.5)) };
        let mut brackets = Vec::new();
        hidden_brackets(&eval, (0.0, -0.25), (1.0, -0.25), 2.0, 1e-12, &mut brackets).unwrap();
        assert_eq!(brackets.len(), 1, "{brackets:?}");
        assert_eq!(brackets[0].1, (0.5, 0.0));
    }

    #[test]
    fn principal_direction_of_a_known_matrix() {
        let (s, c) = 0.4f64.sin_cos();
        let r = Matrix2::new(c, -s, s, c);
        let m = r * Matrix2::new(3.0, 0.0, 0.0, 1.0) * r.transpose();
        let comp = Compliance {
            s_q: 0.0,
            s_p: 0.0,
            q: Vec2::zeros(),
            p: Vec2::zeros(),
            matrix: m,
            couple_q: Vec2::zeros(),
            couple_p: Vec2::zeros(),
        };
        let (e, lam) = principal_direction(&comp, &Vec2::new(-s, c));
        assert!((e - Vec2::new(-s, c)).norm() < 1e-14 && (lam - 1.0).abs() < 1e-14);
        let (e, lam) = principal_direction(&comp, &Vec2::new(-c, -s));
        assert!((e - Vec2::new(-c, -s)).norm() < 1e-14 && (lam - 3.0).abs() < 1e-14);
    }
}
