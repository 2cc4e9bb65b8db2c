//! Errors a user can cause, each one line: where, what is wrong, what to do.

use std::fmt;
use std::path::{Path, PathBuf};

/// Everything that can go wrong when loading inputs or writing outputs.
#[derive(Debug)]
pub enum Error {
    /// A scenario or creature file that cannot be used.
    Input {
        file: PathBuf,
        /// 1-based line and column, where the problem has a place in the text.
        position: Option<(usize, usize)>,
        message: String,
    },
    /// A file or folder that cannot be read or written.
    Io {
        path: PathBuf,
        action: &'static str,
        source: std::io::Error,
    },
    /// A request that contradicts itself or the scenario (for example an output folder that
    /// already holds a run).
    Usage(String),
    /// A run whose numbers blew up (see [`crate::stability`]): the scenario and what the guard
    /// found.
    Unstable {
        file: PathBuf,
        fault: Box<crate::stability::Unstable>,
    },
}

impl Error {
    pub fn input(
        file: &Path,
        position: Option<(usize, usize)>,
        message: impl Into<String>,
    ) -> Self {
        Error::Input {
            file: file.to_path_buf(),
            position,
            message: message.into(),
        }
    }

    pub fn io(path: &Path, action: &'static str, source: std::io::Error) -> Self {
        Error::Io {
            path: path.to_path_buf(),
            action,
            source,
        }
    }

    /// Converts a RON parse error into an input error with its position.
    pub fn ron(file: &Path, err: &ron::error::SpannedError) -> Self {
        let position =
            (err.span.start.line > 0).then_some((err.span.start.line, err.span.start.col));
        Error::input(file, position, ron_message(&err.code))
    }
}

fn ron_message(code: &ron::Error) -> String {
    let text = code.to_string();
    match code {
        ron::Error::NoSuchStructField { .. } | ron::Error::NoSuchEnumVariant { .. } => {
            format!("{text}; check the spelling against the README's file reference")
        }
        ron::Error::MissingStructField { .. } => format!("{text}; add it"),
        _ => text,
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Input {
                file,
                position,
                message,
            } => {
                write!(f, "{}", file.display())?;
                if let Some((line, col)) = position {
                    write!(f, ":{line}:{col}")?;
                }
                write!(f, ": {message}")
            }
            Error::Io {
                path,
                action,
                source,
            } => write!(f, "{}: cannot {action}: {source}", path.display()),
            Error::Usage(message) => f.write_str(message),
            Error::Unstable { file, fault } => write!(f, "{}: {fault}", file.display()),
        }
    }
}

impl std::error::Error for Error {}

pub type Result<T, E = Error> = std::result::Result<T, E>;
