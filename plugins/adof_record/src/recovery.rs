//! Partial files left by a crash or kill, moved into place under free names.
//!
//! [`recover_partials`] moves every `.partial` file of a folder (what a [`LineFile`] leaves
//! when its process dies before finishing) into place, cut to its last whole line;
//! [`free_name`] finds a name not yet taken, by a file or by a file being written.
//!
//! [`LineFile`]: crate::sink::LineFile

use std::fs::OpenOptions;
use std::path::{Path, PathBuf};

use crate::sink::{PARTIAL_SUFFIX, partial_path};

/// Moves every partial file under `folder` (left by a crash or kill) into place, cut to its
/// last whole line; returns the files recovered. A name already taken gets `-recovered`.
pub fn recover_partials(folder: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut recovered = Vec::new();
    let Ok(entries) = std::fs::read_dir(folder) else {
        return Ok(recovered);
    };
    let mut partials: Vec<PathBuf> = entries
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|path| {
            path.is_file()
                && path
                    .file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.ends_with(PARTIAL_SUFFIX))
        })
        .collect();
    partials.sort();
    for partial in partials {
        let bytes = std::fs::read(&partial)?;
        let whole = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        if whole < bytes.len() {
            OpenOptions::new()
                .write(true)
                .open(&partial)?
                .set_len(whole as u64)?;
        }
        let name = partial.to_string_lossy();
        let mut target = PathBuf::from(&name[..name.len() - PARTIAL_SUFFIX.len()]);
        if target.exists() {
            target = free_name(&target, "recovered");
        }
        std::fs::rename(&partial, &target)?;
        recovered.push(target);
    }
    Ok(recovered)
}

/// `path`, or `stem-tag.ext`, `stem-tag-2.ext`, ... whichever does not exist yet.
pub fn free_name(path: &Path, tag: &str) -> PathBuf {
    let stem = path
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let extension = path.extension().map(|e| e.to_string_lossy().into_owned());
    let with = |suffix: String| {
        let name = match &extension {
            Some(ext) => format!("{stem}{suffix}.{ext}"),
            None => format!("{stem}{suffix}"),
        };
        path.with_file_name(name)
    };
    std::iter::once(with(format!("-{tag}")))
        .chain((2..).map(|i| with(format!("-{tag}-{i}"))))
        .find(|candidate| !candidate.exists() && !partial_path(candidate).exists())
        .expect("an unused name")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sink::tests::folder;

    #[test]
    fn recovery_cuts_a_torn_last_line_and_keeps_existing_files() {
        let (_guard, dir) = folder("recover");
        std::fs::write(dir.join("s.csv"), "old\n").unwrap();
        std::fs::write(dir.join("s.csv.partial"), "h\n1\n2").unwrap();
        std::fs::write(dir.join("t.jsonl.partial"), "{}\n").unwrap();
        let recovered = recover_partials(&dir).unwrap();
        assert_eq!(
            recovered,
            vec![dir.join("s-recovered.csv"), dir.join("t.jsonl")]
        );
        assert_eq!(std::fs::read_to_string(&recovered[0]).unwrap(), "h\n1\n");
        assert_eq!(std::fs::read_to_string(dir.join("s.csv")).unwrap(), "old\n");
        assert!(recover_partials(&dir).unwrap().is_empty());
    }
}
