//! The state of one reproduction run: its sizes, the numbers and files so far, the progress bar.

use std::time::Instant;

use serde_json::{Map, Value, json};

use super::progress::Progress;
use super::{Settings, Sizes};
use crate::XtaskError;

pub(super) struct Run<'a> {
    pub(super) settings: &'a Settings,
    pub(super) sizes: Sizes,
    pub(super) numbers: Map<String, Value>,
    pub(super) files: Vec<String>,
    pub(super) bar: Progress,
    /// The step under way: its key and when it started.
    pub(super) current: Option<(&'static str, Instant)>,
    /// Wall-clock seconds of every finished step, in run order.
    pub(super) steps: Vec<(&'static str, f64)>,
}

impl Run<'_> {
    pub(super) fn put(&mut self, key: &str, v: Value) {
        self.numbers.insert(key.to_string(), v);
    }

    /// Starts step `key` (its report.json key, `run.steps.<key>.seconds`), shown as `msg`.
    pub(super) fn step(&mut self, key: &'static str, msg: &str) {
        self.finish_step();
        self.bar.set_message(msg);
        self.current = Some((key, Instant::now()));
    }

    /// Ends the step under way and advances the progress bar.
    pub(super) fn done(&mut self) {
        self.finish_step();
        self.bar.inc();
    }

    /// Records the step under way, if any.
    pub(super) fn finish_step(&mut self) {
        if let Some((key, t)) = self.current.take() {
            self.record(key, t.elapsed().as_secs_f64());
        }
    }

    /// Records step `key`, timed by its caller (steps run side by side are timed each on its
    /// own), and advances the progress bar.
    pub(super) fn record(&mut self, key: &'static str, seconds: f64) {
        self.put(&format!("run.steps.{key}.seconds"), json!(seconds));
        self.steps.push((key, seconds));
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
