//! The state of one reproduction run: its sizes, the numbers and files so far, the progress bar.

use indicatif::ProgressBar;
use serde_json::{Map, Value};

use super::{Settings, Sizes};
use crate::XtaskError;

pub(super) struct Run<'a> {
    pub(super) settings: &'a Settings,
    pub(super) sizes: Sizes,
    pub(super) numbers: Map<String, Value>,
    pub(super) files: Vec<String>,
    pub(super) bar: ProgressBar,
}

impl Run<'_> {
    pub(super) fn put(&mut self, key: &str, v: Value) {
        self.numbers.insert(key.to_string(), v);
    }

    pub(super) fn step(&self, msg: &str) {
        self.bar.set_message(msg.to_string());
    }

    pub(super) fn done(&self) {
        self.bar.inc(1);
    }

    pub(super) fn write(&mut self, name: &str, bytes: &[u8]) -> Result<(), XtaskError> {
        let path = self.settings.out.join(name);
        std::fs::write(&path, bytes).map_err(|e| XtaskError::io(&path, e))?;
        self.files.push(name.to_string());
        Ok(())
    }

    /// Writes an SVG (and, built with the `png` feature, its PNG rendering); returns the name
    /// of the SVG, which is what the report shows.
    pub(super) fn picture(&mut self, stem: &str, svg: &str) -> Result<String, XtaskError> {
        let name = format!("{stem}.svg");
        self.write(&name, svg.as_bytes())?;
        #[cfg(feature = "png")]
        {
            let png = grasp::plot::svg_to_png(svg)?;
            self.write(&format!("{stem}.png"), &png)?;
        }
        Ok(name)
    }
}

/// Steps of the progress bar.
pub(super) const STEPS: u64 = 11;
