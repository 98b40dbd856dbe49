//! The MRU's delay in closed loop, and what prediction gives back.
//!
//! The rig with 500 kg and the thesis' regulator (constant feedforward
//! 60 %/(m/s) on the PLC-filtered heave, PI Kp 100 %/m, Ti 3 s) in a
//! JONSWAP sea Hs 1.5 m, Tp 6 s (sea state 3), heave in the PLC only as on
//! the rig. The regulator's heave comes from the simulated MRU, late by
//! 50 ms or 200 ms, without and with the MRU node's prediction
//! (`mru.prediction.kind: kinematic`, horizon = the delay), for an MRU that
//! gives heave, rate and acceleration (as `#KMB`), and for one that gives
//! heave only, in 1 cm steps at 100 Hz (as TSS1), whose rate and
//! acceleration the node's Kalman filter estimates.
//!
//! `closed_loop` is `ahc_core::sim::Simulation::step` with the heave the
//! regulator sees taken from a [`SimulatedMru`] (the hook proposed for
//! `sim.rs`); a test holds it bit-identical to `Simulation` for an ideal MRU.
//!
//! `cargo test -p ahc_core --release --test mru_delay -- --nocapture` prints the table.

use ahc_core::config::{Config, ParamFile};
use ahc_core::control::{regulator_for, HeaveInput, RegulatorInput, ValveDriver};
use ahc_core::heave::{Heave, MruParams, PredictionKind, PredictionParams, SimulatedMru};
use ahc_core::params::ParamValue;
use ahc_core::plant::Plant;
use ahc_core::sim::Simulation;

const CASE: &str = include_str!("../../../params/load_cases/rig_500kg_heave1.yaml");
const DURATION: f64 = 340.0;
/// The deviation is measured after the sea has ramped in and the loop settled.
const FROM: f64 = 40.0;

fn config() -> Config {
    let sea = [
        ("heave.kind", ParamValue::String("jonswap".into())),
        ("heave.hs", ParamValue::Double(1.5)),
        ("heave.tp", ParamValue::Double(6.0)),
        ("heave.seed", ParamValue::Integer(11)),
        // A slow ramp-in: the regulator holds while a heave-only MRU's
        // estimator settles (1 s), then resumes where the hook is, so the
        // heave then would stay in the deviation as an offset.
        ("heave.ramp_periods", ParamValue::Double(5.0)),
    ]
    .map(|(n, v)| (n.to_string(), v));
    Config::load(&[ParamFile { name: "rig_500kg_heave1.yaml", text: CASE }], &sea, "/ahc/sim").unwrap()
}

#[derive(Debug, Clone, Copy)]
struct Deviation {
    rms: f64,
    peak: f64,
}

/// One closed-loop run; the MRU is sampled every `mru_period` s and held.
fn closed_loop(cfg: &Config, mru: &MruParams, mru_period: f64, mut each: impl FnMut(f64, f64)) -> Deviation {
    let mut plant = Plant::new(cfg).unwrap();
    let mut regulator = regulator_for(cfg, None).unwrap();
    let mut driver = ValveDriver::new(cfg.valve.kind, &cfg.driver).unwrap();
    let mut truth = Heave::new(&cfg.heave).unwrap();
    let mut sensor = SimulatedMru::new(&cfg.heave, mru).unwrap();
    let dt = cfg.sim.control_period;
    let every = (mru_period / dt).round().max(1.0) as u64;
    let ticks = (DURATION / dt).round() as u64;
    let mut held: Option<HeaveInput> = None;
    let (mut sum2, mut n, mut peak) = (0.0, 0.0, 0.0f64);
    for tick in 0..ticks {
        let t = tick as f64 * dt;
        let heave = truth.sample(t);
        if tick % every == 0 {
            let m = sensor.sample(t);
            held = Some(HeaveInput {
                z: m.heave.z,
                rate: Some(m.heave.rate),
                accel: Some(m.heave.accel),
                valid: m.valid,
                stamp: t,
            });
        }
        let measured = plant.read();
        let input = RegulatorInput {
            heave: held,
            p_supply: measured.p_supply,
            p_a: measured.p_a,
            p_b: measured.p_b,
            motor_angle: measured.motor_angle,
            motor_speed: measured.motor_speed,
        };
        let command = regulator.update(t, dt, &input);
        driver.command(t, command.demand);
        let drive = driver.output(t);
        // The rig: the heave lives in the PLC only, deviation = hook + heave.
        let deviation = plant.truth().displacement + heave.z;
        each(t, deviation);
        if t >= FROM {
            sum2 += deviation * deviation;
            n += 1.0;
            peak = peak.max(deviation.abs());
        }
        plant.write(&drive.signal);
        plant.advance(dt).unwrap();
    }
    Deviation { rms: (sum2 / n).sqrt(), peak }
}

fn mru(delay: f64, predict: bool, heave_only: bool) -> MruParams {
    MruParams {
        simulated_delay: delay,
        simulated_resolution: if heave_only { 0.01 } else { 0.0 },
        simulated_rates: !heave_only,
        prediction: PredictionParams {
            kind: if predict { PredictionKind::Kinematic } else { PredictionKind::None },
            horizon: delay,
        },
        ..MruParams::default()
    }
}

#[test]
fn the_closed_loop_with_an_ideal_mru_is_the_simulation() {
    let cfg = Config { sim: ahc_core::config::SimParams { duration: 20.0, ..config().sim }, ..config() };
    let mut sim = Simulation::new(&cfg, None).unwrap();
    let mut reference = Vec::new();
    sim.run(20.0, |r| reference.push(r.deviation)).unwrap();
    let mut mine = Vec::new();
    let cfg_short = cfg.clone();
    let _ = closed_loop(&cfg_short, &MruParams::default(), cfg.sim.control_period, |t, d| {
        if t < 20.0 - 1e-9 {
            mine.push(d)
        }
    });
    assert_eq!(mine[..reference.len()], reference[..], "the hook changes nothing for an ideal MRU");
}

#[test]
fn prediction_removes_most_of_the_deviation_a_delay_adds() {
    let cfg = config();
    let dt = cfg.sim.control_period;
    println!("rig 500 kg, constant_ffw, JONSWAP Hs 1.5 m Tp 6 s, deviation over {FROM}..{DURATION} s");
    println!("{:<34} {:>9} {:>9} {:>9} {:>9} {:>9}", "MRU", "delay ms", "RMS mm", "peak mm", "added mm", "removed");
    for (label, heave_only, period) in
        [("heave, rate, accel every 1 ms", false, dt), ("heave only, 1 cm, 100 Hz", true, 0.01)]
    {
        let ideal = closed_loop(&cfg, &mru(0.0, false, heave_only), period, |_, _| {});
        println!("{label:<34} {:>9} {:>9.2} {:>9.2}", 0, ideal.rms * 1e3, ideal.peak * 1e3);
        for delay in [0.05, 0.2] {
            let late = closed_loop(&cfg, &mru(delay, false, heave_only), period, |_, _| {});
            let predicted = closed_loop(&cfg, &mru(delay, true, heave_only), period, |_, _| {});
            // Deviations add roughly in quadrature: the part the delay adds.
            let added = |d: Deviation| (d.rms.powi(2) - ideal.rms.powi(2)).max(0.0).sqrt();
            let removed = 1.0 - added(predicted) / added(late);
            for (what, d) in [("late", late), ("predicted", predicted)] {
                println!(
                    "  {what:<32} {:>9.0} {:>9.2} {:>9.2} {:>9.2} {}",
                    delay * 1e3,
                    d.rms * 1e3,
                    d.peak * 1e3,
                    added(d) * 1e3,
                    if what == "predicted" { format!("{:>8.1} %", removed * 100.0) } else { String::new() }
                );
            }
            assert!(late.rms > ideal.rms * 1.05, "a {delay} s delay must cost deviation: {late:?} vs {ideal:?}");
            assert!(predicted.rms < late.rms, "{label}, {delay} s: {predicted:?} vs {late:?}");
            assert!(removed > 0.7, "{label}, {delay} s: prediction removes only {:.0} %", removed * 100.0);
        }
    }
}
