//! Hydraulic power unit (section 3.7, 6.5.1): a constant supply pressure at
//! the valve inlet (pressure-compensated pump and a 50 l accumulator) and the
//! tank pressure at the return port.

use crate::params::{check, ParamError};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HpuParams {
    /// Pa gauge (260 bar on the rig, Fig 8.4; 200 bar in chapter 6).
    pub supply_pressure: f64,
    /// Pa gauge (about 1 bar on the rig, Fig 8.5).
    pub tank_pressure: f64,
}

impl Default for HpuParams {
    fn default() -> Self {
        HpuParams { supply_pressure: 260e5, tank_pressure: 1e5 }
    }
}

impl HpuParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        check("hpu.tank_pressure", self.tank_pressure, self.tank_pressure >= 0.0, "must not be negative")?;
        check(
            "hpu.supply_pressure",
            self.supply_pressure,
            self.supply_pressure > self.tank_pressure,
            "must exceed the tank pressure",
        )
    }
}
