//! The electrical signal between valve driver and valve: the D3FP's
//! 0..+-10 V, +-20 mA or 4..12..20 mA command input (Appendix E.2, Table 6.1)
//! and the PVES control voltage U_s = (0.5 -> 0.25) U_DC for P-A and
//! (0.5 -> 0.75) U_DC for P-B (Table 7.3). Both directions of the conversion
//! live here so that driver and valve cannot disagree.

use super::ValveKind;
use serde::{Deserialize, Serialize};

/// Which command input of the D3FP is wired (its ordering code B, E or S).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CurrentLoop {
    /// 0..+-10 V, +10 V = full P-A.
    Voltage,
    /// 0..+-20 mA, +20 mA = full P-A.
    Current,
    /// 4..12..20 mA, 12..20 mA = P-A; below 3.6 mA the valve disables (NAMUR NE43).
    Current4To20,
}

#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub enum ElectricalSignal {
    /// D3FP command in volts or milliamps, as `input` says.
    D3fp { value: f64, input: CurrentLoop },
    /// PVES control voltage `us` with supply `udc`, both V.
    Pves { us: f64, udc: f64 },
    /// Enable line off: the valve's spool returns to its power-down position.
    #[default]
    Disabled,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SignalError {
    #[error("demand {0} is not finite")]
    NotFinite(f64),
    #[error("demand {0} is outside -1..1")]
    OutOfRange(f64),
}

const D3FP_VOLTS_FULL: f64 = 10.0;
const D3FP_MA_FULL: f64 = 20.0;
const LIVE_ZERO_MA: f64 = 12.0;
const LIVE_SPAN_MA: f64 = 8.0;
const NAMUR_DISABLE_MA: f64 = 3.6;

impl ElectricalSignal {
    /// The signal for a spool demand in -1..1 (positive = P-A = hoisting).
    pub fn for_demand(kind: ValveKind, demand: f64, input: CurrentLoop, udc: f64) -> Result<Self, SignalError> {
        if !demand.is_finite() {
            return Err(SignalError::NotFinite(demand));
        }
        if demand.abs() > 1.0 {
            return Err(SignalError::OutOfRange(demand));
        }
        Ok(match kind {
            ValveKind::D3fp => ElectricalSignal::D3fp {
                value: match input {
                    CurrentLoop::Voltage => D3FP_VOLTS_FULL * demand,
                    CurrentLoop::Current => D3FP_MA_FULL * demand,
                    CurrentLoop::Current4To20 => LIVE_ZERO_MA + LIVE_SPAN_MA * demand,
                },
                input,
            },
            ValveKind::Pvg120 => ElectricalSignal::Pves { us: udc * (0.5 - 0.25 * demand), udc },
        })
    }

    /// The neutral signal of a valve kind (spool centred, drive enabled).
    pub fn neutral(kind: ValveKind, input: CurrentLoop, udc: f64) -> Self {
        Self::for_demand(kind, 0.0, input, udc).expect("zero is a valid demand")
    }

    /// The spool reference the valve electronics derive, clamped to -1..1;
    /// `None` when the drive is disabled.
    pub fn spool_reference(&self) -> Option<f64> {
        let r = match *self {
            ElectricalSignal::D3fp { value, input } => match input {
                CurrentLoop::Voltage => value / D3FP_VOLTS_FULL,
                CurrentLoop::Current => value / D3FP_MA_FULL,
                CurrentLoop::Current4To20 if value < NAMUR_DISABLE_MA => return None,
                CurrentLoop::Current4To20 => (value - LIVE_ZERO_MA) / LIVE_SPAN_MA,
            },
            ElectricalSignal::Pves { us, udc } => (0.5 - us / udc) / 0.25,
            ElectricalSignal::Disabled => return None,
        };
        Some(r.clamp(-1.0, 1.0))
    }

    /// The signal's value and whether it is a current (mA) rather than a voltage (V).
    pub fn value(&self) -> (f64, bool) {
        match *self {
            ElectricalSignal::D3fp { value, input } => (value, input != CurrentLoop::Voltage),
            ElectricalSignal::Pves { us, .. } => (us, false),
            ElectricalSignal::Disabled => (0.0, false),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn d3fp_signals_follow_table_6_1_and_the_datasheet() {
        let v = ElectricalSignal::for_demand(ValveKind::D3fp, 1.0, CurrentLoop::Voltage, 24.0).unwrap();
        assert_eq!(v.value(), (10.0, false));
        let c = ElectricalSignal::for_demand(ValveKind::D3fp, -1.0, CurrentLoop::Current4To20, 24.0).unwrap();
        assert_eq!(c.value(), (4.0, true));
        assert_eq!(ElectricalSignal::D3fp { value: 2.0, input: CurrentLoop::Current4To20 }.spool_reference(), None);
    }

    #[test]
    fn pves_voltage_follows_table_7_3() {
        let udc = 24.0;
        let sig = |d| ElectricalSignal::for_demand(ValveKind::Pvg120, d, CurrentLoop::Voltage, udc).unwrap();
        assert_eq!(sig(0.0).value().0, 0.5 * udc);
        assert_eq!(sig(1.0).value().0, 0.25 * udc, "full P-A");
        assert_eq!(sig(-1.0).value().0, 0.75 * udc, "full P-B");
    }

    #[test]
    fn conversion_round_trips_and_rejects_bad_demands() {
        for kind in [ValveKind::D3fp, ValveKind::Pvg120] {
            for input in [CurrentLoop::Voltage, CurrentLoop::Current, CurrentLoop::Current4To20] {
                for d in [-1.0, -0.3, 0.0, 0.7, 1.0] {
                    let s = ElectricalSignal::for_demand(kind, d, input, 24.0).unwrap();
                    assert!((s.spool_reference().unwrap() - d).abs() < 1e-12, "{kind:?} {input:?} {d}");
                }
            }
            assert_eq!(
                ElectricalSignal::for_demand(kind, f64::NAN, CurrentLoop::Voltage, 24.0).unwrap_err().to_string(),
                "demand NaN is not finite"
            );
            assert!(matches!(
                ElectricalSignal::for_demand(kind, 1.2, CurrentLoop::Voltage, 24.0),
                Err(SignalError::OutOfRange(_))
            ));
        }
    }
}
