//! Hose lines between valve and motor (section 6.5.5, Appendix A "Hose1"):
//! laminar resistance, eq 4.57 / 6.17-6.18, and the line volume, eq 6.19, whose
//! pressure builds up with the effective bulk modulus, eq 4.67 / 6.20.
//!
//! Each line is one lumped volume at the valve end with the hose resistance in
//! series to the motor port (thesis-decisions: within ~0.1 bar of 20-sim's
//! two volumes with a stiff link).

use super::fluid::FluidParams;
use crate::params::{check, ParamError};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// `hose.*`: both lines are the same hose (Appendix A: 1.2 m of 3/4").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HoseParams {
    /// m.
    pub length: f64,
    /// Inner diameter, m (0.01905 = 3/4").
    pub diameter: f64,
}

impl Default for HoseParams {
    fn default() -> Self {
        HoseParams { length: 1.2, diameter: 0.01905 }
    }
}

impl HoseParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        check("hose.length", self.length, self.length > 0.0, "must be positive")?;
        check("hose.diameter", self.diameter, self.diameter > 0.0, "must be positive")
    }
}

/// Reynolds number above which eq 4.57 no longer holds (section 4.5.3).
pub const RE_CRITICAL: f64 = 2300.0;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hose {
    /// Pressure drop per flow, Pa s/m^3: 128 nu rho L / (pi D^4), eq 4.57.
    pub resistance: f64,
    /// m^3, eq 6.19.
    pub volume: f64,
    /// Bulk modulus over volume, Pa/m^3 (eq 4.67).
    pub stiffness: f64,
    diameter: f64,
    viscosity: f64,
}

impl Hose {
    pub fn new(p: &HoseParams, fluid: &FluidParams) -> Result<Self, ParamError> {
        p.validate()?;
        let volume = PI / 4.0 * p.diameter.powi(2) * p.length;
        Ok(Hose {
            resistance: 128.0 * fluid.kinematic_viscosity * fluid.density * p.length / (PI * p.diameter.powi(4)),
            volume,
            stiffness: fluid.bulk_modulus / volume,
            diameter: p.diameter,
            viscosity: fluid.kinematic_viscosity,
        })
    }

    /// Reynolds number at flow `q`, eq 4.56: Re = v D / nu.
    pub fn reynolds(&self, q: f64) -> f64 {
        let v_avg = q.abs() / (PI / 4.0 * self.diameter.powi(2));
        v_avg * self.diameter / self.viscosity
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::from_lpm;

    #[test]
    fn appendix_hose_values() {
        let h = Hose::new(&HoseParams::default(), &FluidParams::default()).unwrap();
        // 0.684 l for the two lines (thesis-decisions).
        assert!((2.0 * h.volume * 1e3 - 0.684).abs() < 0.001, "{} l", 2.0 * h.volume * 1e3);
        // eq 4.57 by hand: 128 * 32e-6 * 865 * 1.2 / (pi * 0.01905^4) = 1.0277e7 Pa s/m^3.
        assert!((h.resistance / 1.0277e7 - 1.0).abs() < 1e-3, "{}", h.resistance);
        // Re at the 79 l/min of section 6.7.2: about 2750, just past laminar.
        let re = h.reynolds(from_lpm(79.0));
        assert!((re - 2750.0).abs() < 15.0 && re > RE_CRITICAL, "Re = {re}");
    }

    #[test]
    fn laminar_drop_is_proportional_to_flow() {
        // The 128 in eq 4.57 is Darcy's 64/Re with laminar friction (eq 4.58/4.59).
        let fluid = FluidParams::default();
        let h = Hose::new(&HoseParams::default(), &fluid).unwrap();
        let q = from_lpm(30.0);
        let v = q / (PI / 4.0 * 0.01905f64.powi(2));
        let darcy = 64.0 / h.reynolds(q) * 1.2 * fluid.density * v * v / (2.0 * 0.01905);
        assert!((h.resistance * q / darcy - 1.0).abs() < 1e-9);
    }
}
