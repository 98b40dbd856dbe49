//! `ahc plot RUN_DIR`: the run's figures as PNG from its `channels.csv`
//! (a run of `ahc sim --out` or of `ahc-logger`).

use ahc_runlog::{plots, RunDir, RunSummary, RunTable};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args, Debug)]
pub struct PlotArgs {
    /// The run directory (holds channels.csv).
    pub run_dir: PathBuf,
    /// Where to write the PNG files (default: RUN_DIR/plots).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

pub fn run(args: &PlotArgs) -> Result<ExitCode, String> {
    let dir = RunDir::open(&args.run_dir).map_err(|e| e.to_string())?;
    let table = RunTable::read(&dir.csv()).map_err(|e| e.to_string())?;
    if table.rows() == 0 {
        return Err(format!("{} has no rows", dir.csv().display()));
    }
    // The subtitle names the run: its source and case from summary.json when there is one.
    let subtitle = match RunSummary::read(&dir.summary()) {
        Ok(s) => format!("{} {}  ({})", s.source, s.case, dir.path().display()),
        Err(_) => dir.path().display().to_string(),
    };
    let out = args.out.clone().unwrap_or_else(|| dir.plots());
    let files = plots::render_all(&table, &out, &subtitle).map_err(|e| e.to_string())?;
    for f in files {
        println!("{}", f.display());
    }
    Ok(ExitCode::SUCCESS)
}
