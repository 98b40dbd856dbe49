//! `ahc latency`: a benchmark of the loop over DDS at the plant's 1 kHz: from
//! the plant publishing an encoder sample, through regulator and valve
//! driver, to the plant receiving the valve drive that results; and the
//! messages lost on the way. Runs on a private ROS domain, loopback only.

use crate::cases::{self, CaseArgs};
use crate::processes::{self, stop_all};
use clap::Args;
use std::path::Path;
use std::process::ExitCode;
use std::time::Duration;

#[derive(Args, Debug)]
pub struct LatencyArgs {
    /// The load case (default: params/load_cases/rig_500kg_heave1.yaml).
    #[command(flatten)]
    pub case: CaseArgs,
    /// Measurement time, s.
    #[arg(long, default_value_t = 20.0)]
    pub duration: f64,
}

/// Targets of the issue, us.
const MEDIAN_TARGET: f64 = 500.0;
const P99_TARGET: f64 = 2000.0;

pub fn run(args: &LatencyArgs) -> Result<ExitCode, String> {
    let mut case_args = args.case.clone();
    case_args.params.get_or_insert_with(|| crate::bench_cmd::DEFAULT_CASE.into());
    let case = cases::load(&case_args)?;
    let params = case_args.params.clone().unwrap_or_default().canonicalize().map_err(|e| e.to_string())?;
    let dir = std::env::temp_dir().join(format!("ahc-latency-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let nanos =
        std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_err(|e| e.to_string())?.subsec_nanos();
    let domain = 100 + (nanos % 130);
    let samples = dir.join("latency.txt");
    let env = [("ROS_DOMAIN_ID", domain.to_string()), ("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST".to_string())];
    let node_args = vec!["--params-file".to_string(), params.display().to_string()];
    let mut running = Vec::new();
    for name in ["mru", "plant", "regulator", "valve_driver"] {
        let mut env = env.to_vec();
        if name == "plant" {
            env.push(("AHC_LATENCY_FILE", samples.display().to_string()));
        }
        match processes::start(name, &node_args, &dir.join(format!("{name}.log")), &env) {
            Ok(r) => running.push(r),
            Err(e) => {
                stop_all(&mut running);
                return Err(e);
            }
        }
    }
    eprintln!("ahc latency: measuring for {:.0} s on ROS domain {domain} (loopback)", args.duration);
    std::thread::sleep(Duration::from_secs_f64(args.duration));
    let stopped = stop_all(&mut running);
    if let Some((name, how)) = stopped.iter().find(|(_, how)| how != "stopped cleanly") {
        return Err(format!("{name} {how}; logs in {}", dir.display()));
    }
    let text = std::fs::read_to_string(&samples)
        .map_err(|e| format!("no latency report from the plant ({e}); logs in {}", dir.display()))?;
    let count = |key: &str| {
        text.lines().find_map(|l| l.strip_prefix(&format!("# {key} "))).and_then(|v| v.parse::<u64>().ok()).unwrap_or(0)
    };
    let mut us: Vec<f64> = text.lines().filter(|l| !l.starts_with('#')).filter_map(|l| l.parse().ok()).collect();
    if us.is_empty() {
        return Err(format!("no valve drive reached the plant; logs in {}", dir.display()));
    }
    us.sort_by(f64::total_cmp);
    let q = |p: f64| us[((us.len() - 1) as f64 * p).round() as usize];
    let (median, p99, max) = (q(0.5), q(0.99), q(1.0));
    let (commands, missing_commands) = counts(&dir.join("valve_driver.log"), "valve commands received");
    let (encoders, missing_encoders) = counts(&dir.join("regulator.log"), "encoder samples received");
    let rate = case.config.plant.sensor_rate;
    println!("ahc latency: {}, encoder at {rate:.0} Hz, {:.0} s", params.display(), args.duration);
    println!("  encoder sample -> regulator -> valve driver -> plant ({} samples)", us.len());
    println!("  median {median:.0} us (target < {MEDIAN_TARGET:.0}), p99 {p99:.0} us (target < {P99_TARGET:.0}), max {max:.0} us");
    println!(
        "  rig/encoder (best effort): {} published, {encoders} received by the regulator, {missing_encoders} missing",
        count("encoder_published")
    );
    println!("  valve/command (reliable): {commands} received by the driver, {missing_commands} missing");
    println!(
        "  valve/drive (reliable): {} received by the plant, {} missing",
        count("drives_received"),
        count("drive_seq_gaps")
    );
    std::fs::remove_dir_all(&dir).ok();
    Ok(ExitCode::SUCCESS)
}

/// "<what> N, missing M" from a node's last log line.
fn counts(log: &Path, what: &str) -> (u64, u64) {
    let text = std::fs::read_to_string(log).unwrap_or_default();
    let Some(rest) = text.lines().rev().find_map(|l| l.split_once(what).map(|(_, r)| r.to_string())) else {
        return (0, 0);
    };
    let numbers: Vec<u64> = rest.split(|c: char| !c.is_ascii_digit()).filter_map(|n| n.parse().ok()).collect();
    (numbers.first().copied().unwrap_or(0), numbers.get(1).copied().unwrap_or(0))
}
