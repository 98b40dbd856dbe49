//! `ahc verify`: the thesis' numbers against the model, as a table; exits
//! non-zero if any is outside its tolerance.

use ahc_core::config::{Config, ParamFile};
use ahc_core::verify;
use std::process::ExitCode;

/// Section 6.7's case, built in so that `ahc verify` runs from anywhere.
const VERIFICATION_CASE: &str = include_str!("../../../params/load_cases/verification_2000kg.yaml");

pub fn run() -> Result<ExitCode, String> {
    let file = ParamFile { name: "params/load_cases/verification_2000kg.yaml", text: VERIFICATION_CASE };
    let case = Config::load(&[file], &[], crate::cases::SIM_NODE).map_err(|e| e.to_string())?;
    let checks = verify::run(&case)?;
    let width = checks.iter().map(|c| c.quantity.len() + c.unit.len() + 3).max().unwrap_or(10);
    println!(
        "{:<width$} | {:>10} | {:>10} | {:>9} | {:>11} | ok",
        "quantity", "thesis", "simulated", "error", "tolerance"
    );
    println!("{}", "-".repeat(width + 55));
    let mut failed = 0;
    for c in &checks {
        let label = format!("{} [{}]", c.quantity, c.unit);
        let ok = c.ok();
        failed += usize::from(!ok);
        println!(
            "{label:<width$} | {:>10.2} | {:>10.2} | {:>+9.3} | {:>11} | {}",
            c.thesis,
            c.simulated,
            c.error(),
            c.tolerance_text(),
            if ok { "yes" } else { "NO" }
        );
    }
    println!("{} of {} within tolerance", checks.len() - failed, checks.len());
    Ok(if failed == 0 { ExitCode::SUCCESS } else { ExitCode::FAILURE })
}
