//! `ahc`: run, verify and benchmark the AHC winch suite.

mod cases;
mod sim_cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "ahc", version, about = "Active heave compensation winch: simulate, verify, benchmark")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a load case in one process, faster than real time, and print its summary.
    Sim(sim_cmd::SimArgs),
    /// Print the resolved parameters of a load case as a ROS 2 parameter file.
    Params(cases::CaseArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Sim(args) => sim_cmd::run(&args),
        Command::Params(args) => cases::print_params(&args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("ahc: {e}");
            ExitCode::from(2)
        }
    }
}
