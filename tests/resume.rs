//! Evaluation runs that survive a kill, a stop signal, a torn line and a full disk.
//!
//! Each test runs the `adof` binary (`eval --out`) as a batch job would: killed with
//! SIGKILL at several points, stopped with SIGTERM, resumed with `--resume`, against a
//! changed command, and with a file-size limit that makes the disk "full" part way. The
//! resumed folder must hold the uninterrupted run's `episodes.csv` byte for byte.
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The run every test stops and resumes: 80 short episodes of one option.
const RUN: [&str; 14] = [
    "eval",
    "--scene",
    "square",
    "--options",
    "2,4",
    "--users",
    "expert",
    "--episodes",
    "40",
    "--time-limit",
    "40",
    "--model",
    "oracle",
    "--json",
];

fn folder(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("adof-resume-{name}-"))
        .tempdir()
        .unwrap()
}

fn command(out: &Path, extra: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_adof"));
    command
        .args(RUN)
        .arg("--out")
        .arg(out)
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    command
}

fn run(out: &Path, extra: &[&str]) -> Output {
    command(out, extra).output().unwrap()
}

fn journal(out: &Path) -> PathBuf {
    out.join("episodes.csv.partial")
}

/// Rows in the journal (its lines less the header), 0 while there is none.
fn journal_rows(out: &Path) -> usize {
    std::fs::read(journal(out))
        .map(|b| b.iter().filter(|&&c| c == b'\n').count().saturating_sub(1))
        .unwrap_or(0)
}

/// Starts the run and waits until its journal holds at least `rows` rows (or it ended).
fn started_until(out: &Path, rows: usize) -> Child {
    let mut child = command(out, &[]).spawn().unwrap();
    let deadline = Instant::now() + Duration::from_secs(120);
    while journal_rows(out) < rows && Instant::now() < deadline {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child
}

/// The uninterrupted run's `episodes.csv`, run once per test binary.
fn uninterrupted() -> &'static [u8] {
    static FULL: std::sync::OnceLock<(tempfile::TempDir, Vec<u8>)> = std::sync::OnceLock::new();
    &FULL
        .get_or_init(|| {
            let dir = folder("full");
            let out = dir.path().join("run");
            let output = run(&out, &[]);
            assert!(output.status.success(), "{output:?}");
            assert!(!journal(&out).exists(), "a finished run leaves no journal");
            let csv = std::fs::read(out.join("episodes.csv")).unwrap();
            (dir, csv)
        })
        .1
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn a_run_killed_at_any_point_resumes_to_the_uninterrupted_files() {
    let full = uninterrupted();
    let mut killed = 0;
    for rows in [1, 25, 60] {
        let dir = folder("kill");
        let out = dir.path().join("run");
        let mut child = started_until(&out, rows);
        let _ = child.kill();
        let status = child.wait().unwrap();
        let kept = journal_rows(&out);
        if status.code().is_none() {
            killed += 1;
            assert!(kept >= rows, "killed after {rows} rows");
        }
        let output = run(&out, &["--resume"]);
        assert!(output.status.success(), "{}", stderr(&output));
        // Only the episodes not kept ran again.
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
        let throughput = &summary["throughput"];
        if status.code().is_none() {
            assert_eq!(throughput["kept_episodes"], kept, "killed at {rows}");
            assert_eq!(throughput["episodes"], 80 - kept, "killed at {rows}");
        }
        assert_eq!(
            std::fs::read(out.join("episodes.csv")).unwrap(),
            full,
            "killed at {rows}"
        );
        assert!(!journal(&out).exists());
    }
    assert!(
        killed >= 2,
        "only {killed} of 3 runs were killed before they ended"
    );
}

#[test]
fn sigterm_and_sigint_stop_cleanly_keeping_the_finished_rows() {
    let full = String::from_utf8(uninterrupted().to_vec()).unwrap();
    for (signal, name, code) in [
        (libc::SIGTERM, "SIGTERM", 143),
        (libc::SIGINT, "SIGINT", 130),
    ] {
        let dir = folder("signal");
        let out = dir.path().join("run");
        let child = started_until(&out, 10);
        let pid = child.id() as libc::pid_t;
        // SAFETY: a plain kill(2) of our own child.
        assert_eq!(unsafe { libc::kill(pid, signal) }, 0);
        let started = Instant::now();
        let output = child.wait_with_output().unwrap();
        assert!(
            started.elapsed() < Duration::from_secs(5),
            "stopped within seconds"
        );
        let message = stderr(&output);
        assert_eq!(output.status.code(), Some(code), "{message}");
        assert!(message.contains(&format!("stopped by {name}")), "{message}");
        assert!(message.contains("--resume"), "{message}");
        // Every kept row is whole and one of the uninterrupted run's.
        let text = std::fs::read_to_string(journal(&out)).unwrap();
        assert!(text.ends_with('\n'));
        let rows: Vec<&str> = text.lines().skip(1).collect();
        assert!(rows.len() >= 10);
        assert!(rows.iter().all(|row| full.lines().any(|f| f == *row)));
        assert!(!out.join("episodes.csv").exists());
    }
}

#[test]
fn a_torn_last_line_is_dropped_with_a_warning_and_rerun() {
    let full = uninterrupted();
    let dir = folder("torn");
    let out = dir.path().join("run");
    let mut child = started_until(&out, 5);
    let _ = child.kill();
    child.wait().unwrap();
    let rows = journal_rows(&out);
    // The kill as if it came mid-write: half a row, no line end.
    let mut text = std::fs::read(journal(&out)).unwrap();
    text.extend_from_slice(b"2,expert,999,tr");
    std::fs::write(journal(&out), &text).unwrap();
    let output = run(&out, &["--resume"]);
    let message = stderr(&output);
    assert!(output.status.success(), "{message}");
    assert!(
        message.contains(&format!("episodes.csv.partial, line {}: torn", rows + 2)),
        "{message}"
    );
    assert_eq!(std::fs::read(out.join("episodes.csv")).unwrap(), full);
}

#[test]
fn resuming_another_command_is_refused_naming_the_field() {
    let dir = folder("other");
    let out = dir.path().join("run");
    let mut child = started_until(&out, 3);
    let _ = child.kill();
    child.wait().unwrap();
    let kept = std::fs::read(journal(&out)).unwrap();
    let output = run(&out, &["--resume", "--seed", "7"]);
    let message = stderr(&output);
    assert!(!output.status.success());
    assert!(
        message.contains("`seed` is 1, this command's is 7"),
        "{message}"
    );
    // Without --resume the unfinished run is not overwritten either.
    let output = run(&out, &[]);
    assert!(
        stderr(&output).contains("unfinished run"),
        "{}",
        stderr(&output)
    );
    assert_eq!(std::fs::read(journal(&out)).unwrap(), kept);
}

#[test]
fn a_full_disk_fails_naming_the_file_and_keeps_the_rows_written() {
    let full = String::from_utf8(uninterrupted().to_vec()).unwrap();
    let dir = folder("full-disk");
    let out = dir.path().join("run");
    // Files may grow to 6 KB only: the journal fills part way, the report cannot be
    // written (a full volume, as far as the run can tell).
    let limit: libc::rlim_t = 6000;
    let mut limited = command(&out, &[]);
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        use std::os::unix::process::CommandExt;
        limited.pre_exec(move || {
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            let rlimit = libc::rlimit {
                rlim_cur: limit,
                rlim_max: limit,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &rlimit) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let output = limited.output().unwrap();
    let message = stderr(&output);
    assert!(!output.status.success(), "{message}");
    assert!(message.contains(&out.display().to_string()), "{message}");
    // What was written stays whole: every row one of the uninterrupted run's.
    let text = std::fs::read_to_string(journal(&out)).unwrap();
    assert!(text.ends_with('\n') && text.len() as u64 <= limit);
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert!(!rows.is_empty() && rows.len() < 80, "{} rows", rows.len());
    assert!(rows.iter().all(|row| full.lines().any(|f| f == *row)));
    // With room again, the run resumes to the uninterrupted file.
    let output = run(&out, &["--resume"]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(
        std::fs::read_to_string(out.join("episodes.csv")).unwrap(),
        full
    );
}

#[test]
fn without_a_terminal_progress_is_a_line_every_interval() {
    let dir = folder("log");
    // Without `--json` (which hides progress) and with stderr a pipe, not a terminal.
    let output = Command::new(env!("CARGO_BIN_EXE_adof"))
        .args(&RUN[..RUN.len() - 1])
        .args(["--log-every", "0.2", "--out"])
        .arg(dir.path().join("run"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let message = stderr(&output);
    assert!(output.status.success(), "{message}");
    let lines: Vec<&str> = message
        .lines()
        .filter(|l| l.starts_with("episodes "))
        .collect();
    assert!(!lines.is_empty(), "{message}");
    assert!(
        lines.last().unwrap().starts_with("episodes 80/80 (100 %)"),
        "{message}"
    );
    assert!(
        lines.iter().all(|l| l.contains(" per minute, ")),
        "{message}"
    );
}

/// `eval-merge` of `dirs`: its stderr, empty when it succeeded.
fn merged(dirs: &[&Path], out: &Path) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_adof"))
        .arg("eval-merge")
        .args(dirs)
        .arg("--out")
        .arg(out)
        .arg("--json")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    if output.status.success() {
        String::new()
    } else {
        stderr(&output)
    }
}

#[test]
fn merge_takes_resumed_shards_and_names_missing_or_doubled_episodes() {
    let dir = folder("merge");
    let at = |name: &str| dir.path().join(name);
    let shard = |out: &Path, which: &str, extra: &[&str]| {
        let mut args = vec!["--shard", which];
        args.extend(extra);
        let output = run(out, &args);
        assert!(output.status.success(), "{}", stderr(&output));
    };
    shard(&at("whole"), "0/1", &[]);
    shard(&at("s0"), "0/2", &[]);
    // Shard 1 stopped after two rows and resumed: as good as any.
    shard(&at("done1"), "1/2", &[]);
    let rows = std::fs::read_to_string(at("done1/episodes.csv")).unwrap();
    std::fs::create_dir_all(at("s1")).unwrap();
    std::fs::copy(at("done1/run.json"), at("s1/run.json")).unwrap();
    let kept: Vec<&str> = rows.lines().take(3).collect();
    std::fs::write(journal(&at("s1")), kept.join("\n") + "\n").unwrap();
    shard(&at("s1"), "1/2", &["--resume"]);
    assert_eq!(merged(&[&at("s0"), &at("s1")], &at("m")), "");
    assert_eq!(
        std::fs::read(at("m/episodes.csv")).unwrap(),
        std::fs::read(at("whole/episodes.csv")).unwrap()
    );
    // A row gone, a row twice, a shard not finished: refused, naming what is wrong.
    let text = std::fs::read_to_string(at("s1/episodes.csv")).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    let gone = lines.remove(2);
    let seed = gone.split(',').nth(2).unwrap();
    std::fs::write(at("s1/episodes.csv"), lines.join("\n") + "\n").unwrap();
    let message = merged(&[&at("s0"), &at("s1")], &at("m"));
    assert!(
        message.contains(&format!(
            "shard 1/2 lacks 1 episodes: option 2, user expert, seed {seed}"
        )),
        "{message}"
    );
    lines.push(lines[1]);
    lines.push(gone);
    std::fs::write(at("s1/episodes.csv"), lines.join("\n") + "\n").unwrap();
    let message = merged(&[&at("s0"), &at("s1")], &at("m"));
    let twice = lines[1].split(',').nth(2).unwrap();
    assert!(
        message.contains(&format!(
            "more than once: option 2, user expert, seed {twice}"
        )),
        "{message}"
    );
    std::fs::write(journal(&at("s0")), "").unwrap();
    let message = merged(&[&at("s0"), &at("done1")], &at("m"));
    assert!(message.contains("unfinished run"), "{message}");
}
