//! Types shared by both linear engines: material, contact model, compliance, the engine trait.

use grasp_geom::{Contour, GeomError, Vec2, cross};
use nalgebra::Matrix2;

/// Contacts closer than this fraction of the perimeter (in arc length) are coincident for
/// both engines ([`FemError::CoincidentContacts`]): below it the positions themselves, rounded
/// to f64, keep few digits of the arc between them, and no mesh resolves it.
pub const MIN_SEPARATION: f64 = 1e-9;

/// How the fingers hold the loop.
///
/// The one contact-model vocabulary of every layer: the nonlinear model's supports extend it,
/// the synthesis takes it, and the `grasp` command parses it (with the `clap` feature).
///
/// ```
/// use grasp_fem_linear::ContactModel;
/// assert_eq!(ContactModel::default(), ContactModel::Clamped);
/// assert_eq!(ContactModel::Point.name(), "point");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum ContactModel {
    /// The paper's (C1)+(C2): q fixed, the tangents at q and at p do not rotate.
    #[default]
    Clamped,
    /// Physical point contact: q fixed and its tangent held (this only removes the rigid
    /// rotation), the tangent at p free.
    Point,
}

impl ContactModel {
    /// Lower-case name, as used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ContactModel::Clamped => "clamped",
            ContactModel::Point => "point",
        }
    }
}

/// Which linear engine answers the compliance queries: the one engine vocabulary of every
/// layer (the synthesis parameters, the `grasp` command with the `clap` feature, the report).
///
/// ```
/// use grasp_fem_linear::{ContactModel, EngineKind, LinearEngine, Material};
/// use grasp_fem_linear::exact::ExactEngine;
/// use grasp_geom::{Circle, Contour, Vec2};
/// let ring = Contour::new(Circle::new(Vec2::zeros(), 0.01)?)?;
/// let engine = ExactEngine::new(ring, Material::new(1e6, 1e-4, 1e-4)?, ContactModel::Point)?;
/// assert_eq!(engine.kind(), EngineKind::Exact);
/// assert_eq!(EngineKind::Fem.name(), "fem");
/// # Ok::<(), grasp_fem_linear::FemError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum EngineKind {
    /// The exact curved-beam solution (module `exact`): no mesh, no discretisation error.
    #[default]
    Exact,
    /// Cubic B-spline finite elements (module `fem`).
    Fem,
}

impl EngineKind {
    /// Lower-case name, as used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            EngineKind::Exact => "exact",
            EngineKind::Fem => "fem",
        }
    }
}

/// Linear elastic material and rectangular cross-section (Poisson's ratio zero), SI units.
///
/// ```
/// use grasp_fem_linear::{FemError, Material};
/// // A 1 mm × 0.5 mm strip of a 2 MPa rubber.
/// let m = Material::new(2e6, 1e-3, 5e-4)?;
/// assert!((m.axial_stiffness() - 2e6 * 1e-3 * 5e-4).abs() < 1e-12);
/// // EI / EA = h² / 12 whatever E and w.
/// assert!((m.bending_stiffness() / m.axial_stiffness() - 5e-4_f64.powi(2) / 12.0).abs() < 1e-20);
/// // A constant that is not finite and positive is named in the error.
/// assert!(matches!(
///     Material::new(2e6, 0.0, 5e-4),
///     Err(FemError::InvalidMaterial { name: "width", .. })
/// ));
/// # Ok::<(), FemError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Material {
    /// Young's modulus E (Pa).
    pub youngs_modulus: f64,
    /// Cross-section width w (m), out of the plane.
    pub width: f64,
    /// Cross-section height h (m), in the plane of bending.
    pub height: f64,
}

impl Material {
    /// A validated material.
    ///
    /// # Errors
    /// [`FemError::InvalidMaterial`] unless every constant is finite and positive.
    ///
    /// ```
    /// let m = grasp_fem_linear::Material::new(1e6, 1e-4, 1e-4)?;
    /// assert!((m.bending_stiffness() - 1e6 * 1e-16 / 12.0).abs() < 1e-25);
    /// # Ok::<(), grasp_fem_linear::FemError>(())
    /// ```
    pub fn new(youngs_modulus: f64, width: f64, height: f64) -> Result<Self, FemError> {
        let m = Self {
            youngs_modulus,
            width,
            height,
        };
        m.validate()?;
        Ok(m)
    }

    /// Checks that every constant is finite and positive.
    ///
    /// # Errors
    /// [`FemError::InvalidMaterial`] naming the first bad constant.
    pub fn validate(&self) -> Result<(), FemError> {
        for (name, value) in [
            ("youngs_modulus", self.youngs_modulus),
            ("width", self.width),
            ("height", self.height),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(FemError::InvalidMaterial { name, value });
            }
        }
        Ok(())
    }

    /// Bending stiffness EI = E w h³ / 12 (N m²).
    pub fn bending_stiffness(&self) -> f64 {
        self.youngs_modulus * self.width * self.height.powi(3) / 12.0
    }

    /// Axial stiffness EA = E w h (N).
    pub fn axial_stiffness(&self) -> f64 {
        self.youngs_modulus * self.width * self.height
    }
}

/// Compliance of the squeezed contact p while q is held, in one contact model.
///
/// A force F applied at p (with the opposite reaction at q) displaces p by `δ_p = B F`.
/// The reaction couples are linear in F too: `M_q = couple_q · F`, `M_p = couple_p · F`
/// (N·m per N, counter-clockwise positive; `couple_p` is zero in the `Point` model).
///
/// ```
/// use grasp_fem_linear::Compliance;
/// use grasp_geom::Vec2;
/// use nalgebra::Matrix2;
/// // A compliance whose principal axes are x and y.
/// let b = |p: Vec2| Compliance {
///     s_q: 0.0,
///     s_p: 1.0,
///     q: Vec2::zeros(),
///     p,
///     matrix: Matrix2::new(2.0, 0.0, 0.0, 1.0),
///     couple_q: Vec2::zeros(),
///     couple_p: Vec2::zeros(),
/// };
/// // Squeezed along a principal axis, p moves along the squeeze: (G2) holds.
/// let along = b(Vec2::new(1.0, 0.0));
/// assert!((along.displacement(0.5) - Vec2::new(-1.0, 0.0)).norm() < 1e-15);
/// assert_eq!(along.g2_residual(), 0.0);
/// assert!(along.moves_toward_q());
/// // Squeezed at 45°, B u turns away from u: sin = 1/√10.
/// let oblique = b(Vec2::new(1.0, 1.0));
/// assert!((oblique.g2_sine().abs() - 1.0 / 10f64.sqrt()).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Compliance {
    /// Arc length of the still contact q.
    pub s_q: f64,
    /// Arc length of the squeezed contact p.
    pub s_p: f64,
    /// q = σ(s_q).
    pub q: Vec2,
    /// p = σ(s_p).
    pub p: Vec2,
    /// B (m/N), symmetric positive definite.
    pub matrix: Matrix2<f64>,
    /// Couple at q per unit force at p.
    pub couple_q: Vec2,
    /// Couple at p per unit force at p (zero in the `Point` model).
    pub couple_p: Vec2,
}

impl Compliance {
    /// Unit squeezing direction u = (q − p)/|q − p|.
    pub fn direction(&self) -> Vec2 {
        (self.q - self.p).normalize()
    }

    /// Displacement of p under the squeezing force of magnitude `force` along u.
    pub fn displacement(&self, force: f64) -> Vec2 {
        force * (self.matrix * self.direction())
    }

    /// The (G2) residual r = (B u) × u (m/N): zero exactly when u is an eigenvector of B.
    pub fn g2_residual(&self) -> f64 {
        let u = self.direction();
        cross(&(self.matrix * u), &u)
    }

    /// Dimensionless (G2) residual: the sine of the angle from u to B u.
    pub fn g2_sine(&self) -> f64 {
        let u = self.direction();
        let bu = self.matrix * u;
        cross(&bu, &u) / bu.norm()
    }

    /// Whether p moves toward q (δ_p · u > 0), as it must under a squeeze.
    pub fn moves_toward_q(&self) -> bool {
        self.direction().dot(&(self.matrix * self.direction())) > 0.0
    }
}

/// A linear engine: compliance of any finger pair of one shape, material and contact model.
///
/// ```
/// use grasp_fem_linear::exact::ExactEngine;
/// use grasp_fem_linear::fem::FemEngine;
/// use grasp_fem_linear::{ContactModel, LinearEngine, Material};
/// use grasp_geom::{Contour, Ellipse, Vec2};
/// let oval = Contour::new(Ellipse::new(Vec2::zeros(), 6e-3, 4e-3)?)?;
/// let m = Material::new(1e6, 1e-4, 1e-4)?;
/// let exact = ExactEngine::new(oval.clone(), m, ContactModel::Point)?;
/// let fem = FemEngine::new(oval, m, ContactModel::Point, 96)?;
/// // Either engine answers the same query; they agree within the sum of their stated bounds.
/// let l = exact.contour().perimeter();
/// let engines: [&dyn LinearEngine; 2] = [&exact, &fem];
/// let sines: Vec<f64> = engines
///     .iter()
///     .map(|e| e.compliance(0.1 * l, 0.6 * l).map(|c| c.g2_sine()))
///     .collect::<Result<_, _>>()?;
/// let bound = exact.g2_sine_error_bound() + fem.g2_sine_error_bound();
/// assert!((sines[0] - sines[1]).abs() <= bound, "{sines:?} {bound}");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub trait LinearEngine: Send + Sync {
    /// The shape (arc lengths refer to it).
    fn contour(&self) -> &Contour;
    /// The material.
    fn material(&self) -> &Material;
    /// The contact model.
    fn contact_model(&self) -> ContactModel;
    /// Which engine this is.
    fn kind(&self) -> EngineKind;
    /// Bound on the error of [`Compliance::g2_sine`] that this engine guarantees (used to tell a
    /// root from an identically vanishing residual).
    fn g2_sine_error_bound(&self) -> f64;
    /// Prepares the engine for one still contact q; the result answers many p cheaply.
    ///
    /// # Errors
    /// [`FemError`] for a non-finite `s_q` or a failed factorisation.
    fn fixed_finger(&self, s_q: f64) -> Result<Box<dyn FixedFinger + '_>, FemError>;
    /// Compliance of one pair.
    ///
    /// # Errors
    /// As [`LinearEngine::fixed_finger`], and [`FemError::CoincidentContacts`] when p = q.
    fn compliance(&self, s_q: f64, s_p: f64) -> Result<Compliance, FemError> {
        self.fixed_finger(s_q)?.compliance(s_p)
    }
}

/// An engine prepared for one still contact q.
///
/// ```
/// use grasp_fem_linear::exact::ExactEngine;
/// use grasp_fem_linear::{ContactModel, LinearEngine, Material};
/// use grasp_geom::{Contour, Ellipse, Vec2};
/// let oval = Contour::new(Ellipse::new(Vec2::zeros(), 6e-3, 4e-3)?)?;
/// let engine = ExactEngine::new(oval, Material::new(1e6, 1e-4, 1e-4)?, ContactModel::Clamped)?;
/// let l = engine.contour().perimeter();
/// // Prepared once for q, the finger answers every p as the one-pair query does.
/// let finger = engine.fixed_finger(0.2 * l)?;
/// for k in 1..8 {
///     let s_p = 0.2 * l + k as f64 * l / 8.0;
///     let (a, b) = (finger.compliance(s_p)?, engine.compliance(0.2 * l, s_p)?);
///     assert!((a.matrix - b.matrix).norm() <= 1e-12 * b.matrix.norm());
/// }
/// # Ok::<(), grasp_fem_linear::FemError>(())
/// ```
pub trait FixedFinger: Send + Sync {
    /// Arc length of q.
    fn s_q(&self) -> f64;
    /// Compliance of p = σ(s_p).
    ///
    /// # Errors
    /// [`FemError::CoincidentContacts`] when p = q, [`FemError::NonFinite`] for a bad `s_p`.
    fn compliance(&self, s_p: f64) -> Result<Compliance, FemError>;

    /// Compliance of p at point `k` of a grid of `m` evenly spaced arc lengths, where the caller
    /// has computed `s_p` = k L / m. An engine whose discretisation has these points as nodes
    /// answers from its node table (the FEM's uniform mesh when `m` is its element count);
    /// the default is [`FixedFinger::compliance`] at `s_p`. Both give the same compliance to
    /// rounding.
    ///
    /// # Errors
    /// As [`FixedFinger::compliance`].
    fn grid_compliance(&self, k: usize, m: usize, s_p: f64) -> Result<Compliance, FemError> {
        let _ = (k, m);
        self.compliance(s_p)
    }
}

/// Errors of the linear layer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FemError {
    /// A geometry error from `grasp-geom`.
    #[error(transparent)]
    Geom(#[from] GeomError),
    /// A material constant is not finite and positive.
    #[error("material constant {name} must be finite and positive, got {value}")]
    InvalidMaterial {
        /// Name of the constant.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A force magnitude is not finite and positive.
    #[error("force must be finite and positive, got {value}")]
    InvalidForce {
        /// The value given.
        value: f64,
    },
    /// An arc length or other scalar argument is NaN or infinite.
    #[error("{name} is not finite: {value}")]
    NonFinite {
        /// Name of the argument.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// The two contacts coincide (or are closer than the mesh can tell apart).
    #[error("contacts coincide: s_q = {s_q} m, s_p = {s_p} m")]
    CoincidentContacts {
        /// Arc length of q.
        s_q: f64,
        /// Arc length of p.
        s_p: f64,
    },
    /// The mesh has too few elements.
    #[error("{got} elements requested, at least {min} are needed")]
    TooFewElements {
        /// Number requested.
        got: usize,
        /// Minimum.
        min: usize,
    },
    /// A linear system that should be non-singular is singular to working precision.
    #[error("singular system: {what}")]
    Singular {
        /// Which system.
        what: &'static str,
    },
}

/// The (G2) offset of a displaced contact, one definition for every model:
/// cross(u, p̃ − p) / |pq| with u = (q − p)/|q − p| at rest. It has the sign of the sine of the
/// angle from u to the displacement δ_p = p̃ − p (positive when p moves to the left of u), and
/// 0 when p̃ is on the line pq. Points may be in any units (the ratio is dimensionless); 0 when
/// p = q.
///
/// ```
/// use grasp_fem_linear::g2_offset;
/// use grasp_geom::Vec2;
/// // p at the origin, q at (0, 2): u points up; p̃ moved left by 0.1 → offset +0.05.
/// let off = g2_offset(Vec2::zeros(), Vec2::new(0.0, 2.0), Vec2::new(-0.1, 0.3));
/// assert!((off - 0.05).abs() < 1e-15);
/// ```
pub fn g2_offset(p: Vec2, q: Vec2, p_tilde: Vec2) -> f64 {
    let pq = (q - p).norm();
    if !(pq > 0.0 && pq.is_finite()) {
        return 0.0;
    }
    cross(&((q - p) / pq), &(p_tilde - p)) / pq
}

/// Where a displaced contact p̃ lies relative to the segment pq: the three numbers (G2) is
/// judged by, in any model.
///
/// ```
/// use grasp_fem_linear::G2Measure;
/// use grasp_geom::Vec2;
/// // p at the origin, q at (0, 2); p̃ = (−0.1, 0.3).
/// let g = G2Measure::of(Vec2::zeros(), Vec2::new(0.0, 2.0), Vec2::new(-0.1, 0.3));
/// assert!((g.offset - 0.05).abs() < 1e-15);
/// assert!((g.along - 0.15).abs() < 1e-15);
/// assert!((g.sine - 0.1 / 0.1f64.hypot(0.3)).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct G2Measure {
    /// Sine of the angle from u = (q − p)/|q − p| to p̃ − p (0 when p̃ = p).
    pub sine: f64,
    /// [`g2_offset`]: signed distance of p̃ from the line pq, over |pq|.
    pub offset: f64,
    /// (p̃ − p)·u / |pq|: 0 at p, 1 at q; (G2) needs it in [0, 1).
    pub along: f64,
}

impl G2Measure {
    /// The measures of p̃ for the rest positions p and q (any one length unit).
    pub fn of(p: Vec2, q: Vec2, p_tilde: Vec2) -> Self {
        let pq = (q - p).norm();
        let u = (q - p) / pq;
        let d = p_tilde - p;
        let sine = if d.norm() > 0.0 {
            cross(&u, &d) / d.norm()
        } else {
            0.0
        };
        Self {
            sine,
            offset: g2_offset(p, q, p_tilde),
            along: d.dot(&u) / pq,
        }
    }
}

/// The factor on a linear solution's load at which it reaches the first of the bounds of
/// linear theory: largest strain `strain_limit`, largest rotation `rotation_limit`, |δ_p| equal
/// to `displacement_ratio` |pq|. `max_strain`, `max_rotation` and `displacement_p` are the
/// solution's (they scale with the load); `None` when no bound is ever reached.
///
/// ```
/// use grasp_fem_linear::linear_limit_factor;
/// use grasp_geom::Vec2;
/// // Strain 1e-3 at this load reaches 1e-2 at 10 times it, before the other two bounds.
/// let k = linear_limit_factor((1e-3, 1e-2), (1e-3, 0.1), Vec2::new(0.0, 1e-3), 1.0, 0.1);
/// assert_eq!(k, Some(10.0));
/// ```
pub fn linear_limit_factor(
    (max_strain, strain_limit): (f64, f64),
    (max_rotation, rotation_limit): (f64, f64),
    displacement_p: Vec2,
    pq: f64,
    displacement_ratio: f64,
) -> Option<f64> {
    let limit = [
        strain_limit / max_strain,
        rotation_limit / max_rotation,
        displacement_ratio * pq / displacement_p.norm(),
    ]
    .into_iter()
    .filter(|v| v.is_finite() && *v > 0.0)
    .fold(f64::INFINITY, f64::min);
    limit.is_finite().then_some(limit)
}
