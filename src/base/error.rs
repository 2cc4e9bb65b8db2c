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
    /// A run whose numbers blew up (see [`crate::dynamics::stability`]): the scenario, and the guard's
    /// report (`stability::Unstable`, as text: this low module does not know the stage).
    Unstable { file: PathBuf, report: String },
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

    /// A file that cannot be read or written. Text that is not UTF-8 is bad input, not a
    /// failure to read: it becomes an [`Error::Input`] (exit 2).
    pub fn io(path: &Path, action: &'static str, source: std::io::Error) -> Self {
        if source.kind() == std::io::ErrorKind::InvalidData {
            return Error::input(
                path,
                None,
                "is not UTF-8 text (a binary file, or another encoding): save it as UTF-8",
            );
        }
        Error::Io {
            path: path.to_path_buf(),
            action,
            source,
        }
    }

    /// The same error with paths under `from` named under `to` (an error found in a staging
    /// folder names the folder the user gave).
    pub fn moved(self, from: &Path, to: &Path) -> Self {
        let fix = |p: PathBuf| match p.strip_prefix(from) {
            Ok(rest) => to.join(rest),
            Err(_) => p,
        };
        match self {
            Error::Input {
                file,
                position,
                message,
            } => Error::Input {
                file: fix(file),
                position,
                message: message.replace(&from.display().to_string(), &to.display().to_string()),
            },
            Error::Io {
                path,
                action,
                source,
            } => Error::Io {
                path: fix(path),
                action,
                source,
            },
            other => other,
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
            format!("{text}; check the spelling against docs/formats.md")
        }
        ron::Error::MissingStructField { .. } => format!("{text}; add it"),
        _ => text,
    }
}

/// `text` with every control character (a newline, an escape sequence, a NUL from a broken
/// input) written as an escape, so that an error stays one readable line.
pub fn printable(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.chars().any(char::is_control) {
        return text.into();
    }
    text.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect::<String>()
        .into()
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let line = match self {
            Error::Input {
                file,
                position,
                message,
            } => {
                let at = position.map_or(String::new(), |(line, col)| format!(":{line}:{col}"));
                format!("{}{at}: {message}", file.display())
            }
            Error::Io {
                path,
                action,
                source,
            } => format!("{}: cannot {action}: {source}", path.display()),
            Error::Usage(message) => message.clone(),
            Error::Unstable { file, report } => format!("{}: {report}", file.display()),
        };
        f.write_str(&printable(&line))
    }
}

impl std::error::Error for Error {}

pub type Result<T, E = Error> = std::result::Result<T, E>;
