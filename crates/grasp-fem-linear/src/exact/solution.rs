//! The full linear solution of one squeeze: loads carried by each arc, δ(s), θ(s), M(s), N(s).

use grasp_geom::{Vec2, cross};

use super::moments::{self, Sym3};
use super::{ExactEngine, Located};
use crate::{Compliance, ContactModel, FemError};

/// Number of evenly spaced arc lengths sampled by [`ExactSolution::max_strain`] and
/// [`ExactSolution::max_rotation`] (besides the two contacts).
pub const EXTREMA_SAMPLES: usize = 1024;

/// The exact linear solution for a load at p (and its reaction at q).
///
/// Arc A runs from q forward to p, arc B from p forward back to q; each is a cantilever clamped
/// at q and carries part of the load at p: (C_A, F_A) + (C_B, F_B) = (C_p, F)
/// (`docs/mechanics.md`, section 3.5).
#[derive(Debug, Clone)]
pub struct ExactSolution<'a> {
    engine: &'a ExactEngine,
    q: Located,
    p: Located,
    load: Vec2,
    compliance: Compliance,
    /// (C, F_x, F_y) carried by arc A and by arc B.
    y_a: [f64; 3],
    y_b: [f64; 3],
    /// EI × (θ_p, δ_p).
    response: [f64; 3],
    energy: f64,
}

impl<'a> ExactSolution<'a> {
    pub(crate) fn new(
        engine: &'a ExactEngine,
        q: Located,
        p: Located,
        load: Vec2,
    ) -> Result<Self, FemError> {
        let (s, d_short, a_short, z) = engine.full_compliance(&q, &p);
        let ei = engine.bending();
        let compliance = super::build_compliance(
            q.s,
            p.s,
            q.position,
            p.position,
            &s,
            engine.contact_model(),
            ei,
        )?;
        let couple = match engine.contact_model() {
            ContactModel::Clamped => compliance.couple_p.dot(&load),
            ContactModel::Point => 0.0,
        };
        let y = [couple, load.x, load.y];
        // The long arc carries Z D_s Y (small when the short arc is very stiff); the short one
        // the rest. This avoids inverting the short arc's ill-conditioned flexibility.
        let zd = moments::mul3(&moments::full(&z), &moments::full(&d_short));
        let y_long: [f64; 3] =
            std::array::from_fn(|i| zd[i][0] * y[0] + zd[i][1] * y[1] + zd[i][2] * y[2]);
        let y_short: [f64; 3] = std::array::from_fn(|i| y[i] - y_long[i]);
        let (y_a, y_b) = if a_short {
            (y_short, y_long)
        } else {
            (y_long, y_short)
        };
        let response = moments::sym_mul_vec(&s, y);
        let energy = 0.5 * (y[0] * response[0] + y[1] * response[1] + y[2] * response[2]) / ei;
        Ok(Self {
            engine,
            q,
            p,
            load,
            compliance,
            y_a,
            y_b,
            response,
            energy,
        })
    }

    /// The force at p (N); the reaction at q is its opposite.
    pub fn load(&self) -> Vec2 {
        self.load
    }

    /// The compliance of the pair.
    pub fn compliance(&self) -> &Compliance {
        &self.compliance
    }

    /// δ_p, the displacement of p (m).
    pub fn displacement_p(&self) -> Vec2 {
        Vec2::new(self.response[1], self.response[2]) / self.engine.bending()
    }

    /// p̃ = p + δ_p.
    pub fn p_displaced(&self) -> Vec2 {
        self.p.position + self.displacement_p()
    }

    /// The couples (C_q, C_p) exerted on the loop by the fingers at q and at p (N m,
    /// counter-clockwise positive); C_p is zero in the `Point` model.
    pub fn couples(&self) -> (f64, f64) {
        (
            self.compliance.couple_q.dot(&self.load),
            self.compliance.couple_p.dot(&self.load),
        )
    }

    /// Strain energy U = ½ F·δ_p (J) (the couple at p does no work: θ_p = 0 or C_p = 0).
    pub fn strain_energy(&self) -> f64 {
        self.energy
    }

    /// Whether arc length `s` (wrapped) lies on arc A (q → p), together with its location.
    fn side(&self, name: &'static str, s: f64) -> Result<(Located, bool), FemError> {
        let z = self.engine.locate(name, s)?;
        let len_a = self.engine.forward_length(&self.q, &self.p);
        Ok((z, self.engine.forward_length(&self.q, &z) <= len_a))
    }

    /// Load (C, F) carried by the arc holding z, re-expressed as the moment at z and the force.
    fn load_at(&self, z: &Located, on_a: bool) -> [f64; 3] {
        let y = if on_a { self.y_a } else { self.y_b };
        let f = Vec2::new(y[1], y[2]);
        [y[0] - cross(&(z.position - self.p.position), &f), f.x, f.y]
    }

    /// EI × (θ, δ) at z: the flexibility of the part of z's arc between z and q, about z,
    /// applied to that arc's load (mechanics.md, 3.5).
    fn response_at(&self, z: &Located, on_a: bool) -> [f64; 3] {
        let dd = if on_a {
            self.engine.arc(&self.q, z)
        } else {
            self.engine.arc(z, &self.q)
        };
        let d: Sym3 = dd.about(z.position).flexibility(self.engine.lambda());
        moments::sym_mul_vec(&d, self.load_at(z, on_a))
    }

    /// Displacement δ(s) of the middle curve (m). At s = s_p it equals δ_p.
    ///
    /// # Errors
    /// [`FemError::NonFinite`] for a non-finite `s`.
    pub fn displacement_at(&self, s: f64) -> Result<Vec2, FemError> {
        let (z, on_a) = self.side("s", s)?;
        let r = self.response_at(&z, on_a);
        Ok(Vec2::new(r[1], r[2]) / self.engine.bending())
    }

    /// σ + `factor` δ at `n` points evenly spaced in arc length from s = 0: the deformed
    /// curve under `factor` times this solution's load (the model is linear).
    ///
    /// # Errors
    /// As [`ExactSolution::displacement_at`] (never for a finite perimeter).
    pub fn deformed_curve_scaled(&self, n: usize, factor: f64) -> Result<Vec<Vec2>, FemError> {
        let contour = self.engine.contour();
        let l = contour.perimeter();
        (0..n)
            .map(|k| {
                let s = k as f64 * l / n as f64;
                Ok(contour.point(s) + self.displacement_at(s)? * factor)
            })
            .collect()
    }

    /// The factor on this solution's load at which it leaves linear theory's range (strain
    /// [`crate::fem::LINEAR_STRAIN_LIMIT`], rotation [`crate::fem::LINEAR_ROTATION_LIMIT`],
    /// |δ_p| equal to `displacement_ratio` |pq|, whichever comes first); see
    /// [`crate::linear_limit_factor`].
    pub fn linear_limit_factor(&self, displacement_ratio: f64) -> Option<f64> {
        crate::linear_limit_factor(
            (self.max_strain(), crate::fem::LINEAR_STRAIN_LIMIT),
            (self.max_rotation(), crate::fem::LINEAR_ROTATION_LIMIT),
            self.displacement_p(),
            (self.compliance.q - self.compliance.p).norm(),
            displacement_ratio,
        )
    }

    /// Rotation θ(s) of the tangent (rad, counter-clockwise positive).
    ///
    /// # Errors
    /// [`FemError::NonFinite`] for a non-finite `s`.
    pub fn rotation_at(&self, s: f64) -> Result<f64, FemError> {
        let (z, on_a) = self.side("s", s)?;
        Ok(self.response_at(&z, on_a)[0] / self.engine.bending())
    }

    /// Bending moment M(s) = EI θ'(s) (N m); at s_p, the value on the side of arc A.
    ///
    /// # Errors
    /// [`FemError::NonFinite`] for a non-finite `s`.
    pub fn moment_at(&self, s: f64) -> Result<f64, FemError> {
        let (z, on_a) = self.side("s", s)?;
        Ok(self.moment_located(&z, on_a))
    }

    fn moment_located(&self, z: &Located, on_a: bool) -> f64 {
        let m = self.load_at(z, on_a)[0];
        if on_a { m } else { -m }
    }

    /// Axial force N(s) = EA ε(s) (N, tension positive).
    ///
    /// # Errors
    /// [`FemError::NonFinite`] for a non-finite `s`.
    pub fn axial_force_at(&self, s: f64) -> Result<f64, FemError> {
        let (z, on_a) = self.side("s", s)?;
        Ok(self.axial_located(&z, on_a))
    }

    fn axial_located(&self, z: &Located, on_a: bool) -> f64 {
        let y = if on_a { self.y_a } else { self.y_b };
        let n = y[1] * z.tangent.x + y[2] * z.tangent.y;
        if on_a { n } else { -n }
    }

    /// Sample points for the extrema: the contacts (both sides of p) and
    /// [`EXTREMA_SAMPLES`] evenly spaced arc lengths.
    fn samples(&self) -> Vec<(Located, bool)> {
        let l = self.engine.contour().perimeter();
        let mut out = vec![(self.q, true), (self.p, true), (self.p, false)];
        for k in 0..EXTREMA_SAMPLES {
            let s = k as f64 * l / EXTREMA_SAMPLES as f64;
            if let Ok(sample) = self.side("s", s) {
                out.push(sample);
            }
        }
        out
    }

    /// Largest fibre strain |N|/EA + |M| h / (2 EI) over the samples (dimensionless): linear
    /// theory needs it well below 1.
    pub fn max_strain(&self) -> f64 {
        let m = self.engine.material();
        let (ea, ei, h) = (m.axial_stiffness(), m.bending_stiffness(), m.height);
        self.samples()
            .iter()
            .map(|(z, a)| {
                self.axial_located(z, *a).abs() / ea
                    + self.moment_located(z, *a).abs() * h / (2.0 * ei)
            })
            .fold(0.0, f64::max)
    }

    /// Largest |θ| over the samples (rad): linear theory needs it well below 1.
    pub fn max_rotation(&self) -> f64 {
        self.samples()
            .iter()
            .map(|(z, a)| (self.response_at(z, *a)[0] / self.engine.bending()).abs())
            .fold(0.0, f64::max)
    }
}
