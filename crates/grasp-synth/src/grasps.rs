//! What a synthesis finds: grasps, the rows and regions of degenerate grasps, and the
//! graspable segment pairs with their chart points.
//!
//! Plain data shared by the sweep, the tracer and the atlases; it depends on no other module of
//! the crate, so each of them builds on it without a cycle.

use grasp_fem_linear::ContactModel;
use grasp_geom::{ArcInterval, Vec2};

/// One squeeze grasp G(p, q): (G1) and (G2) hold, p refined in continuous arc length.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Grasp {
    /// Index i of the still-finger placement s_q = i L / N.
    pub finger: usize,
    /// Arc length of the still finger q.
    pub s_q: f64,
    /// Arc length of the squeezing finger p (a root of the (G2) residual, to the tolerance).
    pub s_p: f64,
    /// q = σ(s_q).
    pub q: Vec2,
    /// p = σ(s_p).
    pub p: Vec2,
    /// Unit principal direction of the compliance B at p closest to u = (q − p)/|q − p|; at a
    /// grasp it equals u to the root tolerance.
    pub direction: Vec2,
    /// Eigenvalue of B along `direction` (m/N).
    pub compliance: f64,
    /// p̃ − p under the atlas force (m).
    pub displacement: Vec2,
    /// Friction margin at p (as `grasp_geom` defines it; non-negative where (G1) holds).
    pub margin_p: f64,
    /// Friction margin at q.
    pub margin_q: f64,
    /// Slope d(g2_sine)/d(s_p / L) of the residual across the root: its conditioning. The
    /// root's position is uncertain by about the engine's error bound over this slope (times L).
    pub residual_slope: f64,
    /// The contact model.
    pub model: ContactModel,
}

impl Grasp {
    /// p̃ = p + displacement, the displaced squeezing contact; it lies on segment pq.
    ///
    /// ```
    /// use grasp_fem_linear::{ContactModel, Material};
    /// use grasp_geom::{Contour, Ellipse, Vec2, cross};
    /// use grasp_synth::{AtlasParams, GraspAtlas};
    /// let oval = Contour::new(Ellipse::new(Vec2::zeros(), 6e-3, 4e-3)?)?;
    /// let material = Material::new(1e6, 1e-4, 1e-4)?;
    /// let atlas = GraspAtlas::compute(&oval, &material, 0.8, ContactModel::Point,
    ///     &AtlasParams::with_fingers(32))?;
    /// assert!(!atlas.grasps.is_empty());
    /// // (G2): p̃ lies on segment pq, between p and q.
    /// for g in &atlas.grasps {
    ///     let (pq, pd) = (g.q - g.p, g.displaced() - g.p);
    ///     assert!(cross(&pq, &pd).abs() <= 1e-9 * pq.norm() * pd.norm(), "{g:?}");
    ///     assert!(pd.dot(&pq) > 0.0 && pd.norm() < pq.norm());
    /// }
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn displaced(&self) -> Vec2 {
        self.p + self.displacement
    }
}

/// One still finger's slice of a degenerate region: every p on `p_arc` forms a grasp with q.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RegionRow {
    /// Index i of the still-finger placement.
    pub finger: usize,
    /// Arc length of q.
    pub s_q: f64,
    /// The p where the residual vanishes identically (bounds to the root tolerance).
    pub p_arc: ArcInterval,
}

/// A degenerate graspable region: a connected set of placements where the (G2) residual
/// vanishes identically (a circle in the `Clamped` model), reported by its bounds.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GraspRegion {
    /// Arc of the still fingers involved.
    pub q_arc: ArcInterval,
    /// Smallest arc holding every p of the region.
    pub p_arc: ArcInterval,
    /// The region's rows, one per still finger, by finger index.
    pub rows: Vec<RegionRow>,
}

/// One point of the chart.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ChartPoint {
    /// Arc length of q (the function's argument t).
    pub s_q: f64,
    /// Arc length of p = ω(t).
    pub s_p: f64,
}

/// A maximal pair of graspable segments (Section IV-B): one connected curve of the zero set of
/// the (G2) residual in the (s_q, s_p) chart. Wherever the still finger is placed on `q_arc`,
/// some squeezing finger on `p_arc` forms a grasp with it, and every p on `p_arc` has a partner
/// q on `q_arc` (the curve is continuous).
///
/// The paper's ω(t) is a function of the still finger's position; a curve with `folds` > 0
/// turns back in s_q (two grasps of the same still finger on one curve), so ω is single-valued
/// only between consecutive folds: split `omega` where consecutive points have the same s_q
/// (a fold between two fingers shows as two consecutive points of one finger) to get the
/// single-valued pieces. See `docs/mechanics.md`, section 5.4.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SegmentPair {
    /// The still finger's segment [t_a, t_b]: the arc the curve covers in s_q (grid resolution
    /// L / N); the whole loop if the curve winds around it.
    pub q_arc: ArcInterval,
    /// The squeezing finger's segment: the arc the curve covers in s_p (unwrapped along the
    /// curve); the whole loop if it winds around it.
    pub p_arc: ArcInterval,
    /// The grasps of the curve (one per crossing of a still finger's grid row), in order along
    /// the curve. A curve without folds runs in order of increasing s_q; otherwise its first
    /// step between fingers increases s_q.
    pub omega: Vec<ChartPoint>,
    /// Indices into [`GraspAtlas::grasps`](crate::GraspAtlas::grasps), in the same order as `omega`. Each grasp belongs to
    /// exactly one segment pair.
    pub grasps: Vec<usize>,
    /// Whether the curve returns to its start (a closed curve of the chart; with `q_arc` the
    /// whole loop, ω is defined for every q).
    pub closed: bool,
    /// Turning points of the curve in s_q (each where it re-crosses the same still finger's
    /// row), counted along the whole curve including the closing link; 0 means ω is a
    /// function of s_q, a closed oval has 2.
    #[cfg_attr(feature = "serde", serde(default))]
    pub folds: usize,
}
