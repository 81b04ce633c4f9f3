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

use grasp_geom::{Contour, CubicBSpline, CurvePoint, ParametricCurve, Vec2};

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
        let spline = CubicBSpline::interpolating(&user.sample(n_elements))?;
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
            node_arc_lengths,
        })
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
            if (u - nearest).abs() <= KNOT_MERGE_DISTANCE {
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
        Discretisation::new(self, basis, 1)
    }

    /// As [`Mesh::discretise`] with every quadrature interval split into `splits` equal parts
    /// (a finer rule, to check that the default one already integrates to rounding).
    pub fn discretise_refined(&self, basis: PeriodicBasis, splits: usize) -> Discretisation {
        Discretisation::new(self, basis, splits.max(1))
    }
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
}

impl Discretisation {
    fn new(mesh: &Mesh, basis: PeriodicBasis, splits: usize) -> Self {
        let contour = mesh.contour();
        let mut cuts: Vec<f64> = contour.pieces().iter().map(|p| p.u0).collect();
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
            let (k, _) = basis.interval_at(mid);
            let start = points.len();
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
        }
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
