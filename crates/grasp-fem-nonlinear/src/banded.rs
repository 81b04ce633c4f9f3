//! Symmetric band LDLᵀ (no pivoting) with a small dense border, and the inertia it reveals.
//!
//! The KKT matrix of a squeeze is banded once the cyclic unknowns are interleaved
//! (0, 1, n−1, 2, n−2, …) and each multiplier is placed after the last unknown of its row; a
//! dense constraint row (the mean rotation) and the few unknowns that close it off form a border
//! of size k. The band part is factored as L D Lᵀ with D diagonal, the border's Schur complement
//! S densely. By Sylvester's law of inertia and Haynsworth's formula, the number of negative
//! eigenvalues of the whole matrix is the number of negative pivots in D plus the number of
//! negative eigenvalues of S. One factorisation costs O(n · bw²) for the band plus O(n · bw · k).

// Index loops mirror the textbook elimination; iterator chains would hide the band offsets.
#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, DVector};

/// A symmetric matrix of order `n` whose band part (the first `n − k` unknowns, bandwidth `bw`)
/// is stored as its lower triangle, bordered by `k` dense rows and columns.
#[derive(Debug, Clone, PartialEq)]
pub struct BorderedBand {
    n: usize,
    bw: usize,
    /// Lower band, row-major: entry (i, j), i − bw ≤ j ≤ i, at `i (bw + 1) + bw + j − i`.
    band: Vec<f64>,
    /// Border columns: entry (i, c) of the band rows, at `i k + c`.
    border: Vec<f64>,
    /// Dense corner, k × k, row-major.
    corner: Vec<f64>,
    k: usize,
}

impl BorderedBand {
    /// The zero matrix with `n` band unknowns of bandwidth `bw` and `k` border unknowns
    /// (numbered `n..n + k`).
    pub fn zeros(n: usize, bw: usize, k: usize) -> Self {
        Self {
            n,
            bw,
            band: vec![0.0; n * (bw + 1)],
            border: vec![0.0; n * k],
            corner: vec![0.0; k * k],
            k,
        }
    }

    /// Order of the whole matrix.
    #[cfg(test)]
    pub fn order(&self) -> usize {
        self.n + self.k
    }

    /// Adds `v` to entry (i, j) of the symmetric matrix, given as one of the two triangles:
    /// callers add every entry of a symmetric contribution, and only the stored half is kept
    /// (band entries with j ≤ i, border entries with i in the band and j in the border, every
    /// corner entry).
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let (n, k) = (self.n, self.k);
        match (i < n, j < n) {
            (true, true) => {
                if j <= i {
                    debug_assert!(i - j <= self.bw, "({i}, {j}) outside band");
                    self.band[i * (self.bw + 1) + self.bw + j - i] += v;
                }
            }
            (true, false) => self.border[i * k + (j - n)] += v,
            (false, false) => self.corner[(i - n) * k + (j - n)] += v,
            (false, true) => {}
        }
    }

    /// Where [`BorderedBand::add`] would put entry (i, j) of a matrix of shape (`n`, `bw`,
    /// `k`) as given to [`BorderedBand::zeros`], in the flat storage (band, then border, then
    /// corner), or `None` for an entry of the triangle that is not stored: the symbolic half of
    /// `add`, so that a fixed pattern can be refilled by [`BorderedBand::add_at`] without
    /// re-deciding.
    pub fn position_in((n, bw, k): (usize, usize, usize), i: usize, j: usize) -> Option<usize> {
        let (nb, nr) = Self::storage_lengths((n, bw, k));
        match (i < n, j < n) {
            (true, true) => (j <= i).then(|| i * (bw + 1) + bw + j - i),
            (true, false) => Some(nb + i * k + (j - n)),
            (false, false) => Some(nb + nr + (i - n) * k + (j - n)),
            (false, true) => None,
        }
    }

    /// Lengths of the band and border storage of a matrix of shape (`n`, `bw`, `k`).
    pub fn storage_lengths((n, bw, k): (usize, usize, usize)) -> (usize, usize) {
        (n * (bw + 1), n * k)
    }

    /// The band storage (lower band, row-major, as in [`BorderedBand::position_in`]), to be
    /// refilled at the positions below the band length of [`BorderedBand::storage_lengths`].
    #[inline]
    pub fn band_mut(&mut self) -> &mut [f64] {
        &mut self.band
    }

    /// Adds `v` at a flat position from [`BorderedBand::position_in`].
    #[inline]
    pub fn add_at(&mut self, pos: usize, v: f64) {
        let (nb, nr) = (self.band.len(), self.border.len());
        if pos < nb {
            self.band[pos] += v;
        } else if pos < nb + nr {
            self.border[pos - nb] += v;
        } else {
            self.corner[pos - nb - nr] += v;
        }
    }

    #[cfg(test)]
    fn band_at(&self, i: usize, j: usize) -> f64 {
        // j ≤ i, i − j ≤ bw
        self.band[i * (self.bw + 1) + self.bw + j - i]
    }

    /// y = A x.
    ///
    /// Row i of the band is one contiguous slice, so the loops run over slices (no index
    /// arithmetic, no bounds checks inside). Every y[i] receives its terms in the order of the
    /// textbook loop (row i's own entries by column, its diagonal, its border, then the
    /// transposed entries of the later rows), so the result is the same to the bit.
    pub fn mul(&self, x: &[f64]) -> Vec<f64> {
        let (n, k, bw) = (self.n, self.k, self.bw);
        let w = bw + 1;
        let mut y = vec![0.0; n + k];
        let (xb, xr) = x[..n + k].split_at(n);
        let (yb, yr) = y.split_at_mut(n);
        for i in 0..n {
            let lo = i.saturating_sub(bw);
            let row = &self.band[i * w + bw - (i - lo)..i * w + w];
            let (off, diag) = row.split_at(i - lo);
            let xi = xb[i];
            // y[i] has received nothing yet: later rows add to it after this one.
            let mut acc = yb[i];
            for (a, xj) in off.iter().zip(&xb[lo..i]) {
                acc += a * xj;
            }
            for (yj, a) in yb[lo..i].iter_mut().zip(off) {
                *yj += a * xi;
            }
            acc += diag[0] * xi;
            let border = &self.border[i * k..i * k + k];
            for ((a, xc), yc) in border.iter().zip(xr.iter()).zip(yr.iter_mut()) {
                acc += a * xc;
                *yc += a * xi;
            }
            yb[i] = acc;
        }
        for r in 0..k {
            for c in 0..k {
                yr[r] += self.corner[r * k + c] * xr[c];
            }
        }
        y
    }

    /// [`BorderedBand::mul`] of two vectors in one pass over the matrix: each product has the
    /// bits that `mul` gives it.
    pub fn mul_pair(&self, x: &[f64], z: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let (n, k, bw) = (self.n, self.k, self.bw);
        if k > 0 {
            return (self.mul(x), self.mul(z));
        }
        let w = bw + 1;
        let (mut y, mut v) = (vec![0.0; n], vec![0.0; n]);
        let (xb, zb) = (&x[..n], &z[..n]);
        for i in 0..n {
            let lo = i.saturating_sub(bw);
            let row = &self.band[i * w + bw - (i - lo)..i * w + w];
            let (off, diag) = row.split_at(i - lo);
            let (xi, zi) = (xb[i], zb[i]);
            let (mut acc_y, mut acc_v) = (y[i], v[i]);
            for ((a, xj), zj) in off.iter().zip(&xb[lo..i]).zip(&zb[lo..i]) {
                acc_y += a * xj;
                acc_v += a * zj;
            }
            for ((yj, vj), a) in y[lo..i].iter_mut().zip(&mut v[lo..i]).zip(off) {
                *yj += a * xi;
                *vj += a * zi;
            }
            y[i] = acc_y + diag[0] * xi;
            v[i] = acc_v + diag[0] * zi;
        }
        (y, v)
    }

    /// Factorises. Returns `None` when a pivot of the band part is zero or not finite, or when
    /// the border's Schur complement is singular to working precision.
    pub fn factor(&self) -> Option<BandLdlt> {
        let (n, k, bw) = (self.n, self.k, self.bw);
        let w = bw + 1;
        let mut l = self.band.clone();
        let mut d = vec![0.0; n];
        let mut scratch = vec![0.0; w];
        let mut negative = 0usize;
        for i in 0..n {
            let lo = i.saturating_sub(bw);
            let len = i - lo;
            // Row i of L: l_ij = (a_ij − Σ_m l_im d_m l_jm) / d_j for lo ≤ j < i, every sum
            // taken over m = lo, lo + 1, … in order (the rows of the band are contiguous: row
            // j's entries from column lo on are the slice just before its diagonal).
            let (done, rest) = l.split_at_mut(i * w);
            let row_i = &mut rest[bw - len..w];
            for t in 0..len {
                let j = lo + t;
                let row_j = &done[j * w + bw - t..j * w + bw];
                let s = subtract_products(row_i[t], &scratch[..t], row_j);
                // scratch holds l_im d_m for the finished entries of row i.
                scratch[t] = s;
                row_i[t] = s / d[j];
            }
            let (off, diag) = row_i.split_at_mut(len);
            let di = subtract_products(diag[0], &scratch[..len], off);
            if !di.is_finite() || di == 0.0 {
                return None;
            }
            if di < 0.0 {
                negative += 1;
            }
            d[i] = di;
            diag[0] = 1.0;
        }
        let mut fac = BandLdlt {
            n,
            bw,
            k,
            l,
            d,
            band_negative: negative,
            coupling: Vec::new(),
            schur: None,
            schur_negative: 0,
        };
        if k > 0 {
            // W = A11⁻¹ A12 (k band solves), S = A22 − A12ᵀ W.
            let mut coupling = vec![0.0; n * k];
            for c in 0..k {
                let mut col: Vec<f64> = (0..n).map(|i| self.border[i * k + c]).collect();
                fac.band_solve(&mut col);
                for i in 0..n {
                    coupling[i * k + c] = col[i];
                }
            }
            let mut s = DMatrix::from_row_slice(k, k, &self.corner);
            for r in 0..k {
                for c in 0..k {
                    let mut acc = 0.0;
                    for i in 0..n {
                        acc += self.border[i * k + r] * coupling[i * k + c];
                    }
                    s[(r, c)] -= acc;
                }
            }
            let s = 0.5 * (&s + s.transpose());
            // The corner mixes scales (multiplier rows against stiffness), so its inertia
            // comes from a pivoted elimination, not from eigenvalues with absolute errors.
            fac.schur_negative = small_negative_count(s.clone())?;
            fac.schur = Some(s.lu());
            fac.coupling = coupling;
        }
        Some(fac)
    }
}

/// s − a₀b₀ − a₁b₁ − … over the shorter of `a` and `b`, subtracted one product at a time in
/// that order (so the bits of the plain loop), four products per pass.
#[inline]
fn subtract_products(mut s: f64, a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let (qa, qb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (qa.remainder(), qb.remainder());
    for (x, y) in qa.zip(qb) {
        s -= x[0] * y[0];
        s -= x[1] * y[1];
        s -= x[2] * y[2];
        s -= x[3] * y[3];
    }
    for (x, y) in ra.iter().zip(rb) {
        s -= x * y;
    }
    s
}

/// Number of negative eigenvalues of a small symmetric matrix by Bunch–Parlett elimination:
/// a 1 × 1 pivot on the largest diagonal entry when it is not small against the largest
/// off-diagonal one, a 2 × 2 pivot otherwise (its inertia from its determinant). `None` when a
/// pivot is zero or not finite.
fn small_negative_count(mut a: DMatrix<f64>) -> Option<usize> {
    // Bunch–Parlett's constant (1 + √17) / 8 bounds the element growth.
    const ALPHA: f64 = 0.640_388_203_202_208;
    let mut negative = 0;
    while a.nrows() > 0 {
        let n = a.nrows();
        let (mut id, mut dmax) = (0, 0.0f64);
        let (mut oi, mut oj, mut omax) = (0, 0, 0.0f64);
        for i in 0..n {
            if a[(i, i)].abs() > dmax {
                dmax = a[(i, i)].abs();
                id = i;
            }
            for j in 0..i {
                if a[(i, j)].abs() > omax {
                    omax = a[(i, j)].abs();
                    (oi, oj) = (i, j);
                }
            }
        }
        if !(dmax.is_finite() && omax.is_finite()) {
            return None;
        }
        let pivots: Vec<usize> = if dmax >= ALPHA * omax && dmax > 0.0 {
            vec![id]
        } else {
            vec![oj, oi]
        };
        let p = DMatrix::from_fn(pivots.len(), pivots.len(), |r, c| a[(pivots[r], pivots[c])]);
        if pivots.len() == 1 {
            if p[(0, 0)] < 0.0 {
                negative += 1;
            }
        } else {
            let det = p[(0, 0)] * p[(1, 1)] - p[(0, 1)] * p[(1, 0)];
            if det == 0.0 || !det.is_finite() {
                return None;
            }
            negative += if det < 0.0 {
                1
            } else if p[(0, 0)] + p[(1, 1)] < 0.0 {
                2
            } else {
                0
            };
        }
        let rest: Vec<usize> = (0..n).filter(|i| !pivots.contains(i)).collect();
        let inv = p.try_inverse()?;
        let b = DMatrix::from_fn(rest.len(), pivots.len(), |r, c| a[(rest[r], pivots[c])]);
        let c = DMatrix::from_fn(rest.len(), rest.len(), |r, c| a[(rest[r], rest[c])]);
        a = &c - &b * inv * b.transpose();
    }
    Some(negative)
}

/// The factors of a [`BorderedBand`].
#[derive(Debug, Clone)]
pub struct BandLdlt {
    n: usize,
    bw: usize,
    k: usize,
    /// Unit lower band factor, same layout as the matrix (diagonal stored as 1).
    l: Vec<f64>,
    d: Vec<f64>,
    band_negative: usize,
    /// A11⁻¹ A12, n × k row-major.
    coupling: Vec<f64>,
    schur: Option<nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>>,
    schur_negative: usize,
}

impl BandLdlt {
    /// Number of negative eigenvalues of the factorised matrix (Sylvester's law of inertia).
    pub fn negative_eigenvalues(&self) -> usize {
        self.band_negative + self.schur_negative
    }

    /// Solves the band part L D Lᵀ x = b in place, each row's sum in column order (as the
    /// textbook loop, so the same bits), over contiguous slices.
    fn band_solve(&self, b: &mut [f64]) {
        let (n, bw) = (self.n, self.bw);
        let w = bw + 1;
        let b = &mut b[..n];
        for i in 0..n {
            let lo = i.saturating_sub(bw);
            let row = &self.l[i * w + bw - (i - lo)..i * w + bw];
            let (head, tail) = b.split_at_mut(i);
            let mut s = tail[0];
            for (l, bj) in row.iter().zip(&head[lo..]) {
                s -= l * bj;
            }
            tail[0] = s;
        }
        for (bi, di) in b.iter_mut().zip(&self.d) {
            *bi /= di;
        }
        for i in (0..n).rev() {
            let lo = i.saturating_sub(bw);
            let row = &self.l[i * w + bw - (i - lo)..i * w + bw];
            let (head, tail) = b.split_at_mut(i);
            let bi = tail[0];
            for (bj, l) in head[lo..].iter_mut().zip(row) {
                *bj -= l * bi;
            }
        }
    }

    /// [`BandLdlt::band_solve`] of two right-hand sides in one pass over the factors: each
    /// solution has the bits that `band_solve` gives it.
    fn band_solve_pair(&self, b: &mut [f64], c: &mut [f64]) {
        let (n, bw) = (self.n, self.bw);
        let w = bw + 1;
        let (b, c) = (&mut b[..n], &mut c[..n]);
        for i in 0..n {
            let lo = i.saturating_sub(bw);
            let row = &self.l[i * w + bw - (i - lo)..i * w + bw];
            let (bh, bt) = b.split_at_mut(i);
            let (ch, ct) = c.split_at_mut(i);
            let (mut s, mut t) = (bt[0], ct[0]);
            for ((l, bj), cj) in row.iter().zip(&bh[lo..]).zip(&ch[lo..]) {
                s -= l * bj;
                t -= l * cj;
            }
            bt[0] = s;
            ct[0] = t;
        }
        for ((bi, ci), di) in b.iter_mut().zip(c.iter_mut()).zip(&self.d) {
            *bi /= di;
            *ci /= di;
        }
        for i in (0..n).rev() {
            let lo = i.saturating_sub(bw);
            let row = &self.l[i * w + bw - (i - lo)..i * w + bw];
            let (bh, bt) = b.split_at_mut(i);
            let (ch, ct) = c.split_at_mut(i);
            let (bi, ci) = (bt[0], ct[0]);
            for ((bj, cj), l) in bh[lo..].iter_mut().zip(&mut ch[lo..]).zip(row) {
                *bj -= l * bi;
                *cj -= l * ci;
            }
        }
    }

    /// [`BandLdlt::solve_in_place`] of two right-hand sides (one pass over the band factors
    /// when there is no border): each solution has the bits that `solve_in_place` gives it.
    pub fn solve_pair_in_place(&self, b: &mut [f64], c: &mut [f64]) {
        if self.k > 0 {
            self.solve_in_place(b);
            self.solve_in_place(c);
        } else {
            self.band_solve_pair(b, c);
        }
    }

    /// Solves A x = b in place (b has the order of the whole matrix).
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let (n, k) = (self.n, self.k);
        // With W = A11⁻¹ A12: x2 = S⁻¹ (b2 − Wᵀ b1), x1 = A11⁻¹ b1 − W x2.
        let mut rhs2 = DVector::zeros(k);
        for c in 0..k {
            let mut acc = b[n + c];
            for i in 0..n {
                acc -= self.coupling[i * k + c] * b[i];
            }
            rhs2[c] = acc;
        }
        self.band_solve(&mut b[..n]);
        if let Some(s) = &self.schur {
            let x2 = s.solve(&rhs2).unwrap_or_else(|| DVector::zeros(k));
            for i in 0..n {
                let mut acc = 0.0;
                for c in 0..k {
                    acc += self.coupling[i * k + c] * x2[c];
                }
                b[i] -= acc;
            }
            for c in 0..k {
                b[n + c] = x2[c];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fixed pseudo-random symmetric band-plus-border matrix with the diagonal shifted by
    /// `shift` (a larger shift means fewer negative eigenvalues), and its dense copy.
    fn sample(n: usize, bw: usize, k: usize, shift: f64) -> (BorderedBand, DMatrix<f64>) {
        let mut a = BorderedBand::zeros(n, bw, k);
        let mut dense = DMatrix::zeros(n + k, n + k);
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % 10_000) as f64 / 5_000.0 - 1.0
        };
        let put = |a: &mut BorderedBand, dense: &mut DMatrix<f64>, i: usize, j: usize, v| {
            a.add(i, j, v);
            if i != j {
                a.add(j, i, v);
            }
            dense[(i, j)] += v;
            if i != j {
                dense[(j, i)] += v;
            }
        };
        for i in 0..n {
            for j in i.saturating_sub(bw)..i {
                let v = next();
                put(&mut a, &mut dense, i, j, v);
            }
            let v = shift + next();
            put(&mut a, &mut dense, i, i, v);
            for c in 0..k {
                if i % 3 == c % 3 {
                    let v = next();
                    put(&mut a, &mut dense, i, n + c, v);
                }
            }
        }
        for r in 0..k {
            for c in 0..=r {
                let v = next();
                put(&mut a, &mut dense, n + r, n + c, v);
            }
        }
        (a, dense)
    }

    #[test]
    fn inertia_and_solve_match_a_dense_eigen_decomposition() {
        let mut seen = std::collections::BTreeSet::new();
        for (k, shift) in [(0, 9.0), (0, 3.0), (2, 2.5), (3, 1.0), (1, 0.0), (3, -2.0)] {
            let (a, dense) = sample(60, 4, k, shift);
            let eig = dense.clone().symmetric_eigen();
            let want = eig.eigenvalues.iter().filter(|v| **v < 0.0).count();
            let fac = a.factor().expect("non-singular");
            assert_eq!(fac.negative_eigenvalues(), want, "k = {k}, shift = {shift}");
            seen.insert(want);
            let x: Vec<f64> = (0..a.order()).map(|i| (i as f64 * 0.37).sin()).collect();
            let mut b = a.mul(&x);
            let db = &dense * DVector::from_column_slice(&x);
            for i in 0..b.len() {
                assert!(
                    (b[i] - db[i]).abs() <= 1e-12 * (1.0 + db[i].abs()),
                    "mul {i}"
                );
            }
            fac.solve_in_place(&mut b);
            let cond = eig.eigenvalues.amax()
                / eig.eigenvalues.iter().fold(f64::MAX, |m, v| m.min(v.abs()));
            for i in 0..x.len() {
                assert!(
                    (b[i] - x[i]).abs() <= 1e3 * cond * f64::EPSILON,
                    "solve {i}: {} vs {} (cond {cond:e})",
                    b[i],
                    x[i]
                );
            }
        }
        // The cases cover definite, one-negative and several-negative matrices.
        assert!(
            seen.contains(&0) && seen.iter().any(|&c| c >= 2),
            "{seen:?}"
        );
    }

    /// The band elimination and solves as first written, with explicit index arithmetic: the
    /// reference that the slice loops must reproduce to the bit.
    fn textbook(a: &BorderedBand) -> Option<(Vec<f64>, Vec<f64>, usize)> {
        let (n, bw) = (a.n, a.bw);
        let w = bw + 1;
        let mut l = a.band.clone();
        let mut d = vec![0.0; n];
        let mut scratch = vec![0.0; w];
        let mut negative = 0usize;
        for i in 0..n {
            let lo = i.saturating_sub(bw);
            for j in lo..i {
                let mut s = l[i * w + bw + j - i];
                let mlo = lo.max(j.saturating_sub(bw));
                for m in mlo..j {
                    s -= scratch[m - lo] * l[j * w + bw + m - j];
                }
                scratch[j - lo] = s;
                l[i * w + bw + j - i] = s / d[j];
            }
            let mut di = l[i * w + bw];
            for j in lo..i {
                di -= scratch[j - lo] * l[i * w + bw + j - i];
            }
            if !di.is_finite() || di == 0.0 {
                return None;
            }
            negative += usize::from(di < 0.0);
            d[i] = di;
            l[i * w + bw] = 1.0;
        }
        Some((l, d, negative))
    }

    fn textbook_solve(l: &[f64], d: &[f64], bw: usize, b: &mut [f64]) {
        let n = d.len();
        let w = bw + 1;
        for i in 0..n {
            let lo = i.saturating_sub(bw);
            let mut s = b[i];
            for j in lo..i {
                s -= l[i * w + bw + j - i] * b[j];
            }
            b[i] = s;
        }
        for i in 0..n {
            b[i] /= d[i];
        }
        for i in (0..n).rev() {
            let bi = b[i];
            for j in i.saturating_sub(bw)..i {
                b[j] -= l[i * w + bw + j - i] * bi;
            }
        }
    }

    fn textbook_mul(a: &BorderedBand, x: &[f64]) -> Vec<f64> {
        let (n, k, bw) = (a.n, a.k, a.bw);
        let mut y = vec![0.0; n + k];
        for i in 0..n {
            for j in i.saturating_sub(bw)..i {
                let v = a.band_at(i, j);
                y[i] += v * x[j];
                y[j] += v * x[i];
            }
            y[i] += a.band_at(i, i) * x[i];
            for c in 0..k {
                let v = a.border[i * k + c];
                y[i] += v * x[n + c];
                y[n + c] += v * x[i];
            }
        }
        for r in 0..k {
            for c in 0..k {
                y[n + r] += a.corner[r * k + c] * x[n + c];
            }
        }
        y
    }

    /// The slice loops of `factor`, `band_solve` and `mul` give the textbook loops' results bit
    /// for bit (the same operations in the same order) on random indefinite bordered bands of
    /// several bandwidths, including rows shorter than the band (the first bw rows) and a
    /// bandwidth as wide as the matrix; and their inertia and solution match a dense
    /// eigen-decomposition.
    #[test]
    fn slice_loops_reproduce_the_textbook_elimination_bit_for_bit() {
        for (n, bw, k, shift) in [
            (40, 1, 0, 2.0),
            (60, 7, 2, 0.5),
            (80, 16, 0, 1.0),
            (50, 16, 3, -1.0),
            (9, 8, 1, 0.0),
            (30, 29, 0, 0.3),
        ] {
            let (a, dense) = sample(n, bw, k, shift);
            let fac = a.factor().expect("non-singular");
            let (l, d, negative) = textbook(&a).expect("non-singular");
            assert_eq!(fac.l, l, "n {n} bw {bw}");
            assert_eq!(fac.d, d, "n {n} bw {bw}");
            assert_eq!(fac.band_negative, negative);
            let eig = dense.clone().symmetric_eigen();
            let want = eig.eigenvalues.iter().filter(|v| **v < 0.0).count();
            assert_eq!(fac.negative_eigenvalues(), want, "n {n} bw {bw} k {k}");
            let x: Vec<f64> = (0..n + k).map(|i| (0.7 * i as f64).cos() - 0.2).collect();
            let y = a.mul(&x);
            assert_eq!(y, textbook_mul(&a, &x));
            let mut got = x[..n].to_vec();
            fac.band_solve(&mut got);
            let mut want_solve = x[..n].to_vec();
            textbook_solve(&l, &d, bw, &mut want_solve);
            assert_eq!(got, want_solve);
            // The two-vector passes give each vector the bits of the one-vector passes.
            let z: Vec<f64> = (0..n + k).map(|i| (1.3 * i as f64).sin()).collect();
            let (py, pz) = a.mul_pair(&x, &z);
            assert_eq!(
                (&py[..], &pz[..]),
                (&y[..], &a.mul(&z)[..]),
                "n {n} bw {bw} k {k}"
            );
            let (mut s1, mut s2) = (y.clone(), z.clone());
            fac.solve_pair_in_place(&mut s1, &mut s2);
            let (mut w1, mut w2) = (y.clone(), z.clone());
            fac.solve_in_place(&mut w1);
            fac.solve_in_place(&mut w2);
            assert_eq!((s1, s2), (w1, w2), "n {n} bw {bw} k {k}");
            let mut sol = y.clone();
            fac.solve_in_place(&mut sol);
            let cond = eig.eigenvalues.amax()
                / eig.eigenvalues.iter().fold(f64::MAX, |m, v| m.min(v.abs()));
            for i in 0..n + k {
                assert!(
                    (sol[i] - x[i]).abs() <= 1e3 * cond * f64::EPSILON,
                    "n {n} bw {bw}: solve {i}: {} vs {} (cond {cond:e})",
                    sol[i],
                    x[i]
                );
            }
        }
    }

    #[test]
    fn a_zero_pivot_is_reported() {
        let mut a = BorderedBand::zeros(3, 1, 0);
        a.add(0, 0, 1.0);
        a.add(1, 0, 1.0);
        a.add(0, 1, 1.0);
        a.add(1, 1, 1.0);
        a.add(2, 2, 1.0);
        assert!(a.factor().is_none());
    }
}
