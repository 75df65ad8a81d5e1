//! Whole files written atomically, and JSON read with clear errors.
//!
//! Atomic file writes: the new content goes to a temporary file beside the target (through
//! `tempfile`) and one rename moves it into place, so a reader, a crash or a full disk never
//! leaves a half-written file behind.

use std::io::Write;
use std::path::Path;

use crate::FileError;

/// Reads `path` as UTF-8 text; the error names the file.
pub fn read_text(path: &Path) -> Result<String, FileError> {
    std::fs::read_to_string(path).map_err(FileError::read(path))
}

/// Reads `path`'s bytes; the error names the file.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>, FileError> {
    std::fs::read(path).map_err(FileError::read(path))
}

/// Creates `folder` and its parents where missing; the error names the folder.
pub fn create_folder(folder: &Path) -> Result<(), FileError> {
    std::fs::create_dir_all(folder).map_err(FileError::write(folder))
}

/// Writes `value` as pretty JSON with a final newline to `path`, atomically.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<(), FileError> {
    let json = serde_json::to_string_pretty(value).map_err(|e| FileError::unwritable(path, e))?;
    write_atomically(path, (json + "\n").as_bytes())
}

/// Writes `contents` to `path` atomically (the folder must exist). On failure the old file,
/// if any, stays as it was and the error names `path`.
pub fn write_atomically(path: &Path, contents: &[u8]) -> Result<(), FileError> {
    let folder = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
    let mut temporary = tempfile::Builder::new()
        .prefix(&format!(".{}.", name.unwrap_or_default()))
        .suffix(".partial")
        .tempfile_in(folder)
        .map_err(FileError::write(path))?;
    temporary
        .write_all(contents)
        .and_then(|()| temporary.as_file().sync_all())
        .map_err(FileError::write(path))?;
    temporary
        .persist(path)
        .map_err(|e| FileError::write(path)(e.error))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_write_replaces_the_whole_file_and_leaves_no_temporary() {
        let folder = tempfile::tempdir().unwrap();
        let path = folder.path().join("a.json");
        write_atomically(&path, b"old, longer content\n").unwrap();
        write_atomically(&path, b"new\n").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new\n");
        let names: Vec<_> = std::fs::read_dir(folder.path()).unwrap().collect();
        assert_eq!(names.len(), 1, "only the file itself");
        // A missing folder is an error naming the file; nothing is created.
        let error = write_atomically(&folder.path().join("none/b.json"), b"x").unwrap_err();
        assert!(matches!(error, FileError::Write { .. }), "{error}");
        assert!(error.file().ends_with("none/b.json"), "{error}");
        assert!(
            error.to_string().contains("none/b.json: cannot write"),
            "{error}"
        );
    }
}
