//! The shortest way from a shape to its grasps, for Rust users of the facade.

use grasp_fem_linear::{ContactModel, EngineKind};
use grasp_synth::GraspAtlas;

use crate::commands::synth::{SynthRequest, synth_atlas};
use crate::error::Error;
use crate::format::Shape;

impl Shape {
    /// Every grasp of the shape under linear elasticity, with the exact engine, the still
    /// finger at s_q = i L / N for i = 0..`fingers`, and the shape's own friction coefficient.
    ///
    /// Arc lengths and positions in the atlas are in the shape's SI frame; convert them with
    /// [`Shape::len_out`] and [`Shape::point_out`].
    ///
    /// ```
    /// use std::path::Path;
    /// use grasp::{ContactModel, Shape, ShapeFile};
    /// let text = r#"{"units": "mm", "curve": {"type": "ellipse", "a": 6, "b": 4},
    ///     "material": {"youngs_modulus": 1e6, "width": 0.1, "height": 0.1}, "friction": 0.5}"#;
    /// let path = Path::new("ellipse.json");
    /// let shape = Shape::from_file(ShapeFile::from_json(text, path)?, path)?;
    /// let atlas = shape.grasps(ContactModel::Clamped, 200)?;
    /// // On an ellipse the grasps are the chords perpendicular to an axis.
    /// assert!(!atlas.grasps.is_empty());
    /// for g in &atlas.grasps {
    ///     let d = g.q - g.p;
    ///     assert!(d.x.abs() < 1e-6 * d.norm() || d.y.abs() < 1e-6 * d.norm(), "{g:?}");
    /// }
    /// # Ok::<(), grasp::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::Request`] when `fingers` is out of the supported range; [`Error::Synth`] when
    /// the synthesis fails.
    pub fn grasps(&self, model: ContactModel, fingers: usize) -> Result<GraspAtlas, Error> {
        synth_atlas(
            self,
            &SynthRequest {
                fingers,
                elements: None,
                contact: model,
                engine: EngineKind::Exact,
            },
        )
    }
}
