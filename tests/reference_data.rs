//! The committed fixture reads cleanly with the reference-format reader.

use adof_data::reference_data::read_file;

use crate::common::fixture;

#[test]
fn fixture_files_parse_into_sequences() {
    for file in [
        "square/sDJRPFA_100-0.csv",
        "square/sDJRPFA_100-72.csv",
        "spikes/FmP-2020.10.09_10.10.51.064-first-run.csv",
    ] {
        let sequences = read_file(&fixture(file)).unwrap();
        assert!(!sequences.is_empty(), "{file}");
        let labelled = sequences
            .iter()
            .flat_map(|s| &s.rows)
            .filter(|r| r.is_labelled())
            .count();
        assert!(labelled > 100, "{file}: {labelled} labelled rows");
    }
}

#[test]
fn missing_file_is_an_error_naming_it() {
    let error = read_file(&fixture("nope.csv")).unwrap_err();
    assert!(error.to_string().contains("nope.csv"), "{error}");
}

#[test]
fn folders_are_walked_recursively_for_csv_files_sorted_by_path() {
    use adof_data::reference_data::csv_files;
    let root = crate::common::scratch_dir("csv-walk");
    for name in [
        "b.csv",
        "a/x.CSV",
        "a/deep/y.csv",
        "a-c.csv",
        "notes.txt",
        "a/z.json",
    ] {
        let path = root.join(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, "").unwrap();
    }
    let found: Vec<String> = csv_files(&root)
        .unwrap()
        .iter()
        .map(|p| p.strip_prefix(&root).unwrap().display().to_string())
        .collect();
    // Sorted component by component (a folder's files before a sibling named `a-c.csv`).
    assert_eq!(found, ["a/deep/y.csv", "a/x.CSV", "a-c.csv", "b.csv"]);
    assert_eq!(
        csv_files(&root.join("b.csv")).unwrap(),
        [root.join("b.csv")]
    );
    let missing = csv_files(&root.join("none")).unwrap_err();
    assert!(missing.to_string().contains("none"), "{missing}");
    assert!(
        missing.to_string().contains("cannot read folder"),
        "{missing}"
    );
    let _ = std::fs::remove_dir_all(&root);
}

/// A digest of everything the reader makes of the files (FNV-1a, stable across
/// platforms): paths, sequence starts, every value's bits and the estimated finger closure.
fn digest_of(
    files: &[adof_data::reference_data::DataFile],
    root: &std::path::Path,
) -> (usize, usize, u64) {
    let mut words: Vec<u32> = Vec::new();
    let mut rows = 0;
    for file in files {
        let name = file.path.strip_prefix(root).unwrap().display().to_string();
        words.extend(name.bytes().map(u32::from));
        for sequence in &file.sequences {
            words.push(sequence.first_line as u32);
            for row in &sequence.rows {
                rows += 1;
                for value in row.to_array().iter().chain([&row.fingers]) {
                    let bits = value.to_bits();
                    words.extend([bits as u32, (bits >> 32) as u32]);
                }
            }
        }
    }
    let hash = adof_sim::hash_floats(words.into_iter().map(f32::from_bits));
    (files.len(), rows, hash)
}

#[test]
fn the_original_files_read_as_pinned() {
    let Some(root) = crate::common::shared_dataset("the_original_files_read_as_pinned") else {
        return;
    };
    let files = adof_data::reference_data::read_paths(std::slice::from_ref(&root)).unwrap();
    // Pinned with the hand-written reader the csv crate replaced (main at 771fe5a).
    assert_eq!(
        digest_of(&files, &root),
        (123, 472_898, 14_346_134_503_084_504_902)
    );
}
