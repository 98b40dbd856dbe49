//! `ahc plot RUN_DIR [--compare OTHER_RUN_DIR]`: the run's figures as PNG
//! from its `channels.csv` (a run of `ahc sim --out` or of `ahc-logger`);
//! with `--compare`, both runs in each figure (the other one dashed), as the
//! thesis sets simulated against measured.

use ahc_runlog::{plots, RunDir, RunSummary, RunTable};
use clap::Args;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Args, Debug)]
pub struct PlotArgs {
    /// The run directory (holds channels.csv).
    pub run_dir: PathBuf,
    /// A second run directory drawn over the first (dashed), e.g. `ahc sim --out` of the same case.
    #[arg(long, value_name = "OTHER_RUN_DIR")]
    pub compare: Option<PathBuf>,
    /// Where to write the PNG files (default: RUN_DIR/plots, or RUN_DIR/plots_vs_<other> with --compare).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// A run's table and its label: `source` from summary.json (`ahc sim`,
/// `ahc-logger`), else the directory name.
fn load(path: &Path) -> Result<(RunDir, RunTable, String), String> {
    let dir = RunDir::open(path).map_err(|e| e.to_string())?;
    let table = RunTable::read(&dir.csv()).map_err(|e| e.to_string())?;
    if table.rows() == 0 {
        return Err(format!("{} has no rows", dir.csv().display()));
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| path.display().to_string());
    let label = RunSummary::read(&dir.summary()).map(|s| s.source).unwrap_or(name);
    Ok((dir, table, label))
}

pub fn run(args: &PlotArgs) -> Result<ExitCode, String> {
    let (dir, table, label) = load(&args.run_dir)?;
    let files = match &args.compare {
        None => {
            let out = args.out.clone().unwrap_or_else(|| dir.plots());
            plots::render_all(&table, &out, &format!("{label}: {}", dir.path().display()))
        }
        Some(other) => {
            let (other_dir, other_table, mut other_label) = load(other)?;
            if other_label == label {
                other_label += " (2)";
            }
            let other_name = other_dir.path().file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            let out = args.out.clone().unwrap_or_else(|| dir.path().join(format!("plots_vs_{other_name}")));
            let subtitle = format!(
                "solid: {label} {}   dashed: {other_label} {}",
                dir.path().display(),
                other_dir.path().display()
            );
            plots::render_compared(&[(&label, &table), (&other_label, &other_table)], &out, &subtitle)
        }
    }
    .map_err(|e| e.to_string())?;
    for f in files {
        println!("{}", f.display());
    }
    Ok(ExitCode::SUCCESS)
}
