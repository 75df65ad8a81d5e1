//! `adof eval`'s run: episodes on worker threads, kept as they finish, resumable.
//!
//! Without `--out` the episodes run and the report is printed. With it, `run.json` is
//! written first, every finished episode goes to the folder's journal at once
//! ([`super::journal`]), SIGTERM and SIGINT stop the run between two rows
//! ([`super::signals`]), and `--resume` runs only what the folder does not hold yet. The
//! finished report is the same as an uninterrupted run's: the same episodes in the same
//! order, the same figures (only the throughput, which measures this process, differs).

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use adof_eval::{
    EpisodeResult, EpisodeSource, EpisodeSpec, ModelLibrary, RunSettings, run_episodes,
    stream_episodes,
};

use super::journal::{Finished, Journal, read_finished};
use super::plan::PlanSubset;
use super::progress::Progress;
use super::recordings::{Recordings, write_frames};
use super::signals::StopOnSignal;
use super::{
    EpisodePlan, EpisodeRun, EvalOptions, RunInfo, Throughput, has_people, plot_times,
    print_summary, scene_model, summarize, throughput_of, write_csv,
};
use crate::error::{AppError, AppResult};

/// The process's resident set, MiB (Linux's `/proc/self/status`; `None` elsewhere).
pub fn resident_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let kib = status.lines().find_map(|l| l.strip_prefix("VmRSS:"))?;
    let kib: f64 = kib.trim().trim_end_matches("kB").trim().parse().ok()?;
    Some(kib / 1024.0)
}

/// Runs the episodes as `settings` says (threads, episodes per app, frames kept), with a
/// progress bar if `progress`; every model is loaded once.
pub fn run_specs(
    specs: &[EpisodeSpec],
    settings: RunSettings,
    progress: bool,
) -> AppResult<EpisodeRun> {
    let progress = Progress::new(specs.len(), 0, Duration::ZERO, progress);
    run_watched(specs, settings, &|_| progress.tick())
}

/// Runs the episodes, `on_done` called as each finishes.
fn run_watched(
    specs: &[EpisodeSpec],
    settings: RunSettings,
    on_done: &(dyn Fn(&EpisodeResult) + Sync),
) -> AppResult<EpisodeRun> {
    let models = ModelLibrary::default();
    let start = std::time::Instant::now();
    let (results, stats) = run_episodes(specs, settings, &models, on_done)?;
    Ok(EpisodeRun {
        results,
        wall_s: start.elapsed().as_secs_f64(),
        batch: settings.batch,
        model_loads: models.loads(),
        stats,
    })
}

/// Writes a report folder: `episodes.csv`, `summary.json`, `run.json`, `times.png`.
pub fn write_outputs(
    dir: &Path,
    info: &RunInfo,
    results: &[EpisodeResult],
    summary: &super::EvalSummary,
) -> AppResult<()> {
    adof_data::files::create_folder(dir)?;
    write_csv(&dir.join("episodes.csv"), results)?;
    adof_data::files::write_json(&dir.join("summary.json"), summary)?;
    adof_data::files::write_json(&dir.join("run.json"), info)?;
    let title = format!(
        "{} scene, {}: completion times per option",
        info.scene,
        info.users.join(", ")
    );
    plot_times(&dir.join("times.png"), results, &title)
}

/// Runs `adof eval`.
pub fn run_eval(options: &EvalOptions) -> AppResult<()> {
    let plan = EpisodePlan::of(options)?;
    let info = RunInfo {
        user_episodes: if has_people(options) {
            plan.user_episodes()
        } else {
            Vec::new()
        },
        ..RunInfo::of(options)
    };
    let settings = RunSettings {
        threads: options.threads,
        batch: options.batch as usize,
        record_frames: options.record.is_some(),
    };
    let (results, mut summary, journal) = match &options.out {
        Some(dir) => {
            let (results, summary, journal) = run_kept(options, dir, &info, &plan, settings)?;
            (results, summary, Some(journal))
        }
        None => {
            let specs = plan.specs();
            let progress = Progress::new(
                specs.len(),
                0,
                Duration::from_secs_f32(options.log_every),
                !options.json,
            );
            let run = run_watched(&specs, settings, &|_| progress.tick())?;
            progress.finish();
            if let Some(dir) = &options.record {
                write_frames(dir, options.scene, &run.results)?;
            }
            let mut summary = summarize(&run.results);
            summary.throughput = Some(run.throughput());
            (run.results, summary, None)
        }
    };
    if let Some(t) = summary.throughput.as_mut() {
        t.resident_mib = t.resident_mib.or(resident_mib());
    }
    if let Some(dir) = &options.out {
        write_outputs(dir, &info, &results, &summary)?;
    }
    if let Some(journal) = journal {
        journal.close()?;
    }
    if options.json {
        return crate::print_json(&summary);
    }
    if let (Some(location), Some(hash)) = (scene_model(options), &info.model_hash) {
        println!("model: {location} (hash {hash})");
    }
    print_summary(&summary);
    Ok(())
}

/// The run into `dir`: checked against a run to resume, `run.json` first, each episode
/// journaled as it finishes, stopped cleanly by a signal; returns every episode of the
/// run in order, the summary and the journal (to close once the report is written).
fn run_kept(
    options: &EvalOptions,
    dir: &Path,
    info: &RunInfo,
    plan: &EpisodePlan,
    settings: RunSettings,
) -> AppResult<(Vec<EpisodeResult>, super::EvalSummary, Journal)> {
    let total = plan.count();
    let finished = earlier_episodes(options, dir, info, plan)?;
    if let Some((file, line)) = &finished.torn {
        eprintln!(
            "warning: {}, line {line}: torn (the run stopped while writing it), dropped",
            file.display()
        );
    }
    let kept = finished.count();
    adof_data::files::create_folder(dir)?;
    adof_data::files::write_json(&dir.join("run.json"), info)?;
    let journal = Arc::new(Journal::open(dir, has_people(options), kept)?);
    if kept > 0 && !options.json {
        println!(
            "resuming: {kept} of {total} episodes kept, {} to run",
            total - kept
        );
    }
    // Only which episodes are done is kept while the others run (the rows are read back
    // from the journal for the report: the memory of a long run stays flat).
    let mut done = vec![false; total];
    for (i, _) in finished.results {
        done[i] = true;
    }
    // The episodes still to run, each made as it is claimed.
    let todo = PlanSubset {
        plan,
        indices: (0..total).filter(|&i| !done[i]).collect(),
    };
    drop(done);
    let progress = Progress::new(
        todo.count(),
        kept,
        Duration::from_secs_f32(options.log_every),
        !options.json,
    );
    let watcher = StopOnSignal::watch(journal.clone(), resume_command());
    let told = AtomicBool::new(false);
    let recordings = options
        .record
        .as_deref()
        .map(|d| Recordings::open(d, options.scene))
        .transpose()?;
    let models = ModelLibrary::default();
    let start = std::time::Instant::now();
    let stats = stream_episodes(&todo, settings, &models, &|result| {
        let frames = recordings.as_ref().map(|r| r.keep(result));
        let appended = journal.append(result);
        let error = frames
            .and_then(Result::err)
            .or(appended.err().map(|e| e.to_string()))
            .or_else(|| journal.error());
        match error {
            Some(error) if !told.swap(true, Ordering::SeqCst) => {
                eprintln!("warning: {error} (finished rows kept in memory, retrying)");
            }
            None if told.swap(false, Ordering::SeqCst) => {
                eprintln!("{}: writing again", journal.path().display());
            }
            _ => {}
        }
        progress.tick();
    })?;
    let wall_s = start.elapsed().as_secs_f64();
    progress.finish();
    drop(watcher);
    let throughput = Throughput {
        kept_episodes: kept,
        resident_mib: resident_mib(),
        ..throughput_of(todo.count(), wall_s, settings.batch, models.loads(), stats)
    };
    // Every row on disk, or the run fails naming the file (what is on disk stays whole
    // and --resume runs the rest).
    journal.check()?;
    if let Some(recordings) = recordings {
        recordings.finish()?;
    }
    let rows = read_finished(dir, plan)?;
    if rows.count() < total {
        return Err(AppError::Input(format!(
            "{}: {} of {} episodes written; run the same command with --resume",
            journal.path().display(),
            rows.count(),
            total
        )));
    }
    let results: Vec<EpisodeResult> = rows.results.into_iter().map(|(_, r)| r).collect();
    let mut summary = summarize(&results);
    summary.throughput = Some(throughput);
    let journal = Arc::into_inner(journal)
        .ok_or_else(|| AppError::Input("the journal is still in use".into()))?;
    Ok((results, summary, journal))
}

/// The episodes `dir` already holds for this run: with `--resume`, those of its journal
/// or finished table once its `run.json` is checked to be this run's; without, none (a
/// folder with an unfinished run is refused, so nothing it holds is lost).
fn earlier_episodes(
    options: &EvalOptions,
    dir: &Path,
    info: &RunInfo,
    plan: &EpisodePlan,
) -> AppResult<Finished> {
    let partial = super::journal::journal_path(dir);
    let fresh = Finished::default();
    if !options.resume {
        if partial.exists() {
            return Err(AppError::Input(format!(
                "{} holds an unfinished run ({}): add --resume to go on with it, or give another --out",
                dir.display(),
                partial.display()
            )));
        }
        return Ok(fresh);
    }
    let run_json = dir.join("run.json");
    if !run_json.exists() {
        return Ok(fresh);
    }
    let text = adof_data::files::read_text(&run_json)?;
    let earlier: serde_json::Value =
        serde_json::from_str(&text).map_err(adof_data::JsonError::of(&run_json))?;
    let now = serde_json::to_value(info).map_err(|e| AppError::Input(e.to_string()))?;
    if let Some((field, was, is)) = first_difference(&earlier, &now) {
        return Err(AppError::Input(format!(
            "--resume: {} is another run: its `{field}` is {was}, this command's is {is}",
            run_json.display()
        )));
    }
    read_finished(dir, plan)
}

/// The first field (in `now`'s order, then `earlier`'s) whose value differs: its name,
/// the earlier value and the new one.
fn first_difference(
    earlier: &serde_json::Value,
    now: &serde_json::Value,
) -> Option<(String, String, String)> {
    let (Some(a), Some(b)) = (earlier.as_object(), now.as_object()) else {
        return (earlier != now).then(|| ("run".into(), earlier.to_string(), now.to_string()));
    };
    let absent = serde_json::Value::String("absent".into());
    b.keys()
        .chain(a.keys().filter(|k| !b.contains_key(*k)))
        .find(|k| a.get(*k) != b.get(*k))
        .map(|k| {
            let show = |v: Option<&serde_json::Value>| v.unwrap_or(&absent).to_string();
            (k.clone(), show(a.get(k)), show(b.get(k)))
        })
}

/// This process's command line with `--resume` (added if it is not there).
fn resume_command() -> String {
    let mut args: Vec<String> = std::env::args().collect();
    if !args.iter().any(|a| a == "--resume") {
        args.push("--resume".into());
    }
    args.join(" ")
}
