//! The episodes of an `adof eval` command, made one at a time as they are run.
//!
//! An [`EpisodePlan`] holds what the episodes share (options, users with their people
//! runs, seeds, scene, source) and makes episode `i` when asked: a run of 100,000
//! episodes does not hold 100,000 specs. Its order is the report's: per option, per user,
//! per seed (or recorded run), every N-th from the I-th with `--shard I/N`.

use std::sync::Arc;

use adof_core::UpdatePolicy;
use adof_eval::{AdaptiveSource, EpisodeSource, EpisodeSpec};
use adof_gripper::ControlOption;
use adof_sim::Completion;
use adof_users::{LearnedIntent, PersonRun, UserProfile};

use super::{EvalOptions, Shard, has_people, people, people_hands};
use crate::error::{AppError, AppResult};

/// The episodes of one user per option: a preset's seeds or a person's recorded runs.
#[derive(Debug, Clone)]
enum UserEpisodes {
    /// `count` seeds from the first.
    Seeds(u64),
    /// One episode per recorded run.
    Runs(Vec<PersonRun>),
}

impl UserEpisodes {
    fn count(&self) -> u64 {
        match self {
            Self::Seeds(count) => *count,
            Self::Runs(runs) => runs.len() as u64,
        }
    }
}

/// The episodes a command asks for, made one at a time.
#[derive(Debug, Clone)]
pub struct EpisodePlan {
    options: Vec<ControlOption>,
    users: Vec<(UserProfile, UserEpisodes)>,
    /// The people users' learned intent (`--learned-intent`), if they have one.
    learned_intent: Option<Arc<LearnedIntent>>,
    /// People runs ask only for the boxes the person held (not `--both-boxes`).
    persons_task: bool,
    seed: u64,
    spikes: bool,
    time_limit_s: f64,
    source: AdaptiveSource,
    completion: Completion,
    update_policy: UpdatePolicy,
    shard: Option<Shard>,
}

impl EpisodePlan {
    /// The plan of `options` (people runs read once here).
    pub fn of(options: &EvalOptions) -> AppResult<Self> {
        let spikes = options.scene.spikes();
        let completion = Completion::from_name(&options.completion).ok_or_else(|| {
            AppError::Arguments(format!(
                "unknown completion `{}` (each-delivered or both-at-once)",
                options.completion
            ))
        })?;
        let update_policy = UpdatePolicy::from_name(&options.update_policy).ok_or_else(|| {
            AppError::Arguments(format!(
                "unknown update policy `{}` ({})",
                options.update_policy,
                UpdatePolicy::NAMES.join(", ")
            ))
        })?;
        if options.persons_task && has_people(options) && completion != Completion::EachDelivered {
            return Err(AppError::Arguments(format!(
                "people runs ask for the person's task, which needs `--completion \
                 each-delivered`, not `{}`: add `--both-boxes`",
                options.completion
            )));
        }
        let learned_intent = people::learned_intent(options)?;
        let mut users = Vec::new();
        for name in &options.users {
            users.push(
                match people::parse_user(name, people_hands(options), people::habits(options))? {
                    Some(mut people) => {
                        let runs = people::load_runs(&people, spikes)?;
                        if let Some(learned) = &learned_intent {
                            people::check_unseen(&people.path, learned)?;
                            people.profile =
                                people::named_learned(people.profile, learned.summary());
                        }
                        (people.profile, UserEpisodes::Runs(runs))
                    }
                    None => (
                        UserProfile::named(name)?,
                        UserEpisodes::Seeds(options.episodes),
                    ),
                },
            );
        }
        let mut numbers = Vec::new();
        for &number in &options.options {
            numbers.push(
                ControlOption::from_number(number).ok_or_else(|| {
                    AppError::Arguments(format!("no control option {number} (1-5)"))
                })?,
            );
        }
        Ok(Self {
            options: numbers,
            users,
            learned_intent,
            persons_task: options.persons_task,
            seed: options.seed,
            spikes,
            time_limit_s: options.time_limit,
            source: AdaptiveSource::from_setting(&options.model, &crate::models::catalog()),
            completion,
            update_policy,
            shard: options.shard,
        })
    }

    /// The episodes per option of each user of the whole run (before a shard is taken).
    pub fn user_episodes(&self) -> Vec<u64> {
        self.users.iter().map(|(_, e)| e.count()).collect()
    }

    /// Episodes of the whole run.
    fn whole(&self) -> usize {
        self.options.len() * self.user_episodes().iter().sum::<u64>() as usize
    }

    /// Every episode, in order.
    pub fn specs(&self) -> Vec<EpisodeSpec> {
        (0..self.count()).map(|i| self.spec(i)).collect()
    }
}

impl EpisodeSource for EpisodePlan {
    fn count(&self) -> usize {
        match self.shard {
            Some(s) => self.whole().saturating_sub(s.index).div_ceil(s.count),
            None => self.whole(),
        }
    }

    fn spec(&self, index: usize) -> EpisodeSpec {
        let whole = self.shard.map_or(index, |s| s.index + index * s.count) as u64;
        let (option, user, k) = episode_at(&self.user_episodes(), whole);
        let option = self.options[option];
        let (user, episodes) = &self.users[user];
        let person = match episodes {
            UserEpisodes::Seeds(_) => None,
            UserEpisodes::Runs(runs) => Some(runs[k as usize].clone()),
        };
        let learned_intent = person.as_ref().and(self.learned_intent.clone());
        EpisodeSpec {
            option,
            user: user.clone(),
            seed: self.seed + k,
            spikes: self.spikes,
            time_limit_s: self.time_limit_s,
            source: self.source.clone(),
            completion: self.completion,
            update_policy: self.update_policy,
            person,
            learned_intent,
            persons_task: self.persons_task,
        }
    }
}

/// Where episode `whole` of a run (unsharded, in its order) lies, for users with `counts`
/// episodes per option each: the option's index, the user's index and the user's episode
/// (seed offset or recorded run).
pub(crate) fn episode_at(counts: &[u64], whole: u64) -> (usize, usize, u64) {
    let per_option: u64 = counts.iter().sum();
    let mut k = whole % per_option;
    let user = counts
        .iter()
        .position(|&count| {
            let inside = k < count;
            if !inside {
                k -= count;
            }
            inside
        })
        .expect("the index lies within the run");
    ((whole / per_option) as usize, user, k)
}

/// Some episodes of a plan (those a resumed run has still to run), by index.
pub struct PlanSubset<'a> {
    /// The whole plan.
    pub plan: &'a EpisodePlan,
    /// The plan's indices, in order.
    pub indices: Vec<usize>,
}

impl EpisodeSource for PlanSubset<'_> {
    fn count(&self) -> usize {
        self.indices.len()
    }

    fn spec(&self, index: usize) -> EpisodeSpec {
        self.plan.spec(self.indices[index])
    }
}
