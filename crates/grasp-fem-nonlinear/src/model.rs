//! The model: a loop, its material and support, and the linear FEM mesh it is discretised on,
//! built once and shared by every squeeze of the model.

use std::sync::Arc;

use grasp_fem_linear::fem::low_level::mesh::Mesh as FemMesh;
use grasp_fem_linear::{ContactModel, Material};
use grasp_geom::{Contour, CubicBSpline, Vec2};

use crate::error::NonlinearError;
use crate::squeeze::Squeeze;
use crate::strain::Bending;

/// How the fingers hold the loop in the nonlinear model: one of the linear layer's
/// [`ContactModel`]s, or the paper's Fig. 6 support that only the nonlinear model offers.
///
/// Every support fixes q (two scalar constraints, δ(q) = 0) and removes the rigid rotation with
/// one more scalar constraint; `Clamped` adds a fourth. In the nonlinear model:
/// - [`ContactModel::Clamped`], the paper's (C1)+(C2): the tangents at q and at p do not
///   rotate, r'(q) × t(q) = 0 and r'(p) × t(p) = 0 (both exactly linear in δ);
/// - [`ContactModel::Point`], physical point contact: q's tangent is held (r'(q) × t(q) = 0),
///   p's is free. The holding couple at q is the (G2) residual.
///
/// [`Support::Clamped`] and [`Support::Point`] name the first two (and match them in patterns).
///
/// ```
/// use grasp_fem_linear::ContactModel;
/// use grasp_fem_nonlinear::Support;
/// assert_eq!(Support::from(ContactModel::Point), Support::Point);
/// assert_eq!(Support::Point.contact_model(), Some(ContactModel::Point));
/// assert_eq!(Support::MeanRotation.contact_model(), None);
/// assert_eq!(Support::MeanRotation.name(), "mean_rotation");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Support {
    /// A contact model shared with the linear layer.
    Contact(ContactModel),
    /// Footnote 5 of the paper (its Fig. 6): both contact tangents free; rotation is removed by
    /// the mean-rotation (Tisserand) condition ∫ (σ − q) × δ ds = 0 about q.
    MeanRotation,
}

#[allow(non_upper_case_globals)]
impl Support {
    /// [`ContactModel::Clamped`]: both contact tangents held (the paper's).
    pub const Clamped: Support = Support::Contact(ContactModel::Clamped);
    /// [`ContactModel::Point`]: q's tangent held, p's free.
    pub const Point: Support = Support::Contact(ContactModel::Point);
}

impl Default for Support {
    fn default() -> Self {
        Support::Contact(ContactModel::default())
    }
}

impl From<ContactModel> for Support {
    fn from(m: ContactModel) -> Self {
        Support::Contact(m)
    }
}

impl Support {
    /// Lower-case name, as used in files and on the command line (the contact model's name
    /// for a contact model).
    pub fn name(self) -> &'static str {
        match self {
            Support::Contact(m) => m.name(),
            Support::MeanRotation => "mean_rotation",
        }
    }

    /// The linear layer's contact model this support is, if it is one.
    pub fn contact_model(self) -> Option<ContactModel> {
        match self {
            Support::Contact(m) => Some(m),
            Support::MeanRotation => None,
        }
    }
}

/// Serialised by name (`clamped`, `point`, `mean_rotation`), as before the contact models
/// were shared.
#[cfg(feature = "serde")]
impl serde::Serialize for Support {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

#[cfg(feature = "serde")]
impl<'de> serde::Deserialize<'de> for Support {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = <std::borrow::Cow<'de, str>>::deserialize(d)?;
        match name.as_ref() {
            "clamped" => Ok(Support::Clamped),
            "point" => Ok(Support::Point),
            "mean_rotation" => Ok(Support::MeanRotation),
            other => Err(serde::de::Error::unknown_variant(
                other,
                &["clamped", "point", "mean_rotation"],
            )),
        }
    }
}

/// A shape, a material and a mesh size: the nonlinear model of one loop.
#[derive(Debug, Clone)]
pub struct NonlinearModel {
    contour: Contour,
    material: Material,
    elements: usize,
    /// The FEM mesh of the contour, built once and shared by every squeeze.
    mesh: Arc<FemMesh>,
    /// Its curve in units of the perimeter, origin at σ(0).
    geometry: Arc<CubicBSpline>,
    support: Support,
    bending: Bending,
}

impl NonlinearModel {
    /// A model with `elements` finite elements and the default [`Bending::Objective`].
    ///
    /// Builds the FEM mesh of `contour` (the resampled curve) once; every
    /// [`NonlinearModel::squeeze`] only adds its contact knots and quadrature.
    ///
    /// # Errors
    /// [`NonlinearError::Fem`] for an invalid material or a resampled curve that is rejected
    /// (e.g. self-intersecting on a very coarse mesh), [`NonlinearError::TooFewElements`].
    ///
    /// ```
    /// use grasp_fem_linear::Material;
    /// use grasp_fem_nonlinear::{NewtonParams, NonlinearModel, Support};
    /// use grasp_geom::{Circle, Contour, Vec2};
    /// let ring = Contour::new(Circle::new(Vec2::zeros(), 4e-3)?)?;
    /// let material = Material::new(1e6, 1e-4, 1e-4)?;
    /// let model = NonlinearModel::new(ring, material, 64, Support::Point)?;
    /// let l = model.contour().perimeter();
    /// // Squeeze across a diameter with P R² / EI = 1.
    /// let force = material.bending_stiffness() / (4e-3f64).powi(2);
    /// let sol = model.squeeze(0.0, 0.5 * l)?.solve(force, &NewtonParams::default())?;
    /// assert!(sol.info.relative_residual <= 1e-10);
    /// // The loaded diameter shortens by 0.1669 R (planar elastica; linear theory: 0.1488 R).
    /// let shortening = (sol.p_tilde - sol.p).norm() / 4e-3;
    /// assert!((shortening / 0.1669 - 1.0).abs() < 5e-3, "{shortening}");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(
        contour: Contour,
        material: Material,
        elements: usize,
        support: Support,
    ) -> Result<Self, NonlinearError> {
        material.validate()?;
        if elements < crate::mesh::MIN_ELEMENTS {
            return Err(NonlinearError::TooFewElements {
                got: elements,
                min: crate::mesh::MIN_ELEMENTS,
            });
        }
        let mesh = Arc::new(FemMesh::new(&contour, elements)?);
        let geometry = Arc::new(mesh.spline_in_frame(contour.point(0.0), contour.perimeter())?);
        Ok(Self {
            contour,
            material,
            elements,
            mesh,
            geometry,
            support,
            bending: Bending::default(),
        })
    }

    /// The same model with another bending strain.
    pub fn with_bending(mut self, bending: Bending) -> Self {
        self.bending = bending;
        self
    }

    /// The shape.
    pub fn contour(&self) -> &Contour {
        &self.contour
    }

    /// The material.
    pub fn material(&self) -> &Material {
        &self.material
    }

    /// Number of elements.
    pub fn elements(&self) -> usize {
        self.elements
    }

    /// The contact model.
    pub fn support(&self) -> Support {
        self.support
    }

    /// The bending strain.
    pub fn bending(&self) -> Bending {
        self.bending
    }

    /// Prepares the squeeze with q = σ(s_q) held and p = σ(s_p) pushed toward q: builds the
    /// mesh, the constraints and the band layout once (the symbolic pass); every solve at any
    /// force reuses them.
    ///
    /// # Errors
    /// [`NonlinearError::NonFinite`], [`NonlinearError::CoincidentContacts`] when the contacts
    /// are closer than two elements.
    pub fn squeeze(&self, s_q: f64, s_p: f64) -> Result<Squeeze, NonlinearError> {
        Squeeze::new(
            SqueezeSetup {
                fem: Arc::clone(&self.mesh),
                geometry: Arc::clone(&self.geometry),
                origin: self.contour.point(0.0),
                support: self.support,
                bending: self.bending,
                material: self.material,
            },
            s_q,
            s_p,
            None,
        )
    }

    /// The FEM mesh of the contour (physical units), shared by every squeeze of the model.
    pub fn fem_mesh(&self) -> &FemMesh {
        &self.mesh
    }
}

/// What a squeeze needs of its model: the shared mesh and the mechanics.
#[derive(Debug, Clone)]
pub(crate) struct SqueezeSetup {
    pub(crate) fem: Arc<FemMesh>,
    pub(crate) geometry: Arc<CubicBSpline>,
    pub(crate) origin: Vec2,
    pub(crate) support: Support,
    pub(crate) bending: Bending,
    pub(crate) material: Material,
}
