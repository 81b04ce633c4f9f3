//! The error of the facade: everything the `grasp` command can report, with its exit status.

use std::path::PathBuf;

/// Exit status for bad input (files, arguments) that the user can fix.
pub const EXIT_BAD_INPUT: i32 = 2;
/// Exit status for a numerical failure (a solver that did not converge, a missing engine).
pub const EXIT_NUMERICAL: i32 = 3;

/// What went wrong, and where.
///
/// Every variant renders as one line that names the file (and the JSON path or line and
/// column inside it) or the command-line option at fault.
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
    /// A command-line argument is out of range.
    #[error("argument {name}: {message}")]
    Argument {
        /// The option (`--nodes`).
        name: &'static str,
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
    /// A solver failed or produced no usable answer.
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// A part of the project that this build does not provide yet.
    #[error("not available yet: {0}")]
    Unavailable(&'static str),
}

fn at_path(json_path: &str) -> String {
    if json_path.is_empty() || json_path == "." || json_path == "?" {
        String::new()
    } else {
        format!("{json_path}: ")
    }
}

impl Error {
    /// The process exit status for this error: [`EXIT_BAD_INPUT`] or [`EXIT_NUMERICAL`].
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Numerical(_) | Error::Unavailable(_) => EXIT_NUMERICAL,
            _ => EXIT_BAD_INPUT,
        }
    }

    /// Shorthand for an [`Error::Argument`].
    pub fn argument(name: &'static str, message: impl Into<String>) -> Self {
        Error::Argument {
            name,
            message: message.into(),
        }
    }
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
        assert_eq!(
            Error::argument("--nodes", "too small").exit_code(),
            EXIT_BAD_INPUT
        );
        assert_eq!(
            Error::Numerical("stalled".into()).exit_code(),
            EXIT_NUMERICAL
        );
        assert_eq!(Error::Unavailable("x").exit_code(), EXIT_NUMERICAL);
        let json = Error::Json {
            path: "s.json".into(),
            json_path: "?".into(),
            line: 2,
            column: 0,
            message: "EOF".into(),
        };
        assert_eq!(json.to_string(), "s.json:2:0: EOF");
    }
}
