//! The study protocol and the run plan it gives a participant.
//!
//! The study protocol (`[study]` in the settings file) and the run plan it gives a
//! participant: which control method, with or without spikes, on which layout.

use std::path::Path;

use adof_gripper::{ControlOption, settings_line, toml_error_line};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{StudyError, StudyResult};

/// How a study runs; the defaults are the paper's protocol.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyProtocol {
    /// The two methods compared, as control options: the standard one first, then the
    /// adaptive one (the paper: 2 and 4).
    pub methods: [u8; 2],
    /// Runs per participant (12).
    pub runs: usize,
    /// Consecutive runs with the same method (3); the methods alternate by block.
    pub runs_per_block: usize,
    /// The first run (1-based) with spikes on the boxes (7: after 6 runs).
    pub spikes_from_run: usize,
    /// Scene seconds after which a run ends unfinished.
    pub time_limit_s: f64,
    /// Ask the speed and ease ratings at the end.
    pub questionnaire: bool,
    /// Record each run's demonstrations (reference CSV and log) in the participant's folder.
    pub record: bool,
}

impl Default for StudyProtocol {
    fn default() -> Self {
        Self {
            methods: [2, 4],
            runs: 12,
            runs_per_block: 3,
            spikes_from_run: 7,
            time_limit_s: 300.0,
            questionnaire: true,
            record: true,
        }
    }
}

/// One planned run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlannedRun {
    /// 1-based run number.
    pub run: usize,
    /// 1-based block number.
    pub block: usize,
    /// The control option.
    pub option: u8,
    /// Boxes with spikes.
    pub spikes: bool,
    /// The layout's seed.
    pub seed: u64,
}

impl StudyProtocol {
    /// The `[study]` section of the settings file at `path` (defaults where it is absent).
    /// A bad entry is an error naming file, line and field: a study does not start on a
    /// protocol other than the one written down.
    pub fn load(path: &Path) -> StudyResult<Self> {
        let text = adof_data::files::read_text(path)?;
        Self::parse(path, &text)
    }

    /// Parses the `[study]` section of settings `text` (`path` names it in errors).
    pub fn parse(path: &Path, text: &str) -> StudyResult<Self> {
        let setting = |line: usize, field: &str, message: String| StudyError::Setting {
            file: path.to_path_buf(),
            line,
            field: field.to_string(),
            message,
        };
        let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            setting(
                toml_error_line(text, &e),
                "",
                e.message().trim().to_string(),
            )
        })?;
        let mut protocol = Self::default();
        let Some(section) = table.get("study") else {
            return Ok(protocol);
        };
        let section = section.as_table().ok_or_else(|| {
            let line = settings_line(text, None, "study");
            setting(line, "study", "must be a table ([study])".into())
        })?;
        for (key, value) in section {
            let at = |message: String| {
                let line = settings_line(text, Some("study"), key);
                setting(line, &format!("study.{key}"), message)
            };
            let value = value.clone();
            let result = match key.as_str() {
                "methods" => value.try_into().map(|v| protocol.methods = v),
                "runs" => value.try_into().map(|v| protocol.runs = v),
                "runs_per_block" => value.try_into().map(|v| protocol.runs_per_block = v),
                "spikes_from_run" => value.try_into().map(|v| protocol.spikes_from_run = v),
                "time_limit_s" => value.try_into().map(|v| protocol.time_limit_s = v),
                "questionnaire" => value.try_into().map(|v| protocol.questionnaire = v),
                "record" => value.try_into().map(|v| protocol.record = v),
                _ => return Err(at("unknown study setting".into())),
            };
            result.map_err(|e| at(e.message().to_string()))?;
            protocol.check(key).map_err(|message| at(message.into()))?;
        }
        Ok(protocol)
    }

    /// Whether the value of `key` makes sense.
    fn check(&self, key: &str) -> Result<(), &'static str> {
        match key {
            "methods" => {
                let [a, b] = self.methods;
                if ControlOption::from_number(a).is_none()
                    || ControlOption::from_number(b).is_none()
                {
                    return Err("control options are 1 to 5");
                }
                if a == b {
                    return Err("the two methods must differ");
                }
            }
            "runs" | "runs_per_block" if self.runs == 0 || self.runs_per_block == 0 => {
                return Err("must be at least 1");
            }
            "time_limit_s" if !(self.time_limit_s.is_finite() && self.time_limit_s > 0.0) => {
                return Err("must be a positive number of seconds");
            }
            _ => {}
        }
        Ok(())
    }

    /// The runs of a participant whose draws come from `seed`: the first method is drawn
    /// at random, then the methods alternate every block; spikes from `spikes_from_run`.
    /// Returns the index (0 or 1) of the first method in [`Self::methods`] and the plan.
    pub fn plan(&self, seed: u64) -> (usize, Vec<PlannedRun>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let first = usize::from(rng.random_bool(0.5));
        let runs = (0..self.runs)
            .map(|index| {
                let block = index / self.runs_per_block;
                PlannedRun {
                    run: index + 1,
                    block: block + 1,
                    option: self.methods[(first + block) % 2],
                    spikes: index + 1 >= self.spikes_from_run,
                    seed: rng.random(),
                }
            })
            .collect();
        (first, runs)
    }
}

/// A seed from a participant's ID (FNV-1a), so the same ID gets the same draws.
pub fn seed_of(participant: &str) -> u64 {
    adof_sim::hash_floats(participant.bytes().map(f32::from))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_plan_is_the_papers_protocol() {
        for seed in 0..20 {
            let (first, plan) = StudyProtocol::default().plan(seed);
            assert_eq!(plan.len(), 12);
            let options: Vec<u8> = plan.iter().map(|r| r.option).collect();
            let a = [2, 4][first];
            let b = [2, 4][1 - first];
            assert_eq!(options, [a, a, a, b, b, b, a, a, a, b, b, b]);
            assert!(plan.iter().all(|r| r.spikes == (r.run > 6)));
        }
        let firsts: Vec<usize> = (0..20)
            .map(|s| StudyProtocol::default().plan(s).0)
            .collect();
        assert!(firsts.contains(&0) && firsts.contains(&1));
    }

    #[test]
    fn bad_entries_name_file_line_and_field() {
        let path = Path::new("study.toml");
        let error = StudyProtocol::parse(path, "option = 2\n[study]\nruns = 6\nmethods = [2, 9]\n")
            .unwrap_err();
        assert!(
            matches!(&error, StudyError::Setting { line: 4, field, .. } if field == "study.methods"),
            "{error:?}"
        );
        assert_eq!(
            error.to_string(),
            "study.toml:4: study.methods: control options are 1 to 5"
        );
        let error = StudyProtocol::parse(path, "[study]\nrunz = 6\n")
            .unwrap_err()
            .to_string();
        assert!(error.starts_with("study.toml:2: study.runz"), "{error}");
        let error = StudyProtocol::parse(path, "[study]\ntime_limit_s = \"long\"\n")
            .unwrap_err()
            .to_string();
        assert!(
            error.starts_with("study.toml:2: study.time_limit_s"),
            "{error}"
        );
        let protocol =
            StudyProtocol::parse(path, "[study]\nruns = 4\nruns_per_block = 2\n").unwrap();
        assert_eq!((protocol.runs, protocol.runs_per_block), (4, 2));
    }
}
