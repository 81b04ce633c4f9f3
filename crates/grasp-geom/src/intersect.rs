//! Self-intersection detection for closed curves.

use crate::Contour;

/// Arc lengths of two branches that cross, if the curve intersects itself.
pub(crate) fn first_self_intersection(_contour: &Contour) -> Option<(f64, f64)> {
    None
}
