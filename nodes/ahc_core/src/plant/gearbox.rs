//! Brevini ET3055 two-stage planetary gearbox (section 3.3, 6.5.3; Appendix A
//! "Gearbox"): ratio 35, efficiency 0.9409 (3 % loss per stage) applied with
//! the direction of rotation (eq 6.10), inertia at the input shaft.

use super::motor::{blend_between, direction_blend, WithSlope};
use crate::params::{check, ParamError};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GearboxParams {
    /// Input (motor) speed per output (drum) speed, -.
    pub ratio: f64,
    /// Efficiency, 0 < eff <= 1.
    pub efficiency: f64,
    /// Inertia at the input shaft, kg m^2.
    pub inertia: f64,
    /// Gain of the tanh direction switch of eq 6.10, s/rad (at the input shaft).
    pub switch_gain: f64,
}

impl Default for GearboxParams {
    fn default() -> Self {
        GearboxParams { ratio: 35.0, efficiency: 0.9409, inertia: 1e-5, switch_gain: 1e3 }
    }
}

impl GearboxParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        check("gearbox.ratio", self.ratio, self.ratio > 0.0, "must be positive")?;
        check(
            "gearbox.efficiency",
            self.efficiency,
            self.efficiency > 0.0 && self.efficiency <= 1.0,
            "must be in (0, 1]",
        )?;
        check("gearbox.inertia", self.inertia, self.inertia >= 0.0, "must not be negative")?;
        check("gearbox.switch_gain", self.switch_gain, self.switch_gain > 0.0, "must be positive")
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Gearbox {
    pub ratio: f64,
    pub inertia: f64,
    efficiency: f64,
    switch_gain: f64,
}

impl Gearbox {
    pub fn new(p: &GearboxParams) -> Result<Self, ParamError> {
        p.validate()?;
        Ok(Gearbox { ratio: p.ratio, inertia: p.inertia, efficiency: p.efficiency, switch_gain: p.switch_gain })
    }

    /// u_0 of eq 6.10 at input speed `w`: output torque = ratio * u_0 * input
    /// torque, with u_0 = eff hoisting (the motor drives the drum) and 1/eff
    /// lowering (the load drives the motor). The thesis switches on the speed,
    /// which is the power direction because the payload always pulls down.
    pub fn torque_factor(&self, w: f64) -> WithSlope {
        blend_between(direction_blend(self.switch_gain, w), 1.0 / self.efficiency, self.efficiency)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn power_flows_with_loss_in_both_directions() {
        let g = Gearbox::new(&GearboxParams::default()).unwrap();
        // Hoisting: output power = eff * input power.
        let (w_in, t_in) = (100.0, 90.0);
        let t_out = t_in * g.ratio * g.torque_factor(w_in).0;
        assert!(((t_out * w_in / g.ratio) / (t_in * w_in) - 0.9409).abs() < 1e-9);
        // Lowering: the drum drives; power at the motor = eff * power at the drum.
        let w_in = -100.0;
        let t_out = t_in * g.ratio * g.torque_factor(w_in).0;
        assert!(((t_in * w_in) / (t_out * w_in / g.ratio) - 0.9409).abs() < 1e-9);
    }
}
