//! Heave prediction to cancel the MRU's delay. A real MRU filters, so its
//! heave arrives late by a known amount (its data sheet's group delay, or
//! `mru.simulated_delay` here); the MRU node publishes the heave predicted
//! ahead by `mru.prediction.horizon`, so that the regulator sees the motion
//! of now whatever its strategy.
//!
//! `kinematic`: z + v h + a h^2 / 2 from the sample's rate and acceleration
//! (measured, or the estimator's). With the `kalman` estimator this is the
//! Kalman predictor: the filter's model propagated h ahead. Its error grows
//! as (w h)^3 / 6 of the motion for a wave of w rad/s: 0.15 % for a 6 s
//! wave and h = 0.2 s (`tests/mru_delay.rs` measures it in closed loop).

use super::HeaveSample;
use crate::params::{check, ParamError};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PredictionKind {
    None,
    Kinematic,
}

/// `mru.prediction.*`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PredictionParams {
    pub kind: PredictionKind,
    /// How far ahead, s: the MRU's delay to cancel.
    pub horizon: f64,
}

impl Default for PredictionParams {
    fn default() -> Self {
        PredictionParams { kind: PredictionKind::None, horizon: 0.0 }
    }
}

impl PredictionParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        check("mru.prediction.horizon", self.horizon, (0.0..=2.0).contains(&self.horizon), "must be 0..2 s")
    }

    /// The horizon in effect, s (0 without prediction).
    pub fn effective_horizon(&self) -> f64 {
        match self.kind {
            PredictionKind::None => 0.0,
            PredictionKind::Kinematic => self.horizon,
        }
    }
}

/// z + v h + a h^2 / 2, v + a h, a.
pub fn kinematic(s: HeaveSample, h: f64) -> HeaveSample {
    HeaveSample { z: s.z + s.rate * h + 0.5 * s.accel * h * h, rate: s.rate + s.accel * h, accel: s.accel }
}

/// The predictor of `mru.prediction.*`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeavePredictor {
    horizon: f64,
}

impl HeavePredictor {
    pub fn new(p: &PredictionParams) -> Result<Self, ParamError> {
        p.validate()?;
        Ok(HeavePredictor { horizon: p.effective_horizon() })
    }

    pub fn horizon(&self) -> f64 {
        self.horizon
    }

    /// The motion `horizon` after `now`.
    pub fn predict(&self, now: HeaveSample) -> HeaveSample {
        if self.horizon > 0.0 {
            kinematic(now, self.horizon)
        } else {
            now
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extrapolates_a_sine_ahead() {
        let w = 2.0 * std::f64::consts::PI / 6.0;
        let p = HeavePredictor::new(&PredictionParams { kind: PredictionKind::Kinematic, horizon: 0.2 }).unwrap();
        let t: f64 = 1.3;
        let now = HeaveSample { z: (w * t).sin(), rate: w * (w * t).cos(), accel: -w * w * (w * t).sin() };
        let ahead = p.predict(now);
        assert!((ahead.z - (w * (t + 0.2)).sin()).abs() < (w * 0.2f64).powi(3) / 6.0 + 1e-12);
        assert_eq!(HeavePredictor::new(&PredictionParams::default()).unwrap().predict(now), now);
    }
}
