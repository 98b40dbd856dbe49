//! The wire sheave on the test tower (section 4.4, 6.4.2; Appendix A "Sheave",
//! "Gear", "Bearing/Pin Friction"): a thick-walled cylinder (eq 4.30) coupled
//! rigidly to the drum through wire section 1 (eq 6.4/6.5), with Coulomb
//! bearing friction on the pin, eq 6.7/6.8, whose direction follows the
//! sheave's speed (thesis-decisions; the Appendix code uses its angle).

use crate::params::{check, ParamError};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SheaveParams {
    /// kg (Table 4.1).
    pub mass: f64,
    /// m (280 mm diameter).
    pub outer_radius: f64,
    /// Bearing / pin radius, m (75 mm diameter).
    pub inner_radius: f64,
    /// Bearing friction coefficient mu, - (0.1, eq 4.28).
    pub friction_coefficient: f64,
    /// Gain of the tanh direction switch of eq 6.8, s/rad.
    pub switch_gain: f64,
}

impl Default for SheaveParams {
    fn default() -> Self {
        SheaveParams {
            mass: 15.0,
            outer_radius: 0.14,
            inner_radius: 0.0375,
            friction_coefficient: 0.1,
            switch_gain: 1e3,
        }
    }
}

impl SheaveParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        check("sheave.mass", self.mass, self.mass > 0.0, "must be positive")?;
        check("sheave.outer_radius", self.outer_radius, self.outer_radius > 0.0, "must be positive")?;
        check(
            "sheave.inner_radius",
            self.inner_radius,
            self.inner_radius > 0.0 && self.inner_radius < self.outer_radius,
            "must be positive and below the outer radius",
        )?;
        check(
            "sheave.friction_coefficient",
            self.friction_coefficient,
            self.friction_coefficient >= 0.0,
            "must not be negative",
        )?;
        check("sheave.switch_gain", self.switch_gain, self.switch_gain > 0.0, "must be positive")
    }
}

/// Bearing friction torque and its partials.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SheaveFriction {
    /// N m, in the direction of the sheave's rotation (it opposes it).
    pub torque: f64,
    /// dT/d(upper wire force F_2u), m.
    pub d_force: f64,
    /// dT/d(sheave speed), N m s/rad.
    pub d_speed: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Sheave {
    pub radius: f64,
    /// kg m^2, eq 4.30.
    pub inertia: f64,
    mass: f64,
    bearing_radius: f64,
    mu: f64,
    switch_gain: f64,
}

impl Sheave {
    pub fn new(p: &SheaveParams) -> Result<Self, ParamError> {
        p.validate()?;
        Ok(Sheave {
            radius: p.outer_radius,
            inertia: 0.5 * p.mass * (p.outer_radius.powi(2) + p.inner_radius.powi(2)),
            mass: p.mass,
            bearing_radius: p.inner_radius,
            mu: p.friction_coefficient,
            switch_gain: p.switch_gain,
        })
    }

    /// Eq 6.7/6.8: F_f = mu |2 F_2u + m_sh g|, T_f = F_f r_b tanh(k w_sh).
    pub fn friction(&self, upper_force: f64, speed: f64, gravity: f64) -> SheaveFriction {
        let normal = 2.0 * upper_force + self.mass * gravity;
        let th = (self.switch_gain * speed).tanh();
        let scale = self.mu * self.bearing_radius;
        SheaveFriction {
            torque: scale * normal.abs() * th,
            d_force: scale * 2.0 * normal.signum() * th,
            d_speed: scale * normal.abs() * self.switch_gain * (1.0 - th * th),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inertia_and_friction_by_hand() {
        let s = Sheave::new(&SheaveParams::default()).unwrap();
        assert!((s.inertia - 0.5 * 15.0 * (0.0196 + 0.00140625)).abs() < 1e-12);
        // 2000 kg case, F_2u = 19741.6 N: F_f = 0.1 (2 F + 147.15) = 3963 N, T_f = 148.6 N m.
        let f = s.friction(19741.6, 1.0, 9.81);
        assert!((f.torque - 148.6).abs() < 0.1, "{}", f.torque);
        assert!((s.friction(19741.6, -1.0, 9.81).torque + f.torque).abs() < 1e-9);
    }
}
