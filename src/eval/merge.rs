//! `adof eval-merge`: the shards of one `adof eval` run joined into one report.
//!
//! `adof eval-merge DIR...`: joins the folders of a sharded `adof eval` run into one
//! report. Every folder must hold a shard of the same run (same `run.json` but for the
//! shard) and together they must hold each shard exactly once; the episodes are put back
//! in the order of the unsharded run, so the merged report equals the unsharded one.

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
        parts.push((dir, read_info(dir)?, read_csv(&dir.join("episodes.csv"))?));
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

/// The folders of people runs pooled (`--pool`): every folder a whole run with people
/// users, on the same scene; the run's description lists every folder's users and model.
pub fn pool_dirs(dirs: &[PathBuf]) -> AppResult<(RunInfo, Vec<EpisodeResult>)> {
    let mut pooled: Option<RunInfo> = None;
    let mut results = Vec::new();
    for dir in dirs {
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
