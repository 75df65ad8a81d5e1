//! The fuzzer's smoke run over every reader.
//!
//! The fuzzer's smoke run (CI): every reader takes its seeds as values and a few thousand
//! mutations of them without a panic, a hang or a broken round trip.

use adof::fuzz::{FuzzTarget, fuzz_target, mutate};
use rand::SeedableRng;
use std::time::Duration;

#[test]
fn every_reader_survives_a_smoke_run_and_reads_its_seeds() {
    let crashes = crate::common::scratch_dir("fuzz-crashes");
    for target in FuzzTarget::ALL {
        let seeds = target.seeds();
        assert!(!seeds.is_empty(), "{target:?} has seeds");
        for (index, seed) in seeds.iter().enumerate() {
            assert_eq!(target.check(seed), Ok(true), "{target:?} seed {index}");
        }
        let report = fuzz_target(target, 2_000, 7, Duration::from_secs(20), &crashes);
        assert_eq!(report.inputs, 2_000);
        assert!(
            report.failures.is_empty(),
            "{target:?}: {:?}",
            report.failures
        );
        // Not every mutation breaks the file: the readers are reached beyond the first byte.
        assert!(report.accepted > 0, "{target:?}: {report:?}");
    }
    let _ = std::fs::remove_dir_all(&crashes);
}

#[test]
fn clean_errors_are_not_counted_as_values() {
    let text = adof_gripper::ControlSettings::default().to_toml();
    assert_eq!(FuzzTarget::Settings.check(text.as_bytes()), Ok(true));
    assert_eq!(FuzzTarget::Settings.check(b"option = 3\n"), Ok(false));
    assert_eq!(FuzzTarget::EpisodesCsv.check(b"option\n1\n"), Ok(false));
    assert_eq!(FuzzTarget::Log.check(b"{}\n"), Ok(false));
}

#[test]
fn mutations_are_seeded() {
    let corpus = vec![b"a,b,c\n1,2,3\n".to_vec()];
    let run = |seed| {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..50)
            .map(|_| mutate(&corpus[0], &corpus, &mut rng))
            .collect::<Vec<_>>()
    };
    assert_eq!(run(3), run(3));
    assert_ne!(run(3), run(4));
    assert!(run(3).iter().any(|m| m != &corpus[0]));
}

#[test]
fn inputs_the_fuzzer_found_stay_fixed() {
    // Each file in tests/fixtures/fuzz once broke its reader's contract; the name's first
    // word is the target.
    let folder = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/fuzz");
    let mut checked = 0;
    for entry in std::fs::read_dir(&folder).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let target = match name.split('-').next() {
            Some("log") => FuzzTarget::Log,
            Some("episodes") => FuzzTarget::EpisodesCsv,
            other => panic!("{name}: no target {other:?}"),
        };
        let input = std::fs::read(&path).unwrap();
        assert!(
            target.check(&input).is_ok(),
            "{name}: {:?}",
            target.check(&input)
        );
        checked += 1;
    }
    assert!(checked >= 2, "{checked} fixtures");
}
