//! `ahc sim`.

use crate::cases::{self, CaseArgs};
use ahc_core::sim::{Record, Simulation};
use clap::Args;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct SimArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Simulated time, s (default: `sim.duration` of the case).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Write the run sampled at `sim.csv_rate` (100 Hz) to this CSV file, SI units.
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

pub fn run(args: &SimArgs) -> Result<ExitCode, String> {
    let mut case = cases::load(&args.case)?;
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(format!("--duration must be a positive number of seconds, got {d}"));
        }
        case.config.sim.duration = d;
    }
    let cfg = &case.config;
    let mut sim = Simulation::new(cfg, case.open_loop_csv.as_deref()).map_err(|e| e.to_string())?;
    let mut csv = match &args.csv {
        Some(p) => {
            let f = std::fs::File::create(p).map_err(|e| format!("cannot create {}: {e}", p.display()))?;
            let mut w = std::io::BufWriter::new(f);
            writeln!(w, "{}", Record::CSV_HEADER).map_err(|e| e.to_string())?;
            Some(w)
        }
        None => None,
    };
    let every = ((1.0 / cfg.sim.csv_rate) / cfg.sim.control_period).round().max(1.0) as u64;
    let mut tick = 0u64;
    let mut write_error = None;
    let start = Instant::now();
    let result = sim.run(cfg.sim.duration, |r| {
        if let Some(w) = csv.as_mut() {
            if tick % every == 0 && write_error.is_none() {
                write_error = writeln!(w, "{}", r.csv_row()).err();
            }
        }
        tick += 1;
    });
    let wall = start.elapsed().as_secs_f64();
    if let Some(w) = csv.as_mut() {
        w.flush().map_err(|e| format!("writing the CSV: {e}"))?;
    }
    if let Some(e) = write_error {
        return Err(format!("writing the CSV: {e}"));
    }
    let summary = result.map_err(|e| format!("simulation stopped: {e}"))?;
    let name = args.case.params.as_ref().map(|p| p.display().to_string()).unwrap_or_else(|| "built-in default".into());
    println!("ahc sim: {name}");
    for line in summary.lines(Some(wall)) {
        println!("  {line}");
    }
    Ok(ExitCode::SUCCESS)
}
