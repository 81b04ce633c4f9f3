//! The typed error of the geometry layer.

/// Everything that can be wrong with a curve, a point list or a friction coefficient.
///
/// Each variant carries the offending index or value so that a caller (or the `grasp`
/// command) can say exactly what and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GeomError {
    /// A point list is shorter than the curve type needs.
    #[error("{got} points given, at least {min} are needed")]
    TooFewPoints {
        /// Number of points supplied.
        got: usize,
        /// Minimum number the construction needs.
        min: usize,
    },
    /// A coordinate or scalar parameter is NaN or infinite.
    #[error("point {index} has a coordinate that is NaN or infinite")]
    NonFinitePoint {
        /// Index of the point in the list.
        index: usize,
    },
    /// Two consecutive points (cyclically) coincide.
    #[error("points {index} and {next} coincide")]
    RepeatedPoint {
        /// Index of the first point of the pair.
        index: usize,
        /// Index of the next point (cyclic).
        next: usize,
    },
    /// A scalar shape parameter (radius, semi-axis) is not finite and positive.
    #[error("{name} must be finite and positive, got {value}")]
    InvalidParameter {
        /// Name of the parameter.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// The curve has no length, or a point where its parametric speed vanishes.
    #[error("the curve is degenerate: zero speed near parameter u = {u}")]
    Degenerate {
        /// Curve parameter where the speed vanishes (approximately).
        u: f64,
    },
    /// The curve has zero (or non-finite) total length.
    #[error("the curve has zero or non-finite length ({length})")]
    ZeroLength {
        /// The computed length.
        length: f64,
    },
    /// The curve crosses itself.
    #[error("the curve intersects itself near arc lengths s = {s_a} and s = {s_b}")]
    SelfIntersecting {
        /// Arc length of the first crossing branch.
        s_a: f64,
        /// Arc length of the second crossing branch.
        s_b: f64,
    },
    /// The friction coefficient is negative or not finite.
    #[error("friction coefficient must be finite and non-negative, got {mu}")]
    InvalidFriction {
        /// The coefficient given.
        mu: f64,
    },
    /// An arc length or parameter argument is NaN or infinite.
    #[error("arc length argument is not finite: {value}")]
    NonFiniteArgument {
        /// The value given.
        value: f64,
    },
    /// A shape too small for its distance from the origin: its coordinates do not carry
    /// enough digits of it.
    #[error(
        "the shape (size {size:e}) is too small for its distance from the origin ({distance:e}): \
         its coordinates carry fewer than 4 significant digits of it"
    )]
    TooFarFromOrigin {
        /// Larger side of the bounding box.
        size: f64,
        /// Largest coordinate of the bounding box centre.
        distance: f64,
    },
    /// A fit cannot come within its tolerance of every point.
    #[error(
        "no fit with {control_points} control points comes within the tolerance {tolerance:e} \
         of every point (best: {best:e})"
    )]
    FitTolerance {
        /// Largest distance of a point from the least-smoothed fit.
        best: f64,
        /// The tolerance asked for.
        tolerance: f64,
        /// Control points of the fit.
        control_points: usize,
    },
}
