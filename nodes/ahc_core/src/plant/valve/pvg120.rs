//! Danfoss PVG120 proportional valve with PVES actuation (sections 3.6,
//! 4.5.2, Appendix E.3): closed centre with a +-25 % dead band (+-2 mm of
//! +-8 mm spool travel), metering area linear in the travel past the dead
//! band, and an upstream pressure compensator that holds 10 bar across the
//! metering edge whenever the supply allows, so that the meter-in flow
//! depends on the spool alone. The return edges are plain orifices: with no
//! over-centre valve (as on the rig), an overrunning load is metered out by
//! them alone.

use super::EdgeAreas;
use crate::params::{check, ParamError};
use crate::plant::orifice::Orifice;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Pvg120Params {
    /// Rated port flow at full stroke, m^3/s (180 l/min, Table 3.4).
    pub nominal_flow: f64,
    /// Pressure the compensator holds across the metering edge, Pa (10 bar).
    pub compensator_pressure: f64,
    /// Dead band as a fraction of full travel (0.25 = +-2 of +-8 mm).
    pub dead_band: f64,
    /// Return-edge area as a fraction of the metering-edge area, -.
    pub return_area_ratio: f64,
    /// Laminar A/B-T leakage, m^3/(s Pa) (datasheet: 90 cm^3/min at 100 bar).
    pub leakage_conductance: f64,
    /// PVES reaction time from neutral to full travel, s (0.12 rated).
    pub time_to_full_stroke: f64,
    /// PVES reaction time from full travel to neutral, s (0.09 rated).
    pub time_to_neutral: f64,
    /// PVES position-loop gain, 1/s.
    pub position_gain: f64,
    /// PVES pilot-valve lag, s.
    pub pilot_lag: f64,
}

impl Default for Pvg120Params {
    fn default() -> Self {
        Pvg120Params {
            nominal_flow: 180.0 / 60_000.0,
            compensator_pressure: 10e5,
            dead_band: 0.25,
            return_area_ratio: 1.0,
            leakage_conductance: 90e-6 / 60.0 / 100e5,
            time_to_full_stroke: 0.12,
            time_to_neutral: 0.09,
            position_gain: 50.0,
            pilot_lag: 0.005,
        }
    }
}

impl Pvg120Params {
    pub fn validate(&self) -> Result<(), ParamError> {
        let positive = [
            ("nominal_flow", self.nominal_flow),
            ("compensator_pressure", self.compensator_pressure),
            ("return_area_ratio", self.return_area_ratio),
            ("time_to_full_stroke", self.time_to_full_stroke),
            ("time_to_neutral", self.time_to_neutral),
            ("position_gain", self.position_gain),
            ("pilot_lag", self.pilot_lag),
        ];
        for (name, v) in positive {
            check(&format!("valve.pvg120.{name}"), v, v > 0.0, "must be positive")?;
        }
        check("valve.pvg120.dead_band", self.dead_band, (0.0..1.0).contains(&self.dead_band), "must be in [0, 1)")?;
        check(
            "valve.pvg120.leakage_conductance",
            self.leakage_conductance,
            self.leakage_conductance >= 0.0,
            "must not be negative",
        )
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Pvg120 {
    area_max: f64,
    dead_band: f64,
    return_ratio: f64,
    pub compensator_pressure: f64,
    pub leakage: f64,
}

impl Pvg120 {
    pub fn new(p: &Pvg120Params, orifice: &Orifice) -> Result<Self, ParamError> {
        p.validate()?;
        Ok(Pvg120 {
            area_max: orifice.area_for(p.nominal_flow, p.compensator_pressure),
            dead_band: p.dead_band,
            return_ratio: p.return_area_ratio,
            compensator_pressure: p.compensator_pressure,
            leakage: p.leakage_conductance,
        })
    }

    pub fn areas(&self, x: f64) -> EdgeAreas {
        let travel = x.abs().min(1.0);
        let (open, slope) = if travel > self.dead_band && x.abs() < 1.0 {
            ((travel - self.dead_band) / (1.0 - self.dead_band), 1.0 / (1.0 - self.dead_band))
        } else if travel > self.dead_band {
            (1.0, 0.0)
        } else {
            (0.0, 0.0)
        };
        let (inlet, d_inlet) = (open * self.area_max, slope * self.area_max);
        let (outlet, d_outlet) = (inlet * self.return_ratio, d_inlet * self.return_ratio);
        if x > 0.0 {
            EdgeAreas { p_a: inlet, b_t: outlet, d_p_a: d_inlet, d_b_t: d_outlet, ..EdgeAreas::default() }
        } else {
            EdgeAreas { p_b: inlet, a_t: outlet, d_p_b: -d_inlet, d_a_t: -d_outlet, ..EdgeAreas::default() }
        }
    }
}
