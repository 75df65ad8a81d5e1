//! `adof eval --record`: each finished episode's frames, one reference CSV file each.
//!
//! [`Recordings`] makes the folder before the first episode runs. A file that cannot be
//! written is kept in memory and tried again as each later episode finishes and once at
//! the end; if it still cannot be written the run fails naming it, so no recording is
//! lost without a word.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use adof_eval::EpisodeResult;

use super::SceneChoice;
use crate::error::{AppError, AppResult};

/// Writes each result's frames to `dir` as a reference CSV file,
/// `SCENE-optionN-USER-seedS.csv` (a header, then one row per frame).
pub fn write_frames(dir: &Path, scene: SceneChoice, results: &[EpisodeResult]) -> AppResult<()> {
    adof_data::files::create_folder(dir)?;
    results.iter().try_for_each(|result| {
        let (path, text) = frame_file(dir, scene, result);
        Ok(adof_data::files::write_atomically(&path, text.as_bytes())?)
    })
}

/// One result's frame file: where it goes and what it holds.
fn frame_file(dir: &Path, scene: SceneChoice, result: &EpisodeResult) -> (PathBuf, String) {
    let name = format!(
        "{scene}-option{}-{}-seed{}.csv",
        result.option, result.user, result.seed
    );
    let mut text = adof_data::reference_data::COLUMNS.join(",") + "\n";
    for row in &result.frames {
        text += &adof_data::reference_data::csv_line(row);
        text.push('\n');
    }
    (dir.join(name), text)
}

/// The frame files of a run that writes them as its episodes finish.
pub struct Recordings {
    dir: PathBuf,
    scene: SceneChoice,
    /// Files not written yet (the disk refused them), oldest first.
    pending: Mutex<Vec<(PathBuf, String)>>,
}

impl Recordings {
    /// Recordings into `dir`, made now (with its parents) if it does not exist.
    pub fn open(dir: &Path, scene: SceneChoice) -> AppResult<Self> {
        adof_data::files::create_folder(dir)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            scene,
            pending: Mutex::new(Vec::new()),
        })
    }

    /// Writes `result`'s file after any still pending; returns the first write error
    /// (what failed stays pending).
    pub fn keep(&self, result: &EpisodeResult) -> Result<(), String> {
        let file = frame_file(&self.dir, self.scene, result);
        let mut pending = self.pending.lock().unwrap_or_else(|p| p.into_inner());
        pending.push(file);
        Self::write_pending(&mut pending)
    }

    /// Writes whatever is pending; fails naming the first file that still cannot be
    /// written and how many are left.
    pub fn finish(self) -> AppResult<()> {
        let mut pending = self.pending.into_inner().unwrap_or_else(|p| p.into_inner());
        Self::write_pending(&mut pending).map_err(|error| {
            AppError::Input(format!(
                "{error}: {} recordings of this run could not be written to {}",
                pending.len(),
                self.dir.display()
            ))
        })
    }

    fn write_pending(pending: &mut Vec<(PathBuf, String)>) -> Result<(), String> {
        let mut first_error = None;
        pending.retain(|(path, text)| {
            match adof_data::files::write_atomically(path, text.as_bytes()) {
                Ok(()) => false,
                Err(error) => {
                    first_error.get_or_insert(error.to_string());
                    true
                }
            }
        });
        first_error.map_or(Ok(()), Err)
    }
}
