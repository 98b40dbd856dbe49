//! Heave rate and acceleration estimated from the heave alone (TSS1,
//! `$PSXN,23`, CSV): the PLC's FB90 filter against the node's Kalman
//! filter, on the thesis' sines and on JONSWAP seas, exact and in TSS1's
//! 1 cm steps, sampled at 100 Hz. Lag and gain by projection on the true
//! motion ([`ahc_core::heave::estimator::lag_at`]); RMS rate error over
//! 300 s of sea after 20 s of settling.
//!
//! `cargo test -p ahc_core --release --test mru_estimation -- --nocapture` prints the table.

use ahc_core::heave::estimator::lag_at;
use ahc_core::heave::{EstimatorKind, EstimatorParams, HeaveKind, HeaveParams, RateEstimator, SimulatedMru};
use ahc_core::heave::{Heave, MruParams};

const RATE: f64 = 100.0;

fn params(kind: EstimatorKind) -> EstimatorParams {
    EstimatorParams { kind, ..EstimatorParams::default() }
}

/// RMS rate error over the RMS rate, -, on a sea sampled at 100 Hz.
fn sea_rate_error(kind: EstimatorKind, sea: &HeaveParams, resolution: f64) -> f64 {
    let mut e = RateEstimator::new(&params(kind)).unwrap();
    let mut truth = Heave::new(sea).unwrap();
    let (mut err, mut norm) = (0.0, 0.0);
    for k in 0..(320.0 * RATE) as usize {
        let t = k as f64 / RATE;
        let s = truth.sample(t);
        let z = if resolution > 0.0 { (s.z / resolution).round() * resolution } else { s.z };
        let est = e.update(t, z);
        if t > 20.0 {
            err += (est.rate - s.rate).powi(2);
            norm += s.rate * s.rate;
        }
    }
    (err / norm).sqrt()
}

#[test]
fn the_kalman_filter_lags_less_than_the_plc_filter() {
    println!(
        "{:<10} {:>7} {:>8} {:>13} {:>10} {:>14} {:>12}",
        "estimator", "f Hz", "step m", "rate lag ms", "rate gain", "accel lag ms", "rate err %"
    );
    for f in [0.1, 0.2] {
        for resolution in [0.0, 0.01] {
            let plc = lag_at(&params(EstimatorKind::PlcFilter), f, RATE, resolution).unwrap();
            let kalman = lag_at(&params(EstimatorKind::Kalman), f, RATE, resolution).unwrap();
            for (name, l) in [("plc_filter", plc), ("kalman", kalman)] {
                println!(
                    "{name:<10} {f:>7} {resolution:>8} {:>13.1} {:>10.4} {:>14.1} {:>12.2}",
                    l.rate * 1e3,
                    l.rate_gain,
                    l.accel * 1e3,
                    l.rate_error * 100.0
                );
            }
            assert!(plc.rate > 0.035, "FB90 lags about 42 ms at 100 Hz: {plc:?}");
            assert!(kalman.rate.abs() < plc.rate / 5.0, "{kalman:?} vs {plc:?}");
            assert!(kalman.accel.abs() < plc.accel / 5.0, "{kalman:?} vs {plc:?}");
            assert!((kalman.rate_gain - 1.0).abs() < 0.01, "{kalman:?}");
            assert!(kalman.rate_error < plc.rate_error, "{kalman:?} vs {plc:?}");
        }
    }
    for (name, hs, tp) in [("JONSWAP Hs 1.5 Tp 6", 1.5, 6.0), ("JONSWAP Hs 4 Tp 9", 4.0, 9.0)] {
        let sea = HeaveParams { kind: HeaveKind::Jonswap, hs, tp, ..HeaveParams::default() };
        for resolution in [0.0, 0.01] {
            let plc = sea_rate_error(EstimatorKind::PlcFilter, &sea, resolution);
            let kalman = sea_rate_error(EstimatorKind::Kalman, &sea, resolution);
            println!(
                "{name}, step {resolution} m: RMS rate error plc_filter {:.2} %, kalman {:.2} %",
                plc * 100.0,
                kalman * 100.0
            );
            assert!(kalman < plc, "{name}: {kalman} vs {plc}");
        }
    }
}

#[test]
fn the_node_reports_the_lag_of_what_it_runs() {
    // The simulated heave-only MRU through the node's conditioner: its rate
    // agrees with the truth as well as the estimator alone does.
    let sea = HeaveParams { kind: HeaveKind::Jonswap, hs: 1.5, tp: 6.0, ..HeaveParams::default() };
    let p = MruParams { simulated_rates: false, simulated_resolution: 0.01, ..MruParams::default() };
    let mut mru = SimulatedMru::new(&sea, &p).unwrap();
    let mut truth = Heave::new(&sea).unwrap();
    let (mut err, mut norm) = (0.0, 0.0);
    for k in 0..(120.0 * RATE) as usize {
        let t = k as f64 / RATE;
        let out = mru.sample(t);
        let s = truth.sample(t);
        if t > 20.0 {
            assert!(out.valid);
            err += (out.heave.rate - s.rate).powi(2);
            norm += s.rate * s.rate;
        }
    }
    assert!((err / norm).sqrt() < 0.08, "RMS rate error {}", (err / norm).sqrt());
}
