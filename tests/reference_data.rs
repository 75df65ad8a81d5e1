//! The committed fixture reads cleanly with the reference-format reader.

use adof_core::reference_data::read_file;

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
