//! Sharp-edged orifice flow, eq 4.49-4.51, with the vapour-pressure limit of
//! the Appendix A valve block.
//!
//! Q = C_d A sqrt(2/rho |dp|) sign(dp) has an infinite slope at dp = 0, which
//! makes the pressure equations infinitely stiff there. As hydraulic
//! libraries do, the square root is regularised below a small transition
//! pressure dp_t: Q = C_d A sqrt(2/rho) dp / (dp^2 + dp_t^2)^(1/4), linear
//! (laminar) through zero and within (dp_t/dp)^2 / 4 of eq 4.50 above it
//! (2e-6 relative at 35 bar with the default dp_t = 0.1 bar).

/// Flow through one orifice and its partial derivatives.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OrificeFlow {
    /// m^3/s, positive in the direction of the pressure drop.
    pub q: f64,
    /// dQ/d(dp), m^3/(s Pa).
    pub dq_ddp: f64,
    /// dQ/dA, m/s.
    pub dq_darea: f64,
}

/// Discharge data shared by every orifice of a valve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orifice {
    /// C_d sqrt(2/rho), m^1.5/kg^0.5.
    gain: f64,
    /// dp_t^2, Pa^2.
    transition_sq: f64,
}

impl Orifice {
    pub fn new(discharge_coefficient: f64, density: f64, transition_pressure: f64) -> Self {
        Orifice {
            gain: discharge_coefficient * (2.0 / density).sqrt(),
            transition_sq: transition_pressure * transition_pressure,
        }
    }

    /// Flow through area `area` (m^2) under pressure drop `dp` (Pa), eq 4.50.
    pub fn flow(&self, area: f64, dp: f64) -> OrificeFlow {
        let r = dp * dp + self.transition_sq;
        let inv_root4 = 1.0 / r.sqrt().sqrt();
        let shape = dp * inv_root4;
        OrificeFlow {
            q: self.gain * area * shape,
            dq_ddp: self.gain * area * inv_root4 * (0.5 * dp * dp + self.transition_sq) / r,
            dq_darea: self.gain * shape,
        }
    }

    /// The area that passes `flow` at `dp`: eq 6.14 as the Appendix code has it,
    /// A = Q / (C_d sqrt(2 dp / rho)).
    pub fn area_for(&self, flow: f64, dp: f64) -> f64 {
        flow / (self.gain * dp.sqrt())
    }
}

/// A port pressure no lower than the vapour pressure, and d(limited)/dp.
pub fn vapour_limited(p: f64, vapour_pressure: f64) -> (f64, f64) {
    if p < vapour_pressure {
        (vapour_pressure, 0.0)
    } else {
        (p, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::{from_bar, from_lpm, lpm};

    #[test]
    fn matches_the_orifice_equation_away_from_zero() {
        let o = Orifice::new(0.6, 865.0, 1e4);
        let area = 3e-5;
        for dp_bar in [1.0, 35.0, 200.0] {
            let dp = from_bar(dp_bar);
            let exact = 0.6 * area * (2.0 / 865.0 * dp).sqrt();
            let f = o.flow(area, dp);
            let bound = 0.3 * (1e4 / dp).powi(2);
            assert!((f.q / exact - 1.0).abs() < bound, "{dp_bar} bar: {} vs {}", f.q, exact);
            assert!((o.flow(area, -dp).q + f.q).abs() < 1e-18, "flow must reverse with dp");
        }
    }

    #[test]
    fn area_for_inverts_flow() {
        let o = Orifice::new(0.6, 865.0, 1e4);
        let a = o.area_for(from_lpm(100.0), from_bar(35.0));
        assert!((lpm(o.flow(a, from_bar(35.0)).q) - 100.0).abs() < 1e-3);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let o = Orifice::new(0.6, 865.0, 1e4);
        for dp in [-3e6, -2e4, -1e3, 0.0, 5e3, 1e4, 3e6] {
            let a = 2e-5;
            let f = o.flow(a, dp);
            let h = 1e-3 * (dp.abs() + 1e3);
            let num = (o.flow(a, dp + h).q - o.flow(a, dp - h).q) / (2.0 * h);
            assert!((f.dq_ddp - num).abs() <= 1e-6 * num.abs().max(1e-14), "dp {dp}: {} vs {num}", f.dq_ddp);
            let num_a = (o.flow(a * 1.001, dp).q - o.flow(a * 0.999, dp).q) / (0.002 * a);
            assert!((f.dq_darea - num_a).abs() <= 1e-9 * num_a.abs().max(1e-12));
        }
    }
}
