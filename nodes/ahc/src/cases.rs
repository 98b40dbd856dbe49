//! Loading a load case: its parameter file, `--set` overrides and the files
//! it names (the open-loop CSV, the replayed MRU record).

use ahc_core::config::{Config, ParamFile};
use ahc_core::control::regulator::{OpenLoopKind, Strategy};
use ahc_core::params::{parse_assignment, to_param_file, Configuration};
use clap::Args;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The node name `ahc sim` reads parameter files as.
pub const SIM_NODE: &str = "/ahc/sim";

#[derive(Args, Debug, Clone)]
pub struct CaseArgs {
    /// ROS 2 parameter file (`/**: ros__parameters: ...`); the built-in default when omitted.
    pub params: Option<PathBuf>,
    /// Override a parameter by its dotted name, e.g. `--set payload.mass=200`.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
}

/// A resolved case: its configuration, the open-loop CSV text if it uses
/// one, and the bytes of `mru.file` if it replays a record.
pub struct Case {
    pub config: Config,
    pub open_loop_csv: Option<String>,
    pub mru_record: Option<Vec<u8>>,
}

pub fn load(args: &CaseArgs) -> Result<Case, String> {
    let text = match &args.params {
        Some(p) => Some(std::fs::read_to_string(p).map_err(|e| format!("cannot read {}: {e}", p.display()))?),
        None => None,
    };
    let name = args.params.as_ref().map(|p| p.display().to_string()).unwrap_or_default();
    let files: Vec<ParamFile> = text.as_deref().map(|t| ParamFile { name: &name, text: t }).into_iter().collect();
    let overrides = args
        .set
        .iter()
        .map(|s| parse_assignment(s).map_err(|e| format!("--set {e}")))
        .collect::<Result<Vec<_>, _>>()?;
    let config = Config::load(&files, &overrides, SIM_NODE).map_err(|e| e.to_string())?;
    with_inputs(config, args.params.as_deref())
}

/// `config` with the inputs it names: the open-loop CSV (a relative path is
/// relative to the parameter file `params`) and the MRU record.
pub fn with_inputs(config: Config, params: Option<&Path>) -> Result<Case, String> {
    let r = &config.regulator;
    let open_loop_csv = if r.strategy == Strategy::OpenLoop && r.open_loop_profile == OpenLoopKind::Csv {
        let base = params.and_then(Path::parent).unwrap_or(Path::new("."));
        let path = base.join(&r.open_loop_csv);
        Some(
            std::fs::read_to_string(&path)
                .map_err(|e| format!("cannot read regulator.open_loop_csv {}: {e}", path.display()))?,
        )
    } else {
        None
    };
    // Read as the MRU node reads it (relative to the working directory).
    let mru_record = ahc_suite::record::mru_record(&config)?;
    Ok(Case { config, open_loop_csv, mru_record })
}

pub fn print_params(args: &CaseArgs) -> Result<ExitCode, String> {
    let case = load(args)?;
    print!("{}", to_param_file(&case.config.to_params()));
    Ok(ExitCode::SUCCESS)
}
