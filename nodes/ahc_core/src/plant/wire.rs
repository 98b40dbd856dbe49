//! The 16 mm wire rope (Table 3.1; section 4.4.1, 6.4.3). Section 1 (drum to
//! sheave) is rigid, as in the 20-sim model (thesis-decisions); section 2
//! (sheave to payload) is a tension-only spring-damper, eq 4.12-4.17, with
//! k = EA/L and the effective area of eq 4.15. Its mass is split in halves:
//! the lower half moves with the payload (eq 4.11), the upper half hangs on
//! the sheave (eq 4.22).

use crate::params::{check, ParamError};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WireParams {
    /// Nominal rope diameter, m.
    pub diameter: f64,
    /// kg/m.
    pub mass_per_length: f64,
    /// Modulus of elasticity, Pa.
    pub youngs_modulus: f64,
    /// Fill factor c_F of eq 4.15, -.
    pub fill_factor: f64,
    /// Length of section 2, sheave to payload, m (10 m, Appendix globals).
    pub length: f64,
    /// Damping coefficient, N s/m (272 000, Appendix globals; the text's
    /// "10 % of the spring coefficient" is dimensionally wrong, thesis-decisions).
    pub damping: f64,
}

impl Default for WireParams {
    fn default() -> Self {
        WireParams {
            diameter: 0.016,
            mass_per_length: 1.24,
            youngs_modulus: 1.36e11,
            fill_factor: 0.75,
            length: 10.0,
            damping: 272_000.0,
        }
    }
}

impl WireParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, v) in [
            ("diameter", self.diameter),
            ("mass_per_length", self.mass_per_length),
            ("youngs_modulus", self.youngs_modulus),
            ("length", self.length),
        ] {
            check(&format!("wire.{name}"), v, v > 0.0, "must be positive")?;
        }
        check(
            "wire.fill_factor",
            self.fill_factor,
            self.fill_factor > 0.0 && self.fill_factor <= 1.0,
            "must be in (0, 1]",
        )?;
        check("wire.damping", self.damping, self.damping >= 0.0, "must not be negative")
    }
}

/// Wire force and its partial derivatives.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WireForce {
    /// Tension, N (never negative).
    pub force: f64,
    /// dF/d(elongation), N/m.
    pub d_elongation: f64,
    /// dF/d(elongation rate), N s/m.
    pub d_rate: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wire {
    /// k = EA/L, N/m.
    pub stiffness: f64,
    /// c, N s/m.
    pub damping: f64,
    /// Effective cross-section, eq 4.15, m^2.
    pub area: f64,
    /// Mass of section 2, kg.
    pub mass: f64,
}

impl Wire {
    pub fn new(p: &WireParams) -> Result<Self, ParamError> {
        p.validate()?;
        let area = PI * p.diameter.powi(2) / 4.0 * p.fill_factor;
        Ok(Wire {
            stiffness: p.youngs_modulus * area / p.length,
            damping: p.damping,
            area,
            mass: p.mass_per_length * p.length,
        })
    }

    /// F = k delta + c delta_dot while the wire is stretched, and never pushing
    /// (eq 4.13/4.14 valid for delta >= 0; thesis-decisions).
    pub fn force(&self, elongation: f64, rate: f64) -> WireForce {
        if elongation <= 0.0 {
            return WireForce::default();
        }
        let f = self.stiffness * elongation + self.damping * rate;
        if f <= 0.0 {
            WireForce::default()
        } else {
            WireForce { force: f, d_elongation: self.stiffness, d_rate: self.damping }
        }
    }

    /// Weight of the upper half of section 2, G_w2 of the Appendix, N.
    pub fn upper_weight(&self, gravity: f64) -> f64 {
        0.5 * self.mass * gravity
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn static_stretch_is_eq_6_23() {
        // 2000 kg payload plus half of 10 m of wire: W L / (A E) = 9.6 mm (section 6.7.1).
        let w = Wire::new(&WireParams::default()).unwrap();
        assert!((w.area - 1.508e-4).abs() < 1e-7, "A = {}", w.area);
        let weight = (2000.0 + 0.5 * w.mass) * 9.81;
        let stretch = weight / w.stiffness;
        assert!((stretch * 1e3 - 9.6).abs() < 0.05, "{} mm", stretch * 1e3);
        assert!((w.force(stretch, 0.0).force - weight).abs() < 1e-6);
    }

    #[test]
    fn never_pushes() {
        let w = Wire::new(&WireParams::default()).unwrap();
        assert_eq!(w.force(-0.01, 0.0).force, 0.0, "slack");
        assert_eq!(w.force(0.001, -100.0).force, 0.0, "unloading faster than it can relax");
        assert!(w.force(0.001, 0.0).force > 0.0);
    }
}
