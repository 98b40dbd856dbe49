//! Heave rate and acceleration where the MRU's format lacks them (TSS1 and
//! `$PSXN,23` carry heave only, a CSV record too):
//! - `plc_filter`: the PLC's FB90 of chapter 7 (differences over Delta T,
//!   each smoothed by alpha; [`crate::control::true_heave`]), which lags the
//!   true rate by about Delta T / 2 + tau (46 ms for the rig's 0.05 s, 0.3);
//! - `kalman`: the kinematic Kalman filter of [`super::HeaveKalman`], which
//!   lags far less for the same noise (see [`lag_at`] and
//!   `tests/mru_estimation.rs`).
//!
//! [`lag_at`] measures an estimator's lag and gain on a sine, so that the
//! node can report the lag of the estimator it runs.

use super::kalman::{HeaveKalman, KalmanParams};
use super::HeaveSample;
use crate::control::true_heave::TrueHeave;
use crate::params::{check, ParamError};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EstimatorKind {
    PlcFilter,
    Kalman,
}

/// `mru.estimator.*`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimatorParams {
    pub kind: EstimatorKind,
    /// Use the rate and acceleration the format carries (`#KMB`, `$PSXN,24`,
    /// the simulated MRU) rather than estimating them.
    pub prefer_measured: bool,
    /// FB90 Delta T, s, and alpha, - (the PLC's DB98 values).
    pub delta_t: f64,
    pub alpha: f64,
    /// After a (re)start, the heave stays invalid this long, s, while the
    /// estimator settles.
    pub settle_time: f64,
    pub kalman: KalmanParams,
}

impl Default for EstimatorParams {
    fn default() -> Self {
        EstimatorParams {
            kind: EstimatorKind::Kalman,
            prefer_measured: true,
            delta_t: 0.05,
            alpha: 0.3,
            settle_time: 1.0,
            kalman: KalmanParams::default(),
        }
    }
}

impl EstimatorParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        check("mru.estimator.delta_t", self.delta_t, self.delta_t > 0.0 && self.delta_t <= 1.0, "must be in (0, 1] s")?;
        check("mru.estimator.alpha", self.alpha, (0.0..1.0).contains(&self.alpha), "must be in [0, 1)")?;
        check(
            "mru.estimator.settle_time",
            self.settle_time,
            (0.0..=600.0).contains(&self.settle_time),
            "must be 0..600 s",
        )?;
        self.kalman.validate()
    }
}

/// The estimator in use.
#[derive(Debug, Clone)]
pub enum RateEstimator {
    Plc { filter: TrueHeave, last: Option<(f64, f64)> },
    Kalman(HeaveKalman),
}

impl RateEstimator {
    pub fn new(p: &EstimatorParams) -> Result<Self, ParamError> {
        p.validate()?;
        Ok(match p.kind {
            EstimatorKind::PlcFilter => {
                RateEstimator::Plc { filter: TrueHeave::new(p.delta_t, p.alpha, p.delta_t, p.alpha), last: None }
            }
            EstimatorKind::Kalman => RateEstimator::Kalman(HeaveKalman::new(&p.kalman)?),
        })
    }

    pub fn reset(&mut self) {
        match self {
            RateEstimator::Plc { filter, last } => {
                filter.reset();
                *last = None;
            }
            RateEstimator::Kalman(f) => f.reset(),
        }
    }

    /// The estimate after the heave `z` measured at `t`.
    pub fn update(&mut self, t: f64, z: f64) -> HeaveSample {
        match self {
            RateEstimator::Plc { filter, last } => {
                let dt = last.map_or(0.0, |(lt, _)| (t - lt).max(0.0));
                let (rate, accel) = filter.update(t, z, dt);
                *last = Some((t, z));
                HeaveSample { z, rate, accel }
            }
            RateEstimator::Kalman(f) => {
                f.update(t, z);
                f.predict(0.0)
            }
        }
    }
}

/// An estimator's rate and acceleration against the truth on a sine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lag {
    /// How much later the estimate shows the true rate / acceleration, s.
    pub rate: f64,
    pub accel: f64,
    /// Amplitude of the estimate over the true one, -.
    pub rate_gain: f64,
    /// RMS error of the rate estimate over the rate amplitude, - (includes
    /// the noise from the heave's resolution).
    pub rate_error: f64,
}

/// Runs estimator `p` on a 1 m sine of `frequency` Hz sampled at
/// `sample_rate` Hz and rounded to `resolution` m (0: exact), and measures
/// the lag and gain of its rate and acceleration by projecting them on the
/// true motion over 10 periods after 10 periods of settling.
pub fn lag_at(p: &EstimatorParams, frequency: f64, sample_rate: f64, resolution: f64) -> Result<Lag, ParamError> {
    let mut e = RateEstimator::new(p)?;
    let w = 2.0 * PI * frequency;
    let dt = 1.0 / sample_rate;
    let settle = (10.0 / frequency / dt).ceil() as usize;
    let count = (10.0 / frequency / dt).round() as usize;
    // Projections of the rate on cos/sin and of the acceleration on -sin/cos.
    let (mut rc, mut rs, mut ac, mut as_, mut err2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in 0..settle + count {
        let t = k as f64 * dt;
        let z = (w * t).sin();
        let z = if resolution > 0.0 { (z / resolution).round() * resolution } else { z };
        let s = e.update(t, z);
        if k >= settle {
            let (sn, cs) = (w * t).sin_cos();
            rc += s.rate * cs;
            rs += s.rate * sn;
            ac += -s.accel * sn;
            as_ += s.accel * cs;
            err2 += (s.rate - w * cs).powi(2);
        }
    }
    let n = count as f64;
    // rate_est = G w cos(w (t - lag)) = G w (cos cos(w lag) + sin sin(w lag)).
    let (rc, rs) = (2.0 * rc / n, 2.0 * rs / n);
    let (ac, as_) = (2.0 * ac / n, 2.0 * as_ / n);
    Ok(Lag {
        rate: rs.atan2(rc) / w,
        accel: as_.atan2(ac) / w,
        rate_gain: rc.hypot(rs) / w,
        rate_error: (err2 / n).sqrt() / w,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plc_filter_lags_as_its_reading_says() {
        let p = EstimatorParams { kind: EstimatorKind::PlcFilter, ..EstimatorParams::default() };
        let lag = lag_at(&p, 0.1, 1000.0, 0.0).unwrap();
        assert!((lag.rate - 0.046).abs() < 0.002, "{lag:?}");
        assert!((lag.rate_gain - 1.0).abs() < 0.01, "{lag:?}");
    }
}
