//! Brevini TNE5600 winch drum (section 3.3, 4.2; Appendix A "Drum"): pitch
//! circle diameter per wire layer (eq 4.1), turns and wire length per layer
//! (eq 4.2, Table 4.2), and the inertia of the drum with the wire on it in the
//! Appendix code's form (thesis-decisions: shell at the PCD radius plus wire,
//! end disks, steel 7850 kg/m^3).

use crate::params::{check, ParamError};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DrumParams {
    /// Wire layers on the drum, n of eq 4.1.
    pub layers: i64,
    /// Drum (core) diameter d_D, m (Table 4.1).
    pub diameter: f64,
    /// Drum width w_D, m.
    pub width: f64,
    /// Drum shell thickness t_D, m.
    pub thickness: f64,
    /// End disk diameter d_DE, m.
    pub end_disk_diameter: f64,
    /// End disk thickness t_DE, m.
    pub end_disk_thickness: f64,
    /// Steel density, kg/m^3.
    pub steel_density: f64,
}

impl Default for DrumParams {
    fn default() -> Self {
        DrumParams {
            layers: 3,
            diameter: 0.266,
            width: 0.4335,
            thickness: 0.040,
            end_disk_diameter: 0.47244,
            end_disk_thickness: 0.013,
            steel_density: 7850.0,
        }
    }
}

impl DrumParams {
    pub fn validate(&self, wire_diameter: f64) -> Result<(), ParamError> {
        for (name, v) in [
            ("diameter", self.diameter),
            ("width", self.width),
            ("thickness", self.thickness),
            ("end_disk_diameter", self.end_disk_diameter),
            ("end_disk_thickness", self.end_disk_thickness),
            ("steel_density", self.steel_density),
        ] {
            check(&format!("drum.{name}"), v, v > 0.0, "must be positive")?;
        }
        let max_pcd = self.end_disk_diameter - wire_diameter;
        if self.layers < 1 || pitch_circle_diameter(self, wire_diameter, self.layers) > max_pcd {
            return Err(ParamError::invalid(
                "drum.layers",
                self.layers,
                "must be at least 1 and fit inside the end disks",
            ));
        }
        Ok(())
    }
}

/// PCD of layer n, eq 4.1: d_D + d_w + 2 (n - 1) 0.8 d_w.
pub fn pitch_circle_diameter(p: &DrumParams, wire_diameter: f64, layer: i64) -> f64 {
    p.diameter + wire_diameter + 2.0 * (layer - 1) as f64 * 0.8 * wire_diameter
}

/// Whole turns per layer, eq 4.2: w_D / d_w (27 on this drum).
pub fn turns_per_layer(p: &DrumParams, wire_diameter: f64) -> f64 {
    (p.width / wire_diameter).floor()
}

/// Wire on layer n as Table 4.2 computes it: pi (PCD + d_w) n_turns
/// (not eq 4.3's pi PCD n_turns, thesis-decisions).
pub fn layer_wire_length(p: &DrumParams, wire_diameter: f64, layer: i64) -> f64 {
    PI * (pitch_circle_diameter(p, wire_diameter, layer) + wire_diameter) * turns_per_layer(p, wire_diameter)
}

/// Wire on the drum with `layers` layers, eq 4.4.
pub fn wire_on_drum(p: &DrumParams, wire_diameter: f64, layers: i64) -> f64 {
    (1..=layers).map(|n| layer_wire_length(p, wire_diameter, n)).sum()
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drum {
    /// Winding radius PCD/2 of the outer layer, m ("outer_radius_drum" in the Appendix).
    pub radius: f64,
    /// kg m^2.
    pub inertia: f64,
}

impl Drum {
    pub fn new(p: &DrumParams, wire_diameter: f64, wire_mass_per_length: f64) -> Result<Self, ParamError> {
        p.validate(wire_diameter)?;
        let radius = pitch_circle_diameter(p, wire_diameter, p.layers) / 2.0;
        Ok(Drum {
            radius,
            inertia: drum_inertia(p, radius, wire_on_drum(p, wire_diameter, p.layers) * wire_mass_per_length),
        })
    }
}

/// The Appendix "Drum" block: a thick shell from the PCD radius inwards by the
/// drum thickness, carrying the wire mass, plus two end disks (1/2 m r^2 each).
pub fn drum_inertia(p: &DrumParams, outer_radius: f64, wire_mass: f64) -> f64 {
    let inner = outer_radius - p.thickness;
    let shell_mass = PI * p.width * (outer_radius.powi(2) - inner.powi(2)) * p.steel_density + wire_mass;
    let disk_radius = p.end_disk_diameter / 2.0;
    let disk_mass = PI * disk_radius.powi(2) * p.end_disk_thickness * p.steel_density;
    0.5 * shell_mass * (inner.powi(2) + outer_radius.powi(2)) + disk_mass * disk_radius.powi(2)
}

#[cfg(test)]
mod tests {
    use super::*;

    const D_W: f64 = 0.016;

    #[test]
    fn table_4_2() {
        let p = DrumParams::default();
        let pcd_mm = [282.0, 307.6, 333.2, 358.8, 384.4];
        let l_w = [25.3, 27.4, 29.6, 31.8, 34.0];
        let l_tot = [25.3, 52.7, 82.3, 114.1, 148.1];
        for n in 1..=5 {
            let k = (n - 1) as usize;
            assert!((pitch_circle_diameter(&p, D_W, n) * 1e3 - pcd_mm[k]).abs() < 0.05, "PCD layer {n}");
            assert!((layer_wire_length(&p, D_W, n) - l_w[k]).abs() < 0.06, "L_w layer {n}");
            assert!((wire_on_drum(&p, D_W, n) - l_tot[k]).abs() < 0.1, "L_tot {n} layers");
        }
        assert_eq!(turns_per_layer(&p, D_W), 27.0);
    }

    #[test]
    fn inertia_by_hand() {
        // 3 layers: r = 0.1666, r_i = 0.1266; shell 0.4335 * pi * (r^2 - r_i^2) * 7850
        // = 125.4 kg + 82.35 m * 1.24 = 102.1 kg; disks 17.89 kg at r = 0.23622.
        let d = Drum::new(&DrumParams::default(), D_W, 1.24).unwrap();
        let hand = 0.5 * (125.43 + 102.11) * (0.1266f64.powi(2) + 0.1666f64.powi(2)) + 17.89 * 0.23622f64.powi(2);
        assert!((d.inertia / hand - 1.0).abs() < 2e-3, "J = {} vs {hand}", d.inertia);
        assert!((d.radius - 0.1666).abs() < 1e-12);
    }

    #[test]
    fn too_many_layers_are_refused() {
        let p = DrumParams { layers: 9, ..DrumParams::default() };
        let e = Drum::new(&p, D_W, 1.24).unwrap_err().to_string();
        assert!(e.contains("drum.layers"), "{e}");
    }
}
