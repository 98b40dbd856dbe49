//! The model-based feedforward of chapter 5 (eq 5.2-5.11, PLC FB170): the flow
//! the motor needs for a demanded hook speed, as a fraction of the flow the
//! valve passes fully open at the measured pressure drop across its metering
//! edge. That drop is p_s - p_A hoisting and p_s - p_B lowering, as the text
//! of eq 5.7 and FB170 use them (eq 5.10/5.11 print them swapped,
//! thesis-decisions). A pressure-compensated valve (PVG120) needs no pressure.

use crate::plant::valve::ValveKind;
use std::f64::consts::PI;

/// What the feedforward knows of the winch and valve (design data).
#[derive(Debug, Clone, PartialEq)]
pub struct WinchModel {
    /// Motor displacement, m^3/rev.
    pub displacement: f64,
    /// eta_vM assumed by the regulator, -.
    pub volumetric_efficiency: f64,
    /// Gear ratio i and drum winding radius r_drum (PCD/2), m.
    pub ratio: f64,
    pub drum_radius: f64,
    pub valve: ValveKind,
    /// Valve flow fully open at its nominal drop, m^3/s, and that drop, Pa
    /// (D3FP: 100 l/min at 35 bar per edge; PVG120: 180 l/min, compensated).
    pub nominal_flow: f64,
    pub nominal_pressure_drop: f64,
}

/// Smallest metering drop the feedforward divides by, Pa (keeps it finite
/// when the supply collapses; the output limit does the rest).
const MIN_DROP: f64 = 1e5;

impl WinchModel {
    /// Motor flow for a hook speed, eq 5.2/5.3: Q = n D / eta_v hoisting,
    /// eta_v n D lowering, n = v i / (pi PCD) rev/s.
    pub fn motor_flow(&self, hook_speed: f64) -> f64 {
        let n = hook_speed * self.ratio / (2.0 * PI * self.drum_radius);
        let q = n * self.displacement;
        if hook_speed >= 0.0 {
            q / self.volumetric_efficiency
        } else {
            q * self.volumetric_efficiency
        }
    }

    /// Eq 5.9: u = Q_ref / (Q_nom sqrt(dp_x / dp_nom)), a fraction of full flow.
    pub fn flow_fraction(&self, hook_speed: f64, p_supply: f64, p_a: f64, p_b: f64) -> f64 {
        let q = self.motor_flow(hook_speed);
        match self.valve {
            ValveKind::Pvg120 => q / self.nominal_flow,
            ValveKind::D3fp => {
                let drop = if hook_speed >= 0.0 { p_supply - p_a } else { p_supply - p_b };
                q / (self.nominal_flow * (drop.max(MIN_DROP) / self.nominal_pressure_drop).sqrt())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::{from_bar, from_lpm};

    fn model() -> WinchModel {
        WinchModel {
            displacement: 59.8e-6,
            volumetric_efficiency: 0.96,
            ratio: 35.0,
            drum_radius: 0.1666,
            valve: ValveKind::D3fp,
            nominal_flow: from_lpm(100.0),
            nominal_pressure_drop: from_bar(35.0),
        }
    }

    #[test]
    fn section_6_7_2_flows() {
        // Peak heave rate 2 pi 0.1 m/s: 1260.5 rpm, 78.5 l/min hoisting, 72.4 lowering.
        let m = model();
        let v = 2.0 * PI * 0.1;
        assert!((m.motor_flow(v) / from_lpm(78.52) - 1.0).abs() < 1e-3);
        assert!((m.motor_flow(-v) / from_lpm(-72.36) - 1.0).abs() < 1e-3);
    }

    #[test]
    fn fraction_is_one_at_nominal_flow_and_drop() {
        let m = model();
        let v = from_lpm(100.0) * 0.96 / (59.8e-6 * 35.0 / (2.0 * PI * 0.1666));
        let u = m.flow_fraction(v, from_bar(200.0), from_bar(165.0), from_bar(50.0));
        assert!((u - 1.0).abs() < 1e-9, "{u}");
        // Lowering uses p_s - p_B.
        let u = m.flow_fraction(-v, from_bar(200.0), from_bar(100.0), from_bar(60.0));
        assert!(u < 0.0 && (u + 0.96 * 0.96 * (35.0f64 / 140.0).sqrt()).abs() < 1e-9, "{u}");
    }
}
