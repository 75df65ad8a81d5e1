//! `adof dofs pca`: the static DoF set of a data set, written as JSON.
//!
//! `adof dofs pca`: the static DoF set of a data set (the eigenvectors of the covariance
//! of its recorded commands), written as JSON for the demo's adaptive options.

use std::path::PathBuf;

use adof_data::reference_data::read_paths;
use adof_gripper::{StoredDofSet, label_covariance};

use crate::error::{AppError, AppResult};

/// Options of `adof dofs pca`.
#[derive(clap::Args, Debug, Clone)]
pub struct PcaOptions {
    /// CSV files or folders (read recursively) in the reference format.
    #[arg(long = "data", required = true, num_args = 1..)]
    pub data: Vec<PathBuf>,
    /// Where to write the DoF set (JSON).
    #[arg(long)]
    pub out: PathBuf,
}

/// Reads all rows, builds the label covariance and writes its DoF set.
pub fn run_pca(options: &PcaOptions) -> AppResult<()> {
    let files = read_paths(&options.data)?;
    let rows: Vec<_> = files
        .into_iter()
        .flat_map(|file| file.sequences)
        .flat_map(|sequence| sequence.rows)
        .collect();
    let labelled = rows.iter().filter(|r| r.is_labelled()).count();
    let covariance = label_covariance(&rows)
        .ok_or_else(|| AppError::Input(format!("{}: no labelled rows", names_of(&options.data))))?;
    let stored = StoredDofSet::from_covariance(
        format!(
            "PCA of the unit command vectors of {}",
            names_of(&options.data)
        ),
        labelled,
        &covariance,
    );
    if let Some(parent) = options.out.parent() {
        adof_data::files::create_folder(parent)?;
    }
    adof_data::files::write_json(&options.out, &stored)?;
    println!(
        "{}: {labelled} labelled rows, eigenvalues {:?}",
        options.out.display(),
        stored.eigenvalues
    );
    Ok(())
}

/// The data paths as one list for messages.
fn names_of(paths: &[PathBuf]) -> String {
    let names: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
    names.join(", ")
}
