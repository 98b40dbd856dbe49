//! `ahc study`: a matrix of `ahc sim` cases ([`crate::study_spec`]) run in
//! parallel over the cores (rayon), with a progress bar and ETA (indicatif);
//! each finished case is kept in `OUT/cases/<key>.json` (its resolved
//! parameters' FNV-1a hash), so a study that is run again runs only what is
//! missing, and a changed case is a new key. `--shard K/N` runs a
//! deterministic slice (a Slurm or Kubernetes array task); `ahc study merge
//! DIR...` joins slices. The report: `results.csv`, `results.md` and
//! `figures/*.png` (residual heave, RMS deviation / RMS heave, against each
//! axis per level of the first axis; a heat map of two axes).
//! `ahc study bench SPEC` prints the cases per second on 1 and 2 threads.

use crate::cases::{self, SIM_NODE};
use crate::study_spec::{Case, Shard, Spec};
use ahc_core::config::{Config, ParamFile};
use ahc_core::params::{to_param_file, Configuration};
use ahc_core::sim::Simulation;
use ahc_runlog::plots::study::{heat_map, levels_chart};
use ahc_runlog::RunSummary;
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct StudyArgs {
    #[command(subcommand)]
    pub command: Option<StudyCommand>,
    #[command(flatten)]
    pub run: RunArgs,
}

#[derive(Args, Debug, Clone)]
pub struct RunArgs {
    /// The study specification (YAML).
    pub spec: Option<PathBuf>,
    /// Results directory (default: studies/<study>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run only the K-th of N slices (1-based), e.g. a job array's task.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
}

#[derive(Subcommand, Debug)]
pub enum StudyCommand {
    /// Join the results of several runs or shards of one study into one report.
    Merge {
        /// Results directories of the same study.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Where the joined report goes (default: the first directory).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Cases per second on 1 and 2 threads, on the study's first cases (nothing is written).
    Bench {
        spec: PathBuf,
        /// Cases per thread count.
        #[arg(long, default_value_t = 4)]
        cases: usize,
    },
}

/// One finished case as kept on disk.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct CaseResult {
    index: usize,
    labels: Vec<(String, String)>,
    /// The resolved parameters, as `ahc params` prints them.
    params: String,
    summary: RunSummary,
}

/// A case ready to run.
struct Prepared {
    case: Case,
    config: Config,
    params: String,
    key: String,
}

/// FNV-1a, 64 bit: a stable key of a case's parameters.
fn key(text: &str) -> String {
    use std::hash::Hasher;
    let mut h = fnv::FnvHasher::default();
    h.write(text.as_bytes());
    format!("{:016x}", h.finish())
}

fn prepare(spec: &Spec, spec_path: &Path) -> Result<(String, Vec<Prepared>), String> {
    let base = spec.base_path(spec_path);
    let base_text = std::fs::read_to_string(&base).map_err(|e| format!("cannot read {}: {e}", base.display()))?;
    let name = base.display().to_string();
    let file = ParamFile { name: &name, text: &base_text };
    let cases = spec.cases()?;
    let prepared = cases
        .into_iter()
        .map(|case| {
            let config = Config::load(std::slice::from_ref(&file), &case.assignments, SIM_NODE)
                .map_err(|e| format!("case {} {:?}: {e}", case.index, case.labels))?;
            let params = to_param_file(&config.to_params());
            Ok(Prepared { key: key(&params), case, config, params })
        })
        .collect::<Result<Vec<_>, String>>()?;
    Ok((name, prepared))
}

/// Runs one case as `ahc sim` does, with the open-loop CSV or MRU record it
/// names (read per case, so a study of many holds one at a time).
fn run_case(p: &Prepared, base: &str) -> Result<CaseResult, String> {
    let case_error = |e: String| format!("case {}: {e}", p.case.index);
    let inputs = cases::with_inputs(p.config.clone(), Some(Path::new(base))).map_err(case_error)?;
    let mut sim = Simulation::new(&inputs.config, inputs.open_loop_csv.as_deref(), inputs.mru_record.as_deref())
        .map_err(|e| case_error(e.to_string()))?;
    let summary = sim.run(p.config.sim.duration, |_| ()).map_err(|e| case_error(e.to_string()))?;
    Ok(CaseResult {
        index: p.case.index,
        labels: p.case.labels.clone(),
        params: p.params.clone(),
        summary: RunSummary::new("ahc study", base, &summary, p.config.sim.duration),
    })
}

fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, String> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        b = b.num_threads(n);
    }
    b.build().map_err(|e| e.to_string())
}

pub fn run(args: &StudyArgs) -> Result<ExitCode, String> {
    match &args.command {
        Some(StudyCommand::Merge { dirs, out }) => merge(dirs, out.as_deref()),
        Some(StudyCommand::Bench { spec, cases }) => bench(spec, *cases),
        None => {
            let spec_path = args.run.spec.as_deref().ok_or("ahc study needs SPEC.yaml (or merge, bench)")?;
            study(spec_path, &args.run)
        }
    }
}

fn study(spec_path: &Path, args: &RunArgs) -> Result<ExitCode, String> {
    let (spec, spec_text) = Spec::read(spec_path)?;
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("studies").join(&spec.study));
    let cases_dir = out.join("cases");
    std::fs::create_dir_all(&cases_dir).map_err(|e| format!("cannot create {}: {e}", cases_dir.display()))?;
    std::fs::write(out.join("spec.yaml"), &spec_text).map_err(|e| e.to_string())?;
    let (base, prepared) = prepare(&spec, spec_path)?;
    let total = prepared.len();
    let mine: Vec<&Prepared> = prepared.iter().filter(|p| args.shard.is_none_or(|s| s.holds(&p.case))).collect();
    let todo: Vec<&Prepared> =
        mine.iter().copied().filter(|p| !cases_dir.join(format!("{}.json", p.key)).exists()).collect();
    let shard = args.shard.map(|s| format!(", shard {}/{}", s.k, s.n)).unwrap_or_default();
    eprintln!(
        "ahc study {}: {total} cases{shard}, {} to run ({} done before)",
        spec.study,
        todo.len(),
        mine.len() - todo.len()
    );
    let bar = ProgressBar::new(todo.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("  {bar:40} {pos}/{len} cases, {elapsed} elapsed, ETA {eta}")
            .map_err(|e| e.to_string())?,
    );
    let pool = pool(args.threads)?;
    let start = Instant::now();
    let results: Vec<Result<(), String>> = pool.install(|| {
        todo.par_iter()
            .map(|p| {
                let r = run_case(p, &base)?;
                let text = serde_json::to_string_pretty(&r).map_err(|e| e.to_string())?;
                // Written whole, then renamed: an interrupted study leaves no half case.
                let path = cases_dir.join(format!("{}.json", p.key));
                let tmp = path.with_extension("tmp");
                std::fs::write(&tmp, text).and_then(|_| std::fs::rename(&tmp, &path)).map_err(|e| e.to_string())?;
                bar.inc(1);
                Ok(())
            })
            .collect()
    });
    bar.finish_and_clear();
    results.into_iter().collect::<Result<Vec<()>, String>>()?;
    let wall = start.elapsed().as_secs_f64();
    if !todo.is_empty() {
        println!(
            "ahc study {}: {} cases in {wall:.1} s, {:.2} cases/s on {} threads",
            spec.study,
            todo.len(),
            todo.len() as f64 / wall,
            pool.current_num_threads()
        );
    }
    let keys: Vec<String> = prepared.iter().map(|p| p.key.clone()).collect();
    report(&spec, &[out.clone()], &keys, &out)?;
    Ok(ExitCode::SUCCESS)
}

fn bench(spec_path: &Path, per_run: usize) -> Result<ExitCode, String> {
    let (spec, _) = Spec::read(spec_path)?;
    let (base, prepared) = prepare(&spec, spec_path)?;
    let sample: Vec<&Prepared> = prepared.iter().take(per_run.max(1) * 2).collect();
    println!("ahc study bench {}: the first {} cases, each run on 1 and on 2 threads", spec.study, sample.len());
    println!("| threads | cases | wall [s] | cases/s |");
    println!("|---|---|---|---|");
    for threads in [1, 2] {
        let pool = pool(Some(threads))?;
        let start = Instant::now();
        let r: Result<Vec<_>, String> = pool.install(|| sample.par_iter().map(|p| run_case(p, &base)).collect());
        r?;
        let wall = start.elapsed().as_secs_f64();
        println!("| {threads} | {} | {wall:.2} | {:.2} |", sample.len(), sample.len() as f64 / wall);
    }
    Ok(ExitCode::SUCCESS)
}

fn merge(dirs: &[PathBuf], out: Option<&Path>) -> Result<ExitCode, String> {
    let first = &dirs[0];
    let spec_path = first.join("spec.yaml");
    let (spec, text) = Spec::read(&spec_path)?;
    for d in &dirs[1..] {
        let other = std::fs::read_to_string(d.join("spec.yaml")).map_err(|e| format!("{}: {e}", d.display()))?;
        if other != text {
            return Err(format!("{} holds another study than {}", d.display(), first.display()));
        }
    }
    let out = out.unwrap_or(first);
    std::fs::create_dir_all(out).map_err(|e| e.to_string())?;
    std::fs::write(out.join("spec.yaml"), &text).map_err(|e| e.to_string())?;
    // The keys follow from the spec; the base case file is read where the spec says, as for a run.
    let keys = match prepare(&spec, &spec_path) {
        Ok((_, p)) => p.into_iter().map(|p| p.key).collect(),
        Err(_) => Vec::new(),
    };
    report(&spec, dirs, &keys, out)?;
    Ok(ExitCode::SUCCESS)
}

/// Every case result in `dirs`, by index (a key not in `keys` is a stale case
/// of an earlier spec; with no keys, all count).
fn collect(dirs: &[PathBuf], keys: &[String]) -> Result<BTreeMap<usize, CaseResult>, String> {
    let mut all = BTreeMap::new();
    for d in dirs {
        let cases = d.join("cases");
        let entries = std::fs::read_dir(&cases).map_err(|e| format!("{}: {e}", cases.display()))?;
        for e in entries {
            let path = e.map_err(|e| e.to_string())?.path();
            let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or_default().to_string();
            if path.extension().is_none_or(|x| x != "json") || (!keys.is_empty() && !keys.contains(&stem)) {
                continue;
            }
            let text = std::fs::read_to_string(&path).map_err(|e| e.to_string())?;
            let r: CaseResult = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
            all.insert(r.index, r);
        }
    }
    Ok(all)
}

/// The columns of `results.csv` and `results.md`: name and value of a case.
type Column = (&'static str, fn(&RunSummary) -> Option<f64>);
const COLUMNS: [Column; 8] = [
    ("residual_heave", |s| s.residual_heave),
    ("compensation_ratio", |s| s.compensation_ratio),
    ("rms_deviation_mm", |s| s.rms_deviation_mm),
    ("heave_rms_mm", |s| s.heave_rms_mm),
    ("peak_deviation_mm", |s| s.peak_deviation_mm),
    ("peak_motor_speed_rpm", |s| s.peak_motor_speed_rpm),
    ("mean_motor_dp_hoisting_bar", |s| s.mean_motor_dp_hoisting_bar),
    ("peak_spool_percent", |s| s.peak_spool_percent),
];

fn report(spec: &Spec, dirs: &[PathBuf], keys: &[String], out: &Path) -> Result<(), String> {
    let results = collect(dirs, keys)?;
    let axes: Vec<&str> = spec.axes.iter().map(|a| a.name.as_str()).collect();
    let expected = spec.cases()?.len();
    let fmt = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    let mut csv = format!("case,{},{}\n", axes.join(","), COLUMNS.map(|c| c.0).join(","));
    let mut md = format!(
        "{}\n\n| {} | residual heave | compensation ratio | RMS deviation [mm] | peak deviation [mm] |\n|{}---|---|---|---|\n",
        spec.description,
        axes.join(" | "),
        "---|".repeat(axes.len())
    );
    for r in results.values() {
        let labels: Vec<&str> = r.labels.iter().map(|(_, l)| l.as_str()).collect();
        let values: Vec<String> = COLUMNS.iter().map(|(_, f)| fmt(f(&r.summary))).collect();
        csv += &format!("{},{},{}\n", r.index, labels.join(","), values.join(","));
        let s = &r.summary;
        let short = |v: Option<f64>, d: usize| v.map_or("-".to_string(), |v| format!("{v:.d$}"));
        md += &format!(
            "| {} | {} | {} | {} | {} |\n",
            labels.join(" | "),
            short(s.residual_heave, 4),
            short(s.compensation_ratio, 4),
            short(s.rms_deviation_mm, 2),
            short(s.peak_deviation_mm, 1)
        );
    }
    std::fs::write(out.join("results.csv"), csv).map_err(|e| e.to_string())?;
    std::fs::write(out.join("results.md"), &md).map_err(|e| e.to_string())?;
    figures(spec, &results, &out.join("figures"))?;
    println!("ahc study {}: {} of {expected} cases in {}", spec.study, results.len(), out.display());
    print!("{md}");
    Ok(())
}

/// The levels of each axis in spec order.
fn levels(spec: &Spec) -> Result<Vec<Vec<String>>, String> {
    let cases = spec.cases()?;
    Ok((0..spec.axes.len())
        .map(|k| {
            let mut seen: Vec<String> = Vec::new();
            for c in &cases {
                if !seen.contains(&c.labels[k].1) {
                    seen.push(c.labels[k].1.clone());
                }
            }
            seen
        })
        .collect())
}

/// Mean residual heave over the cases with these (axis index, label) levels.
fn mean_residual(results: &BTreeMap<usize, CaseResult>, fixed: &[(usize, &str)]) -> f64 {
    let v: Vec<f64> = results
        .values()
        .filter(|r| fixed.iter().all(|(k, l)| r.labels[*k].1 == *l))
        .filter_map(|r| r.summary.residual_heave)
        .collect();
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

fn figures(spec: &Spec, results: &BTreeMap<usize, CaseResult>, dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    let levels = levels(spec)?;
    let y = "residual heave (RMS deviation / RMS heave) [-]";
    // Against each axis, one line per level of the first axis (mean over the others).
    for (k, axis) in spec.axes.iter().enumerate().skip(1) {
        let series: Vec<(String, Vec<f64>)> = levels[0]
            .iter()
            .map(|s| (s.clone(), levels[k].iter().map(|l| mean_residual(results, &[(0, s), (k, l)])).collect()))
            .collect();
        let title = format!("{}: residual heave against {} per {}", spec.study, axis.name, spec.axes[0].name);
        let path = dir.join(format!("residual_by_{}.png", axis.name));
        levels_chart(&path, &title, &axis.name, &levels[k], y, &series).map_err(|e| e.to_string())?;
    }
    if let Some([x, yname]) = &spec.heatmap {
        let ix = spec.axes.iter().position(|a| &a.name == x).expect("checked when parsed");
        let iy = spec.axes.iter().position(|a| &a.name == yname).expect("checked when parsed");
        let values: Vec<Vec<f64>> = levels[iy]
            .iter()
            .map(|ly| levels[ix].iter().map(|lx| mean_residual(results, &[(ix, lx), (iy, ly)])).collect())
            .collect();
        let title = format!("{}: residual heave, mean over the other axes", spec.study);
        let path = dir.join(format!("heatmap_{x}_{yname}.png"));
        heat_map(&path, &title, (x, &levels[ix]), (yname, &levels[iy]), &values).map_err(|e| e.to_string())?;
    }
    Ok(())
}
