//! The ServiceLab-style channel set (thesis Table 7.6) plus the few the
//! plots need, SI inside and engineering units in the CSV.
//!
//! | Table 7.6 | column |
//! |---|---|
//! | 0 Joystick | none: the suite has no operator joystick |
//! | 1 PVG command signal, 2 Servo command signal | `valve command [%]` (the regulator's demand) and `drive demand [%]` (what the valve driver applied; 0 when it holds the valve) |
//! | 3 Servo feedback | `servo feedback [%]` (spool position) |
//! | 4-7 PT1-PT4 | `PT1 supply [bar]`, `PT2 tank [bar]`, `PT3 port B [bar]`, `PT4 port A [bar]` |
//! | 8 Hook position | `hook position [mm]` |
//! | 9 Deviation | `deviation [mm]` |
//! | 10 FFW contribution, 11 PID contribution | `FFW contribution [%]`, `PID contribution [%]` |
//! | 12-14 Heave position, velocity, acceleration | `heave position [mm]`, `heave velocity [mm/s]`, `heave acceleration [mm/s^2]` |
//!
//! Added: `payload position [mm]`, `motor speed [rpm]`, `motor flow [l/min]`,
//! `wire force [kN]` (simulated ground truth, or the encoder for the speed).
//! Percent is of the full valve command (-100..100, positive = P to A = hoisting).

use ahc_core::sim::Record;
use ahc_core::summary::SummarySample;
use ahc_core::units::{bar, lpm, rpm};

/// The latest value of every channel, SI; NaN until known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Channels {
    /// Regulator demand, -1..1.
    pub valve_command: f64,
    /// Demand the valve driver applied, -1..1.
    pub drive_demand: f64,
    /// Spool feedback, -1..1.
    pub spool: f64,
    /// PT1..PT4, Pa gauge.
    pub p_supply: f64,
    pub p_tank: f64,
    pub p_b: f64,
    pub p_a: f64,
    /// Hook position from the encoder, m, up.
    pub hook_position: f64,
    /// Payload deviation, m, up.
    pub deviation: f64,
    /// Feedforward and feedback parts of the demand, -1..1.
    pub ffw: f64,
    pub fb: f64,
    /// m, m/s, m/s^2, up.
    pub heave: f64,
    pub heave_rate: f64,
    pub heave_accel: f64,
    /// Payload height in the earth frame, m.
    pub payload_z: f64,
    /// rad/s, positive hoisting.
    pub motor_speed: f64,
    /// m^3/s, positive hoisting.
    pub motor_flow: f64,
    /// N.
    pub wire_force: f64,
}

impl Default for Channels {
    fn default() -> Self {
        let n = f64::NAN;
        Channels {
            valve_command: n,
            drive_demand: n,
            spool: n,
            p_supply: n,
            p_tank: n,
            p_b: n,
            p_a: n,
            hook_position: n,
            deviation: n,
            ffw: n,
            fb: n,
            heave: n,
            heave_rate: n,
            heave_accel: n,
            payload_z: n,
            motor_speed: n,
            motor_flow: n,
            wire_force: n,
        }
    }
}

impl Channels {
    /// The channels of one `ahc sim` tick. `travel_per_rad`: hook travel per
    /// motor radian, m/rad (as the plant node publishes the hook position).
    pub fn from_record(r: &Record, travel_per_rad: f64) -> Channels {
        Channels {
            valve_command: r.command.demand,
            drive_demand: r.drive.demand,
            spool: r.measured.spool,
            p_supply: r.measured.p_supply,
            p_tank: r.measured.p_tank,
            p_b: r.measured.p_b,
            p_a: r.measured.p_a,
            hook_position: r.measured.motor_angle * travel_per_rad,
            deviation: r.deviation,
            ffw: r.command.ffw,
            fb: r.command.fb,
            heave: r.heave.z,
            heave_rate: r.heave.rate,
            heave_accel: r.heave.accel,
            payload_z: r.truth.payload_z,
            motor_speed: r.measured.motor_speed,
            motor_flow: r.truth.outputs.motor_flow,
            wire_force: r.truth.outputs.wire_force,
        }
    }
}

impl Channels {
    /// What the summary needs of these channels at `t` s (measured
    /// pressures PT4/PT3 at the motor ports, the encoder's speed).
    pub fn summary_sample(&self, t: f64) -> SummarySample {
        SummarySample {
            t,
            deviation: self.deviation,
            heave: self.heave,
            motor_speed: self.motor_speed,
            p_motor_a: self.p_a,
            p_motor_b: self.p_b,
            spool: self.spool,
            motor_flow: self.motor_flow,
        }
    }
}

/// One CSV column: its header (name and unit) and its value in that unit.
#[derive(Clone, Copy)]
pub struct Column {
    pub header: &'static str,
    /// Decimals written.
    pub decimals: usize,
    pub value: fn(&Channels) -> f64,
}

fn percent(x: f64) -> f64 {
    x * 100.0
}
fn mm(x: f64) -> f64 {
    x * 1e3
}

/// Header of the time column.
pub const TIME: &str = "t [s]";
pub const VALVE_COMMAND: &str = "valve command [%]";
pub const DRIVE_DEMAND: &str = "drive demand [%]";
pub const SERVO_FEEDBACK: &str = "servo feedback [%]";
pub const PT1: &str = "PT1 supply [bar]";
pub const PT2: &str = "PT2 tank [bar]";
pub const PT3: &str = "PT3 port B [bar]";
pub const PT4: &str = "PT4 port A [bar]";
pub const HOOK_POSITION: &str = "hook position [mm]";
pub const DEVIATION: &str = "deviation [mm]";
pub const FFW: &str = "FFW contribution [%]";
pub const PID: &str = "PID contribution [%]";
pub const HEAVE: &str = "heave position [mm]";
pub const HEAVE_VELOCITY: &str = "heave velocity [mm/s]";
pub const HEAVE_ACCELERATION: &str = "heave acceleration [mm/s^2]";
pub const PAYLOAD_POSITION: &str = "payload position [mm]";
pub const MOTOR_SPEED: &str = "motor speed [rpm]";
pub const MOTOR_FLOW: &str = "motor flow [l/min]";
pub const WIRE_FORCE: &str = "wire force [kN]";

/// The CSV columns after `t [s]`, in order.
pub const COLUMNS: [Column; 18] = [
    Column { header: VALVE_COMMAND, decimals: 3, value: |c| percent(c.valve_command) },
    Column { header: DRIVE_DEMAND, decimals: 3, value: |c| percent(c.drive_demand) },
    Column { header: SERVO_FEEDBACK, decimals: 3, value: |c| percent(c.spool) },
    Column { header: PT1, decimals: 3, value: |c| bar(c.p_supply) },
    Column { header: PT2, decimals: 3, value: |c| bar(c.p_tank) },
    Column { header: PT3, decimals: 3, value: |c| bar(c.p_b) },
    Column { header: PT4, decimals: 3, value: |c| bar(c.p_a) },
    Column { header: HOOK_POSITION, decimals: 3, value: |c| mm(c.hook_position) },
    Column { header: DEVIATION, decimals: 3, value: |c| mm(c.deviation) },
    Column { header: FFW, decimals: 3, value: |c| percent(c.ffw) },
    Column { header: PID, decimals: 3, value: |c| percent(c.fb) },
    Column { header: HEAVE, decimals: 3, value: |c| mm(c.heave) },
    Column { header: HEAVE_VELOCITY, decimals: 3, value: |c| mm(c.heave_rate) },
    Column { header: HEAVE_ACCELERATION, decimals: 3, value: |c| mm(c.heave_accel) },
    Column { header: PAYLOAD_POSITION, decimals: 3, value: |c| mm(c.payload_z) },
    Column { header: MOTOR_SPEED, decimals: 2, value: |c| rpm(c.motor_speed) },
    Column { header: MOTOR_FLOW, decimals: 3, value: |c| lpm(c.motor_flow) },
    Column { header: WIRE_FORCE, decimals: 4, value: |c| c.wire_force * 1e-3 },
];

/// `t [s],valve command [%],...`
pub fn csv_header() -> String {
    std::iter::once(TIME).chain(COLUMNS.iter().map(|c| c.header)).collect::<Vec<_>>().join(",")
}

/// One CSV row at `t` s; a channel not known yet is an empty cell.
pub fn csv_row(t: f64, c: &Channels) -> String {
    let mut row = format!("{t:.4}");
    for col in &COLUMNS {
        row.push(',');
        let v = (col.value)(c);
        if v.is_finite() {
            row.push_str(&format!("{v:.*}", col.decimals));
        }
    }
    row
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_header_names_its_unit_and_headers_are_unique() {
        let header = csv_header();
        let names: Vec<&str> = header.split(',').collect();
        assert_eq!(names.len(), 19);
        for n in &names {
            assert!(n.ends_with(']') && n.contains(" ["), "{n} names no unit");
        }
        let mut sorted = names.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len());
    }

    #[test]
    fn rows_are_in_engineering_units_and_unknown_is_empty() {
        let c = Channels {
            valve_command: 0.25,
            p_supply: 260e5,
            deviation: -0.0123,
            motor_speed: 2.0 * std::f64::consts::PI,
            motor_flow: 1e-3 / 60.0,
            wire_force: 4905.0,
            ..Channels::default()
        };
        let row = csv_row(1.5, &c);
        let cells: Vec<&str> = row.split(',').collect();
        let at = |h: &str| cells[1 + COLUMNS.iter().position(|c| c.header == h).unwrap()];
        assert_eq!(cells[0], "1.5000");
        assert_eq!(at(VALVE_COMMAND), "25.000");
        assert_eq!(at(PT1), "260.000");
        assert_eq!(at(DEVIATION), "-12.300");
        assert_eq!(at(MOTOR_SPEED), "60.00");
        assert_eq!(at(MOTOR_FLOW), "1.000");
        assert_eq!(at(WIRE_FORCE), "4.9050");
        assert_eq!(at(PT3), "");
    }

    #[test]
    fn a_sim_record_fills_every_channel() {
        let r = Record::default();
        let c = Channels::from_record(&r, 0.01);
        let row = csv_row(0.0, &c);
        assert!(row.split(',').all(|cell| !cell.is_empty()), "{row}");
    }
}
