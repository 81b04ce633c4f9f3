//! Assembly of the periodic block-banded stiffness matrix K.

use nalgebra::{Matrix2, SMatrix};

use super::element::point_stiffness;
use super::mesh::Discretisation;

/// Largest block distance coupled by one cubic element (functions `j` and `j + 3`).
pub const BLOCK_BANDWIDTH: usize = 3;

/// A symmetric periodic block-banded matrix: blocks `K(j, j + d)` (2 × 2) for `d = 0..=3`,
/// indices modulo the number of blocks `m ≥ 7` (so the 7 blocks of a row are distinct).
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicBandMatrix {
    blocks: Vec<[Matrix2<f64>; BLOCK_BANDWIDTH + 1]>,
}

impl PeriodicBandMatrix {
    /// The zero matrix with `m` blocks.
    pub fn zeros(m: usize) -> Self {
        Self {
            blocks: vec![[Matrix2::zeros(); BLOCK_BANDWIDTH + 1]; m],
        }
    }

    /// Number of 2 × 2 blocks per row (half the size).
    pub fn n_blocks(&self) -> usize {
        self.blocks.len()
    }

    /// Block (i, j); zero unless the cyclic distance is at most [`BLOCK_BANDWIDTH`].
    pub fn block(&self, i: usize, j: usize) -> Matrix2<f64> {
        let m = self.blocks.len();
        let d = (j + m - i % m) % m;
        if d <= BLOCK_BANDWIDTH {
            self.blocks[i % m][d]
        } else if m - d <= BLOCK_BANDWIDTH {
            self.blocks[j % m][m - d].transpose()
        } else {
            Matrix2::zeros()
        }
    }

    /// Scalar entry (a, b) of the 2m × 2m matrix.
    pub fn entry(&self, a: usize, b: usize) -> f64 {
        self.block(a / 2, b / 2)[(a % 2, b % 2)]
    }

    /// The scalar lower band, `band[a][d] = K(a, a − d mod 2m)` for `d = 0..=7`, read once so
    /// that a factorisation per q needs no block look-ups ([`lower_band_entry`]).
    pub(crate) fn lower_band(&self) -> Vec<[f64; 8]> {
        let n = 2 * self.blocks.len();
        (0..n)
            .map(|a| std::array::from_fn(|d| self.entry(a, (a + n - d) % n)))
            .collect()
    }

    /// Adds an 8 × 8 element matrix on blocks `first .. first + 3` (cyclic).
    pub fn add_local(&mut self, first: usize, local: &SMatrix<f64, 8, 8>) {
        let m = self.blocks.len();
        for a in 0..4 {
            for b in a..4 {
                let blk = local.fixed_view::<2, 2>(2 * a, 2 * b).into_owned();
                self.blocks[(first + a) % m][b - a] += blk;
            }
        }
    }

    /// y = K x.
    pub fn mul_vec(&self, x: &[f64]) -> Vec<f64> {
        let m = self.blocks.len();
        let mut y = vec![0.0; 2 * m];
        for i in 0..m {
            for d in 0..=BLOCK_BANDWIDTH {
                let j = (i + d) % m;
                let blk = self.blocks[i][d];
                let xj = nalgebra::Vector2::new(x[2 * j], x[2 * j + 1]);
                let yi = blk * xj;
                y[2 * i] += yi.x;
                y[2 * i + 1] += yi.y;
                if d > 0 {
                    let xi = nalgebra::Vector2::new(x[2 * i], x[2 * i + 1]);
                    let yj = blk.transpose() * xi;
                    y[2 * j] += yj.x;
                    y[2 * j + 1] += yj.y;
                }
            }
        }
        y
    }

    /// ½ xᵀ K x.
    pub fn energy(&self, x: &[f64]) -> f64 {
        0.5 * self
            .mul_vec(x)
            .iter()
            .zip(x)
            .map(|(a, b)| a * b)
            .sum::<f64>()
    }

    /// The dense 2m × 2m matrix (tests and the dense reference).
    #[cfg(feature = "faer")]
    pub fn to_dense(&self) -> faer::Mat<f64> {
        let n = 2 * self.blocks.len();
        faer::Mat::from_fn(n, n, |a, b| self.entry(a, b))
    }
}

/// Scalar entry (a, b) of K from its [`PeriodicBandMatrix::lower_band`] (equal to
/// [`PeriodicBandMatrix::entry`]: K is stored symmetric, and zero beyond scalar distance 7).
pub(crate) fn lower_band_entry(band: &[[f64; 8]], a: usize, b: usize) -> f64 {
    let n = band.len();
    let d = (a + n - b) % n;
    if d < 8 {
        band[a][d]
    } else if n - d < 8 {
        band[b][n - d]
    } else {
        0.0
    }
}

/// Assembles K of energy (4) in dimensionless units: lengths over `length_scale`, stiffness
/// over EI, so that `axial_ratio = EA L² / EI` (= 12 L²/h²) is the only parameter.
pub fn assemble_stiffness(
    disc: &Discretisation,
    axial_ratio: f64,
    length_scale: f64,
) -> PeriodicBandMatrix {
    let mut k = PeriodicBandMatrix::zeros(disc.n_blocks());
    for el in disc.elements() {
        let mut local = SMatrix::<f64, 8, 8>::zeros();
        for q in &disc.points()[el.points.clone()] {
            local += point_stiffness(q, axial_ratio, 1.0, length_scale);
        }
        k.add_local(el.first, &local);
    }
    k
}
