//! The whole chart at speed: a table at N evenly spaced arc lengths, O(1) per grid pair.

use grasp_geom::Vec2;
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
    /// Moments of cell i = [s_i, s_{i+1}] about its start p_i.
    cells: Vec<Moments>,
    /// prefix[i]: moments of [0, s_i] about the origin; n + 1 entries.
    prefix: Vec<DdMoments>,
    /// Inverse of EI × the loop's flexibility about p_i.
    loop_inverse: Vec<Sym3>,
}

impl ExactGrid {
    pub(crate) fn new(engine: &ExactEngine, n: usize) -> Result<Self, FemError> {
        if n < 2 {
            return Err(FemError::TooFewElements { got: n, min: 2 });
        }
        let l = engine.contour().perimeter();
        let points = (0..n)
            .map(|i| engine.locate("s", i as f64 * l / n as f64))
            .collect::<Result<Vec<_>, _>>()?;
        let mut cells = Vec::with_capacity(n);
        let mut prefix = Vec::with_capacity(n + 1);
        let mut acc = DdMoments::default();
        prefix.push(acc);
        for i in 0..n {
            let a = &points[i];
            let b = &points[(i + 1) % n];
            let cell = engine.arc(a, b);
            cells.push(cell.about(a.position));
            acc = acc.add(&cell);
            prefix.push(acc);
        }
        Ok(Self {
            n,
            perimeter: l,
            bending: engine.bending(),
            lambda: engine.lambda(),
            model: engine.contact_model(),
            positions: points.iter().map(|p| p.position).collect(),
            tangents: points.iter().map(|p| p.tangent).collect(),
            cells,
            prefix,
            loop_inverse: points
                .iter()
                .map(|p| engine.loop_inverse(p.position))
                .collect(),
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
    /// residual of the pair (i_q, j); the diagonal entry (p = q) is 0. O(n), allocation-free
    /// apart from the returned vector.
    pub fn g2_sine_row(&self, i_q: usize) -> Vec<f64> {
        let mut out = vec![0.0; self.n];
        self.row_into(i_q % self.n, &mut out);
        out
    }

    /// The residuals of all n² pairs, row-major (row = q index, column = p index), rows in
    /// parallel with rayon; the result does not depend on the number of threads.
    pub fn g2_sine_chart(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.n * self.n];
        out.par_chunks_mut(self.n)
            .enumerate()
            .for_each(|(i, row)| self.row_into(i, row));
        out
    }

    /// One row. The shorter arc between q and each p is accumulated cell by cell outward from
    /// q, about q, so it stays exact-to-rounding however close p is (mechanics.md, 3.7).
    fn row_into(&self, i: usize, out: &mut [f64]) {
        match self.model {
            ContactModel::Clamped => self.row_kernel::<true>(i, out),
            ContactModel::Point => self.row_kernel::<false>(i, out),
        }
    }

    #[inline(always)]
    fn row_kernel<const CLAMPED: bool>(&self, i: usize, out: &mut [f64]) {
        let n = self.n;
        let q = self.positions[i];
        out[i] = 0.0;
        let eval = |acc: &Moments, j: usize| -> f64 {
            let p = self.positions[j];
            let (rx, ry) = (p.x - q.x, p.y - q.y);
            let m = acc.shifted(-rx, -ry);
            let d = m.flexibility(self.lambda);
            let s = moments::parallel(&d, &self.loop_inverse[j]);
            let model = if CLAMPED {
                ContactModel::Clamped
            } else {
                ContactModel::Point
            };
            match moments::reduce(&s, model) {
                Some((b, _)) => moments::sine(&b, rx, ry),
                None => 0.0,
            }
        };
        // Forward: arc A = [q, p_j] for j = i + 1 … i + ⌊n/2⌋.
        let mut acc = Moments::default();
        let mut cell = i;
        for _ in 0..n / 2 {
            let c = self.positions[cell];
            acc.add(&self.cells[cell].shifted(c.x - q.x, c.y - q.y));
            cell = if cell + 1 == n { 0 } else { cell + 1 };
            out[cell] = eval(&acc, cell);
        }
        // Backward: arc B = [p_j, q] for j = i − 1 … (the rest).
        let mut acc = Moments::default();
        let mut j = i;
        for _ in 0..n - 1 - n / 2 {
            j = if j == 0 { n - 1 } else { j - 1 };
            let c = self.positions[j];
            acc.add(&self.cells[j].shifted(c.x - q.x, c.y - q.y));
            out[j] = eval(&acc, j);
        }
    }
}
