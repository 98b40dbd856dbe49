//! `ahc study` as a user runs it: a two-case study's results equal two `ahc
//! sim` runs of the same cases bit for bit; a second run runs nothing; shards
//! merge into the same results; cases that read inputs (an open-loop CSV, an
//! MRU record) read them as `ahc sim` does.

mod common;

use common::{ahc, repo};
use std::path::Path;

const SPEC: &str = "study: two\nbase: rig_500kg_heave1.yaml\nset: {sim.duration: 4.0}\naxes:\n  - {name: strategy, parameter: regulator.strategy, values: [constant_ffw, model_ffw]}\nheatmap: [strategy, strategy]\n";

/// The open-loop case (its command CSV beside it) and the same rig fed by a
/// replayed TSS1 record (relative to the working directory, as `mru.file` is).
const INPUTS_SPEC: &str = "study: inputs\nbase: rig_500kg_open_loop.yaml\nset: {sim.duration: 4.0}\naxes:\n  - name: input\n    levels:\n      - {label: open_loop_csv, set: {}}\n      - {label: tss1_record, set: {regulator.strategy: constant_ffw, regulator.open_loop_profile: constant, mru.source: file, mru.format: tss1, mru.rate: 50, mru.file: nodes/mru/tests/data/heave2_tss1.txt}}\n";

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A fresh work directory, the spec `text` written beside the load cases (so
/// that its base resolves as a user's would), and the cases of `ahc study` run
/// on it into `DIR/out`.
fn run_study(name: &str, text: &str) -> (std::path::PathBuf, std::path::PathBuf, Vec<serde_json::Value>) {
    let dir = std::env::temp_dir().join(format!("ahc-study-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let spec = repo().join("params/load_cases").join(format!("study-{name}-test-{}.yaml", std::process::id()));
    std::fs::write(&spec, text).unwrap();
    let out = dir.join("out");
    let o = ahc(&["study", spec.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let cases = std::fs::read_dir(out.join("cases")).unwrap().map(|e| json(&e.unwrap().path())).collect();
    (dir, spec, cases)
}

#[test]
fn a_two_case_study_equals_two_sim_runs_and_resumes_and_merges() {
    let (dir, spec, cases) = run_study("two", SPEC);
    let out = dir.join("out");
    assert_eq!(cases.len(), 2);
    for strategy in ["constant_ffw", "model_ffw"] {
        let run = dir.join(strategy);
        let set = format!("regulator.strategy={strategy}");
        let o = ahc(&[
            "sim",
            "params/load_cases/rig_500kg_heave1.yaml",
            "--set",
            "sim.duration=4.0",
            "--set",
            &set,
            "--out",
            run.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let sim = json(&run.join("summary.json"));
        let case = cases.iter().find(|c| c["labels"][0][1] == strategy).unwrap();
        for key in
            ["rms_deviation_mm", "peak_deviation_mm", "residual_heave", "compensation_ratio", "peak_motor_speed_rpm"]
        {
            let (a, b) = (case["summary"][key].as_f64().unwrap(), sim[key].as_f64().unwrap());
            assert_eq!(a.to_bits(), b.to_bits(), "{strategy} {key}: study {a} vs sim {b}");
        }
    }
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    for f in ["results.md", "figures/heatmap_strategy_strategy.png"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // Run again: nothing to run.
    let o = ahc(&["study", spec.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("0 to run (2 done before)"));
    // Two shards, merged: the same CSV.
    let (a, b) = (dir.join("s1"), dir.join("s2"));
    for (k, d) in [("1/2", &a), ("2/2", &b)] {
        let o = ahc(&["study", spec.to_str().unwrap(), "--shard", k, "--out", d.to_str().unwrap()]);
        assert!(String::from_utf8_lossy(&o.stderr).contains("1 to run"), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let merged = dir.join("merged");
    let o = ahc(&["study", "merge", a.to_str().unwrap(), b.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(merged.join("results.csv")).unwrap(), csv);
    std::fs::remove_file(&spec).unwrap();
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_study_reads_the_open_loop_csv_and_the_mru_record_its_cases_name() {
    let (dir, spec, cases) = run_study("inputs", INPUTS_SPEC);
    std::fs::remove_file(&spec).unwrap();
    let record = ["mru.source=file", "mru.format=tss1", "mru.rate=50", "mru.file=nodes/mru/tests/data/heave2_tss1.txt"];
    for (label, sets) in [
        ("open_loop_csv", vec![]),
        (
            "tss1_record",
            [&["regulator.strategy=constant_ffw", "regulator.open_loop_profile=constant"][..], &record].concat(),
        ),
    ] {
        let run = dir.join(label);
        let mut args = vec!["sim", "params/load_cases/rig_500kg_open_loop.yaml", "--set", "sim.duration=4.0"];
        for s in &sets {
            args.extend(["--set", s]);
        }
        args.extend(["--out", run.to_str().unwrap()]);
        let o = ahc(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let sim = json(&run.join("summary.json"));
        let case = cases.iter().find(|c| c["labels"][0][1] == label).unwrap();
        for key in ["rms_deviation_mm", "peak_deviation_mm", "peak_motor_speed_rpm"] {
            let (a, b) = (case["summary"][key].as_f64().unwrap(), sim[key].as_f64().unwrap());
            assert_eq!(a.to_bits(), b.to_bits(), "{label} {key}: study {a} vs sim {b}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}
