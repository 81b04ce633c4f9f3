//! Parameters of a grasp atlas, with documented defaults and validation.

use grasp_fem_linear::EngineKind;

use crate::SynthError;

/// Parameters of [`crate::GraspAtlas::compute`].
///
/// Every length is relative to the perimeter L, every force relative to EI / L², so the same
/// parameters mean the same thing for a shape given in millimetres or in metres. The friction
/// coefficient μ is not a parameter of the method but of the object: it is an explicit
/// argument of [`crate::GraspAtlas::compute`], never defaulted.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct AtlasParams {
    /// N: the still finger is placed at s_q = i L / N, i = 0..N−1, and p is sampled at least at
    /// the same resolution L / N. Default 500 (the paper's coarser setting). At least 8.
    pub fingers: usize,
    /// Dimensionless squeezing force f L² / EI. It only sets the reported displacement
    /// p̃ − p (Theorem 2: the grasps themselves do not depend on it) and rejects placements
    /// where p would pass q, which is outside the linear range. Default 1e-3.
    pub load: f64,
    /// The linear engine. Default [`EngineKind::Exact`].
    pub engine: EngineKind,
    /// Elements of the FEM mesh with [`EngineKind::Fem`]; `None` (the default) uses one element
    /// per still-finger placement, so that every placement s_q = i L / N is a mesh node as in
    /// the paper. Ignored by the exact engine. At least 8.
    #[cfg_attr(feature = "serde", serde(default))]
    pub elements: Option<usize>,
    /// Roots of the (G2) residual are refined in continuous arc length to this fraction of L.
    /// Default 1e-9.
    pub root_tolerance: f64,
    /// Iteration cap of the root refinement (Brent's method). Default 100.
    pub max_root_iterations: usize,
    /// Samples of p per grid cell L / N along each (G1) arc. Default 1 (the grid resolution).
    pub samples_per_cell: usize,
    /// A residual |g2_sine| ≤ `region_factor` × the engine's `g2_sine_error_bound()` counts as
    /// zero. Default 8.
    pub region_factor: f64,
    /// Consecutive zero samples needed to report a degenerate graspable region instead of roots
    /// (a whole (G1) arc of zero samples always is one). Default 4.
    pub min_region_samples: usize,
    /// Ignored; kept so that parameter sets written before stay readable and valid. It was ϱ / τ
    /// of Section IV-B (the next root of a traced segment was searched within ϱ of the last);
    /// segments now follow the zero curves of the residual through the sample grid, which needs
    /// no window however steep the curve (`docs/mechanics.md`, section 5.4). Still validated
    /// (finite, at least 1). Default 4.
    pub trace_window: f64,
}

impl Default for AtlasParams {
    fn default() -> Self {
        Self {
            fingers: 500,
            load: 1e-3,
            engine: EngineKind::Exact,
            elements: None,
            root_tolerance: 1e-9,
            max_root_iterations: 100,
            samples_per_cell: 1,
            region_factor: 8.0,
            min_region_samples: 4,
            trace_window: 4.0,
        }
    }
}

/// Smallest number of still-finger placements.
pub const MIN_FINGERS: usize = 8;

impl AtlasParams {
    /// Default parameters with `fingers` placements.
    pub fn with_fingers(fingers: usize) -> Self {
        Self {
            fingers,
            ..Self::default()
        }
    }

    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`SynthError::InvalidParameter`] naming the first bad field.
    ///
    /// ```
    /// let mut p = grasp_synth::AtlasParams::default();
    /// assert!(p.validate().is_ok());
    /// p.load = -1.0;
    /// assert!(p.validate().is_err());
    /// ```
    pub fn validate(&self) -> Result<(), SynthError> {
        let bad = |name, value, reason| {
            Err(SynthError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        if self.fingers < MIN_FINGERS {
            return bad("fingers", self.fingers as f64, "at least 8 placements");
        }
        if !(self.load.is_finite() && self.load > 0.0) {
            return bad("load", self.load, "finite and positive");
        }
        if !(self.root_tolerance.is_finite() && self.root_tolerance > 0.0) {
            return bad("root_tolerance", self.root_tolerance, "finite and positive");
        }
        if self.root_tolerance > 1.0 / self.fingers as f64 {
            return bad(
                "root_tolerance",
                self.root_tolerance,
                "not coarser than the grid 1/N",
            );
        }
        if self.max_root_iterations == 0 {
            return bad("max_root_iterations", 0.0, "at least 1");
        }
        if self.samples_per_cell == 0 {
            return bad("samples_per_cell", 0.0, "at least 1");
        }
        if !(self.region_factor.is_finite() && self.region_factor >= 1.0) {
            return bad("region_factor", self.region_factor, "finite and at least 1");
        }
        if self.min_region_samples < 2 {
            return bad(
                "min_region_samples",
                self.min_region_samples as f64,
                "at least 2",
            );
        }
        if !(self.trace_window.is_finite() && self.trace_window >= 1.0) {
            return bad("trace_window", self.trace_window, "finite and at least 1");
        }
        if let Some(n) = self.elements
            && n < MIN_FINGERS
        {
            return bad("elements", n as f64, "at least 8 elements");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_each_bad_field_is_named() {
        assert!(AtlasParams::default().validate().is_ok());
        let cases: [(&str, AtlasParams); 7] = [
            (
                "fingers",
                AtlasParams {
                    fingers: 3,
                    ..Default::default()
                },
            ),
            (
                "load",
                AtlasParams {
                    load: 0.0,
                    ..Default::default()
                },
            ),
            (
                "root_tolerance",
                AtlasParams {
                    root_tolerance: 1e-2,
                    ..Default::default()
                },
            ),
            (
                "samples_per_cell",
                AtlasParams {
                    samples_per_cell: 0,
                    ..Default::default()
                },
            ),
            (
                "region_factor",
                AtlasParams {
                    region_factor: 0.5,
                    ..Default::default()
                },
            ),
            (
                "trace_window",
                AtlasParams {
                    trace_window: f64::INFINITY,
                    ..Default::default()
                },
            ),
            (
                "elements",
                AtlasParams {
                    engine: EngineKind::Fem,
                    elements: Some(2),
                    ..Default::default()
                },
            ),
        ];
        for (field, p) in cases {
            match p.validate() {
                Err(SynthError::InvalidParameter { name, .. }) => assert_eq!(name, field),
                other => panic!("{field}: {other:?}"),
            }
        }
    }
}
