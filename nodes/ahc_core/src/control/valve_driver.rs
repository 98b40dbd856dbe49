//! The valve driver: turns the regulator's spool demand into the valve's
//! electrical signal (D3FP 0..+-10 V / +-20 mA / 4..20 mA, PVES
//! 0.25..0.75 U_DC), with a real drive's safety behaviour: neutral and a
//! fault when the demand is older than a timeout, not finite, or out of
//! range; an emergency stop that disables the valve until re-armed.

use crate::params::{check, ParamError};
use crate::plant::valve::{CurrentLoop, ElectricalSignal, SignalError, ValveKind};
use serde::{Deserialize, Serialize};

/// `driver.*`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DriverParams {
    /// A demand older than this is stale, s.
    pub timeout: f64,
    /// The D3FP command input wired: `voltage`, `current` or `current4_to20`.
    pub d3fp_input: CurrentLoop,
    /// PVES supply voltage U_DC, V.
    pub pves_supply_voltage: f64,
    /// How often the driver node re-sends its output and checks the timeout, Hz.
    pub watchdog_rate: f64,
}

impl Default for DriverParams {
    fn default() -> Self {
        DriverParams {
            timeout: 0.05,
            d3fp_input: CurrentLoop::Voltage,
            pves_supply_voltage: 24.0,
            watchdog_rate: 200.0,
        }
    }
}

impl DriverParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        check("driver.timeout", self.timeout, self.timeout > 0.0, "must be positive")?;
        check(
            "driver.watchdog_rate",
            self.watchdog_rate,
            self.watchdog_rate >= 1.0 / self.timeout,
            "must check at least once per timeout",
        )?;
        check(
            "driver.pves_supply_voltage",
            self.pves_supply_voltage,
            (11.0..=32.0).contains(&self.pves_supply_voltage),
            "must be 11..32 V (PVES datasheet)",
        )
    }
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum DriveFault {
    #[default]
    None,
    Stale,
    NotFinite,
    OutOfRange,
    EmergencyStop,
}

/// What the driver sends, and why.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DriveOutput {
    pub signal: ElectricalSignal,
    /// The demand actually applied, -1..1 (0 in any fault).
    pub demand: f64,
    pub enabled: bool,
    pub fault: DriveFault,
    /// A sentence for logs and status.
    pub detail: String,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ValveDriver {
    kind: ValveKind,
    params: DriverParams,
    /// Latest demand and its time stamp, s.
    latest: Option<(f64, f64)>,
    estop: bool,
}

impl ValveDriver {
    pub fn new(kind: ValveKind, params: &DriverParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(ValveDriver { kind, params: params.clone(), latest: None, estop: false })
    }

    /// A new demand stamped `stamp` (s).
    pub fn command(&mut self, stamp: f64, demand: f64) {
        self.latest = Some((stamp, demand));
    }

    /// `true` stops (latched), `false` re-arms.
    pub fn emergency_stop(&mut self, engaged: bool) {
        self.estop = engaged;
    }

    pub fn estop_engaged(&self) -> bool {
        self.estop
    }

    pub fn set_timeout(&mut self, timeout: f64) {
        self.params.timeout = timeout;
    }

    /// The output at time `now` (s).
    pub fn output(&self, now: f64) -> DriveOutput {
        let neutral = ElectricalSignal::neutral(self.kind, self.params.d3fp_input, self.params.pves_supply_voltage);
        let fault = |fault, detail: String| DriveOutput { signal: neutral, demand: 0.0, enabled: true, fault, detail };
        if self.estop {
            return DriveOutput {
                signal: ElectricalSignal::Disabled,
                demand: 0.0,
                enabled: false,
                fault: DriveFault::EmergencyStop,
                detail: "emergency stop: valve disabled until re-armed".into(),
            };
        }
        let Some((stamp, demand)) = self.latest else {
            return fault(DriveFault::Stale, "no valve command received yet: neutral".into());
        };
        let age = now - stamp;
        if age > self.params.timeout {
            return fault(
                DriveFault::Stale,
                format!(
                    "valve command is {:.0} ms old (timeout {:.0} ms): neutral",
                    age * 1e3,
                    self.params.timeout * 1e3
                ),
            );
        }
        match ElectricalSignal::for_demand(self.kind, demand, self.params.d3fp_input, self.params.pves_supply_voltage) {
            Ok(signal) => DriveOutput { signal, demand, enabled: true, fault: DriveFault::None, detail: String::new() },
            Err(e @ SignalError::NotFinite(_)) => fault(DriveFault::NotFinite, format!("{e}: neutral")),
            Err(e @ SignalError::OutOfRange(_)) => fault(DriveFault::OutOfRange, format!("{e}: neutral")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn driver() -> ValveDriver {
        ValveDriver::new(ValveKind::D3fp, &DriverParams::default()).unwrap()
    }

    #[test]
    fn passes_good_demands_as_volts() {
        let mut d = driver();
        d.command(1.0, 0.5);
        let out = d.output(1.01);
        assert_eq!((out.signal.value(), out.fault), ((5.0, false), DriveFault::None));
    }

    #[test]
    fn stale_nan_and_out_of_range_demands_give_neutral_and_a_fault() {
        let mut d = driver();
        assert_eq!(d.output(0.0).fault, DriveFault::Stale, "nothing received yet");
        d.command(1.0, 0.5);
        let out = d.output(1.051);
        assert_eq!((out.fault, out.signal.value().0), (DriveFault::Stale, 0.0));
        assert!(out.detail.contains("51 ms"), "{}", out.detail);
        d.command(2.0, f64::NAN);
        assert_eq!(d.output(2.0).fault, DriveFault::NotFinite);
        d.command(3.0, -1.5);
        let out = d.output(3.0);
        assert_eq!((out.fault, out.demand), (DriveFault::OutOfRange, 0.0));
        d.command(4.0, -0.5);
        assert_eq!(d.output(4.0).fault, DriveFault::None, "recovers on a good demand");
    }

    #[test]
    fn emergency_stop_latches_until_re_armed() {
        let mut d = ValveDriver::new(ValveKind::Pvg120, &DriverParams::default()).unwrap();
        d.emergency_stop(true);
        d.command(1.0, 0.5);
        let out = d.output(1.0);
        assert_eq!(
            (out.fault, out.enabled, out.signal),
            (DriveFault::EmergencyStop, false, ElectricalSignal::Disabled)
        );
        d.emergency_stop(false);
        assert_eq!(d.output(1.0).fault, DriveFault::None);
        assert_eq!(d.output(1.0).signal.value().0, 24.0 * (0.5 - 0.125));
    }
}
