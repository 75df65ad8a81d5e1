//! The CSV tables read back exactly, bad rows named by line and column.
//!
//! The CSV tables (`episodes.csv`, `runs.csv`): text fields quoted where they need it and
//! read back exactly, bad rows named by file, line and column.

use adof_data::table::TableError;
use adof_eval::EpisodeResult;

fn episode(user: &str, final_phase: &str, time_s: f64) -> EpisodeResult {
    EpisodeResult {
        option: 4,
        user: user.into(),
        seed: 7,
        success: true,
        time_s,
        first_delivery_s: Some(12.5),
        mode_switches: 3,
        idle_share: 0.25,
        button_presses: 9,
        path_length_px: 1e-7,
        final_phase: final_phase.into(),
        cardinal_dof_share: 0.1 + 0.2,
        approach_s: 1.5,
        enter_s: 0.25,
        grasp_s: 0.1 + 0.2,
        carry_s: 7.0,
        release_s: 0.0,
        back_off_s: 1e-9,
        approach_switches: 2,
        enter_switches: 0,
        grasp_switches: 1,
        carry_switches: 0,
        release_switches: 0,
        back_off_switches: u64::MAX,
        frames: Vec::new(),
        file: None,
        sequence: None,
        off_intent_s: None,
        switch_wait_share: None,
        first_dof_share: None,
    }
}

#[test]
fn text_with_commas_quotes_and_line_ends_reads_back_exactly() {
    let dir = crate::common::scratch_dir("table-quoting");
    let path = dir.join("episodes.csv");
    let rows = vec![
        episode("expert, tired", "Carry(\"box 1\")", 31.0),
        episode("novice\nline two", "", 240.0),
        episode("  padded  ", " x ", 1.0),
        EpisodeResult {
            first_delivery_s: None,
            ..episode("plain", "Done", 0.1 + 0.2)
        },
    ];
    adof::eval::write_csv(&path, &rows).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("\"expert, tired\""), "{text}");
    assert_eq!(adof::eval::read_csv(&path).unwrap(), rows);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_rows_name_file_line_and_column() {
    let dir = crate::common::scratch_dir("table-errors");
    let path = dir.join("episodes.csv");
    adof::eval::write_csv(&path, &[episode("expert", "Done", 30.0)]).unwrap();
    let good = std::fs::read_to_string(&path).unwrap();
    let (header, row) = good.split_once('\n').unwrap();
    let read_with = |body: &str| {
        std::fs::write(&path, format!("{header}\n{body}")).unwrap();
        adof::eval::read_csv(&path).unwrap_err()
    };
    // A blank line is skipped, so the bad row is still named by its own line.
    let error = read_with(&format!("\n{}", row.replacen("4,", "x,", 1)));
    assert!(
        matches!(&error, TableError::Field { line: 3, column, .. } if column == "option"),
        "{error:?}"
    );
    assert!(
        error.to_string().contains("episodes.csv:3: column option"),
        "{error}"
    );
    let error = read_with(&row.replacen("30.0", "NaN", 1)).to_string();
    assert!(error.contains(":2: column time_s: not finite"), "{error}");
    let error = read_with(&row.replacen(",1.5,", ",NaN,", 1)).to_string();
    assert!(
        error.contains(":2: column approach_s: not finite"),
        "{error}"
    );
    let error = read_with(&row.replacen(",0.30000000000000004,", ",NaN,", 1)).to_string();
    assert!(
        error.contains(":2: column cardinal_dof_share: not finite"),
        "{error}"
    );
    let error = read_with(&row.replacen(",18446744073709551615", ",-1", 1)).to_string();
    assert!(error.contains(":2: column back_off_switches"), "{error}");
    let error = read_with("4,expert,7\n");
    assert!(
        matches!(
            error,
            TableError::FieldCount {
                line: 2,
                found: 3,
                expected: 24,
                ..
            }
        ),
        "{error:?}"
    );
    assert!(
        error.to_string().contains(":2: 3 fields, expected 24"),
        "{error}"
    );
    std::fs::write(&path, "option,seed\n").unwrap();
    let error = adof::eval::read_csv(&path).unwrap_err().to_string();
    assert!(
        error.contains("episodes.csv:1: expected the header"),
        "{error}"
    );
    let error = adof::eval::read_csv(&dir.join("none.csv")).unwrap_err();
    assert!(matches!(error, TableError::Read { .. }), "{error:?}");
    assert!(
        error.to_string().contains("none.csv: cannot read"),
        "{error}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_study_run_line_reads_back_through_the_runs_file() {
    use adof_study::results::{RUN_COLUMNS, RunResult, read_runs};
    let run = RunResult {
        run: 2,
        block: 1,
        option: 3,
        spikes: true,
        seed: 11,
        success: false,
        time_s: 300.0,
        mode_switches: 17,
        idle_share: 0.5,
    };
    let dir = crate::common::scratch_dir("table-runs");
    let path = dir.join("runs.csv");
    let line = run.to_csv().unwrap();
    assert!(!line.ends_with('\n'), "{line:?}");
    std::fs::write(&path, format!("{}\n{line}\n", RUN_COLUMNS.join(","))).unwrap();
    assert_eq!(read_runs(&path).unwrap(), [run]);
    let _ = std::fs::remove_dir_all(&dir);
}
