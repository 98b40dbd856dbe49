//! Replay end to end: each recorded sample file through ahc-mru, paced
//! `fast` to a reliable subscriber (every sample arrives, stamped with its
//! record time) or in real time; then the replayed heave drives the rig's
//! regulator and plant in closed loop, and the hook compensates it.

mod common;

use ahc_core::config::{Config, ParamFile};
use ahc_core::control::{regulator_for, RegulatorInput, ValveDriver};
use ahc_core::plant::Plant;
use ahc_msgs::HeaveState;
use common::*;
use std::time::Duration;

const CASE: &str = include_str!("../../../params/load_cases/rig_500kg_heave2.yaml");

/// The rig (500 kg, Heave 2 gains, heave in the PLC only) driven by the
/// replayed heave at its stamps; returns (RMS deviation, RMS heave) after
/// 10 s. The deviation is taken about its mean: the regulator holds until
/// the heave is valid (1 s of estimator settling) and then compensates
/// from where the hook is, which leaves the heave of that moment as an offset.
fn rig_compensates(heave: &[HeaveState]) -> (f64, f64) {
    let cfg = Config::load(&[ParamFile { name: "rig_500kg_heave2.yaml", text: CASE }], &[], "/ahc/sim").unwrap();
    let mut plant = Plant::new(&cfg).unwrap();
    let mut regulator = regulator_for(&cfg, None).unwrap();
    let mut driver = ValveDriver::new(cfg.valve.kind, &cfg.driver).unwrap();
    let t0 = heave[0].header.stamp.as_secs_f64();
    let dt = cfg.sim.control_period;
    let end = heave.last().unwrap().header.stamp.as_secs_f64() - t0;
    let (mut next, mut held) = (0, None);
    let (mut dev, mut dev2, mut heave2, mut n) = (0.0, 0.0, 0.0, 0.0);
    let mut t = 0.0;
    while t < end {
        while next < heave.len() && heave[next].header.stamp.as_secs_f64() - t0 <= t + 1e-9 {
            let mut h = ahc_suite::convert::heave_input(&heave[next]);
            h.stamp -= t0;
            held = Some((h, heave[next].heave));
            next += 1;
        }
        let m = plant.read();
        let input = RegulatorInput {
            heave: held.map(|(h, _)| h),
            p_supply: m.p_supply,
            p_a: m.p_a,
            p_b: m.p_b,
            motor_angle: m.motor_angle,
            motor_speed: m.motor_speed,
        };
        let cmd = regulator.update(t, dt, &input);
        driver.command(t, cmd.demand);
        let z = held.map_or(0.0, |(_, z)| z);
        if t > 10.0 {
            let deviation = plant.truth().displacement + z;
            dev += deviation;
            dev2 += deviation * deviation;
            heave2 += z * z;
            n += 1.0;
        }
        plant.write(&driver.output(t).signal);
        plant.advance(dt).unwrap();
        t += dt;
    }
    ((dev2 / n - (dev / n).powi(2)).max(0.0).sqrt(), (heave2 / n).sqrt())
}

async fn fast_replay(params: &[(&str, &str)], name: &str, tol: (f64, f64)) {
    let mru = MruNode::start(params);
    let probe = probe(&format!("replay_{name}"));
    let sub = heave_subscription(&probe, &mru, true);
    connected(&sub, &mru).await;
    let got = collect(&sub, Duration::from_secs(15)).await;
    let sent = known_motion(50.0, 30.0);
    // Every sample and the end marker, in order, stamped 20 ms apart.
    assert_eq!(got.len(), sent.len() + 1, "{name}: log:\n{}", mru.log_text());
    assert!(got.windows(2).all(|w| w[1].seq == w[0].seq + 1));
    assert!(!got.last().unwrap().valid, "the end of the replay is marked invalid");
    let samples = &got[..sent.len()];
    let t0 = samples[0].header.stamp.as_secs_f64();
    for (m, (t, v)) in samples.iter().zip(&sent) {
        assert!((m.header.stamp.as_secs_f64() - t0 - t).abs() < 1e-6, "{name}: stamp at {t}");
        assert!((m.heave - v.centre.z).abs() <= tol.0 && (m.roll - v.roll.value).abs() <= tol.1, "{name} at {t}");
        assert_eq!(m.source, HeaveState::SOURCE_FILE_REPLAY);
    }
    assert!(samples.iter().filter(|m| m.valid).count() > sent.len() - 110, "valid after the 1 s settling");
    let (deviation, heave) = rig_compensates(samples);
    println!("{name}: rig deviation {:.1} mm RMS against {:.0} mm RMS replayed heave", deviation * 1e3, heave * 1e3);
    assert!(deviation < 0.1 * heave, "{name}: deviation {deviation} m vs heave {heave} m");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn raw_records_replay_fast_and_the_rig_compensates_them() {
    for (format, file, tol) in [
        ("tss1", "heave2_tss1.txt", (0.0051, 0.0051f64.to_radians())),
        ("psxn", "heave2_psxn.nmea", (0.00051, 0.0051f64.to_radians())),
        ("kmb", "heave2_kmb.bin", (1e-6, 1e-6)),
    ] {
        let path = data_file(file);
        let params = [
            ("mru.source", "file"),
            ("mru.format", format),
            ("mru.file", path.as_str()),
            ("mru.pacing", "fast"),
            ("mru.rate", "50.0"),
        ];
        fast_replay(&params, format, tol).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_csv_record_replays_fast_and_the_rig_compensates_it() {
    let path = data_file("heave2.csv");
    fast_replay(&[("mru.source", "csv"), ("mru.file", path.as_str()), ("mru.pacing", "fast")], "csv", (0.6e-6, 0.6e-6))
        .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_real_time_replay_keeps_the_record_s_pace() {
    let path = data_file("heave2.csv");
    let mru = MruNode::start(&[("mru.source", "csv"), ("mru.file", path.as_str())]);
    let probe = probe("replay_rt");
    let sub = heave_subscription(&probe, &mru, false);
    connected(&sub, &mru).await;
    let got: Vec<HeaveState> = collect(&sub, Duration::from_secs(3))
        .await
        .into_iter()
        .filter(|m| m.source == HeaveState::SOURCE_FILE_REPLAY)
        .collect();
    // 50 Hz for 3 s, whatever discovery took of it.
    assert!((100..=160).contains(&got.len()), "{} samples in 3 s", got.len());
    let span = got.last().unwrap().header.stamp.as_secs_f64() - got[0].header.stamp.as_secs_f64();
    assert!((span - (got.len() - 1) as f64 * 0.02).abs() < 0.2, "stamps span {span} s");
}
