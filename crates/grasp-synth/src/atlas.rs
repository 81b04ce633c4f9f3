//! The result of a synthesis: every grasp, degenerate region and graspable segment of a shape.

use grasp_fem_linear::{ContactModel, EngineKind, LinearEngine, Material};
use grasp_geom::{ArcInterval, Contour, CurvePoint, GeomError};
use rayon::prelude::*;

use grasp_fem_linear::exact::{ExactEngine, ExactFinger, ExactGrid};
use grasp_fem_linear::fem::FemEngine;
use grasp_fem_linear::{Compliance, FemError, FixedFinger};
use grasp_geom::G1Solver;

use crate::grasps::{ChartPoint, Grasp, GraspRegion, RegionRow, SegmentPair};
use crate::sweep::{
    Counters, FingerProbe, FingerSweep, GridFrames, Probe, SweepContext, sweep_finger,
};
use crate::trace::{FingerSamples, StripLinks, non_negative, strip_links};
use crate::{AtlasParams, SynthError};

/// Counters of a synthesis.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SynthInfo {
    /// Still fingers with at least one (G1) arc (only those need mechanics).
    pub fingers_with_arcs: usize,
    /// Residual samples on (G1) arcs.
    pub samples: usize,
    /// Sign changes (and exact zeros) refined into roots.
    pub sign_changes: usize,
    /// Residual evaluations spent by root refinement.
    pub refinement_evaluations: usize,
    /// Roots rejected because p would pass q at the atlas force (outside the linear range).
    pub rejected_displacement: usize,
    /// Roots bracketed across the end of a (G1) arc that fell outside it.
    pub rejected_friction: usize,
}

/// Every squeeze grasp of one shape, material and contact model under linear elasticity.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GraspAtlas {
    /// The parameters used.
    pub params: AtlasParams,
    /// The friction coefficient μ at both contacts.
    pub friction: f64,
    /// The engine that produced it.
    pub engine: EngineKind,
    /// The contact model.
    pub model: ContactModel,
    /// Perimeter L of the shape.
    pub perimeter: f64,
    /// The squeezing force (N), `params.load` × EI / L².
    pub force: f64,
    /// |g2_sine| at or below this counted as zero: `params.region_factor` × the engine's
    /// `g2_sine_error_bound()`.
    pub zero_threshold: f64,
    /// Every isolated grasp, sorted by still finger, then by s_p.
    pub grasps: Vec<Grasp>,
    /// Degenerate regions, in order of their first row.
    pub regions: Vec<GraspRegion>,
    /// Maximal graspable segment pairs, one per connected zero curve, in order of their lowest
    /// grasp index.
    pub segments: Vec<SegmentPair>,
    /// Counters.
    pub info: SynthInfo,
    /// What limits the accuracy of this atlas, if anything (empty when nothing does).
    #[cfg_attr(feature = "serde", serde(default))]
    pub warnings: Vec<AtlasWarning>,
}

/// A limit on the accuracy of an atlas that the caller should know about.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(tag = "kind", rename_all = "snake_case"))]
pub enum AtlasWarning {
    /// The FEM mesh is finer than its accurate range: the estimated rounding error of its
    /// solve exceeds the discretisation error, so more elements make the residual worse.
    FemRoundingDominates {
        /// Elements of the mesh.
        elements: usize,
        /// Largest element count at which rounding stays below discretisation.
        accurate_elements: usize,
        /// Estimated rounding error of the (G2) sine at `elements`.
        rounding: f64,
        /// Estimated discretisation error of the (G2) sine at `elements`.
        discretisation: f64,
    },
}

impl std::fmt::Display for AtlasWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::FemRoundingDominates {
                elements,
                accurate_elements,
                rounding,
                discretisation,
            } => write!(
                f,
                "FEM mesh of {elements} elements is past its accurate range: estimated \
                 rounding {rounding:.1e} exceeds discretisation {discretisation:.1e} (use at \
                 most {accurate_elements} elements, or the exact engine)"
            ),
        }
    }
}

impl GraspAtlas {
    /// Every grasp of `contour` made of `material` with friction coefficient `friction` (μ at
    /// both contacts), in contact model `model`, with the engine chosen by `params.engine`.
    ///
    /// # Errors
    /// [`SynthError::InvalidParameter`] for bad parameters, [`SynthError::Geom`] for a negative
    /// or non-finite μ, [`SynthError::Fem`] when the engine cannot be built or fails,
    /// [`SynthError::RootNotConverged`] if a refinement stalls.
    ///
    /// ```
    /// use grasp_fem_linear::{ContactModel, Material};
    /// use grasp_geom::{Circle, Contour, Vec2};
    /// use grasp_synth::{AtlasParams, GraspAtlas};
    /// let ring = Contour::new(Circle::new(Vec2::zeros(), 0.01)?)?;
    /// let material = Material::new(1e6, 1e-4, 1e-4)?;
    /// let params = AtlasParams::with_fingers(64);
    /// // Point contacts on a ring: the only grasps are the antipodal pairs ...
    /// let atlas = GraspAtlas::compute(&ring, &material, 1.0, ContactModel::Point, &params)?;
    /// let l = ring.perimeter();
    /// assert_eq!(atlas.grasps.len(), 64);
    /// for g in &atlas.grasps {
    ///     assert!(((g.s_p - g.s_q).rem_euclid(l) - 0.5 * l).abs() < 1e-9 * l);
    /// }
    /// // ... and they form one graspable segment pair covering the whole loop.
    /// assert!(atlas.segments.len() == 1 && atlas.segments[0].closed);
    /// // Clamped contacts: every force-closure chord of a ring is a grasp, one region.
    /// let atlas = GraspAtlas::compute(&ring, &material, 1.0, ContactModel::Clamped, &params)?;
    /// assert!(atlas.grasps.is_empty() && atlas.regions.len() == 1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn compute(
        contour: &Contour,
        material: &Material,
        friction: f64,
        model: ContactModel,
        params: &AtlasParams,
    ) -> Result<Self, SynthError> {
        params.validate()?;
        material.validate()?;
        check_friction(friction)?;
        match params.engine {
            EngineKind::Exact => {
                let engine = ExactEngine::new(contour.clone(), *material, model)?;
                // One table of the grid answers every sample in O(1); continuous p (arc ends,
                // refinement) goes through the engine's fixed finger.
                let grid = if params.samples_per_cell == 1 {
                    Some(engine.grid(params.fingers)?)
                } else {
                    None
                };
                // Swap symmetry holds in the `Clamped` model only (see `SwapStore`).
                let swap = model == ContactModel::Clamped;
                Self::sweep(&engine, grid.as_ref(), &engine, friction, params, swap)
            }
            EngineKind::Fem => {
                let n = params.elements.unwrap_or(params.fingers);
                let engine = FemEngine::new(contour.clone(), *material, model, n)?;
                let oracle = ExactEngine::new(contour.clone(), *material, model)?;
                let mut atlas = Self::sweep(&engine, None, &oracle, friction, params, false)?;
                if engine.rounding_dominates() {
                    atlas.warnings.push(AtlasWarning::FemRoundingDominates {
                        elements: n,
                        accurate_elements: engine.accurate_elements(),
                        rounding: engine.rounding_bound(n),
                        discretisation: engine.discretisation_bound(n),
                    });
                }
                Ok(atlas)
            }
        }
    }

    /// Every grasp found with a given engine (its shape, material and contact model) and
    /// friction coefficient `friction`; every sample goes through the engine's
    /// [`LinearEngine::fixed_finger`]. `params.engine` and `params.elements` are ignored.
    ///
    /// # Errors
    /// As [`GraspAtlas::compute`].
    ///
    /// ```
    /// use grasp_fem_linear::fem::FemEngine;
    /// use grasp_fem_linear::{ContactModel, EngineKind, Material};
    /// use grasp_geom::{Contour, Ellipse, Vec2};
    /// use grasp_synth::{AtlasParams, GraspAtlas};
    /// let oval = Contour::new(Ellipse::new(Vec2::zeros(), 6e-3, 4e-3)?)?;
    /// let m = Material::new(1e6, 1e-4, 1e-4)?;
    /// // A FEM engine of your choice (here the default space on 100 elements).
    /// let fem = FemEngine::new(oval, m, ContactModel::Clamped, 100)?;
    /// let atlas = GraspAtlas::from_engine(&fem, 1.0, &AtlasParams::with_fingers(100))?;
    /// assert_eq!((atlas.engine, atlas.friction), (EngineKind::Fem, 1.0));
    /// // On an ellipse the grasps are the chords perpendicular to an axis.
    /// assert!(!atlas.grasps.is_empty());
    /// for g in &atlas.grasps {
    ///     let d = (g.q - g.p).normalize();
    ///     assert!(d.x.abs() < 1e-3 || d.y.abs() < 1e-3, "{g:?}");
    /// }
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn from_engine(
        engine: &dyn LinearEngine,
        friction: f64,
        params: &AtlasParams,
    ) -> Result<Self, SynthError> {
        params.validate()?;
        check_friction(friction)?;
        let oracle = ExactEngine::new(
            engine.contour().clone(),
            *engine.material(),
            engine.contact_model(),
        )?;
        Self::sweep(engine, None, &oracle, friction, params, false)
    }

    /// Section IV-A for every still finger in parallel, then Section IV-B. Candidate regions
    /// are confirmed with `oracle`, the exact engine of the same shape, material and model.
    /// With a grid and `swap` (the caller's promise that the model is `Clamped`), a row takes
    /// the samples of pairs that an earlier row has already computed swapped ([`SwapStore`]).
    fn sweep(
        engine: &dyn LinearEngine,
        grid: Option<&ExactGrid>,
        oracle: &ExactEngine,
        friction: f64,
        params: &AtlasParams,
        swap: bool,
    ) -> Result<Self, SynthError> {
        let contour = engine.contour();
        let material = engine.material();
        let l = contour.perimeter();
        let n = params.fingers;
        let bound = engine.g2_sine_error_bound();
        if !(bound.is_finite() && bound >= 0.0) {
            return Err(SynthError::InvalidParameter {
                name: "g2_sine_error_bound",
                value: bound,
                reason: "the engine must state a finite, non-negative bound",
            });
        }
        let force = params.load * material.bending_stiffness() / (l * l);
        let ctx = SweepContext {
            contour,
            fingers: n,
            friction,
            force,
            tolerance: params.root_tolerance * l,
            max_iterations: params.max_root_iterations,
            samples_per_cell: params.samples_per_cell,
            zero_threshold: params.region_factor * bound,
            confirm_threshold: params.region_factor * oracle.g2_sine_error_bound(),
            min_region_samples: params.min_region_samples,
            engine: engine.kind(),
            model: engine.contact_model(),
        };
        let m = n * params.samples_per_cell;
        // Frames from the contour (the screen of the (G1) runs needs κ and κ' too).
        let frames = GridFrames::from_contour(contour, m, friction);
        // The certified (G1) arcs are needed only to bound degenerate regions exactly, which
        // most atlases never meet: the solver's scan table is built on first use (serial work
        // before the sweep otherwise). Its only error, a bad friction coefficient, was already
        // refused by `check_friction`.
        let g1 = std::sync::OnceLock::new();
        let g1_solver = || -> Result<&G1Solver<'_>, SynthError> {
            match g1.get_or_init(|| G1Solver::new(contour, friction)) {
                Ok(solver) => Ok(solver),
                Err(e) => Err(e.clone().into()),
            }
        };
        let swap = swap && grid.is_some() && n <= SWAP_MAX_FINGERS;
        let sweep_one = |i: usize, store: &SwapStore| -> Result<Swept, SynthError> {
            let s_q = i as f64 * l / n as f64;
            let runs = frames.g1_runs(i * params.samples_per_cell);
            if runs.is_empty() {
                return Ok((false, FingerSweep::default(), KeptPart::default()));
            }
            let mut kept = KeptPart::default();
            // The row buffer is the thread's, reused without zeroing: only entries on the runs
            // are ever read, and each row writes all of those (zeroing n entries per finger
            // was 4 % of an atlas's work).
            let mut row = if grid.is_some() {
                RowBuffer::take(n)
            } else {
                Vec::new()
            };
            let probe: Box<dyn Probe + '_> = match grid {
                Some(grid) => {
                    // Samples are asked only on the runs (the grid is the sample grid here);
                    // with swap symmetry, those an earlier row already has come from it.
                    if swap {
                        let own = store.fill(i, &runs, &mut row);
                        grid.g2_sine_row_on_into(i, &own, &mut row);
                        kept = SwapStore::kept_part(i, &runs, &row);
                    } else {
                        grid.g2_sine_row_on_into(i, &runs, &mut row);
                    }
                    // q located once, by the grid (the engine is `oracle` here).
                    Box::new(GridProbe {
                        finger: oracle.finger_at(grid.point(i)),
                        grid,
                        i_q: i,
                        row: &row,
                    })
                }
                None => Box::new(FingerProbe {
                    finger: engine.fixed_finger(s_q)?,
                    m,
                    oracle: oracle.fixed_finger(s_q)?,
                }),
            };
            let exact = || g1_arcs(g1_solver()?, s_q);
            let sweep = sweep_finger(&ctx, probe.as_ref(), i, s_q, &runs, &exact)?;
            drop(probe);
            RowBuffer::give_back(row);
            Ok((true, sweep, kept))
        };
        // Fingers go in bands: each band is swept in parallel, then the strips it closes are
        // followed and the samples no strip needs any more are dropped, so a band of rows (and
        // finger 0's, for the last strip) is all the sample memory in use. With swap symmetry
        // the bands are the store's blocks, whatever the number of threads, so that which
        // samples are taken swapped does not depend on it.
        let band = if swap {
            SWAP_BLOCK
        } else {
            (BAND_PER_THREAD * rayon::current_num_threads()).max(1)
        };
        warm_worker_heaps(n);
        let mut store = SwapStore::new(if swap { n } else { 0 });
        let mut acc = Accumulator::default();
        let mut strips = Vec::with_capacity(n);
        let mut start = 0;
        while start < n {
            let end = (start + band).min(n);
            let sweeps: Vec<Result<Swept, SynthError>> = (start..end)
                .into_par_iter()
                .map(|i| sweep_one(i, &store))
                .collect();
            for (i, sweep) in (start..end).zip(sweeps) {
                let (had_arcs, sweep, kept) = sweep?;
                store.keep(i, &kept);
                acc.push((had_arcs, sweep));
            }
            // Strips (i, i + 1) for i from start − 1 (the previous band's last finger) on.
            let first = start.saturating_sub(1);
            let band_strips: Vec<StripLinks> = (first..end - 1)
                .into_par_iter()
                .map(|i| strip_links((i, &acc.samples[i]), (i + 1, &acc.samples[i + 1]), m))
                .collect();
            // Kept to the end: copied into this thread's allocations, so that the workers'
            // memory is reused by the next band instead of growing their malloc arenas.
            strips.extend(
                band_strips
                    .into_iter()
                    .map(|(up, down)| (up.as_slice().to_vec(), down.as_slice().to_vec())),
            );
            for i in first..end - 1 {
                if i > 0 {
                    acc.samples[i].runs = Vec::new();
                }
            }
            start = end;
        }
        strips.push(strip_links(
            (n - 1, &acc.samples[n - 1]),
            (0, &acc.samples[0]),
            m,
        ));
        for f in &mut acc.samples {
            f.runs = Vec::new();
        }
        let segments = crate::trace::trace_with_strips(&acc.grasps, &acc.samples, strips, m, l);
        let regions = crate::trace::merge_regions(&acc.rows, params.fingers, l);
        Ok(Self {
            params: *params,
            friction,
            engine: ctx.engine,
            model: ctx.model,
            perimeter: l,
            force: ctx.force,
            zero_threshold: ctx.zero_threshold,
            grasps: acc.grasps,
            regions,
            segments,
            info: acc.info,
            warnings: Vec::new(),
        })
    }

    /// The number (from 0) of each segment pair in pictures and reports: a pair whose chart is
    /// an earlier pair's with the fingers swapped (at least half of its points within three
    /// grid cells L / N of that pair's swapped points; the `Clamped` model makes G(q, p) a
    /// grasp whenever G(p, q) is) shares that pair's number. One entry per segment.
    ///
    /// ```
    /// use grasp_fem_linear::{ContactModel, Material};
    /// use grasp_geom::{Contour, Ellipse, Vec2};
    /// use grasp_synth::{AtlasParams, GraspAtlas};
    /// let oval = Contour::new(Ellipse::new(Vec2::zeros(), 6e-3, 4e-3)?)?;
    /// let m = Material::new(1e6, 1e-4, 1e-4)?;
    /// let params = AtlasParams::with_fingers(120);
    /// let atlas = GraspAtlas::compute(&oval, &m, 1.0, ContactModel::Clamped, &params)?;
    /// let groups = atlas.mirror_groups();
    /// assert_eq!(groups.len(), atlas.segments.len());
    /// // Numbers are given in order of first appearance, and every segment has a twin.
    /// assert_eq!(groups.first(), Some(&0));
    /// let pictures = groups.iter().max().map_or(0, |g| g + 1);
    /// assert!(2 * pictures <= atlas.segments.len(), "{groups:?}");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn mirror_groups(&self) -> Vec<usize> {
        let l = self.perimeter;
        let window = 3.0 * l / self.params.fingers as f64;
        let cyclic = |a: f64, b: f64| {
            let d = (a - b).rem_euclid(l);
            d.min(l - d)
        };
        // Each segment's points sorted by s_q (in [0, L)), so that the partners of a point are
        // looked up in a window of s_q instead of by a scan of the whole segment: the pairwise
        // test was O(points²) per pair of segments, most of a whole `grasp synth` run's serial
        // time. The window searched is twice the test's, and every candidate is then judged by
        // the exact test, so the result is the scan's. Per segment: its points with s_q in
        // [0, L), sorted, and any others.
        let by_s_q: Vec<(Vec<ChartPoint>, Vec<ChartPoint>)> = self
            .segments
            .iter()
            .map(|s| {
                let (mut inside, others): (Vec<ChartPoint>, Vec<ChartPoint>) = s
                    .omega
                    .iter()
                    .copied()
                    .partition(|c| c.s_q >= 0.0 && c.s_q < l);
                inside.sort_by(|a, b| a.s_q.total_cmp(&b.s_q));
                (inside, others)
            })
            .collect();
        let search = 2.0 * window;
        // Whether some point of segment `j` is within the window of `p`, fingers swapped.
        let has_partner = |j: usize, p: &ChartPoint| {
            let (sorted, others) = &by_s_q[j];
            let near = |c: &ChartPoint| cyclic(c.s_q, p.s_p).max(cyclic(c.s_p, p.s_q)) <= window;
            let scan = |lo: f64, hi: f64| {
                let start = sorted.partition_point(|c| c.s_q < lo);
                sorted[start..].iter().take_while(|c| c.s_q <= hi).any(near)
            };
            let x = p.s_p.rem_euclid(l);
            if !x.is_finite() {
                return sorted.iter().chain(others).any(near);
            }
            scan(x - search, x + search)
                || (x + search >= l && scan(x - search - l, x + search - l))
                || (x - search < 0.0 && scan(x - search + l, x + search + l))
                || others.iter().any(near)
        };
        // Whether at least half of segment k's chart lies near segment j's, fingers swapped.
        let is_mirror = |k: usize, j: usize| {
            let pts = &self.segments[k].omega;
            if pts.is_empty() || self.segments[j].omega.is_empty() {
                return false;
            }
            let near = pts.iter().filter(|p| has_partner(j, p)).count();
            2 * near >= pts.len()
        };
        // Each segment's first twin is found on its own (in parallel: this is serial work at
        // the end of a run otherwise); the numbering then goes in order.
        let twins: Vec<Option<usize>> = (0..self.segments.len())
            .into_par_iter()
            .map(|k| (0..k).find(|&j| is_mirror(k, j)))
            .collect();
        let mut groups: Vec<usize> = Vec::with_capacity(self.segments.len());
        let mut next = 0;
        for twin in twins {
            match twin {
                Some(j) => groups.push(groups[j]),
                None => {
                    groups.push(next);
                    next += 1;
                }
            }
        }
        groups
    }

    /// The chart: every (s_q, s_p) of an isolated grasp, grouped by segment.
    ///
    /// ```
    /// use grasp_fem_linear::{ContactModel, Material};
    /// use grasp_geom::{Contour, Ellipse, Vec2};
    /// use grasp_synth::{AtlasParams, GraspAtlas};
    /// let oval = Contour::new(Ellipse::new(Vec2::zeros(), 6e-3, 4e-3)?)?;
    /// let material = Material::new(1e6, 1e-4, 1e-4)?;
    /// let atlas = GraspAtlas::compute(&oval, &material, 0.8, ContactModel::Point,
    ///     &AtlasParams::with_fingers(32))?;
    /// // Every isolated grasp is on the chart exactly once, in the segment that holds it.
    /// let chart: Vec<_> = atlas.chart().collect();
    /// assert_eq!(chart.len(), atlas.grasps.len());
    /// for (k, point) in &chart {
    ///     let seg = &atlas.segments[*k];
    ///     assert!(seg.grasps.iter().any(|&g| {
    ///         atlas.grasps[g].s_q == point.s_q && atlas.grasps[g].s_p == point.s_p
    ///     }));
    /// }
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn chart(&self) -> impl Iterator<Item = (usize, ChartPoint)> + '_ {
        self.segments
            .iter()
            .enumerate()
            .flat_map(|(k, seg)| seg.omega.iter().map(move |c| (k, *c)))
    }
}

/// μ must be finite and non-negative.
fn check_friction(mu: f64) -> Result<(), SynthError> {
    if mu.is_finite() && mu >= 0.0 {
        Ok(())
    } else {
        Err(GeomError::InvalidFriction { mu }.into())
    }
}

/// The (G1) arcs of p for q at `s_q`, as spans.
fn g1_arcs(solver: &G1Solver<'_>, s_q: f64) -> Result<Vec<ArcInterval>, SynthError> {
    Ok(solver
        .arcs(s_q)?
        .into_iter()
        .filter(|a| a.length > 0.0)
        .collect())
}

/// The exact engine's fixed finger, with grid samples answered from the table's row of q
/// (O(N) for the whole row, cheaper per entry than single pairs).
struct GridProbe<'a> {
    finger: ExactFinger<'a>,
    grid: &'a ExactGrid,
    i_q: usize,
    row: &'a [f64],
}

impl Probe for GridProbe<'_> {
    fn compliance(&self, s_p: f64) -> Result<Compliance, FemError> {
        self.finger.compliance(s_p)
    }

    fn compliance_with_point(
        &self,
        s_p: f64,
    ) -> Result<(Compliance, Option<CurvePoint>), FemError> {
        let (c, point) = self.finger.compliance_with_point(s_p)?;
        Ok((c, Some(point)))
    }

    fn q_point(&self) -> Option<CurvePoint> {
        Some(*self.finger.q_point())
    }

    fn sample_residual(&self, index: usize, _s_p: f64) -> Result<f64, FemError> {
        let r = self.row[index];
        if r == 0.0 {
            // The row reports a singular pair as 0: ask the pair itself for the typed error.
            return Ok(self.grid.compliance(self.i_q, index)?.g2_sine());
        }
        Ok(r)
    }

    fn sample_residuals(
        &self,
        a: usize,
        m: usize,
        s: &[f64],
        out: &mut Vec<f64>,
    ) -> Result<(), FemError> {
        // The run's entries of the row, in order (a run may wrap past m).
        let mut index = a % m;
        for _ in s {
            let r = self.row[index];
            out.push(if r == 0.0 {
                self.sample_residual(index, 0.0)?
            } else {
                r
            });
            index = if index + 1 == m { 0 } else { index + 1 };
        }
        Ok(())
    }
}

/// Still fingers swept per rayon thread in one band of the atlas.
const BAND_PER_THREAD: usize = 64;

/// A thread's buffer for one row of grid samples, kept between fingers.
struct RowBuffer;

thread_local! {
    static ROW_BUFFER: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

impl RowBuffer {
    /// The thread's buffer with `n` entries (zeros if new; otherwise whatever the last row
    /// left there).
    fn take(n: usize) -> Vec<f64> {
        let mut row = ROW_BUFFER.with(|b| std::mem::take(&mut *b.borrow_mut()));
        if row.len() != n {
            row = vec![0.0; n];
        }
        row
    }

    /// Returns the buffer for the thread's next finger.
    fn give_back(row: Vec<f64>) {
        ROW_BUFFER.with(|b| *b.borrow_mut() = row);
    }
}

/// Grows each rayon worker's heap once to what a band of an N-finger atlas holds at its peak,
/// and frees it: glibc extends a thread's malloc arena by the page, one `mprotect` call each,
/// as a band's sweeps allocate (samples, kept parts, grasps), and the calls, each taking the
/// process's memory-map lock that the other thread's page faults wait for, were most of a
/// run's system time. A few large blocks grow it in a few calls instead; once freed, the
/// memory is released to the system (`madvise`) but the arena stays writable, so the band's
/// allocations later grow it without further calls. Only block headers are written. With
/// another allocator this is a few allocations and nothing else.
fn warm_worker_heaps(n: usize) {
    /// Below glibc's threshold for serving a block by `mmap` of its own (128 KB).
    const BLOCK: usize = 96 << 10;
    // A worker's arena grew by about 150 pages at N = 1000 on an 8-point bean (the band's
    // samples grow like N).
    let bytes = (n * 640).clamp(BLOCK, 8 << 20);
    rayon::broadcast(|_| {
        let blocks: Vec<Vec<u8>> = (0..bytes.div_ceil(BLOCK))
            .map(|_| std::hint::black_box(Vec::with_capacity(BLOCK)))
            .collect();
        drop(std::hint::black_box(blocks));
    });
}

/// One finger's sweep: whether it has (G1) runs, its sweep, and the samples it keeps for the
/// swapped pairs of later rows.
type Swept = (bool, FingerSweep, KeptPart);

/// Still fingers per block of the swap store: a row takes a sample from the store only from a
/// row of an earlier block, which is complete when the row's block (its band) starts.
const SWAP_BLOCK: usize = 128;
/// Largest N for which the atlas takes samples from the swap store. A taken sample saves only
/// the closed form (a few dozen vectorised flops) against a look-up in another row; measured
/// by callgrind on an 8-point bean, the store saved 2 % of the workers' instructions at
/// N = 1000, broke even at 2000 and cost 3 % at 4000, where the rows it reads no longer stay
/// in cache.
const SWAP_MAX_FINGERS: usize = 2000;
/// Most samples the swap store keeps (8 bytes each, so 64 MB); past it, rows are computed in
/// full, as without the store.
const SWAP_BUDGET: usize = 8 << 20;

/// Residual samples of finished rows, kept for the swapped pairs of later rows.
///
/// **Swap symmetry of the `Clamped` model.** With both contact tangents held, the still finger
/// at q and the squeezing finger at p play the same part: the loop is loaded by F at p and −F
/// at q, and neither contact may rotate. Fixing q (position and tangent) and fixing p instead
/// are two supports of the same rotation-free state; they differ by a rigid translation, which
/// moves neither tangent. So the relative displacement δ_p − δ_q, and with it the compliance
/// B, is the same for the pair (q, p) and for the pair (p, q): B(s_q, s_p) = B(s_p, s_q). The
/// squeeze direction flips, u' = −u, and the (G2) sine, cross(u, B u) / |B u|, is odd in u
/// twice over: sine(B, −u) = sine(B, u). Hence r(s_q, s_p) = r(s_p, s_q). (G1) is symmetric in
/// every model (the segment and both cones are the same). In the `Point` model it fails: the
/// tangent is held at q but free at p, and swapping moves the free tangent to the other
/// contact, so B changes (`swapped_residuals_agree_only_in_the_clamped_model`).
///
/// Computed, the two residuals differ only by rounding (each is accumulated about its own
/// still contact). A row therefore takes r(i, j) = r(j, i) from row j when row j is in an
/// earlier block and sampled index i, and computes every other sample itself; the roots are
/// refined in continuous arc length as before, so they move only by rounding.
struct SwapStore {
    /// Per finger: its kept pieces, `pieces[rows[j].0 .. rows[j].1]`.
    rows: Vec<(usize, usize)>,
    /// Kept pieces: (unwrapped start index, offset in `values`, length).
    pieces: Vec<(usize, usize, usize)>,
    /// Every kept sample, row after row. The store is filled on the calling thread and kept
    /// in one growing vector: rows kept in the workers' own allocations made glibc grow the
    /// workers' malloc arenas one page (one `mprotect` call) at a time, most of a run's
    /// system time.
    values: Vec<f64>,
}

impl SwapStore {
    /// A store for `n` fingers (0: no swap reuse).
    fn new(n: usize) -> Self {
        Self {
            rows: vec![(0, 0); n],
            pieces: Vec::new(),
            values: Vec::new(),
        }
    }

    /// r(j, i) as row j sampled it, if kept. Only fingers j < i are kept for i, at the
    /// unwrapped index i (row j's runs start after j).
    fn get(&self, j: usize, i: usize) -> Option<f64> {
        let &(begin, end) = self.rows.get(j)?;
        for &(a, offset, len) in &self.pieces[begin..end] {
            if i < a {
                return None;
            }
            if i < a + len {
                return Some(self.values[offset + i - a]);
            }
        }
        None
    }

    /// Fills `row` (finger `i`'s) on `runs` with the samples that earlier blocks' rows kept,
    /// and returns the runs still to be computed by the row itself: the samples not kept, and
    /// both ends of every cell whose kept samples change sign or vanish, or that has one end
    /// not kept (its sign is not known yet). Those ends start
    /// Brent's refinement, so the roots are refined from the row's own values, exactly as
    /// without the store; a kept sample only ever stands where no root is bracketed.
    fn fill(&self, i: usize, runs: &[(usize, usize)], row: &mut [f64]) -> Vec<(usize, usize)> {
        let n = row.len();
        let first_of_block = (i / SWAP_BLOCK) * SWAP_BLOCK;
        // Per sample of the runs, in order: whether it was taken from the store.
        let mut taken: Vec<bool> = Vec::with_capacity(runs.iter().map(|r| r.1 - r.0 + 1).sum());
        for &(a, b) in runs {
            for k in a..=b {
                // Indices past n are the p behind q; those in an earlier block may be kept.
                let j = k.wrapping_sub(n);
                let kept = (k >= n && j < first_of_block)
                    .then(|| self.get(j, i))
                    .flatten();
                if let Some(v) = kept {
                    row[j] = v;
                }
                taken.push(kept.is_some());
            }
        }
        let mut own: Vec<(usize, usize)> = Vec::with_capacity(runs.len() + 2);
        let mut add = |k: usize| match own.last_mut() {
            Some(last) if last.1 + 1 == k => last.1 = k,
            _ => own.push((k, k)),
        };
        let mut t = 0;
        for &(a, b) in runs {
            let flags = &mut taken[t..t + (b - a + 1)];
            t += b - a + 1;
            let value = |k: usize| row[k % n];
            for k in a..b {
                let (fx, fy) = (flags[k - a], flags[k + 1 - a]);
                // A cell with one end still to be computed may bracket a root: its kept end
                // is computed too. One with both ends kept, if they bracket one.
                let recompute = match (fx, fy) {
                    (false, false) => false,
                    (true, true) => {
                        let (x, y) = (value(k), value(k + 1));
                        non_negative(x) != non_negative(y) || x == 0.0 || y == 0.0
                    }
                    _ => true,
                };
                if recompute {
                    flags[k - a] = false;
                    flags[k + 1 - a] = false;
                }
            }
            if a == b && row[a % n] == 0.0 {
                flags[0] = false;
            }
            for (k, &f) in (a..=b).zip(flags.iter()) {
                if !f {
                    add(k);
                }
            }
        }
        own
    }

    /// The part of finger `i`'s row that later blocks can ask for: the samples on `runs` of p
    /// in a later block, before the row wraps past n (pieces as (start index, length), and
    /// their values one after the other).
    fn kept_part(i: usize, runs: &[(usize, usize)], row: &[f64]) -> KeptPart {
        let n = row.len();
        let from = (i / SWAP_BLOCK + 1) * SWAP_BLOCK;
        let mut part = KeptPart::default();
        for &(a, b) in runs {
            let (a, b) = (a.max(from), b.min(n - 1));
            if a <= b {
                part.pieces.push((a, b - a + 1));
                part.values.extend_from_slice(&row[a..=b]);
            }
        }
        part
    }

    /// Keeps finger `i`'s samples, within the budget (decided in finger order, so the same
    /// whatever the number of threads).
    fn keep(&mut self, i: usize, part: &KeptPart) {
        let size = part.values.len();
        if size > 0 && self.values.len() + size <= SWAP_BUDGET {
            let begin = self.pieces.len();
            let mut offset = self.values.len();
            for &(a, len) in &part.pieces {
                self.pieces.push((a, offset, len));
                offset += len;
            }
            self.values.extend_from_slice(&part.values);
            self.rows[i] = (begin, self.pieces.len());
        }
    }
}

/// The samples one row keeps for the swap store ([`SwapStore::kept_part`]).
#[derive(Default)]
struct KeptPart {
    /// (unwrapped start index, length) per piece.
    pieces: Vec<(usize, usize)>,
    /// The pieces' samples, one piece after the other.
    values: Vec<f64>,
}

/// The per-finger sweeps gathered in finger order.
#[derive(Default)]
struct Accumulator {
    info: SynthInfo,
    grasps: Vec<Grasp>,
    rows: Vec<RegionRow>,
    samples: Vec<FingerSamples>,
}

impl Accumulator {
    fn push(&mut self, (had_arcs, mut sweep): (bool, FingerSweep)) {
        let info = &mut self.info;
        info.fingers_with_arcs += usize::from(had_arcs);
        let Counters {
            samples,
            sign_changes,
            evaluations,
            rejected_displacement,
            rejected_friction,
        } = sweep.counters;
        info.samples += samples;
        info.sign_changes += sign_changes;
        info.refinement_evaluations += evaluations;
        info.rejected_displacement += rejected_displacement;
        info.rejected_friction += rejected_friction;
        // Crossings refer to the finger's grasps; make them indices into the atlas's.
        let offset = self.grasps.len();
        for c in &mut sweep.samples.crossings {
            c.grasp = c.grasp.map(|g| g + offset);
        }
        self.grasps.extend(sweep.grasps);
        self.rows.extend(sweep.rows);
        // The crossings are kept until the segments are traced: copied into this thread's
        // allocation (the worker's is freed and reused by its next fingers), since memory a
        // worker allocates and keeps grows its malloc arena one page, one `mprotect` call, at
        // a time.
        let crossings = sweep.samples.crossings.as_slice().to_vec();
        self.samples.push(FingerSamples {
            runs: sweep.samples.runs,
            crossings,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_shapes::{bean, ellipse};

    /// The pairing rule of [`GraspAtlas::mirror_groups`] by a plain scan of every pair of
    /// points, written out independently as the reference for its windowed search.
    fn groups_by_scan(atlas: &GraspAtlas) -> Vec<usize> {
        let l = atlas.perimeter;
        let window = 3.0 * l / atlas.params.fingers as f64;
        let cyclic = |a: f64, b: f64| {
            let d = (a - b).rem_euclid(l);
            d.min(l - d)
        };
        let segs = &atlas.segments;
        let mut groups: Vec<usize> = Vec::new();
        let mut next = 0;
        for k in 0..segs.len() {
            let twin = (0..k).find(|&j| {
                let (pts, other) = (&segs[k].omega, &segs[j].omega);
                let near = pts
                    .iter()
                    .filter(|p| {
                        other.iter().any(|c| {
                            cyclic(c.s_q, p.s_p) <= window && cyclic(c.s_p, p.s_q) <= window
                        })
                    })
                    .count();
                !pts.is_empty() && !other.is_empty() && 2 * near >= pts.len()
            });
            match twin {
                Some(j) => groups.push(groups[j]),
                None => {
                    groups.push(next);
                    next += 1;
                }
            }
        }
        groups
    }

    /// A 0.1 mm square section of E = 1 MPa, the non-convex bean in mm and a 6 × 4 mm
    /// ellipse: the shapes of the tests below.
    fn test_shapes() -> (Material, Contour, Contour) {
        let material = Material::new(1e6, 1e-4, 1e-4).unwrap();
        (material, bean(1e-3), ellipse(6e-3, 4e-3))
    }

    #[test]
    fn windowed_mirror_groups_equal_the_full_scan() {
        let (material, bean, oval) = test_shapes();
        let mut paired = 0;
        for (contour, n) in [(&bean, 150), (&bean, 9), (&oval, 120), (&oval, 8)] {
            for model in [ContactModel::Clamped, ContactModel::Point] {
                let params = AtlasParams::with_fingers(n);
                let atlas = GraspAtlas::compute(contour, &material, 1.0, model, &params).unwrap();
                let groups = atlas.mirror_groups();
                assert_eq!(groups, groups_by_scan(&atlas), "{model:?} N = {n}");
                paired += groups.len() - groups.iter().max().map_or(0, |g| g + 1);
            }
        }
        // The cases include twins (a search that never matched would pass vacuously otherwise).
        assert!(paired > 0);
    }

    #[test]
    fn swap_symmetry_moves_roots_only_by_rounding() {
        // Clamped atlases with and without samples taken from the swapped pair: the same
        // grasps (count, fingers), roots within 1e-12 L, the same regions and segments. N
        // spans several blocks of the store (SWAP_BLOCK), so later rows take most of the
        // pairs behind q from earlier rows.
        let (material, bean, oval) = test_shapes();
        for (contour, n) in [(&bean, 400), (&oval, 300)] {
            let params = AtlasParams::with_fingers(n);
            let engine =
                ExactEngine::new(contour.clone(), material, ContactModel::Clamped).unwrap();
            let grid = engine.grid(n).unwrap();
            let run = |swap| {
                GraspAtlas::sweep(&engine, Some(&grid), &engine, 1.0, &params, swap).unwrap()
            };
            let (plain, swapped) = (run(false), run(true));
            let l = plain.perimeter;
            assert!(plain.grasps.len() > 100, "{}", plain.grasps.len());
            assert_eq!(plain.grasps.len(), swapped.grasps.len(), "N = {n}");
            for (a, b) in plain.grasps.iter().zip(&swapped.grasps) {
                assert_eq!((a.finger, a.s_q), (b.finger, b.s_q));
                assert!((a.s_p - b.s_p).abs() <= 1e-12 * l, "{a:?} {b:?}");
            }
            assert_eq!(plain.regions.len(), swapped.regions.len());
            assert_eq!(plain.segments.len(), swapped.segments.len());
            assert_eq!(plain.info.samples, swapped.info.samples);
        }
    }
}
