//! Atomic file writes: the new content goes to a temporary file beside the target (through
//! `tempfile`) and one rename moves it into place, so a reader, a crash or a full disk never
//! leaves a half-written file behind.

use std::io::Write;
use std::path::Path;

/// Writes `contents` to `path` atomically (the folder must exist). On failure the old file,
/// if any, stays as it was and the error names `path`.
pub fn write_atomically(path: &Path, contents: &[u8]) -> Result<(), String> {
    let folder = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
    let mut temporary = tempfile::Builder::new()
        .prefix(&format!(".{}.", name.unwrap_or_default()))
        .suffix(".partial")
        .tempfile_in(folder)
        .map_err(|e| format!("{}: cannot write: {e}", path.display()))?;
    temporary
        .write_all(contents)
        .and_then(|()| temporary.as_file().sync_all())
        .map_err(|e| format!("{}: cannot write: {e}", path.display()))?;
    temporary
        .persist(path)
        .map_err(|e| format!("{}: cannot write: {}", path.display(), e.error))?;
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
        assert!(error.contains("none/b.json"), "{error}");
    }
}
