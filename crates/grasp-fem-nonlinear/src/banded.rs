//! LU factorisation with partial pivoting of a band matrix (LAPACK `gbtrf` layout, unblocked).
//!
//! The KKT matrix of a squeeze is banded once the cyclic unknowns are interleaved
//! (0, 1, n−1, 2, n−2, …), so one factorisation costs O(n · kl · (kl + ku)).

// Index loops mirror the textbook elimination; iterator chains would hide the band offsets.
#![allow(clippy::needless_range_loop)]

/// A square band matrix with `kl` sub- and `ku` super-diagonals, stored with room for the fill
/// of partial pivoting (`kl` more super-diagonals).
#[derive(Debug, Clone, PartialEq)]
pub struct BandMatrix {
    n: usize,
    kl: usize,
    ku: usize,
    width: usize,
    data: Vec<f64>,
}

impl BandMatrix {
    /// The zero matrix of order `n` and bandwidths `kl`, `ku`.
    pub fn zeros(n: usize, kl: usize, ku: usize) -> Self {
        let width = 2 * kl + ku + 1;
        Self {
            n,
            kl,
            ku,
            width,
            data: vec![0.0; n * width],
        }
    }

    #[inline]
    fn index(&self, i: usize, j: usize) -> usize {
        debug_assert!(
            j + self.kl >= i && j <= i + self.kl + self.ku,
            "({i}, {j}) outside band"
        );
        i * self.width + (j + self.kl - i)
    }

    /// Adds `v` to entry (i, j), which must lie inside the band.
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let k = self.index(i, j);
        self.data[k] += v;
    }

    /// y = A x (before factorisation).
    pub fn mul(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.n];
        for (i, yi) in y.iter_mut().enumerate() {
            let lo = i.saturating_sub(self.kl);
            let hi = (i + self.ku).min(self.n - 1);
            let row = self.index(i, lo);
            *yi = (lo..=hi).map(|j| self.data[row + (j - lo)] * x[j]).sum();
        }
        y
    }

    /// Largest absolute entry.
    pub fn max_abs(&self) -> f64 {
        self.data.iter().fold(0.0, |m, v| m.max(v.abs()))
    }

    /// Factorises in place. Returns `None` when a pivot is zero or below `n ε` times the largest
    /// entry (singular to working precision).
    pub fn factor(mut self) -> Option<BandLu> {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        let scale = self.max_abs();
        let tiny = (n as f64) * f64::EPSILON * scale;
        let mut pivots = vec![0usize; n];
        let mut lower = vec![0.0; n * kl.max(1)];
        let mut swaps = 0usize;
        let mut negative = 0usize;
        for k in 0..n {
            let last_row = (k + kl).min(n - 1);
            let last_col = (k + kl + ku).min(n - 1);
            let mut p = k;
            let mut best = self.data[self.index(k, k)].abs();
            for i in k + 1..=last_row {
                let v = self.data[self.index(i, k)].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if !best.is_finite() || best <= tiny {
                return None;
            }
            pivots[k] = p;
            if p != k {
                swaps += 1;
                for j in k..=last_col {
                    let a = self.index(k, j);
                    let b = self.index(p, j);
                    self.data.swap(a, b);
                }
            }
            let pivot = self.data[self.index(k, k)];
            if pivot < 0.0 {
                negative += 1;
            }
            for i in k + 1..=last_row {
                let ik = self.index(i, k);
                let l = self.data[ik] / pivot;
                self.data[ik] = 0.0;
                lower[k * kl.max(1) + (i - k - 1)] = l;
                if l != 0.0 {
                    let row_k = self.index(k, k);
                    let row_i = self.index(i, k);
                    for off in 1..=(last_col - k) {
                        self.data[row_i + off] -= l * self.data[row_k + off];
                    }
                }
            }
        }
        let det_negative = (swaps + negative) % 2 == 1;
        Some(BandLu {
            band: self,
            pivots,
            lower,
            det_negative,
        })
    }
}

/// The factors of a [`BandMatrix`].
#[derive(Debug, Clone, PartialEq)]
pub struct BandLu {
    band: BandMatrix,
    pivots: Vec<usize>,
    lower: Vec<f64>,
    det_negative: bool,
}

impl BandLu {
    /// Whether the determinant of the factorised matrix is negative.
    pub fn determinant_is_negative(&self) -> bool {
        self.det_negative
    }

    /// Solves A x = b in place.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let BandMatrix { n, kl, ku, .. } = self.band;
        let stride = kl.max(1);
        for k in 0..n {
            let p = self.pivots[k];
            if p != k {
                b.swap(k, p);
            }
            let bk = b[k];
            if bk != 0.0 {
                for i in k + 1..=(k + kl).min(n - 1) {
                    b[i] -= self.lower[k * stride + (i - k - 1)] * bk;
                }
            }
        }
        for k in (0..n).rev() {
            let last = (k + kl + ku).min(n - 1);
            let row = self.band.index(k, k);
            let mut s = b[k];
            for (off, bj) in b[k + 1..=last].iter().enumerate() {
                s -= self.band.data[row + off + 1] * bj;
            }
            b[k] = s / self.band.data[row];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_an_indefinite_band_system_needing_pivots() {
        let n = 40;
        let (kl, ku) = (3, 2);
        let mut a = BandMatrix::zeros(n, kl, ku);
        let mut dense = vec![vec![0.0; n]; n];
        for i in 0..n {
            for j in i.saturating_sub(kl)..=(i + ku).min(n - 1) {
                // Small diagonal forces pivoting; values are a fixed pseudo-random pattern.
                let v = if i == j {
                    1e-3 * ((i % 3) as f64 - 1.0)
                } else {
                    ((i * 7 + j * 3) % 11) as f64 - 5.0
                };
                a.add(i, j, v);
                dense[i][j] = v;
            }
        }
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let mut b: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| dense[i][j] * x[j]).sum())
            .collect();
        let lu = a.factor().expect("non-singular");
        lu.solve_in_place(&mut b);
        for i in 0..n {
            assert!((b[i] - x[i]).abs() < 1e-9, "{i}: {} vs {}", b[i], x[i]);
        }
    }

    #[test]
    fn determinant_sign_and_singularity() {
        // diag(2, −3, 4): negative determinant; a zero row: singular.
        let mut a = BandMatrix::zeros(3, 1, 1);
        a.add(0, 0, 2.0);
        a.add(1, 1, -3.0);
        a.add(2, 2, 4.0);
        assert!(a.factor().unwrap().determinant_is_negative());
        let mut s = BandMatrix::zeros(3, 1, 1);
        s.add(0, 0, 1.0);
        s.add(0, 1, 1.0);
        s.add(2, 2, 1.0);
        assert!(s.factor().is_none());
    }
}
