//! What the sweep hands the tracer: each still finger's residual samples and crossing edges.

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
    pub(super) fn fill(&self, row: &mut [f64]) {
        let m = row.len();
        for run in &self.runs {
            // Index (first + t) mod m, advanced with the loop (no division per sample).
            let mut k = run.first % m;
            for &v in &run.values {
                row[k] = v;
                k = if k + 1 == m { 0 } else { k + 1 };
            }
        }
    }

    pub(super) fn crossing_at(&self, edge: usize) -> Option<usize> {
        self.crossings.binary_search_by_key(&edge, |c| c.edge).ok()
    }
}
