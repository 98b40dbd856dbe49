//! The payload (section 4.4.1, 6.4.1; Appendix A "Payload"): a mass carrying
//! the lower half of wire section 2 (eq 4.11), under wire force and gravity,
//! and, when submerged, buoyancy and quadratic drag (eq 4.7-4.10).

use crate::params::{check, ParamError};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PayloadParams {
    /// kg.
    pub mass: f64,
    /// Whether the payload is in water (it was not on the rig).
    pub submerged: bool,
    /// Density of the payload material, kg/m^3 (eq 4.8).
    pub density: f64,
    /// Drag coefficient C_D, - (eq 4.9).
    pub drag_coefficient: f64,
    /// Projected area A_PL, m^2 (eq 4.9).
    pub projected_area: f64,
    /// Seawater density, kg/m^3 (1030, section 4.4.1).
    pub water_density: f64,
}

impl Default for PayloadParams {
    fn default() -> Self {
        PayloadParams {
            mass: 500.0,
            submerged: false,
            density: 7850.0,
            drag_coefficient: 1.0,
            projected_area: 0.5,
            water_density: 1030.0,
        }
    }
}

impl PayloadParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        check("payload.mass", self.mass, self.mass > 0.0, "must be positive")?;
        check("payload.density", self.density, self.density > 0.0, "must be positive")?;
        check("payload.drag_coefficient", self.drag_coefficient, self.drag_coefficient >= 0.0, "must not be negative")?;
        check("payload.projected_area", self.projected_area, self.projected_area >= 0.0, "must not be negative")?;
        check("payload.water_density", self.water_density, self.water_density > 0.0, "must be positive")
    }
}

/// Payload acceleration and its partials.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PayloadAcceleration {
    /// m/s^2, up.
    pub accel: f64,
    /// d(accel)/d(wire force), 1/kg.
    pub d_force: f64,
    /// d(accel)/d(velocity), 1/s.
    pub d_velocity: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Payload {
    /// m_c of eq 4.11, kg.
    pub combined_mass: f64,
    /// Net weight m_c g - B, N (eq 4.8, 4.10).
    pub net_weight: f64,
    /// 1/2 rho_sw C_D A_PL, kg/m (eq 4.9), zero out of water.
    drag: f64,
}

impl Payload {
    pub fn new(p: &PayloadParams, wire_mass: f64, gravity: f64) -> Result<Self, ParamError> {
        p.validate()?;
        let combined_mass = p.mass + 0.5 * wire_mass;
        let buoyancy = if p.submerged { p.water_density * combined_mass / p.density * gravity } else { 0.0 };
        let drag = if p.submerged { 0.5 * p.water_density * p.drag_coefficient * p.projected_area } else { 0.0 };
        Ok(Payload { combined_mass, net_weight: combined_mass * gravity - buoyancy, drag })
    }

    /// Eq 4.7: m_c z'' = F_2 + B - G - D, with the drag opposing the motion.
    pub fn acceleration(&self, wire_force: f64, velocity: f64) -> PayloadAcceleration {
        let m = self.combined_mass;
        PayloadAcceleration {
            accel: (wire_force - self.net_weight - self.drag * velocity * velocity.abs()) / m,
            d_force: 1.0 / m,
            d_velocity: -2.0 * self.drag * velocity.abs() / m,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combined_mass_and_weight_of_table_6_4() {
        // 2000 kg plus 6.2 kg of wire: 19680.8 N (Table 6.4).
        let p = Payload::new(&PayloadParams { mass: 2000.0, ..PayloadParams::default() }, 12.4, 9.81).unwrap();
        assert!((p.net_weight - 19680.8).abs() < 0.05, "{}", p.net_weight);
        assert_eq!(p.acceleration(p.net_weight, 0.0).accel, 0.0);
    }

    #[test]
    fn submerged_payload_floats_by_archimedes_and_drag_opposes_motion() {
        let params = PayloadParams { mass: 1000.0, submerged: true, ..PayloadParams::default() };
        let p = Payload::new(&params, 0.0, 9.81).unwrap();
        assert!((p.net_weight - 1000.0 * 9.81 * (1.0 - 1030.0 / 7850.0)).abs() < 1e-9);
        assert!(p.acceleration(p.net_weight, 1.0).accel < 0.0 && p.acceleration(p.net_weight, -1.0).accel > 0.0);
    }
}
