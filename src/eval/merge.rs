//! `adof eval-merge`: the shards of one `adof eval` run joined into one report.
//!
//! `adof eval-merge DIR...`: joins the folders of a sharded `adof eval` run into one
//! report. Every folder must hold a shard of the same run (same `run.json` but for the
//! shard) and together they must hold each shard exactly once, each shard finished (a
//! resumed one is as good as any) and holding exactly its episodes (one given twice or
//! missing is named); the episodes are put back in the order of the unsharded run, so
//! the merged report equals the unsharded one.

use std::path::PathBuf;

use adof_eval::EpisodeResult;

use super::{RunInfo, print_summary, read_csv, summarize, write_outputs};

use crate::error::{AppError, AppResult};

/// Options of `adof eval-merge`.
#[derive(clap::Args, Debug, Clone)]
pub struct MergeOptions {
    /// The shard folders (each with `run.json` and `episodes.csv`).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Folder for the merged report.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Pool the folders of different people runs (one per held-out person, each with its
    /// own model) instead of joining shards: their episodes, in the order given, pair by
    /// the recorded run they followed.
    #[arg(long)]
    pub pool: bool,
}

fn read_info(dir: &std::path::Path) -> AppResult<RunInfo> {
    let path = dir.join("run.json");
    let text = adof_data::files::read_text(&path)?;
    Ok(serde_json::from_str(&text).map_err(adof_data::JsonError::of(&path))?)
}

/// Reads and checks the shard folders; returns the run (without shard) and its episodes
/// in the unsharded order.
pub fn merge_dirs(dirs: &[PathBuf]) -> AppResult<(RunInfo, Vec<EpisodeResult>)> {
    let mut parts = Vec::new();
    for dir in dirs {
        refuse_unfinished(dir)?;
        let info = read_info(dir)?;
        let rows = read_csv(&dir.join("episodes.csv"))?;
        check_episodes(dir, &info, &rows)?;
        parts.push((dir, info, rows));
    }
    let Some((first_dir, first, _)) = parts.first() else {
        return Err(AppError::Input("no folders to merge".into()));
    };
    let whole = RunInfo {
        shard: None,
        ..first.clone()
    };
    let count = first.shard.map_or(1, |s| s.count);
    let mut slices: Vec<Option<Vec<EpisodeResult>>> = vec![None; count];
    for (dir, info, rows) in &parts {
        let same_run = RunInfo {
            shard: None,
            ..info.clone()
        } == whole;
        if !same_run || info.shard.map_or(1, |s| s.count) != count {
            return Err(AppError::Input(format!(
                "{}: another run than {} (run.json differs)",
                dir.display(),
                first_dir.display()
            )));
        }
        let index = info.shard.map_or(0, |s| s.index);
        if slices[index].replace(rows.clone()).is_some() {
            return Err(AppError::Input(format!(
                "{}: shard {index}/{count} given twice",
                dir.display()
            )));
        }
    }
    let missing: Vec<String> = (0..count)
        .filter(|&i| slices[i].is_none())
        .map(|i| format!("{i}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(AppError::Input(format!(
            "missing shards: {}",
            missing.join(", ")
        )));
    }
    // Shard i holds episodes i, i + N, ...: deal them back in turn.
    let mut queues: Vec<std::vec::IntoIter<EpisodeResult>> = slices
        .into_iter()
        .map(|s| s.unwrap_or_default().into_iter())
        .collect();
    let mut merged = Vec::new();
    'deal: loop {
        for queue in &mut queues {
            match queue.next() {
                Some(row) => merged.push(row),
                None => break 'deal,
            }
        }
    }
    if queues.iter_mut().any(|q| q.next().is_some()) {
        return Err(AppError::Input(
            "the shards' episode counts do not fit one run".into(),
        ));
    }
    Ok((whole, merged))
}

/// An error if `dir` holds a run that was stopped and not resumed to its end.
fn refuse_unfinished(dir: &std::path::Path) -> AppResult<()> {
    let partial = super::journal::journal_path(dir);
    if partial.exists() {
        return Err(AppError::Input(format!(
            "{}: an unfinished run ({} is still there): finish it with `adof eval ... --resume` first",
            dir.display(),
            partial.display()
        )));
    }
    Ok(())
}

/// The episodes of the whole run `info` describes (shard left out), as (option, user, seed),
/// in its order; `None` for people runs written before `run.json` held their counts.
fn planned_keys(info: &RunInfo) -> AppResult<Option<Vec<(u8, String, u64)>>> {
    let mut users = Vec::new();
    for (k, setting) in info.users.iter().enumerate() {
        let hands = info.people_hands.unwrap_or_default();
        let (name, count) = match super::people::parse_user(setting, hands, info.people_habits())? {
            Some(people) => match info.user_episodes.get(k) {
                Some(&count) if info.people_learned_intent.is_empty() => {
                    (people.profile.name, count)
                }
                Some(&count) => {
                    let summary = info.people_learned_summary.unwrap_or_default();
                    let profile = super::people::named_learned(people.profile, summary);
                    (profile.name, count)
                }
                None => return Ok(None),
            },
            None => (setting.clone(), info.episodes),
        };
        users.push((name, count));
    }
    let counts: Vec<u64> = users.iter().map(|(_, count)| *count).collect();
    let whole = info.options.len() as u64 * counts.iter().sum::<u64>();
    let keys = (0..whole)
        .map(|g| {
            let (option, user, k) = super::plan::episode_at(&counts, g);
            (info.options[option], users[user].0.clone(), info.seed + k)
        })
        .collect();
    Ok(Some(keys))
}

/// An error naming the episodes a shard's `rows` hold more often than the run has them,
/// lack, or should not hold (folders whose `run.json` predates the counts are not checked).
fn check_episodes(dir: &std::path::Path, info: &RunInfo, rows: &[EpisodeResult]) -> AppResult<()> {
    use std::collections::BTreeMap;
    type Key = (u8, String, u64);
    let Some(planned) = planned_keys(info)? else {
        return Ok(());
    };
    let (index, count) = info.shard.map_or((0, 1), |s| (s.index, s.count));
    let tally = |keys: &mut dyn Iterator<Item = Key>| {
        let mut counts: BTreeMap<Key, usize> = BTreeMap::new();
        for key in keys {
            *counts.entry(key).or_default() += 1;
        }
        counts
    };
    let mine = tally(&mut planned.into_iter().skip(index).step_by(count));
    let held = tally(&mut rows.iter().map(|r| (r.option, r.user.clone(), r.seed)));
    let name = |(option, user, seed): &Key| {
        super::journal::describe(&(*option, user.clone(), *seed, None, None))
    };
    let listed = |keys: Vec<String>| match keys.len() {
        0..=5 => keys.join("; "),
        n => format!("{} and {} more", keys[..5].join("; "), n - 5),
    };
    let over = |a: &BTreeMap<Key, usize>, b: &BTreeMap<Key, usize>| -> Vec<Key> {
        a.iter()
            .filter(|(k, n)| **n > b.get(*k).copied().unwrap_or(0))
            .map(|(k, _)| k.clone())
            .collect()
    };
    let named = |keys: Vec<Key>| listed(keys.iter().map(name).collect());
    let (extra, missing) = (over(&held, &mine), over(&mine, &held));
    if !extra.is_empty() {
        let (twice, foreign): (Vec<Key>, Vec<Key>) =
            extra.into_iter().partition(|k| mine.contains_key(k));
        if !twice.is_empty() {
            return Err(AppError::Input(format!(
                "{}: episodes given more than once: {}",
                dir.display(),
                named(twice)
            )));
        }
        return Err(AppError::Input(format!(
            "{}: episodes not of shard {index}/{count}: {}",
            dir.display(),
            named(foreign)
        )));
    }
    if !missing.is_empty() {
        return Err(AppError::Input(format!(
            "{}: shard {index}/{count} lacks {} episodes: {}",
            dir.display(),
            missing.len(),
            named(missing)
        )));
    }
    Ok(())
}

/// The folders of people runs pooled (`--pool`): every folder a whole run with people
/// users, on the same scene; the run's description lists every folder's users and model.
pub fn pool_dirs(dirs: &[PathBuf]) -> AppResult<(RunInfo, Vec<EpisodeResult>)> {
    let mut pooled: Option<RunInfo> = None;
    let mut results = Vec::new();
    for dir in dirs {
        refuse_unfinished(dir)?;
        let info = read_info(dir)?;
        let rows = read_csv(&dir.join("episodes.csv"))?;
        if info.shard.is_some() || rows.iter().any(|r| r.file.is_none()) {
            return Err(AppError::Input(format!(
                "{}: --pool joins whole people runs (merge a sharded run first)",
                dir.display()
            )));
        }
        match &mut pooled {
            None => pooled = Some(info),
            Some(all) if all.scene != info.scene => {
                return Err(AppError::Input(format!(
                    "{}: the {} scene, but {} before it",
                    dir.display(),
                    info.scene,
                    all.scene
                )));
            }
            Some(all) => {
                all.users.extend(info.users);
                all.model = format!("{}, {}", all.model, info.model);
                all.model_hash = None;
            }
        }
        results.extend(rows);
    }
    let info = pooled.ok_or_else(|| AppError::Input("no folders to pool".into()))?;
    Ok((info, results))
}

/// Runs `adof eval-merge`.
pub fn run_merge(options: &MergeOptions) -> AppResult<()> {
    let (info, results) = if options.pool {
        pool_dirs(&options.dirs)?
    } else {
        merge_dirs(&options.dirs)?
    };
    let summary = summarize(&results);
    if let Some(dir) = &options.out {
        write_outputs(dir, &info, &results, &summary)?;
    }
    if options.json {
        return crate::print_json(&summary);
    }
    println!(
        "{} episodes from {} folders",
        results.len(),
        options.dirs.len()
    );
    print_summary(&summary);
    Ok(())
}
