//! A frame centred on a shape, so that where a shape lies never changes how it is computed.
//!
//! A shape measured by a robot comes in world coordinates: a 10 mm part may sit at x = 30 m.
//! Differences of such coordinates keep only the digits left after the offset, and every
//! computation that forms them (derivatives, areas, moments, stiffness) loses accuracy with the
//! offset, or, worse, never meets a tolerance that is relative to the shape's size. The layers
//! above are therefore given the shape in a [`CentredFrame`]: origin at the centre of the
//! shape's bounding box, axes unchanged, so coordinates are of the order of the shape's size.
//! The caller maps positions back to the world frame with [`CentredFrame::to_world`];
//! directions, lengths, arc lengths and curvatures are the same in both frames.

use crate::{GeomError, Vec2};

/// Fewest significant digits of the shape's size that its coordinates must carry: a shape
/// that spans fewer than `10^MIN_DIGITS` rounding steps (ulps) of its distance from the
/// origin is refused. A 10 mm part at 1000 km still keeps 8 digits.
pub const MIN_DIGITS: i32 = 4;

/// A translation of the plane that brings a shape's bounding box centre to the origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CentredFrame {
    origin: Vec2,
    size: f64,
}

impl CentredFrame {
    /// The frame of a point set (control points, samples): origin at the centre of the
    /// bounding box, `size` its larger side.
    ///
    /// # Errors
    /// [`GeomError::TooFewPoints`] for an empty set, [`GeomError::NonFinitePoint`] for a NaN or
    /// infinite coordinate (or a box too large to represent), [`GeomError::TooFarFromOrigin`]
    /// when the set spans fewer than `10^MIN_DIGITS` rounding steps of its distance from the
    /// origin (its coordinates then do not describe its shape).
    ///
    /// ```
    /// use grasp_geom::{CentredFrame, Vec2};
    /// let pts = [Vec2::new(30.0, 1.0), Vec2::new(30.01, 1.0), Vec2::new(30.0, 1.02)];
    /// let f = CentredFrame::of_points(&pts)?;
    /// let local = f.to_local(&pts[1]);
    /// assert!((local - Vec2::new(0.005, -0.01)).norm() < 1e-12);
    /// assert_eq!(f.to_world(&f.to_local(&pts[2])), pts[2]);
    /// # Ok::<(), grasp_geom::GeomError>(())
    /// ```
    pub fn of_points(points: &[Vec2]) -> Result<Self, GeomError> {
        if points.is_empty() {
            return Err(GeomError::TooFewPoints { got: 0, min: 1 });
        }
        if let Some(index) = points
            .iter()
            .position(|p| !(p.x.is_finite() && p.y.is_finite()))
        {
            return Err(GeomError::NonFinitePoint { index });
        }
        let (mut lo, mut hi) = (points[0], points[0]);
        for p in points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        // Halves first, so that neither the sum nor the difference overflows.
        let origin = lo * 0.5 + hi * 0.5;
        let extent = hi * 0.5 - lo * 0.5;
        let size = 2.0 * extent.x.max(extent.y);
        if !(origin.x.is_finite() && origin.y.is_finite() && size.is_finite()) {
            return Err(GeomError::NonFinitePoint { index: 0 });
        }
        let distance = origin.x.abs().max(origin.y.abs());
        if size <= 10f64.powi(MIN_DIGITS) * f64::EPSILON * distance {
            return Err(GeomError::TooFarFromOrigin { size, distance });
        }
        Ok(Self { origin, size })
    }

    /// A frame centred on `origin` (no scaling); `size` is only reported.
    pub fn at(origin: Vec2, size: f64) -> Self {
        Self { origin, size }
    }

    /// The world frame itself.
    pub fn identity() -> Self {
        Self {
            origin: Vec2::zeros(),
            size: 0.0,
        }
    }

    /// The frame's origin, in world coordinates.
    pub fn origin(&self) -> Vec2 {
        self.origin
    }

    /// The larger side of the bounding box the frame was built from.
    pub fn size(&self) -> f64 {
        self.size
    }

    /// A world point in this frame.
    pub fn to_local(&self, p: &Vec2) -> Vec2 {
        p - self.origin
    }

    /// A point of this frame in world coordinates.
    pub fn to_world(&self, p: &Vec2) -> Vec2 {
        p + self.origin
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn far_points_are_centred_exactly() {
        // Coordinates that are exact binary fractions: the subtraction is exact.
        let d = 1e9;
        let pts = [
            Vec2::new(d + 0.5, d - 0.25),
            Vec2::new(d - 0.5, d + 0.25),
            Vec2::new(d + 0.125, d),
        ];
        let f = CentredFrame::of_points(&pts).unwrap();
        assert_eq!(f.origin(), Vec2::new(d, d));
        assert_eq!(f.to_local(&pts[0]), Vec2::new(0.5, -0.25));
        assert_eq!(f.size(), 1.0);
    }

    #[test]
    fn degenerate_sets_are_typed_errors() {
        assert!(matches!(
            CentredFrame::of_points(&[]),
            Err(GeomError::TooFewPoints { .. })
        ));
        assert!(matches!(
            CentredFrame::of_points(&[Vec2::new(f64::NAN, 0.0)]),
            Err(GeomError::NonFinitePoint { index: 0 })
        ));
        let tiny = [Vec2::new(1e9, 0.0), Vec2::new(1e9 + 1e-6, 0.0)];
        assert!(matches!(
            CentredFrame::of_points(&tiny),
            Err(GeomError::TooFarFromOrigin { .. })
        ));
        let huge = [Vec2::new(-1.7e308, 0.0), Vec2::new(1.7e308, 1.0)];
        assert!(matches!(
            CentredFrame::of_points(&huge),
            Err(GeomError::NonFinitePoint { .. })
        ));
    }
}
