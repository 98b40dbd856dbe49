//! Core types <-> `ahc_msgs` messages, at the edge of each node. Both sides
//! are SI with the same sign conventions (z up, hoisting positive), so the
//! conversions only rename and pick fields; the PLC's downward hook position
//! never appears on a topic.

use ahc_core::control::{DriveFault, DriveOutput, HeaveInput, Mode, RegulatorOutput};
use ahc_core::heave::HeaveSample;
use ahc_core::plant::sensors::Measurements;
use ahc_core::plant::valve::{CurrentLoop, ElectricalSignal, ValveKind};
use ahc_core::plant::Truth;
use ahc_msgs::{
    Encoder, Header, HeaveState, PayloadTruth, RegulatorStatus, RigPressures, SpoolFeedback, ValveCommand, ValveDrive,
};

/// A per-publisher message sequence number, from 0.
#[derive(Debug, Clone, Copy, Default)]
pub struct Sequence(u64);

impl Sequence {
    pub fn next(&mut self) -> u64 {
        let s = self.0;
        self.0 += 1;
        s
    }
}

/// Counts the messages missing from a stream by their sequence numbers.
#[derive(Debug, Clone, Copy, Default)]
pub struct Gaps {
    last: Option<u64>,
    /// Messages skipped so far.
    pub missing: u64,
    pub received: u64,
}

impl Gaps {
    pub fn add(&mut self, seq: u64) {
        if let Some(last) = self.last {
            self.missing += seq.saturating_sub(last + 1);
        }
        self.last = Some(seq.max(self.last.unwrap_or(0)));
        self.received += 1;
    }
}

pub fn heave_state(h: &HeaveSample, valid: bool, source: u8, header: Header, seq: u64) -> HeaveState {
    HeaveState {
        header,
        seq,
        heave: h.z,
        heave_rate: h.rate,
        heave_accel: h.accel,
        roll: 0.0,
        pitch: 0.0,
        valid,
        source,
    }
}

/// The regulator's view of a heave message; `stamp` is its header time in s.
pub fn heave_input(m: &HeaveState) -> HeaveInput {
    HeaveInput {
        z: m.heave,
        rate: m.heave_rate.is_finite().then_some(m.heave_rate),
        accel: m.heave_accel.is_finite().then_some(m.heave_accel),
        valid: m.valid,
        stamp: m.header.stamp.as_secs_f64(),
    }
}

pub fn pressures(m: &Measurements, header: Header, seq: u64) -> RigPressures {
    RigPressures { header, seq, p_supply: m.p_supply, p_tank: m.p_tank, p_b: m.p_b, p_a: m.p_a }
}

/// `travel_per_rad`: hook travel per motor radian, m/rad.
pub fn encoder(m: &Measurements, travel_per_rad: f64, header: Header, seq: u64) -> Encoder {
    Encoder {
        header,
        seq,
        counts: m.encoder_counts,
        motor_angle: m.motor_angle,
        motor_speed: m.motor_speed,
        hook_position: m.motor_angle * travel_per_rad,
    }
}

pub fn spool(m: &Measurements, header: Header, seq: u64) -> SpoolFeedback {
    SpoolFeedback { header, seq, spool: m.spool }
}

/// `deviation`: payload displacement from rest (plus the heave on the rig), m.
pub fn truth(t: &Truth, deviation: f64, heave: f64, header: Header, seq: u64) -> PayloadTruth {
    PayloadTruth {
        header,
        seq,
        payload_z: t.payload_z,
        payload_velocity: t.payload_velocity,
        deviation,
        wire_force: t.outputs.wire_force,
        motor_torque: t.outputs.motor_torque,
        motor_flow: t.outputs.motor_flow,
        heave,
    }
}

pub fn valve_command(out: &RegulatorOutput, header: Header, seq: u64) -> ValveCommand {
    ValveCommand { header, seq, demand: out.demand, ffw: out.ffw, fb: out.fb }
}

pub fn mode(m: Mode) -> u8 {
    match m {
        Mode::Hold => RegulatorStatus::MODE_HOLD,
        Mode::Ahc => RegulatorStatus::MODE_AHC,
        Mode::OpenLoop => RegulatorStatus::MODE_OPEN_LOOP,
    }
}

pub fn regulator_status(
    out: &RegulatorOutput,
    strategy: &str,
    detail: String,
    header: Header,
    seq: u64,
) -> RegulatorStatus {
    RegulatorStatus {
        header,
        seq,
        mode: mode(out.mode),
        strategy: strategy.to_string(),
        setpoint: out.setpoint,
        deviation: out.deviation,
        heave_valid: out.heave_valid,
        detail,
    }
}

pub fn valve_kind(kind: ValveKind) -> u8 {
    match kind {
        ValveKind::D3fp => ValveDrive::VALVE_D3FP,
        ValveKind::Pvg120 => ValveDrive::VALVE_PVG120,
    }
}

pub fn fault(f: DriveFault) -> u8 {
    match f {
        DriveFault::None => ValveDrive::FAULT_NONE,
        DriveFault::Stale => ValveDrive::FAULT_STALE,
        DriveFault::NotFinite => ValveDrive::FAULT_NOT_FINITE,
        DriveFault::OutOfRange => ValveDrive::FAULT_OUT_OF_RANGE,
        DriveFault::EmergencyStop => ValveDrive::FAULT_ESTOP,
    }
}

pub fn valve_drive(d: &DriveOutput, kind: ValveKind, header: Header, seq: u64) -> ValveDrive {
    let (signal, milliamps) = d.signal.value();
    ValveDrive {
        header,
        seq,
        valve_kind: valve_kind(kind),
        signal_unit: if milliamps { ValveDrive::UNIT_MILLIAMP } else { ValveDrive::UNIT_VOLT },
        signal,
        demand: d.demand,
        enabled: d.enabled,
        fault: fault(d.fault),
        fault_detail: d.detail.clone(),
    }
}

/// The electrical signal a valve drive message carries, as the valve reads
/// it. The D3FP's current range and the PVES supply come from the shared
/// `driver.*` parameters; a message for another valve kind, a disabled
/// drive or a non-finite signal leaves the valve without command.
pub fn electrical_signal(
    m: &ValveDrive,
    kind: ValveKind,
    d3fp_input: CurrentLoop,
    pves_supply: f64,
) -> ElectricalSignal {
    if !m.enabled || !m.signal.is_finite() || m.valve_kind != valve_kind(kind) {
        return ElectricalSignal::Disabled;
    }
    match kind {
        ValveKind::D3fp => ElectricalSignal::D3fp { value: m.signal, input: d3fp_input },
        ValveKind::Pvg120 => ElectricalSignal::Pves { us: m.signal, udc: pves_supply },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ahc_core::control::{DriverParams, ValveDriver};

    #[test]
    fn gaps_count_skipped_sequence_numbers() {
        let mut g = Gaps::default();
        for s in [0, 1, 2, 5, 6, 9] {
            g.add(s);
        }
        assert_eq!((g.missing, g.received), (4, 6));
    }

    #[test]
    fn a_drive_message_carries_the_signal_the_driver_chose() {
        for kind in [ValveKind::D3fp, ValveKind::Pvg120] {
            for input in [CurrentLoop::Voltage, CurrentLoop::Current4To20] {
                let p = DriverParams { d3fp_input: input, ..DriverParams::default() };
                let mut d = ValveDriver::new(kind, &p).unwrap();
                d.command(1.0, 0.42);
                let out = d.output(1.0);
                let msg = valve_drive(&out, kind, Header::default(), 0);
                let sig = electrical_signal(&msg, kind, input, p.pves_supply_voltage);
                assert!((sig.spool_reference().unwrap() - 0.42).abs() < 1e-12, "{kind:?} {input:?}");
            }
        }
    }

    #[test]
    fn disabled_or_foreign_drives_leave_the_valve_without_command() {
        let mut m =
            ValveDrive { valve_kind: ValveDrive::VALVE_D3FP, signal: 5.0, enabled: true, ..ValveDrive::default() };
        assert_ne!(electrical_signal(&m, ValveKind::D3fp, CurrentLoop::Voltage, 24.0), ElectricalSignal::Disabled);
        assert_eq!(electrical_signal(&m, ValveKind::Pvg120, CurrentLoop::Voltage, 24.0), ElectricalSignal::Disabled);
        m.enabled = false;
        assert_eq!(electrical_signal(&m, ValveKind::D3fp, CurrentLoop::Voltage, 24.0), ElectricalSignal::Disabled);
        m.enabled = true;
        m.signal = f64::NAN;
        assert_eq!(electrical_signal(&m, ValveKind::D3fp, CurrentLoop::Voltage, 24.0), ElectricalSignal::Disabled);
    }
}
