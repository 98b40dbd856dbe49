//! Hydraulic fluid, RANDO HDZ 32 (Table 3.5), as the model uses it.

use crate::params::{check, ParamError};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FluidParams {
    /// kg/m^3 (865 in the Appendix blocks).
    pub density: f64,
    /// m^2/s (32 cSt at 40 C).
    pub kinematic_viscosity: f64,
    /// Effective bulk modulus, Pa (800 MPa, section 6.5.5; "B" in the Appendix globals).
    pub bulk_modulus: f64,
    /// Vapour pressure, Pa gauge (-0.999 bar, Appendix A).
    pub vapour_pressure: f64,
}

impl Default for FluidParams {
    fn default() -> Self {
        FluidParams { density: 865.0, kinematic_viscosity: 32e-6, bulk_modulus: 800e6, vapour_pressure: -0.999e5 }
    }
}

impl FluidParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        check("fluid.density", self.density, self.density > 0.0, "must be positive")?;
        check(
            "fluid.kinematic_viscosity",
            self.kinematic_viscosity,
            self.kinematic_viscosity > 0.0,
            "must be positive",
        )?;
        check("fluid.bulk_modulus", self.bulk_modulus, self.bulk_modulus > 0.0, "must be positive")?;
        check(
            "fluid.vapour_pressure",
            self.vapour_pressure,
            self.vapour_pressure < 0.0 && self.vapour_pressure > -1.01325e5,
            "must lie between -1 atm and 0 Pa gauge",
        )
    }
}
