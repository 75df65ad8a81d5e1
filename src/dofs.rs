//! `adof dofs pca`: the static DoF set of a data set (the eigenvectors of the covariance
//! of its recorded commands), written as JSON for the demo's adaptive options.

use std::path::PathBuf;

use adof_control::{StoredDofSet, label_covariance};
use adof_core::reference_data::read_paths;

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
pub fn run_pca(options: &PcaOptions) -> Result<(), String> {
    let files = read_paths(&options.data).map_err(|e| e.to_string())?;
    let rows: Vec<_> = files
        .into_iter()
        .flat_map(|file| file.sequences)
        .flat_map(|sequence| sequence.rows)
        .collect();
    let labelled = rows.iter().filter(|r| r.is_labelled()).count();
    let covariance =
        label_covariance(&rows).ok_or_else(|| "no labelled rows in the given data".to_string())?;
    let names: Vec<String> = options
        .data
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    let stored = StoredDofSet::from_covariance(
        format!("PCA of the unit command vectors of {}", names.join(", ")),
        labelled,
        &covariance,
    );
    let json = serde_json::to_string_pretty(&stored).map_err(|e| e.to_string())?;
    if let Some(parent) = options.out.parent() {
        std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
    }
    adof_core::files::write_atomically(&options.out, (json + "\n").as_bytes())?;
    println!(
        "{}: {labelled} labelled rows, eigenvalues {:?}",
        options.out.display(),
        stored.eigenvalues
    );
    Ok(())
}
