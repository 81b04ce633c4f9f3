//! Friction cones: the directions a frictional point contact can push along.

use crate::parametric::cross;
use crate::{GeomError, Vec2};

/// The friction cone at a contact: apex at the contact, axis along the inward normal,
/// half-angle atan μ (Coulomb friction with coefficient μ).
///
/// ```
/// use grasp_geom::{FrictionCone, Vec2};
/// let cone = FrictionCone::new(Vec2::zeros(), Vec2::new(0.0, 1.0), 1.0)?;
/// assert!((cone.half_angle() - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
/// assert!(cone.contains(&Vec2::new(0.5, 1.0)));
/// assert!(!cone.contains(&Vec2::new(1.5, 1.0)));
/// # Ok::<(), grasp_geom::GeomError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionCone {
    apex: Vec2,
    axis: Vec2,
    half_angle: f64,
}

impl FrictionCone {
    /// The cone at `apex` opening along `inward_normal` (normalised here) with coefficient `mu`.
    ///
    /// # Errors
    /// [`GeomError::InvalidFriction`] when `mu` is negative or not finite;
    /// [`GeomError::NonFinitePoint`] for a non-finite apex; [`GeomError::InvalidParameter`]
    /// when the normal is zero or not finite.
    ///
    /// ```
    /// use grasp_geom::{FrictionCone, Vec2};
    /// // μ = 1: a half-angle of 45° about the normal.
    /// let cone = FrictionCone::new(Vec2::zeros(), Vec2::new(0.0, 2.0), 1.0)?;
    /// assert!((cone.half_angle() - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
    /// assert!(cone.contains(&Vec2::new(0.5, 1.0)));
    /// assert!(!cone.contains(&Vec2::new(1.0, 0.5)));
    /// // The margin is the angle left to the edge: 45° along the axis.
    /// assert!((cone.margin(&Vec2::new(0.0, 1.0)) - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
    /// assert!(FrictionCone::new(Vec2::zeros(), Vec2::zeros(), 1.0).is_err());
    /// # Ok::<(), grasp_geom::GeomError>(())
    /// ```
    pub fn new(apex: Vec2, inward_normal: Vec2, mu: f64) -> Result<Self, GeomError> {
        let half_angle = half_angle_of(mu)?;
        if !(apex.x.is_finite() && apex.y.is_finite()) {
            return Err(GeomError::NonFinitePoint { index: 0 });
        }
        let len = inward_normal.norm();
        if !(len.is_finite() && len > 0.0) {
            return Err(GeomError::InvalidParameter {
                name: "inward normal length",
                value: len,
            });
        }
        Ok(Self {
            apex,
            axis: inward_normal / len,
            half_angle,
        })
    }

    /// The apex (the contact point).
    pub fn apex(&self) -> Vec2 {
        self.apex
    }

    /// The unit axis (inward normal).
    pub fn axis(&self) -> Vec2 {
        self.axis
    }

    /// Half-angle atan μ, in `[0, π/2)`.
    pub fn half_angle(&self) -> f64 {
        self.half_angle
    }

    /// Whether `direction` (from the apex, any length) lies in the closed cone.
    ///
    /// A zero or non-finite direction is in no cone.
    pub fn contains(&self, direction: &Vec2) -> bool {
        self.margin(direction) >= 0.0
    }

    /// Angular margin in radians: half-angle minus the angle between `direction` and the axis.
    ///
    /// Non-negative exactly inside the cone; `−π` for a zero or non-finite direction (it has no
    /// direction, so it is treated as far outside), never NaN.
    pub fn margin(&self, direction: &Vec2) -> f64 {
        angular_margin(&self.axis, direction, self.half_angle)
    }

    /// Unit edge directions `(right, left)`: the axis rotated clockwise, respectively
    /// counter-clockwise, by the half-angle.
    pub fn edges(&self) -> (Vec2, Vec2) {
        let (s, c) = self.half_angle.sin_cos();
        let a = self.axis;
        let right = Vec2::new(c * a.x + s * a.y, -s * a.x + c * a.y);
        let left = Vec2::new(c * a.x - s * a.y, s * a.x + c * a.y);
        (right, left)
    }
}

/// atan μ after validating μ.
pub(crate) fn half_angle_of(mu: f64) -> Result<f64, GeomError> {
    if mu.is_finite() && mu >= 0.0 {
        Ok(mu.atan())
    } else {
        Err(GeomError::InvalidFriction { mu })
    }
}

/// `half_angle − ∠(axis, direction)`, with the angle from `atan2` (accurate near 0 and π).
pub(crate) fn angular_margin(axis: &Vec2, direction: &Vec2, half_angle: f64) -> f64 {
    let along = axis.dot(direction);
    let across = cross(axis, direction);
    if !(along.is_finite() && across.is_finite()) || (along == 0.0 && across == 0.0) {
        return -std::f64::consts::PI;
    }
    half_angle - across.atan2(along).abs()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn edges_are_unit_and_on_the_boundary() {
        let n = Vec2::new(0.3, -0.7);
        let cone = FrictionCone::new(Vec2::new(1.0, 2.0), n, 0.4).unwrap();
        let (r, l) = cone.edges();
        assert!((r.norm() - 1.0).abs() < 1e-15 && (l.norm() - 1.0).abs() < 1e-15);
        assert!(cone.margin(&r).abs() < 1e-15 && cone.margin(&l).abs() < 1e-15);
        // Right edge is clockwise from the axis: axis × right < 0.
        assert!(cross(&cone.axis(), &r) < 0.0 && cross(&cone.axis(), &l) > 0.0);
        assert!((cross(&r, &l) - (2.0 * cone.half_angle()).sin()).abs() < 1e-15);
    }

    #[test]
    fn margin_is_signed_angle_distance() {
        let cone = FrictionCone::new(Vec2::zeros(), Vec2::new(0.0, 2.0), 3f64.sqrt()).unwrap();
        assert!((cone.half_angle() - PI / 3.0).abs() < 1e-15);
        assert!((cone.margin(&Vec2::new(0.0, 5.0)) - PI / 3.0).abs() < 1e-15);
        assert!((cone.margin(&Vec2::new(1.0, 0.0)) - (PI / 3.0 - FRAC_PI_2)).abs() < 1e-15);
        assert!((cone.margin(&Vec2::new(0.0, -1.0)) - (PI / 3.0 - PI)).abs() < 1e-15);
        assert_eq!(cone.margin(&Vec2::zeros()), -PI);
        assert_eq!(cone.margin(&Vec2::new(f64::NAN, 1.0)), -PI);
        assert!(!cone.contains(&Vec2::zeros()));
    }

    #[test]
    fn zero_friction_cone_is_the_normal_ray() {
        let cone = FrictionCone::new(Vec2::zeros(), Vec2::new(1.0, 0.0), 0.0).unwrap();
        assert!(cone.contains(&Vec2::new(2.0, 0.0)));
        assert!(!cone.contains(&Vec2::new(2.0, 1e-9)));
    }

    #[test]
    fn bad_inputs_are_typed_errors() {
        let n = Vec2::new(0.0, 1.0);
        for mu in [-0.1, f64::NAN, f64::INFINITY] {
            let e = FrictionCone::new(Vec2::zeros(), n, mu).unwrap_err();
            assert!(
                matches!(e, GeomError::InvalidFriction { .. }),
                "{mu}: {e:?}"
            );
        }
        assert!(matches!(
            FrictionCone::new(Vec2::zeros(), Vec2::zeros(), 1.0),
            Err(GeomError::InvalidParameter { .. })
        ));
        assert!(matches!(
            FrictionCone::new(Vec2::new(f64::INFINITY, 0.0), n, 1.0),
            Err(GeomError::NonFinitePoint { .. })
        ));
    }
}
