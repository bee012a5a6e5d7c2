//! The error of the readers of the generator's own text files (CSV and JSON outputs read back
//! by `campaign compare`, `campaign replot` and the reports): the file, and the line where one
//! is known.
use std::path::{Path, PathBuf};

/// A file that cannot be read, or whose content is malformed.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A malformed file.
    #[error("{path}:{line}: {reason}")]
    Format {
        /// The file.
        path: PathBuf,
        /// 1-based line number (0: the whole file).
        line: usize,
        /// What is wrong.
        reason: String,
    },
}

impl FileError {
    /// An I/O error on `path`.
    pub fn io(path: &Path, source: std::io::Error) -> FileError {
        FileError::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// A format error at 1-based `line` of `path`.
    pub fn format(path: &Path, line: usize, reason: impl Into<String>) -> FileError {
        FileError::Format {
            path: path.to_path_buf(),
            line,
            reason: reason.into(),
        }
    }
}

/// The whole text of `path`, or the I/O error naming it.
pub fn read_text(path: &Path) -> Result<String, FileError> {
    std::fs::read_to_string(path).map_err(|e| FileError::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_file_and_line() {
        let p = Path::new("out/fragility.csv");
        assert_eq!(
            FileError::format(p, 3, "`x` is not a number").to_string(),
            "out/fragility.csv:3: `x` is not a number"
        );
        let e = read_text(Path::new("no-such-folder/none.csv")).unwrap_err();
        assert!(matches!(e, FileError::Io { .. }));
        assert!(
            e.to_string().starts_with("no-such-folder/none.csv: "),
            "{e}"
        );
    }
}
