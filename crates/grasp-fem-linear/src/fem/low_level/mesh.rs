//! The finite-element mesh: the resampled middle curve, its displacement space with contact
//! knots, element quadrature points carrying geometry, and constraint/load rows at curve points.
//!
//! This module is the stable interface that the nonlinear FEM (`grasp-fem-nonlinear`) builds
//! on. Conventions (see `docs/mechanics.md` §2):
//! - The mesh with N elements is the uniform periodic cubic B-spline with N control points that
//!   interpolates N points of the user's curve evenly spaced in arc length (`σ_h(k) = σ(k L/N)`);
//!   its parameter u runs over `[0, N)` and node k is the curve point at `u = k`.
//! - Degrees of freedom are Cartesian displacement vectors `δ_j` of the basis functions of a
//!   [`PeriodicBasis`]; `δ(u) = Σ_j b_j(u) δ_j`. Dof block j occupies entries `2j, 2j+1`.
//! - Loads and constraints act at curve points through the basis functions ([`ValueRow`],
//!   [`RotationRow`]), never at control points.
//! - A contact gets a knot of multiplicity 2 (the moment may jump) or 3 (the membrane strain
//!   may jump as well, the rotation's continuity then being a constraint) ([`ContactKnot`]);
//!   the geometry is the uniform spline whatever the displacement knots.

use grasp_geom::{Contour, CubicBSpline, CurveJet, CurvePoint, ParametricCurve, Vec2};

use super::basis::{BasisEval, PeriodicBasis};
use crate::FemError;

/// Smallest number of elements of a mesh.
pub const MIN_ELEMENTS: usize = 8;

/// A contact knot closer than this (in the mesh parameter, i.e. in elements) to an integer knot
/// replaces that knot instead of being inserted beside it, so that no knot interval is shorter
/// than this fraction of an element (short intervals would make the stiffness ill-conditioned).
pub const KNOT_MERGE_DISTANCE: f64 = 0.2;

/// The resampled middle curve: a uniform periodic cubic B-spline with N control points.
#[derive(Debug, Clone)]
pub struct Mesh {
    contour: Contour,
    n_elements: usize,
    user_perimeter: f64,
    /// The user's curve points the mesh interpolates (node k is `samples[k]`).
    samples: Vec<Vec2>,
    /// Mesh arc length of node k, k = 0..=N.
    node_arc_lengths: Vec<f64>,
}

impl Mesh {
    /// The mesh with `n_elements` elements of the user's curve.
    ///
    /// # Errors
    /// [`FemError::TooFewElements`] below [`MIN_ELEMENTS`]; [`FemError::Geom`] if the resampled
    /// spline is rejected (e.g. self-intersecting on a very coarse mesh).
    ///
    /// ```
    /// use grasp_fem_linear::fem::low_level::mesh::Mesh;
    /// use grasp_geom::{Contour, Ellipse, Vec2};
    /// let user = Contour::new(Ellipse::new(Vec2::zeros(), 2.0, 1.0)?)?;
    /// let mesh = Mesh::new(&user, 64)?;
    /// assert_eq!(mesh.n_elements(), 64);
    /// // Node k is the user's curve point at arc length k L / N.
    /// let l = user.perimeter();
    /// assert!((mesh.point_at_param(5.0).position - user.point(5.0 * l / 64.0)).norm() < 1e-12);
    /// assert!((mesh.contour().perimeter() / l - 1.0).abs() < 1e-4); // O(h⁴) geometry error
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(user: &Contour, n_elements: usize) -> Result<Self, FemError> {
        if n_elements < MIN_ELEMENTS {
            return Err(FemError::TooFewElements {
                got: n_elements,
                min: MIN_ELEMENTS,
            });
        }
        let samples = user.sample(n_elements);
        let spline = CubicBSpline::interpolating(&samples)?;
        let contour = Contour::new(spline)?;
        let node_arc_lengths = (0..=n_elements)
            .map(|k| {
                if k == n_elements {
                    contour.perimeter()
                } else {
                    contour.arc_length_at(k as f64)
                }
            })
            .collect();
        Ok(Self {
            contour,
            n_elements,
            user_perimeter: user.perimeter(),
            samples,
            node_arc_lengths,
        })
    }

    /// The mesh curve in another frame: the same interpolation of the same N points of the
    /// user's curve, each mapped to (x − `origin`) / `unit` before interpolating (so a shape
    /// far from the origin keeps its digits; the parameter u is unchanged).
    ///
    /// # Errors
    /// [`FemError::NonFinite`] when `unit` is not finite and positive; [`FemError::Geom`] when
    /// the mapped points do not form a spline (a non-finite `origin`).
    ///
    /// ```
    /// use grasp_fem_linear::fem::low_level::mesh::Mesh;
    /// use grasp_geom::{Contour, Ellipse, ParametricCurve, Vec2};
    /// let user = Contour::new(Ellipse::new(Vec2::new(1e3, 0.0), 2.0, 1.0)?)?;
    /// let mesh = Mesh::new(&user, 64)?;
    /// let origin = user.point(0.0);
    /// let local = mesh.spline_in_frame(origin, user.perimeter())?;
    /// let back = origin + user.perimeter() * local.jet(2.5).position;
    /// assert!((back - mesh.point_at_param(2.5).position).norm() < 1e-9);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn spline_in_frame(&self, origin: Vec2, unit: f64) -> Result<CubicBSpline, FemError> {
        if !(unit.is_finite() && unit > 0.0) {
            return Err(FemError::NonFinite {
                name: "frame unit",
                value: unit,
            });
        }
        let local: Vec<Vec2> = self.samples.iter().map(|p| (p - origin) / unit).collect();
        Ok(CubicBSpline::interpolating(&local)?)
    }

    /// The mesh curve (arc length s_h, frames, curvature of the discretised geometry).
    pub fn contour(&self) -> &Contour {
        &self.contour
    }

    /// Number of elements N (= control points of the geometry = knot spans).
    pub fn n_elements(&self) -> usize {
        self.n_elements
    }

    /// Perimeter of the user's curve the mesh was built from.
    pub fn user_perimeter(&self) -> f64 {
        self.user_perimeter
    }

    /// Mesh parameter u of the point that corresponds to arc length `s` of the user's curve:
    /// nodes map to nodes exactly, and between nodes mesh arc length is proportional to the
    /// user's (so the two differ by the O(h⁴) geometry error only).
    ///
    /// # Errors
    /// [`FemError::NonFinite`] for a NaN or infinite `s`.
    pub fn param_at_user_arc_length(&self, s: f64) -> Result<f64, FemError> {
        if !s.is_finite() {
            return Err(FemError::NonFinite {
                name: "arc length",
                value: s,
            });
        }
        let n = self.n_elements as f64;
        let x = s.rem_euclid(self.user_perimeter) / self.user_perimeter * n;
        let k = (x.floor() as usize).min(self.n_elements - 1);
        let frac = x - k as f64;
        let (a, b) = (self.node_arc_lengths[k], self.node_arc_lengths[k + 1]);
        let u = self.contour.param_at(a + frac * (b - a));
        // Keep the node exactly on its knot (param_at is accurate to ~1e-15 only).
        Ok(if frac == 0.0 { k as f64 } else { u })
    }

    /// Arc length on the user's curve of mesh parameter `u` (inverse of
    /// [`Mesh::param_at_user_arc_length`]).
    pub fn user_arc_length_at_param(&self, u: f64) -> f64 {
        let n = self.n_elements as f64;
        let u = u.rem_euclid(n);
        let k = (u.floor() as usize).min(self.n_elements - 1);
        let (a, b) = (self.node_arc_lengths[k], self.node_arc_lengths[k + 1]);
        let frac = if u == k as f64 {
            0.0
        } else {
            (self.contour.arc_length_at(u) - a) / (b - a)
        };
        (k as f64 + frac) * self.user_perimeter / n
    }

    /// Geometry (position, frame, curvature, speed) of the mesh curve at parameter `u`.
    pub fn point_at_param(&self, u: f64) -> CurvePoint {
        self.contour.at_param(u)
    }

    /// The displacement space without contact knots (the geometry's own space).
    pub fn uniform_basis(&self) -> PeriodicBasis {
        PeriodicBasis::uniform(self.n_elements)
    }

    /// The C¹ cubic space with a double knot at every node (u = 0, 1, …, N − 1): twice the
    /// dofs of [`Mesh::uniform_basis`], and the bending moment may jump at any node, so a
    /// contact at a node with a held tangent is represented exactly.
    pub fn hermite_basis(&self) -> PeriodicBasis {
        let knots: Vec<f64> = (0..self.n_elements)
            .flat_map(|k| [k as f64, k as f64])
            .collect();
        PeriodicBasis::from_knots(self.n_elements as f64, &knots)
            .expect("double integer knots form a valid periodic basis")
    }

    /// The displacement space with contact knots: each contact gets a knot of the requested
    /// multiplicity at its parameter, inserted between the integer knots, or replacing the
    /// nearest integer knot when closer than [`KNOT_MERGE_DISTANCE`].
    ///
    /// # Errors
    /// [`FemError::NonFinite`] for a bad parameter; [`FemError::CoincidentContacts`] when two
    /// contacts would share a knot (closer than the merge distance to the same knot, or equal).
    pub fn basis_with_contacts(&self, contacts: &[ContactKnot]) -> Result<PeriodicBasis, FemError> {
        self.basis_with_contacts_merging(contacts, KNOT_MERGE_DISTANCE)
    }

    /// As [`Mesh::basis_with_contacts`] with another merge distance (in elements, clamped to
    /// `[0, 0.5]`). At 0.5 every contact replaces its nearest integer knot, so the dimension is
    /// the same for every placement of the contacts (N plus the extra multiplicities) and no
    /// knot is ever inserted; at 0 a contact off a node is always inserted.
    ///
    /// # Errors
    /// As [`Mesh::basis_with_contacts`].
    ///
    /// ```
    /// use grasp_fem_linear::fem::low_level::mesh::{ContactKnot, Mesh};
    /// use grasp_geom::{Circle, Contour, Vec2};
    /// let mesh = Mesh::new(&Contour::new(Circle::new(Vec2::zeros(), 1.0)?)?, 16)?;
    /// let knot = |u| ContactKnot { u, multiplicity: 2 };
    /// // The contact at 3.45 moves the knot at 3 and gets a second copy: 17 functions.
    /// let b = mesh.basis_with_contacts_merging(&[knot(3.45)], 0.5)?;
    /// assert_eq!(b.dim(), 17);
    /// assert!(!b.knots().contains(&3.0));
    /// // With the default merge distance it is inserted beside the knot at 3: 18 functions.
    /// assert_eq!(mesh.basis_with_contacts(&[knot(3.45)])?.dim(), 18);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn basis_with_contacts_merging(
        &self,
        contacts: &[ContactKnot],
        merge_distance: f64,
    ) -> Result<PeriodicBasis, FemError> {
        let merge_distance = if merge_distance.is_nan() {
            KNOT_MERGE_DISTANCE
        } else {
            merge_distance.clamp(0.0, 0.5)
        };
        let n = self.n_elements;
        let period = n as f64;
        // One entry per integer knot (possibly moved) plus inserted ones: (position, multiplicity).
        let mut knots: Vec<(f64, usize)> = (0..n).map(|k| (k as f64, 1)).collect();
        let mut moved = vec![false; n];
        let mut inserted: Vec<(f64, usize)> = Vec::new();
        for c in contacts {
            if !c.u.is_finite() {
                return Err(FemError::NonFinite {
                    name: "contact parameter",
                    value: c.u,
                });
            }
            let u = c.u.rem_euclid(period);
            let mult = c.multiplicity.clamp(1, super::basis::MAX_MULTIPLICITY);
            let nearest = u.round();
            let k = (nearest as usize) % n;
            if (u - nearest).abs() <= merge_distance {
                if moved[k] {
                    return Err(FemError::CoincidentContacts {
                        s_q: knots[k].0,
                        s_p: u,
                    });
                }
                moved[k] = true;
                knots[k] = (u, mult);
            } else {
                if inserted.iter().any(|&(v, _)| v == u) {
                    return Err(FemError::CoincidentContacts { s_q: u, s_p: u });
                }
                inserted.push((u, mult));
            }
        }
        let mut flat = Vec::with_capacity(n + 2 * contacts.len());
        for &(u, m) in knots.iter().chain(inserted.iter()) {
            flat.extend(std::iter::repeat_n(u, m));
        }
        PeriodicBasis::from_knots(period, &flat).ok_or(FemError::Singular {
            what: "contact knots",
        })
    }

    /// Quadrature points of every element for a displacement space on this mesh.
    pub fn discretise(&self, basis: PeriodicBasis) -> Discretisation {
        Discretisation::new(self, basis, 1, QuadratureCuts::ArcLengthPieces, None)
    }

    /// As [`Mesh::discretise`] with the element intervals cut where `cuts` says (and at every
    /// displacement knot).
    pub fn discretise_with(&self, basis: PeriodicBasis, cuts: QuadratureCuts) -> Discretisation {
        Discretisation::new(self, basis, 1, cuts, None)
    }

    /// Identifies this mesh's geometry for [`Discretisation::with_basis`].
    fn key(&self) -> MeshKey {
        MeshKey {
            n_elements: self.n_elements,
            pieces: self.contour.pieces().len(),
            perimeter: self.contour.perimeter().to_bits(),
        }
    }

    /// As [`Mesh::discretise`] with every quadrature interval split into `splits` equal parts
    /// (a finer rule, to check that the default one already integrates to rounding).
    pub fn discretise_refined(&self, basis: PeriodicBasis, splits: usize) -> Discretisation {
        Discretisation::new(
            self,
            basis,
            splits.max(1),
            QuadratureCuts::ArcLengthPieces,
            None,
        )
    }
}

/// With [`QuadratureCuts::Spans`], how close (in elements) a displacement knot may come to a
/// geometry knot before the geometry knot is no longer a cut.
pub const SPAN_CUT_MERGE: f64 = 1e-12;

/// Where the element intervals of a [`Discretisation`] are cut, besides every displacement
/// knot (each interval gets the 8-point Gauss–Legendre rule).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum QuadratureCuts {
    /// At every piece of the curve's adaptive arc-length subdivision (each span at least
    /// halved): integrates the stiffness to rounding.
    #[default]
    ArcLengthPieces,
    /// At the geometry's knots (the integers) only, but not within [`SPAN_CUT_MERGE`] of a
    /// displacement knot: half the points or fewer, for integrands
    /// evaluated many times (a nonlinear energy at every Newton step); the rule is still exact
    /// for polynomials of degree 15 in u on each interval.
    Spans,
}

/// What ties a discretisation to the mesh it was built on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct MeshKey {
    n_elements: usize,
    pieces: usize,
    perimeter: u64,
}

/// A knot requested at a contact: multiplicity 2 lets the bending moment jump (a couple acts),
/// 3 lets the membrane strain jump as well (a force with a tangential component acts; the
/// caller then imposes the continuity of the rotation with [`Discretisation::rotation_row_left`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactKnot {
    /// Mesh parameter u of the contact.
    pub u: f64,
    /// Knot multiplicity, 1 to 3.
    pub multiplicity: usize,
}

/// One quadrature point of an element, with the geometry and the basis there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadraturePoint {
    /// Mesh parameter.
    pub u: f64,
    /// Quadrature weight times ds/du: `Σ weight f(u) ≈ ∫ f ds` over the mesh curve.
    pub weight: f64,
    /// Geometry of the mesh curve: position, t, n (inward), κ, κ' (per arc length), speed.
    pub geometry: CurvePoint,
    /// d(speed)/du, needed to turn u-derivatives into s-derivatives.
    pub speed_rate: f64,
    /// Dof block of the first of the four non-zero functions.
    pub first: usize,
    /// Values, first and second arc-length derivatives of the four functions.
    pub basis: [[f64; 4]; 3],
    /// Gauss weight in the parameter: `Σ param_weight f(u) ≈ ∫ f du` (`weight` is this times
    /// the speed).
    pub param_weight: f64,
    /// The mesh curve's jet (position and u-derivatives) at the point.
    pub jet: CurveJet,
    /// Derivatives 0..=3 with respect to u of the four functions (for models written in the
    /// mesh parameter).
    pub param_basis: [[f64; 4]; 4],
}

/// An element interval: a maximal parameter interval on which both geometry and displacement
/// are polynomial, split further where the arc-length quadrature of the curve needed it.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Start parameter.
    pub u0: f64,
    /// End parameter.
    pub u1: f64,
    /// Dof block of the first of the four functions non-zero here.
    pub first: usize,
    /// Range of this element's points in [`Discretisation::points`].
    pub points: std::ops::Range<usize>,
}

/// A displacement space on a mesh together with its quadrature.
///
/// The 8-point Gauss–Legendre rule runs on every piece of the curve's adaptive arc-length
/// subdivision (itself accurate to ~1e-13 for smooth integrands), further cut at every
/// displacement knot, so every integrand is smooth on each interval and integrated to rounding.
#[derive(Debug, Clone)]
pub struct Discretisation {
    basis: PeriodicBasis,
    elements: Vec<Element>,
    points: Vec<QuadraturePoint>,
    splits: usize,
    cuts: QuadratureCuts,
    mesh: MeshKey,
}

impl Discretisation {
    /// The quadrature of `basis` on `mesh`; elements of `previous` (a discretisation of the
    /// same mesh and splits) whose interval and local knots are unchanged are copied.
    fn new(
        mesh: &Mesh,
        basis: PeriodicBasis,
        splits: usize,
        cut_at: QuadratureCuts,
        previous: Option<&Discretisation>,
    ) -> Self {
        let previous =
            previous.filter(|d| d.splits == splits && d.cuts == cut_at && d.mesh == mesh.key());
        let mut reuse = previous.map(|d| (d, 0usize));
        let m = basis.dim() as isize;
        let contour = mesh.contour();
        let mut cuts: Vec<f64> = match cut_at {
            QuadratureCuts::ArcLengthPieces => contour.pieces().iter().map(|p| p.u0).collect(),
            QuadratureCuts::Spans => {
                // A geometry knot within SPAN_CUT_MERGE of a displacement knot is dropped: the
                // geometry is smooth enough across it, and an interval of 1e-14 would give the
                // basis derivatives no digits.
                let knots = basis.breakpoints();
                (0..mesh.n_elements)
                    .map(|k| k as f64)
                    .filter(|&k| {
                        let i = knots.partition_point(|&t| t < k);
                        let near = |j: usize| {
                            knots
                                .get(j)
                                .is_some_and(|&t| (t - k).abs() <= SPAN_CUT_MERGE)
                        };
                        !(near(i) || (i > 0 && near(i - 1)))
                    })
                    .collect()
            }
        };
        cuts.extend(basis.breakpoints());
        cuts.push(basis.period());
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        if splits > 1 {
            let coarse = std::mem::take(&mut cuts);
            for w in coarse.windows(2) {
                cuts.extend((0..splits).map(|i| w[0] + (w[1] - w[0]) * i as f64 / splits as f64));
            }
            cuts.push(basis.period());
        }
        let mut elements = Vec::with_capacity(cuts.len());
        let mut points = Vec::with_capacity(8 * cuts.len());
        for w in cuts.windows(2) {
            let (u0, u1) = (w[0], w[1]);
            if u1 <= u0 {
                continue;
            }
            let mid = 0.5 * (u0 + u1);
            let k = interval_index(&basis, mid);
            let start = points.len();
            if let Some((old, j)) = reuse.as_mut() {
                while *j < old.elements.len() && old.elements[*j].u0 < u0 {
                    *j += 1;
                }
                if let Some(e) = old.elements.get(*j).filter(|e| e.u0 == u0 && e.u1 == u1) {
                    // The four functions on an interval depend on the knots t_{k−2} … t_{k+3}
                    // only: where those are the same numbers, so is every point (bit for bit),
                    // up to the block index of the first function.
                    let ko = interval_index(&old.basis, mid);
                    let same = (-2..=3).all(|d| old.basis.knot(ko + d) == basis.knot(k + d));
                    if same {
                        let first = (k - 1).rem_euclid(m) as usize;
                        points.extend(
                            old.points[e.points.clone()]
                                .iter()
                                .map(|q| QuadraturePoint { first, ..*q }),
                        );
                        elements.push(Element {
                            u0,
                            u1,
                            first,
                            points: start..points.len(),
                        });
                        continue;
                    }
                }
            }
            let mut first = 0;
            for (u, wu) in grasp_geom::quadrature::gauss_legendre_on(u0, u1) {
                let jet = contour.curve().jet(u);
                // Arc length is not needed by the mechanics; the piece start is kept cheap.
                let geometry = contour.point_from_jet(f64::NAN, u, &jet);
                let v = geometry.speed;
                let speed_rate = jet.d1.dot(&jet.d2) / v;
                let e = basis.eval_on(k, u);
                first = e.first;
                let basis = arc_length_derivatives(&e, v, speed_rate);
                points.push(QuadraturePoint {
                    u,
                    weight: wu * v,
                    geometry: CurvePoint { s: 0.0, ..geometry },
                    speed_rate,
                    first,
                    basis,
                    param_weight: wu,
                    jet,
                    param_basis: e.ders,
                });
            }
            elements.push(Element {
                u0,
                u1,
                first,
                points: start..points.len(),
            });
        }
        Self {
            basis,
            elements,
            points,
            splits,
            cuts: cut_at,
            mesh: mesh.key(),
        }
    }

    /// The discretisation of another displacement space on the same mesh, equal bit for bit to
    /// [`Mesh::discretise`] (or [`Mesh::discretise_refined`] with this one's splits) of
    /// `basis`, but only the elements whose interval or nearby knots changed are computed
    /// again: moving one contact knot re-evaluates a few elements, not the whole loop. On
    /// another mesh than this one's everything is computed.
    ///
    /// ```
    /// use grasp_fem_linear::fem::low_level::mesh::{ContactKnot, Mesh};
    /// use grasp_geom::{Contour, Ellipse, Vec2};
    /// let mesh = Mesh::new(&Contour::new(Ellipse::new(Vec2::zeros(), 2.0, 1.0)?)?, 32)?;
    /// let at = |u| -> Result<_, grasp_fem_linear::FemError> {
    ///     mesh.basis_with_contacts(&[ContactKnot { u: 3.0, multiplicity: 2 }, ContactKnot { u, multiplicity: 2 }])
    /// };
    /// let before = mesh.discretise(at(14.5)?);
    /// let moved = before.with_basis(&mesh, at(20.25)?);
    /// assert_eq!(moved.points(), mesh.discretise(at(20.25)?).points());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_basis(&self, mesh: &Mesh, basis: PeriodicBasis) -> Discretisation {
        Discretisation::new(mesh, basis, self.splits, self.cuts, Some(self))
    }

    /// The displacement space.
    pub fn basis(&self) -> &PeriodicBasis {
        &self.basis
    }

    /// Number of dof blocks (2 scalar dofs each).
    pub fn n_blocks(&self) -> usize {
        self.basis.dim()
    }

    /// The element intervals, in increasing u.
    pub fn elements(&self) -> &[Element] {
        &self.elements
    }

    /// All quadrature points, element by element. (Their `geometry.s` is not filled in.)
    pub fn points(&self) -> &[QuadraturePoint] {
        &self.points
    }

    /// Displacement δ(u) from the dof vector (length `2 · n_blocks`).
    pub fn displacement(&self, dofs: &[f64], u: f64) -> Vec2 {
        self.value_row(u).apply(dofs)
    }

    /// Row giving δ(u) = Σ coeffs\[r\] δ_{first+r}.
    pub fn value_row(&self, u: f64) -> ValueRow {
        let e = self.basis.eval(u);
        ValueRow {
            first: e.first,
            coeffs: e.ders[0],
            n_blocks: self.basis.dim(),
        }
    }

    /// Row giving the tangent rotation at the curve point u: φ = n · dδ/ds (the paper's
    /// β' + κα, counter-clockwise positive on a counter-clockwise curve), on `mesh`'s geometry.
    pub fn rotation_row(&self, mesh: &Mesh, u: f64) -> RotationRow {
        let e = self.basis.eval(u);
        let g = mesh.point_at_param(u);
        let coeffs = std::array::from_fn(|r| g.normal * (e.ders[1][r] / g.speed));
        RotationRow {
            first: e.first,
            coeffs,
            n_blocks: self.basis.dim(),
        }
    }

    /// As [`Discretisation::rotation_row`] but from the knot interval to the left of `u` (the
    /// left limit at a knot; the same row as the right one where the field is C¹ at `u`).
    pub fn rotation_row_left(&self, mesh: &Mesh, u: f64) -> RotationRow {
        let (mut k, uu) = self.basis.interval_at(u);
        while self.basis.knot(k) >= uu {
            k -= 1;
        }
        let e = self.basis.eval_on(k, uu);
        let g = mesh.point_at_param(u);
        let coeffs = std::array::from_fn(|r| g.normal * (e.ders[1][r] / g.speed));
        RotationRow {
            first: e.first,
            coeffs,
            n_blocks: self.basis.dim(),
        }
    }
}

/// The extended index k of the knot interval `t_k ≤ u < t_{k+1}` that contains `u` itself (in
/// `[0, period)`), not a copy of `u` shifted by the period: before the first knot (when the
/// knot at 0 was moved onto a contact just past 0, or wrapped to just below the period) that
/// is the last interval of the previous period, index `k − dim`. Evaluating the basis at the
/// quadrature point's own `u` on the shifted interval instead would extrapolate its
/// polynomials a whole period away.
fn interval_index(basis: &PeriodicBasis, u: f64) -> isize {
    let (k, shifted) = basis.interval_at(u);
    if shifted == u {
        k
    } else {
        k - basis.dim() as isize
    }
}

/// Turns u-derivatives of the basis into arc-length derivatives (values, d/ds, d²/ds²).
fn arc_length_derivatives(e: &BasisEval, v: f64, dv: f64) -> [[f64; 4]; 3] {
    [
        e.ders[0],
        e.ders[1].map(|d| d / v),
        // d²/ds² = (d²/du² − (v_u / v) d/du) / v².
        std::array::from_fn(|r| (e.ders[2][r] - dv / v * e.ders[1][r]) / (v * v)),
    ]
}

/// Value row at a curve point: δ(u) = Σ_r coeffs\[r\] δ_{(first + r) mod n_blocks}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValueRow {
    /// First dof block.
    pub first: usize,
    /// Basis values.
    pub coeffs: [f64; 4],
    /// Number of dof blocks (for the cyclic index).
    pub n_blocks: usize,
}

impl ValueRow {
    /// Dof block of local function r.
    pub fn block(&self, r: usize) -> usize {
        (self.first + r) % self.n_blocks
    }

    /// δ at the point from a dof vector.
    pub fn apply(&self, dofs: &[f64]) -> Vec2 {
        (0..4).fold(Vec2::zeros(), |acc, r| {
            let j = self.block(r);
            acc + self.coeffs[r] * Vec2::new(dofs[2 * j], dofs[2 * j + 1])
        })
    }

    /// Adds the consistent nodal load of a force `f` at the point to `rhs`.
    pub fn add_load(&self, f: Vec2, rhs: &mut [f64]) {
        for r in 0..4 {
            let j = self.block(r);
            rhs[2 * j] += self.coeffs[r] * f.x;
            rhs[2 * j + 1] += self.coeffs[r] * f.y;
        }
    }
}

/// Tangent-rotation row at a curve point: φ = Σ_r coeffs\[r\] · δ_{(first + r) mod n_blocks}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotationRow {
    /// First dof block.
    pub first: usize,
    /// Vector coefficients n b_r'(s).
    pub coeffs: [Vec2; 4],
    /// Number of dof blocks.
    pub n_blocks: usize,
}

impl RotationRow {
    /// Dof block of local function r.
    pub fn block(&self, r: usize) -> usize {
        (self.first + r) % self.n_blocks
    }

    /// φ at the point from a dof vector.
    pub fn apply(&self, dofs: &[f64]) -> f64 {
        (0..4)
            .map(|r| {
                let j = self.block(r);
                self.coeffs[r].dot(&Vec2::new(dofs[2 * j], dofs[2 * j + 1]))
            })
            .sum()
    }

    /// Adds the nodal load of a couple-like generalised force `m` (work m φ) to `rhs`.
    pub fn add_load(&self, m: f64, rhs: &mut [f64]) {
        for r in 0..4 {
            let j = self.block(r);
            rhs[2 * j] += m * self.coeffs[r].x;
            rhs[2 * j + 1] += m * self.coeffs[r].y;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use grasp_geom::{Ellipse, quadrature::gauss_legendre_on};

    fn ellipse_mesh(n: usize) -> Mesh {
        let user = Contour::new(Ellipse::new(Vec2::new(0.1, 0.2), 3.0, 1.5).unwrap()).unwrap();
        Mesh::new(&user, n).unwrap()
    }

    #[test]
    fn quadrature_weights_sum_to_the_perimeter_and_area() {
        let mesh = ellipse_mesh(24);
        let disc = mesh.discretise(mesh.uniform_basis());
        let len: f64 = disc.points().iter().map(|q| q.weight).sum();
        assert!((len / mesh.contour().perimeter() - 1.0).abs() < 1e-14);
        // ∮ (x n_x) ds = −area for the inward normal.
        let a: f64 = disc
            .points()
            .iter()
            .map(|q| q.weight * q.geometry.position.x * q.geometry.normal.x)
            .sum();
        assert!((a / mesh.contour().signed_area() + 1.0).abs() < 1e-13);
    }

    /// Largest distance between the mesh point of user arc length s and σ(s), over 4 points
    /// inside every span.
    fn geometric_error(user: &Contour, n: usize) -> f64 {
        let mesh = Mesh::new(user, n).unwrap();
        let l = user.perimeter();
        (0..4 * n)
            .map(|k| {
                let s = (k as f64 + 0.5) * l / (4 * n) as f64;
                let u = mesh.param_at_user_arc_length(s).unwrap();
                (mesh.point_at_param(u).position - user.point(s)).norm()
            })
            .fold(0.0, f64::max)
    }

    fn geometric_orders(user: &Contour) -> Vec<f64> {
        let e: Vec<f64> = [64, 128, 256, 512]
            .iter()
            .map(|&n| geometric_error(user, n))
            .collect();
        e.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
    }

    #[test]
    fn mesh_converges_like_h4_on_a_smooth_curve() {
        let user = Contour::new(Ellipse::new(Vec2::zeros(), 0.02, 0.008).unwrap()).unwrap();
        for order in geometric_orders(&user) {
            assert!((3.7..4.5).contains(&order), "order {order}");
        }
    }

    #[test]
    fn mesh_converges_like_h3_on_a_cubic_spline_input() {
        // A cubic B-spline is only C² (σ''' jumps at its knots), so the interpolation error
        // falls like h³ until the mesh resolves every original span.
        let pts: Vec<Vec2> = (0..24)
            .map(|i| {
                let th = std::f64::consts::TAU * i as f64 / 24.0;
                let r = 0.02 * (1.0 + 0.2 * (3.0 * th).cos());
                Vec2::new(r * th.cos(), r * th.sin())
            })
            .collect();
        let blob = Contour::new(CubicBSpline::interpolating(&pts).unwrap()).unwrap();
        for order in geometric_orders(&blob) {
            assert!((2.9..4.5).contains(&order), "order {order}");
        }
    }

    #[test]
    fn a_moved_basis_reuses_elements_and_equals_a_fresh_discretisation() {
        let mesh = ellipse_mesh(40);
        let knots = |u: &[f64], m: usize| -> Vec<ContactKnot> {
            u.iter()
                .map(|&u| ContactKnot { u, multiplicity: m })
                .collect()
        };
        for (merge, mult, splits, spans) in [
            (0.5, 2, 1, false),
            (KNOT_MERGE_DISTANCE, 2, 1, false),
            (0.5, 3, 2, false),
            (0.5, 2, 1, true),
        ] {
            let basis = |u: &[f64]| {
                mesh.basis_with_contacts_merging(&knots(u, mult), merge)
                    .unwrap()
            };
            let build = |b| {
                if spans {
                    mesh.discretise_with(b, QuadratureCuts::Spans)
                } else {
                    mesh.discretise_refined(b, splits)
                }
            };
            let mut disc = build(basis(&[2.0, 10.3]));
            // p moves along, across the wrap, onto a node and past q.
            for u_p in [10.6, 11.45, 17.0, 39.7, 0.6, 25.5] {
                let fresh = build(basis(&[5.2, u_p]));
                let moved = disc.with_basis(&mesh, basis(&[5.2, u_p]));
                assert_eq!(moved.points(), fresh.points(), "{merge} {mult} {u_p}");
                assert_eq!(moved.elements(), fresh.elements());
                assert_eq!(moved.basis(), fresh.basis());
                disc = moved;
            }
        }
        // Another mesh is never reused.
        let other = ellipse_mesh(41);
        let d = mesh.discretise(mesh.uniform_basis());
        assert_eq!(
            d.with_basis(&other, other.uniform_basis()).points(),
            other.discretise(other.uniform_basis()).points()
        );
    }

    #[test]
    fn quadrature_before_the_first_knot_uses_its_own_interval() {
        // A contact that moves the knot at 0 just past 0, or wraps it to just below N, leaves
        // [0, first knot) as the last interval of the previous period: every quadrature point
        // there must carry the basis at its own u (a partition of unity in [0, 1]), not the
        // interval's cubics extrapolated a period away.
        let mesh = ellipse_mesh(24);
        for u in [1e-7, 0.3, 24.0 - 1e-7, 23.6, 0.0] {
            for (merge, mult) in [(0.5, 2), (KNOT_MERGE_DISTANCE, 2), (0.5, 3)] {
                let basis = mesh
                    .basis_with_contacts_merging(
                        &[
                            ContactKnot {
                                u: 11.5,
                                multiplicity: mult,
                            },
                            ContactKnot {
                                u,
                                multiplicity: mult,
                            },
                        ],
                        merge,
                    )
                    .unwrap();
                for cuts in [QuadratureCuts::ArcLengthPieces, QuadratureCuts::Spans] {
                    let disc = mesh.discretise_with(basis.clone(), cuts);
                    for q in disc.points() {
                        let want = basis.eval(q.u);
                        assert_eq!(q.first, want.first, "u_c {u} at {}", q.u);
                        for (d, (got, row)) in q.param_basis.iter().zip(&want.ders).enumerate() {
                            for (r, (&g, &w)) in got.iter().zip(row).enumerate() {
                                assert!(
                                    (g - w).abs() <= 1e-9 * (1.0 + w.abs()),
                                    "u_c {u} at {}: d{d} b{r} {g} vs {w}",
                                    q.u
                                );
                            }
                        }
                        assert!(q.param_basis[0].iter().all(|&b| (0.0..=1.0).contains(&b)));
                    }
                }
            }
        }
    }

    #[test]
    fn span_cuts_integrate_like_arc_length_pieces() {
        // One 8-point rule per span converges like h¹⁶ for smooth integrands: the difference
        // from the finer arc-length pieces falls by far more than 1000 from 24 to 48 elements.
        let diff = |n: usize, f: &dyn Fn(&QuadraturePoint) -> f64| -> f64 {
            let mesh = ellipse_mesh(n);
            let basis = mesh
                .basis_with_contacts(&[ContactKnot {
                    u: 7.4,
                    multiplicity: 2,
                }])
                .unwrap();
            let fine = mesh.discretise(basis.clone());
            let coarse = mesh.discretise_with(basis, QuadratureCuts::Spans);
            assert!(coarse.points().len() < fine.points().len());
            let sum =
                |d: &Discretisation| -> f64 { d.points().iter().map(|q| q.weight * f(q)).sum() };
            let (a, b) = (sum(&fine), sum(&coarse));
            (a - b).abs() / a.abs()
        };
        // Perimeter, and the bending energy density of a smooth field (κ²).
        for f in [
            &(|_: &QuadraturePoint| 1.0) as &dyn Fn(&QuadraturePoint) -> f64,
            &|q: &QuadraturePoint| q.geometry.curvature.powi(2),
        ] {
            let (d24, d48) = (diff(24, f), diff(48, f));
            assert!(d24 < 1e-9, "{d24}");
            assert!(d48 < d24 / 1000.0 || d48 < 1e-14, "{d24} {d48}");
        }
    }

    #[test]
    fn user_arc_length_round_trips_and_nodes_are_knots() {
        let mesh = ellipse_mesh(16);
        let l = mesh.user_perimeter();
        assert_eq!(mesh.param_at_user_arc_length(3.0 * l / 16.0).unwrap(), 3.0);
        for k in 0..50 {
            let s = (k as f64 + 0.3) * l / 50.0;
            let u = mesh.param_at_user_arc_length(s).unwrap();
            assert!((mesh.user_arc_length_at_param(u) - s).abs() < 1e-12 * l);
        }
        assert!(mesh.param_at_user_arc_length(f64::NAN).is_err());
    }

    #[test]
    fn contact_knots_are_inserted_or_merged() {
        let mesh = ellipse_mesh(10);
        let b = mesh
            .basis_with_contacts(&[
                ContactKnot {
                    u: 3.5,
                    multiplicity: 2,
                },
                ContactKnot {
                    u: 7.1,
                    multiplicity: 2,
                },
            ])
            .unwrap();
        assert_eq!(b.dim(), 13);
        assert_eq!(b.knots().iter().filter(|&&t| t == 7.1).count(), 2);
        assert!(!b.knots().contains(&7.0));
        assert!(
            mesh.basis_with_contacts(&[
                ContactKnot {
                    u: 7.1,
                    multiplicity: 2
                },
                ContactKnot {
                    u: 6.9,
                    multiplicity: 2
                },
            ])
            .is_err()
        );
    }

    #[test]
    fn rows_reproduce_a_rigid_rotation() {
        // δ = θ J (σ − c): no stretch, rotation φ = n·Jt θ = ±θ at every point.
        let mesh = ellipse_mesh(12);
        let basis = mesh
            .basis_with_contacts(&[ContactKnot {
                u: 2.5,
                multiplicity: 2,
            }])
            .unwrap();
        // Geometry in the refined space by interpolation at Greville-like points is not needed:
        // the refined space contains the uniform one, so represent σ by least squares exactly.
        let disc = mesh.discretise(basis);
        let m = disc.n_blocks();
        // Solve the L2 projection of J σ onto the space (exact, as J σ lies in it).
        let mut mass = nalgebra::DMatrix::<f64>::zeros(m, m);
        let mut rhs = nalgebra::DMatrix::<f64>::zeros(m, 2);
        for q in disc.points() {
            let js = Vec2::new(-q.geometry.position.y, q.geometry.position.x);
            for a in 0..4 {
                let ia = (q.first + a) % m;
                rhs[(ia, 0)] += q.weight * q.basis[0][a] * js.x;
                rhs[(ia, 1)] += q.weight * q.basis[0][a] * js.y;
                for b in 0..4 {
                    mass[(ia, (q.first + b) % m)] += q.weight * q.basis[0][a] * q.basis[0][b];
                }
            }
        }
        let c = mass.lu().solve(&rhs).unwrap();
        let dofs: Vec<f64> = (0..m).flat_map(|j| [c[(j, 0)], c[(j, 1)]]).collect();
        let sign = mesh.contour().orientation().sign();
        for k in 0..31 {
            let u = 0.17 + k as f64 * 0.37;
            let p = mesh.point_at_param(u).position;
            assert!((disc.displacement(&dofs, u) - Vec2::new(-p.y, p.x)).norm() < 1e-10);
            assert!((disc.rotation_row(&mesh, u).apply(&dofs) - sign).abs() < 1e-9);
        }
        let _ = gauss_legendre_on(0.0, 1.0);
    }
}
