//! The error of the facade: everything the `grasp` command can report, with its exit status.

use std::path::PathBuf;

use grasp_fem_linear::FemError;
use grasp_fem_nonlinear::NonlinearError;
use grasp_geom::GeomError;
use grasp_synth::{StrengthError, SynthError};

/// Exit status for bad input (files, arguments) that the user can fix.
pub const EXIT_BAD_INPUT: i32 = 2;
/// Exit status for a numerical failure (a solver that did not converge, a singular system).
pub const EXIT_NUMERICAL: i32 = 3;

/// What went wrong, and where.
///
/// Input errors name the file (and the JSON path or line and column inside it) or the request
/// field at fault; errors of a layer wrap that layer's typed error as their source, so
/// [`Error::line`] renders the whole chain on one line and the original (with, for a
/// nonlinear solver failure, its last iterate) stays available to a caller.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A file is not valid JSON, or does not have the expected structure.
    #[error("{}:{line}:{column}: {at}{message}", path.display(), at = at_path(json_path))]
    Json {
        /// The file.
        path: PathBuf,
        /// Where in the document (`curve.radius`); empty at the top level.
        json_path: String,
        /// Line (1-based) where the parser stopped.
        line: usize,
        /// Column (1-based) where the parser stopped.
        column: usize,
        /// What the parser says.
        message: String,
    },
    /// A well-formed file holds a value that makes no sense (negative radius, μ < 0, ...).
    #[error("{}: {field}: {message}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// JSON path of the offending value (`material.width`, `curve.points[3]`).
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// A field of a command's request is out of range (`fingers`, `elements`, `s_q`, `force`,
    /// ...). The `grasp` command names the option that set it.
    #[error("{field}: {message}")]
    Request {
        /// The field of the request, in the library's words (`fingers`, `s_q`).
        field: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// An output file could not be written (nothing was left behind).
    #[error("{}: cannot write: {message}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// A geometry error (force closure of a placement, arc length).
    #[error("geometry")]
    Geom(#[from] GeomError),
    /// A linear engine failed or refused its input.
    #[error("linear engine")]
    Fem(#[from] FemError),
    /// The nonlinear model failed or refused its input; solver failures keep the last iterate.
    #[error("nonlinear solver")]
    Nonlinear(#[from] NonlinearError),
    /// The synthesis of the atlas failed or refused its parameters.
    #[error("grasp synthesis")]
    Synth(#[from] SynthError),
    /// The strength search refused its parameters.
    #[error("grasp strength")]
    Strength(#[from] StrengthError),
    /// A report could not be serialised.
    #[error("cannot serialise the report")]
    Serialise(#[from] serde_json::Error),
    /// A result holds a non-finite number (reported instead of writing `null`).
    #[error("the result has a non-finite value at {at}")]
    NonFinite {
        /// JSON path of the value.
        at: String,
    },
    /// A picture could not be rendered or encoded as PNG.
    #[error("cannot render the picture: {message}")]
    Render {
        /// What the renderer says.
        message: String,
    },
}

fn at_path(json_path: &str) -> String {
    if json_path.is_empty() || json_path == "." || json_path == "?" {
        String::new()
    } else {
        format!("{json_path}: ")
    }
}

impl Error {
    /// The process exit status for this error: [`EXIT_BAD_INPUT`] for input the user can fix
    /// (files, request fields, a placement or force a layer refuses), [`EXIT_NUMERICAL`] for a
    /// solver or renderer that failed on valid input.
    ///
    /// ```
    /// use grasp::Error;
    /// use grasp::error::{EXIT_BAD_INPUT, EXIT_NUMERICAL};
    /// use grasp::fem_linear::FemError;
    /// // A request field the user can fix is bad input.
    /// assert_eq!(Error::request("--fingers", "must be at least 8").exit_code(), EXIT_BAD_INPUT);
    /// // A singular system on valid input is a numerical failure.
    /// let singular = Error::Fem(FemError::Singular { what: "loop flexibility" });
    /// assert_eq!(singular.exit_code(), EXIT_NUMERICAL);
    /// assert_ne!(EXIT_BAD_INPUT, EXIT_NUMERICAL);
    /// ```
    pub fn exit_code(&self) -> i32 {
        let bad = match self {
            Error::Read { .. }
            | Error::Json { .. }
            | Error::Invalid { .. }
            | Error::Request { .. }
            | Error::Write { .. } => true,
            Error::Geom(_) | Error::Serialise(_) | Error::NonFinite { .. } => false,
            Error::Render { .. } => false,
            Error::Fem(e) => fem_is_input(e),
            Error::Nonlinear(e) => match e {
                NonlinearError::Fem(f) => fem_is_input(f),
                NonlinearError::TooFewElements { .. }
                | NonlinearError::CoincidentContacts { .. }
                | NonlinearError::NonFinite { .. }
                | NonlinearError::InvalidForce { .. }
                | NonlinearError::InvalidParameter { .. }
                | NonlinearError::ForceBeyondModel { .. } => true,
                _ => false,
            },
            Error::Synth(e) => match e {
                SynthError::Fem(f) => fem_is_input(f),
                SynthError::InvalidParameter { .. } => true,
                _ => false,
            },
            Error::Strength(e) => matches!(e, StrengthError::InvalidParameter { .. }),
        };
        if bad { EXIT_BAD_INPUT } else { EXIT_NUMERICAL }
    }

    /// Shorthand for an [`Error::Request`].
    pub fn request(field: &'static str, message: impl Into<String>) -> Self {
        Error::Request {
            field,
            message: message.into(),
        }
    }

    /// The error and its sources on one line, `outer: inner: innermost` (a source whose text
    /// its parent already ends with is not repeated).
    ///
    /// ```
    /// use grasp::Error;
    /// use grasp::fem_linear::FemError;
    /// let e = Error::from(FemError::Singular { what: "q-system" });
    /// assert_eq!(e.line(), "linear engine: singular system: q-system");
    /// assert_eq!(e.exit_code(), grasp::error::EXIT_NUMERICAL);
    /// ```
    pub fn line(&self) -> String {
        let mut line = self.to_string();
        let mut source = std::error::Error::source(self);
        while let Some(s) = source {
            let text = s.to_string();
            if !text.is_empty() && !line.ends_with(&text) {
                line.push_str(": ");
                line.push_str(&text);
            }
            source = s.source();
        }
        line
    }
}

/// Whether a linear-layer error is about its input (material, force, placement, mesh size).
fn fem_is_input(e: &FemError) -> bool {
    matches!(
        e,
        FemError::InvalidMaterial { .. }
            | FemError::InvalidForce { .. }
            | FemError::NonFinite { .. }
            | FemError::CoincidentContacts { .. }
            | FemError::TooFewElements { .. }
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn input_errors_exit_2_and_solver_failures_exit_3() {
        let bad = Error::Invalid {
            path: "s.json".into(),
            field: "friction".into(),
            message: "negative".into(),
        };
        assert_eq!(bad.exit_code(), EXIT_BAD_INPUT);
        assert_eq!(bad.to_string(), "s.json: friction: negative");
        let req = Error::request("fingers", "too small");
        assert_eq!(req.exit_code(), EXIT_BAD_INPUT);
        assert_eq!(req.line(), "fingers: too small");
        let json = Error::Json {
            path: "s.json".into(),
            json_path: "?".into(),
            line: 2,
            column: 0,
            message: "EOF".into(),
        };
        assert_eq!(json.to_string(), "s.json:2:0: EOF");
    }

    #[test]
    fn layer_errors_keep_their_source_and_exit_code() {
        let placement = Error::from(FemError::CoincidentContacts { s_q: 1.0, s_p: 1.0 });
        assert_eq!(placement.exit_code(), EXIT_BAD_INPUT);
        assert_eq!(
            placement.line(),
            "linear engine: contacts coincide: s_q = 1 m, s_p = 1 m"
        );
        let singular = Error::from(SynthError::Fem(FemError::Singular { what: "K" }));
        assert_eq!(singular.exit_code(), EXIT_NUMERICAL);
        // The synthesis error is transparent over the engine's, so the chain names each once.
        assert_eq!(singular.line(), "grasp synthesis: singular system: K");
        let nested = Error::from(NonlinearError::Fem(FemError::Geom(GeomError::ZeroLength {
            length: 0.0,
        })));
        assert_eq!(nested.exit_code(), EXIT_NUMERICAL);
        assert!(matches!(
            std::error::Error::source(&nested).and_then(|s| s.downcast_ref::<NonlinearError>()),
            Some(NonlinearError::Fem(FemError::Geom(_)))
        ));
        let read = Error::Read {
            path: "s.json".into(),
            source: std::io::Error::other("gone"),
        };
        // The read error's text already ends with its source: not repeated.
        assert_eq!(read.line(), "s.json: cannot read: gone");
    }
}
