//! Writing outputs so that a failed run never leaves a half-written file
//! under the name asked for: write to a temporary name in the same
//! directory, rename when complete.

use std::io::Write;
use std::path::{Path, PathBuf};

use thiserror::Error;

/// Why an output could not be written.
#[derive(Debug, Error)]
pub enum OutputError {
    /// The directory could not be created.
    #[error("cannot create output directory {}: {source}", dir.display())]
    CreateDir {
        /// The directory.
        dir: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The path names no file.
    #[error("output path {} has no file name", path.display())]
    NoFileName {
        /// The path.
        path: PathBuf,
    },
    /// The file could not be created or written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The finished file could not be renamed to its name.
    #[error("cannot move {} to {}: {source}", from.display(), to.display())]
    Rename {
        /// The temporary file.
        from: PathBuf,
        /// The name asked for.
        to: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// The temporary name, in the same directory, under which `path` is written
/// before the rename; the directory is created if needed.
pub fn temporary_path(path: &Path) -> Result<PathBuf, OutputError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir).map_err(|source| OutputError::CreateDir {
        dir: dir.clone(),
        source,
    })?;
    let name = path.file_name().ok_or_else(|| OutputError::NoFileName {
        path: path.to_path_buf(),
    })?;
    Ok(dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    )))
}

/// Renames the finished temporary file `tmp` to `path`.
pub fn commit(tmp: &Path, path: &Path) -> Result<(), OutputError> {
    std::fs::rename(tmp, path).map_err(|source| OutputError::Rename {
        from: tmp.to_path_buf(),
        to: path.to_path_buf(),
        source,
    })
}

/// Writes `contents` to `path` through a temporary file in the same
/// directory and a rename, creating the directory if needed.
pub fn write_atomically(path: &Path, contents: &[u8]) -> Result<(), OutputError> {
    let tmp = temporary_path(path)?;
    let result = std::fs::File::create(&tmp)
        .and_then(|mut file| {
            file.write_all(contents)?;
            file.sync_all()
        })
        .map_err(|source| OutputError::Write {
            path: tmp.clone(),
            source,
        })
        .and_then(|()| commit(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
