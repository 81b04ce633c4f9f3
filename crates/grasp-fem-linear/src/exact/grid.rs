//! The whole chart at speed: a table at N evenly spaced arc lengths, O(1) per grid pair.

use std::cell::RefCell;

use grasp_geom::{CurvePoint, Vec2};
use rayon::prelude::*;

use super::moments::{self, DdMoments, Moments, Sym3};
use super::{ExactEngine, build_compliance};
use crate::{Compliance, ContactModel, FemError};

/// The exact engine tabulated at s_i = i L / n, i = 0 … n − 1.
///
/// Holds per grid point its position, the moments of the cell [s_i, s_{i+1}] about it, the
/// double-double prefix sums of those moments, and the loop's inverse flexibility about it.
/// Grid indices are cyclic: every method takes them modulo n.
///
/// ```
/// use grasp_fem_linear::exact::ExactEngine;
/// use grasp_fem_linear::{ContactModel, LinearEngine, Material};
/// use grasp_geom::{Contour, Ellipse, Vec2};
/// let contour = Contour::new(Ellipse::new(Vec2::zeros(), 0.03, 0.02)?)?;
/// let engine = ExactEngine::new(contour, Material::new(1e6, 1e-3, 1e-4)?, ContactModel::Clamped)?;
/// let grid = engine.grid(64)?;
/// let direct = engine.compliance(grid.arc_length(3), grid.arc_length(40))?;
/// let tabled = grid.compliance(3, 40)?;
/// assert!((tabled.matrix - direct.matrix).norm() < 1e-12 * direct.matrix.norm());
/// let chart = grid.g2_sine_chart();
/// assert!((chart[3 * 64 + 40] - direct.g2_sine()).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct ExactGrid {
    n: usize,
    perimeter: f64,
    bending: f64,
    lambda: f64,
    model: ContactModel,
    positions: Vec<Vec2>,
    tangents: Vec<Vec2>,
    /// Each grid point's whole frame, as `Contour::at` gives it.
    points: Vec<CurvePoint>,
    /// Moments of cell i = [s_i, s_{i+1}] about its start p_i.
    cells: Vec<Moments>,
    /// prefix[i]: moments of [0, s_i] about the origin; n + 1 entries.
    prefix: Vec<DdMoments>,
    /// Inverse of EI × the loop's flexibility about p_i.
    loop_inverse: Vec<Sym3>,
    /// Positions and loop inverses again as structure-of-arrays, for the chart's inner loop.
    px: Vec<f64>,
    py: Vec<f64>,
    z_soa: [Vec<f64>; 6],
}

impl ExactGrid {
    pub(crate) fn new(engine: &ExactEngine, n: usize) -> Result<Self, FemError> {
        if n < 2 {
            return Err(FemError::TooFewElements { got: n, min: 2 });
        }
        let l = engine.contour().perimeter();
        // Each point and each cell is computed on its own (in parallel: this setup is serial
        // work before the chart otherwise); only the prefix sum runs in order, so the table is
        // the same bit for bit whatever the number of threads.
        let points = (0..n)
            .into_par_iter()
            .map(|i| engine.locate("s", i as f64 * l / n as f64))
            .collect::<Result<Vec<_>, _>>()?;
        let arcs: Vec<DdMoments> = (0..n)
            .into_par_iter()
            .map(|i| engine.arc(&points[i], &points[(i + 1) % n]))
            .collect();
        let mut cells = Vec::with_capacity(n);
        let mut prefix = Vec::with_capacity(n + 1);
        let mut acc = DdMoments::default();
        prefix.push(acc);
        for (a, cell) in points.iter().zip(&arcs) {
            cells.push(cell.about(a.position));
            acc = acc.add(cell);
            prefix.push(acc);
        }
        let loop_inverse: Vec<Sym3> = points
            .par_iter()
            .map(|p| engine.loop_inverse(p.position))
            .collect();
        let z_soa = std::array::from_fn(|k| loop_inverse.iter().map(|z| z[k]).collect());
        Ok(Self {
            n,
            perimeter: l,
            bending: engine.bending(),
            lambda: engine.lambda(),
            model: engine.contact_model(),
            positions: points.iter().map(|p| p.position).collect(),
            tangents: points.iter().map(|p| p.tangent).collect(),
            points: points.iter().map(|p| p.point).collect(),
            cells,
            prefix,
            px: points.iter().map(|p| p.position.x).collect(),
            py: points.iter().map(|p| p.position.y).collect(),
            loop_inverse,
            z_soa,
        })
    }

    /// Number of grid points n.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Always false (a grid has at least two points).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Arc length s_i = i L / n (i taken modulo n).
    pub fn arc_length(&self, i: usize) -> f64 {
        (i % self.n) as f64 * self.perimeter / self.n as f64
    }

    /// σ(s_i).
    pub fn position(&self, i: usize) -> Vec2 {
        self.positions[i % self.n]
    }

    /// Unit tangent at s_i.
    pub fn tangent(&self, i: usize) -> Vec2 {
        self.tangents[i % self.n]
    }

    /// The whole frame at s_i, bit for bit what `Contour::at(s_i)` gives (s_i computed as
    /// `i as f64 * L / n as f64`), for a still finger placed there without locating it again
    /// ([`ExactEngine::finger_at`]).
    pub fn point(&self, i: usize) -> &CurvePoint {
        &self.points[i % self.n]
    }

    /// Compliance of the grid pair (q = point `i_q`, p = point `i_p`) in O(1), from the
    /// double-double prefix sums; no curve evaluation.
    ///
    /// # Errors
    /// [`FemError::CoincidentContacts`] when the indices are equal modulo n.
    pub fn compliance(&self, i_q: usize, i_p: usize) -> Result<Compliance, FemError> {
        let (iq, ip) = (i_q % self.n, i_p % self.n);
        let (s_q, s_p) = (self.arc_length(iq), self.arc_length(ip));
        if iq == ip {
            return Err(FemError::CoincidentContacts { s_q, s_p });
        }
        let forward = (ip + self.n - iq) % self.n;
        let (a, b) = if 2 * forward <= self.n {
            (iq, ip)
        } else {
            (ip, iq)
        };
        let arc = if b > a {
            self.prefix[b].sub(&self.prefix[a])
        } else {
            self.prefix[self.n]
                .sub(&self.prefix[a])
                .add(&self.prefix[b])
        };
        let p = self.positions[ip];
        let d = arc.about(p).flexibility(self.lambda);
        let s = moments::parallel(&d, &self.loop_inverse[ip]);
        build_compliance(
            s_q,
            s_p,
            self.positions[iq],
            p,
            &s,
            self.model,
            self.bending,
        )
    }

    /// The (G2) residual [`Compliance::g2_sine`] of every p for q = point `i_q`: entry j is the
    /// residual of the pair (i_q, j); the diagonal entry (p = q) is 0. O(n); allocates the
    /// returned vector (the O(n) scratch is reused per thread). Bitwise equal to row i_q of
    /// [`Self::g2_sine_chart`].
    pub fn g2_sine_row(&self, i_q: usize) -> Vec<f64> {
        let mut out = vec![0.0; self.n];
        self.row_into(i_q % self.n, &mut out);
        out
    }

    /// [`Self::g2_sine_row`] evaluated only on the runs of p indices `runs`: each `(a, b)` is
    /// the inclusive run a, a + 1, …, b of indices taken modulo n (so a run may wrap past
    /// n − 1; one longer than n covers every index once). Entries on the runs are bitwise
    /// those of [`Self::g2_sine_row`]; all others are 0. A sweep that needs only the p where
    /// (G1) may hold pays the O(n) accumulation once and the closed form only on the runs.
    ///
    /// ```
    /// # use grasp_fem_linear::exact::ExactEngine;
    /// # use grasp_fem_linear::{ContactModel, Material};
    /// # use grasp_geom::{Contour, Ellipse, Vec2};
    /// # let contour = Contour::new(Ellipse::new(Vec2::zeros(), 0.03, 0.02)?)?;
    /// # let engine = ExactEngine::new(contour, Material::new(1e6, 1e-3, 1e-4)?, ContactModel::Point)?;
    /// let grid = engine.grid(50)?;
    /// let full = grid.g2_sine_row(7);
    /// // Indices 45 … 49 and 0 … 2 (wrapping), and 20 … 30.
    /// let part = grid.g2_sine_row_on(7, &[(45, 52), (20, 30)]);
    /// for j in 0..50 {
    ///     let on = (20..=30).contains(&j) || j >= 45 || j <= 2;
    ///     assert_eq!(part[j], if on { full[j] } else { 0.0 });
    /// }
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn g2_sine_row_on(&self, i_q: usize, runs: &[(usize, usize)]) -> Vec<f64> {
        let mut out = vec![0.0; self.n];
        self.row_on_into(i_q % self.n, runs, &mut out);
        out
    }

    /// [`Self::g2_sine_row_on`] into `out` (n entries): the entries on the runs are written,
    /// bitwise those of [`Self::g2_sine_row`], entry `i_q` is set to 0, and every other entry
    /// is left as it was, so a caller can fill a row from several sources without a second
    /// O(n) buffer.
    ///
    /// # Panics
    /// If `out` does not have n entries.
    ///
    /// ```
    /// # use grasp_fem_linear::exact::ExactEngine;
    /// # use grasp_fem_linear::{ContactModel, Material};
    /// # use grasp_geom::{Contour, Ellipse, Vec2};
    /// # let contour = Contour::new(Ellipse::new(Vec2::zeros(), 0.03, 0.02)?)?;
    /// # let engine = ExactEngine::new(contour, Material::new(1e6, 1e-3, 1e-4)?, ContactModel::Clamped)?;
    /// let grid = engine.grid(30)?;
    /// let mut row = vec![7.0; 30];
    /// grid.g2_sine_row_on_into(4, &[(10, 12)], &mut row);
    /// let full = grid.g2_sine_row(4);
    /// assert_eq!(&row[10..=12], &full[10..=12]);
    /// assert_eq!((row[4], row[9], row[13]), (0.0, 7.0, 7.0));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn g2_sine_row_on_into(&self, i_q: usize, runs: &[(usize, usize)], out: &mut [f64]) {
        assert_eq!(out.len(), self.n, "a row has n entries");
        self.row_on_into(i_q % self.n, runs, out);
    }

    /// The residuals of all n² pairs, row-major (row = q index, column = p index), rows in
    /// parallel with rayon; the result does not depend on the number of threads.
    pub fn g2_sine_chart(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.n * self.n];
        out.par_chunks_mut(self.n).enumerate().for_each_init(
            || RowScratch::new(self.n),
            |scratch, (i, row)| self.row_with(i, row, scratch),
        );
        out
    }

    /// One row. The shorter arc between q and each p is accumulated cell by cell outward from
    /// q, about q, so it stays exact-to-rounding however close p is (mechanics.md, 3.7).
    /// The scratch is kept per thread between calls (a sweep asks for one row per still
    /// finger; allocating and zeroing nine rows each time was 8 % of an atlas's work).
    fn row_into(&self, i: usize, out: &mut [f64]) {
        self.row_on_into(i, &[(0, self.n - 1)], out);
    }

    /// [`Self::row_into`] on the index runs `runs` only (see [`Self::row_on_with`]).
    fn row_on_into(&self, i: usize, runs: &[(usize, usize)], out: &mut [f64]) {
        thread_local! {
            static SCRATCH: RefCell<Option<RowScratch>> = const { RefCell::new(None) };
        }
        SCRATCH.with(|cell| {
            let mut slot = cell.borrow_mut();
            if slot.as_ref().is_some_and(|s| s.len.len() != self.n) {
                *slot = None;
            }
            let scratch = slot.get_or_insert_with(|| RowScratch::new(self.n));
            self.row_on_with(i, runs, out, scratch);
        });
    }

    /// [`Self::row_into`] with caller-owned scratch (one per rayon task in the chart).
    fn row_with(&self, i: usize, out: &mut [f64], scratch: &mut RowScratch) {
        self.row_on_with(i, &[(0, self.n - 1)], out, scratch);
    }

    /// [`Self::row_with`] evaluated only on the unwrapped, inclusive index runs `runs`
    /// (index j stands for j mod n); other entries of `out` are left alone.
    fn row_on_with(
        &self,
        i: usize,
        runs: &[(usize, usize)],
        out: &mut [f64],
        scratch: &mut RowScratch,
    ) {
        let n = self.n;
        // The runs as contiguous index ranges (at most one full turn each, split where they
        // wrap past n), and which indices they hold.
        let ranges = || {
            runs.iter()
                .filter(|(a, b)| b >= a)
                .flat_map(move |&(a, b)| {
                    let (start, end) = (a % n, a % n + (b - a).min(n - 1) + 1);
                    [start..end.min(n), 0..end.saturating_sub(n)]
                })
        };
        scratch.need.iter_mut().for_each(|x| *x = false);
        for js in ranges() {
            scratch.need[js].iter_mut().for_each(|x| *x = true);
        }
        self.accumulate_row(i, scratch);
        for js in ranges().filter(|js| !js.is_empty()) {
            match self.model {
                ContactModel::Clamped => self.evaluate_row::<true>(i, scratch, out, js),
                ContactModel::Point => self.evaluate_row::<false>(i, scratch, out, js),
            }
        }
        out[i] = 0.0;
    }

    /// Pass 1 (serial in j): the shorter arc's moments about q for every p_j with
    /// `sc.need[j]`, stored at index j. Forward arcs [q, p_j] for j = i + 1 … i + ⌊n/2⌋,
    /// backward arcs [p_j, q] for the rest; each side is accumulated only as far as its last
    /// needed p (the sums up to there are the same, so are the stored moments).
    fn accumulate_row(&self, i: usize, sc: &mut RowScratch) {
        let n = self.n;
        let q = self.positions[i];
        let forward = n / 2;
        let backward = n - 1 - n / 2;
        let reach_forward = (1..=forward)
            .rev()
            .find(|t| sc.need[(i + t) % n])
            .unwrap_or(0);
        let reach_backward = (1..=backward)
            .rev()
            .find(|t| sc.need[(i + n - t) % n])
            .unwrap_or(0);
        let mut acc = Moments::default();
        let mut cell = i;
        for _ in 0..reach_forward {
            let c = self.positions[cell];
            acc.add(&self.cells[cell].shifted(c.x - q.x, c.y - q.y));
            cell = if cell + 1 == n { 0 } else { cell + 1 };
            if sc.need[cell] {
                sc.store(cell, &acc);
            }
        }
        let mut acc = Moments::default();
        let mut j = i;
        for _ in 0..reach_backward {
            j = if j == 0 { n - 1 } else { j - 1 };
            let c = self.positions[j];
            acc.add(&self.cells[j].shifted(c.x - q.x, c.y - q.y));
            if sc.need[j] {
                sc.store(j, &acc);
            }
        }
    }

    /// Pass 2 (independent in j, branch-free over contiguous arrays so that it vectorises):
    /// moments moved to p_j, the closed form of mechanics.md 3.3–3.4, and the (G2) sine.
    /// Entry i is garbage (the caller zeroes it). Every pair gets the same f64 operations in
    /// the same order whatever the lane width, so the result does not depend on vectorisation.
    #[inline(always)]
    fn evaluate_row<const CLAMPED: bool>(
        &self,
        i: usize,
        sc: &RowScratch,
        out: &mut [f64],
        js: std::ops::Range<usize>,
    ) {
        let q = self.positions[i];
        let lambda = self.lambda;
        let js = js.start.min(self.n)..js.end.min(self.n);
        let len = js.len();
        let (px, py) = (&self.px[js.clone()], &self.py[js.clone()]);
        let z = &self.z_soa;
        let (z0, z1, z2, z3, z4, z5) = (
            &z[0][js.clone()],
            &z[1][js.clone()],
            &z[2][js.clone()],
            &z[3][js.clone()],
            &z[4][js.clone()],
            &z[5][js.clone()],
        );
        let (mlen, mx, my) = (&sc.len[js.clone()], &sc.mx[js.clone()], &sc.my[js.clone()]);
        let (qxx, qxy, qyy) = (
            &sc.qxx[js.clone()],
            &sc.qxy[js.clone()],
            &sc.qyy[js.clone()],
        );
        let (txx, txy, tyy) = (
            &sc.txx[js.clone()],
            &sc.txy[js.clone()],
            &sc.tyy[js.clone()],
        );
        let out = &mut out[js];
        for j in 0..len {
            let (rx, ry) = (px[j] - q.x, py[j] - q.y);
            let acc = Moments {
                len: mlen[j],
                mx: mx[j],
                my: my[j],
                qxx: qxx[j],
                qxy: qxy[j],
                qyy: qyy[j],
                txx: txx[j],
                txy: txy[j],
                tyy: tyy[j],
            };
            let d = acc.shifted(-rx, -ry).flexibility(lambda);
            let s = moments::parallel(&d, &[z0[j], z1[j], z2[j], z3[j], z4[j], z5[j]]);
            out[j] = if CLAMPED {
                let (b, ok) = moments::reduce_clamped_unchecked(&s);
                let v = moments::sine(&b, rx, ry);
                if ok { v } else { 0.0 }
            } else {
                moments::sine(&[s[3], s[4], s[5]], rx, ry)
            };
        }
    }
}

/// Per-row structure-of-arrays of the shorter arc's moments about q, indexed by p's grid index.
#[derive(Debug, Clone)]
struct RowScratch {
    len: Vec<f64>,
    mx: Vec<f64>,
    my: Vec<f64>,
    qxx: Vec<f64>,
    qxy: Vec<f64>,
    qyy: Vec<f64>,
    txx: Vec<f64>,
    txy: Vec<f64>,
    tyy: Vec<f64>,
    /// Which p indices the current row is asked for.
    need: Vec<bool>,
}

impl RowScratch {
    fn new(n: usize) -> Self {
        let v = || vec![0.0; n];
        Self {
            len: v(),
            mx: v(),
            my: v(),
            qxx: v(),
            qxy: v(),
            qyy: v(),
            txx: v(),
            txy: v(),
            tyy: v(),
            need: vec![true; n],
        }
    }

    #[inline(always)]
    fn store(&mut self, j: usize, m: &Moments) {
        self.len[j] = m.len;
        self.mx[j] = m.mx;
        self.my[j] = m.my;
        self.qxx[j] = m.qxx;
        self.qxy[j] = m.qxy;
        self.qyy[j] = m.qyy;
        self.txx[j] = m.txx;
        self.txy[j] = m.txy;
        self.tyy[j] = m.tyy;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Material;
    use grasp_geom::{Contour, CubicBSpline};

    /// The per-pair scalar kernel the two-pass row replaced, kept as the reference.
    fn scalar_row(g: &ExactGrid, i: usize) -> Vec<f64> {
        let n = g.n;
        let q = g.positions[i];
        let mut out = vec![0.0; n];
        let eval = |acc: &Moments, j: usize| -> f64 {
            let p = g.positions[j];
            let (rx, ry) = (p.x - q.x, p.y - q.y);
            let d = acc.shifted(-rx, -ry).flexibility(g.lambda);
            let s = moments::parallel(&d, &g.loop_inverse[j]);
            match moments::reduce(&s, g.model) {
                Some((b, _)) => moments::sine(&b, rx, ry),
                None => 0.0,
            }
        };
        let mut acc = Moments::default();
        for k in 0..n / 2 {
            let cell = (i + k) % n;
            let c = g.positions[cell];
            acc.add(&g.cells[cell].shifted(c.x - q.x, c.y - q.y));
            out[(cell + 1) % n] = eval(&acc, (cell + 1) % n);
        }
        let mut acc = Moments::default();
        for k in 1..n - n / 2 {
            let j = (i + n - k) % n;
            let c = g.positions[j];
            acc.add(&g.cells[j].shifted(c.x - q.x, c.y - q.y));
            out[j] = eval(&acc, j);
        }
        out
    }

    #[test]
    fn rows_on_runs_are_bitwise_the_full_rows_there_and_zero_elsewhere() {
        let xy = [(0.03, 0.0), (0.01, 0.02), (-0.02, 0.015), (-0.01, -0.02)];
        let pts = xy.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
        let contour = Contour::new(CubicBSpline::new(pts).unwrap()).unwrap();
        let material = Material::new(1e6, 1e-3, 1e-4).unwrap();
        let n = 37;
        for model in [ContactModel::Clamped, ContactModel::Point] {
            let g = ExactEngine::new(contour.clone(), material, model)
                .unwrap()
                .grid(n)
                .unwrap();
            // Plain, wrapping, longer than a turn, and an empty (reversed) run.
            let runs = [(3, 9), (30, 40), (50, 50 + 2 * n), (12, 11)];
            for i in [0, 5, 36] {
                let full = g.g2_sine_row(i);
                for k in 0..runs.len() {
                    let part = g.g2_sine_row_on(i, &runs[k..=k]);
                    let (a, b) = runs[k];
                    for j in 0..n {
                        let on = b >= a && (a..=b).any(|r| r % n == j);
                        let want = if on { full[j] } else { 0.0 };
                        assert_eq!(part[j].to_bits(), want.to_bits(), "{model:?} {i} {k} {j}");
                    }
                }
            }
        }
    }

    #[test]
    fn two_pass_rows_are_bitwise_the_scalar_kernel() {
        let xy = [
            (0.03, 0.0),
            (0.01, 0.02),
            (0.0, 0.008),
            (-0.02, 0.015),
            (-0.01, -0.02),
        ];
        let pts = xy.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
        let contour = Contour::new(CubicBSpline::new(pts).unwrap()).unwrap();
        let material = Material::new(1e6, 1e-3, 1e-4).unwrap();
        for model in [ContactModel::Clamped, ContactModel::Point] {
            let e = ExactEngine::new(contour.clone(), material, model).unwrap();
            for n in [2usize, 3, 64, 101] {
                let g = e.grid(n).unwrap();
                let chart = g.g2_sine_chart();
                for i in 0..n {
                    let want = scalar_row(&g, i);
                    let got = &chart[i * n..(i + 1) * n];
                    for j in 0..n {
                        assert_eq!(got[j].to_bits(), want[j].to_bits(), "{model:?} {n} {i} {j}");
                    }
                }
            }
        }
    }
    #[test]
    fn swapped_residuals_agree_only_in_the_clamped_model() {
        // Reciprocity (proved at grasp-synth's swap store): in `Clamped` the residual of (q, p)
        // is that of (p, q), so the chart is symmetric up to the rounding of each entry; in
        // `Point` the free tangent moves to the other contact and the chart is not symmetric.
        let xy = [
            (0.03, 0.0),
            (0.01, 0.02),
            (0.0, 0.008),
            (-0.02, 0.015),
            (-0.01, -0.02),
        ];
        let pts = xy.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
        let contour = Contour::new(CubicBSpline::new(pts).unwrap()).unwrap();
        let material = Material::new(1e6, 1e-3, 1e-4).unwrap();
        let n = 160;
        let largest_gap = |model| {
            let e = ExactEngine::new(contour.clone(), material, model).unwrap();
            let chart = e.grid(n).unwrap().g2_sine_chart();
            let mut gap = 0.0f64;
            for i in 0..n {
                for j in i + 1..n {
                    gap = gap.max((chart[i * n + j] - chart[j * n + i]).abs());
                }
            }
            (gap, crate::LinearEngine::g2_sine_error_bound(&e))
        };
        let (gap, bound) = largest_gap(ContactModel::Clamped);
        // Each entry is within the engine's bound of the true residual.
        assert!(gap <= 2.0 * bound, "Clamped: {gap:e} > 2 × {bound:e}");
        let (gap, _) = largest_gap(ContactModel::Point);
        assert!(gap > 1e-3, "Point: {gap:e}");
    }
}
