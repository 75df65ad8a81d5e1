//! `--users people:PATH`: simulated users that start from and follow people's runs.
//!
//! A user setting `people:PATH` runs one episode per recorded run under `PATH` (a
//! reference CSV file or a folder of them) with the primary people user
//! ([`UserProfile::person`] at [`adof_users::PRIMARY_PATH_WEIGHT`]);
//! `people:PATH@LAMBDA` picks another path weight. The run's scene is the folder's: a
//! path through a `Dataset_boxes_with_poles` (or `spikes`) folder is the spikes scene, one
//! through `Dataset_square_boxes` (or `square`) the square one.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use adof_users::learned::Summary;
use adof_users::{Hands, LearnedIntent, PersonRun, UserProfile, person_runs};

use crate::error::{AppError, AppResult};

/// The prefix of a people user setting.
pub const PEOPLE_PREFIX: &str = "people:";

/// A parsed `people:PATH[@LAMBDA]` setting.
#[derive(Debug, Clone, PartialEq)]
pub struct PeopleUsers {
    /// Where the runs are read from.
    pub path: PathBuf,
    /// The simulated user that follows them.
    pub profile: UserProfile,
}

/// The habits a command line gives its people users besides their hands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PeopleHabits {
    /// They hold a box without squeezing (`--hold-without-squeezing`).
    pub holds: bool,
    /// They try the person's way in again after it failed (`--keep-the-persons-way`).
    pub keeps_way: bool,
    /// They turn as they move in on the person's way (`--turn-on-the-way-in`).
    pub turns_on_the_way_in: bool,
}

/// A user setting: a preset's name, or `people:PATH[@LAMBDA]` (a user with `hands` and
/// `habits`).
pub fn parse_user(
    setting: &str,
    hands: Hands,
    habits: PeopleHabits,
) -> AppResult<Option<PeopleUsers>> {
    let Some(rest) = setting.strip_prefix(PEOPLE_PREFIX) else {
        UserProfile::named(setting)?;
        return Ok(None);
    };
    let (path, weight) = match rest.rsplit_once('@') {
        Some((path, weight)) => {
            let lambda = weight
                .trim()
                .parse::<f32>()
                .ok()
                .filter(|w| w.is_finite() && *w >= 0.0);
            let lambda = lambda.ok_or_else(|| {
                AppError::Arguments(format!(
                    "`{setting}`: the path weight after @ must be a number 0 or above, not `{weight}`"
                ))
            })?;
            (path, lambda)
        }
        None => (rest, adof_users::PRIMARY_PATH_WEIGHT),
    };
    if path.is_empty() {
        return Err(AppError::Arguments(format!(
            "`{setting}`: name a file or folder of people's runs after `people:`"
        )));
    }
    let mut profile = UserProfile::person(weight).with_hands(hands);
    if habits.holds {
        profile = profile.holding_without_squeezing();
    }
    if habits.keeps_way {
        profile = profile.keeping_the_persons_way();
    }
    if habits.turns_on_the_way_in {
        profile = profile.turning_on_the_way_in();
    }
    Ok(Some(PeopleUsers {
        path: PathBuf::from(path),
        profile,
    }))
}

/// The people users' habits `options` set.
pub fn habits(options: &super::EvalOptions) -> PeopleHabits {
    PeopleHabits {
        holds: options.hold_without_squeezing,
        keeps_way: options.keep_the_persons_way,
        turns_on_the_way_in: options.turn_on_the_way_in,
    }
}

/// A `--users` entry checked as the command line is read: a preset's name or
/// `people:PATH[@LAMBDA]`; the error names what is allowed.
pub fn user_setting(text: &str) -> Result<String, String> {
    match parse_user(text, Hands::default(), PeopleHabits::default()) {
        Ok(_) => Ok(text.to_string()),
        Err(AppError::User(unknown)) => Err(format!("{unknown}, or people:PATH[@LAMBDA]")),
        Err(error) => Err(error.to_string()),
    }
}

/// Whether `path` names the spikes scene's data (`Some(true)`), the square one's
/// (`Some(false)`), or neither.
pub fn scene_of_path(path: &Path) -> Option<bool> {
    path.components().find_map(|part| {
        let name = part.as_os_str().to_string_lossy().to_lowercase();
        if name.contains("poles") || name.contains("spikes") {
            Some(true)
        } else if name.contains("square") {
            Some(false)
        } else {
            None
        }
    })
}

/// The runs of `users`, checked against the scene the run is for (`spikes`).
pub fn load_runs(users: &PeopleUsers, spikes: bool) -> AppResult<Vec<PersonRun>> {
    if let Some(folder_spikes) = scene_of_path(&users.path).filter(|s| *s != spikes) {
        let (folder, asked) = if folder_spikes {
            ("spikes", "square")
        } else {
            ("square", "spikes")
        };
        return Err(AppError::Arguments(format!(
            "{}: these are runs of the {folder} scene, but the run is for the {asked} scene \
             (set --scene {folder})",
            users.path.display()
        )));
    }
    let runs = person_runs(&users.path)?;
    if runs.is_empty() {
        return Err(AppError::Input(format!(
            "{}: no recorded runs in the reference CSV format",
            users.path.display()
        )));
    }
    let inside = runs
        .iter()
        .filter(|r| (0..2).any(|b| r.layout.box_inside_the_gripper(b, spikes)))
        .count();
    if inside > 0 {
        println!(
            "{}: {inside} of {} runs start with a box inside the gripper; it starts moved clear of it",
            users.path.display(),
            runs.len()
        );
    }
    Ok(runs)
}

/// `profile` as a user with a learned intent summarised by `summary` is named
/// (`people-learned`, `people-l3-learned-median`, ...).
pub fn named_learned(profile: UserProfile, summary: Summary) -> UserProfile {
    let suffix = match summary {
        Summary::Mean => "learned".to_string(),
        other => format!("learned-{}", other.name()),
    };
    UserProfile {
        name: format!("{}-{suffix}", profile.name),
        ..profile
    }
}

/// The summary a `--learned-summary` name stands for; an error names the ones allowed.
fn learned_summary(name: &str) -> AppResult<Summary> {
    Summary::from_name(name).ok_or_else(|| {
        AppError::Arguments(format!(
            "unknown learned summary `{name}` ({})",
            Summary::NAMES.join(", ")
        ))
    })
}

/// The learned intent `--learned-intent` names, read once (`None` without it).
pub fn learned_intent(options: &super::EvalOptions) -> AppResult<Option<Arc<LearnedIntent>>> {
    if options.learned_intent.is_empty() {
        return Ok(None);
    }
    if !super::has_people(options) {
        return Err(AppError::Arguments(
            "--learned-intent applies to people users (`--users people:PATH`) only".into(),
        ));
    }
    let summary = learned_summary(&options.learned_summary)?;
    let intent = LearnedIntent::from_paths(&options.learned_intent)?.with_summary(summary);
    if intent.rows() == 0 {
        return Err(AppError::Input(format!(
            "--learned-intent {}: no recorded rows in the reference CSV format",
            list(intent.sources())
        )));
    }
    Ok(Some(Arc::new(intent)))
}

/// An error if the runs under `served` (a person's, whose layouts a learned user runs)
/// lie among the runs `learned` was read from, or hold them: the intent must come from
/// other people.
pub fn check_unseen(served: &Path, learned: &LearnedIntent) -> AppResult<()> {
    let resolved = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let person = resolved(served);
    for source in learned.sources() {
        let source_path = resolved(source);
        if person.starts_with(&source_path) || source_path.starts_with(&person) {
            return Err(AppError::Arguments(format!(
                "--learned-intent {}: it holds the runs of people:{}, whom the users serve; \
                 learn the intent from other people only",
                source.display(),
                served.display()
            )));
        }
    }
    Ok(())
}

/// Paths joined with commas.
fn list(paths: &[PathBuf]) -> String {
    let names: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
    names.join(",")
}
