//! Spool dynamics: the spool position (-1..1) following its reference.

use std::f64::consts::PI;

/// Spool state derivatives and the partials the solver needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpoolRates {
    /// d(position)/dt, 1/s.
    pub dx: f64,
    /// d(velocity)/dt, 1/s^2.
    pub dv: f64,
    pub ddv_dx: f64,
    pub ddv_dv: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpoolDynamics {
    /// D3FP: G(s) = w0^2 / (s^2 + 2 zeta w0 s + w0^2), eq 4.55/6.11/8.9 with the
    /// `s` that those equations drop restored (thesis-decisions).
    SecondOrder { w0: f64, zeta: f64 },
    /// PVES (PVG120): a position loop of gain `gain` (1/s) that sets the spool
    /// velocity through pilot valves, so the velocity saturates at
    /// `rate_away` (moving away from neutral) or `rate_toward` (towards it)
    /// and follows its demand with the pilot lag `pilot_lag` (s). The rates
    /// come from the datasheet reaction times (Appendix E.3): full travel in
    /// 0.12 s from neutral, back to neutral in 0.09 s (rated, constant voltage).
    RateLimited { gain: f64, rate_away: f64, rate_toward: f64, pilot_lag: f64 },
}

impl SpoolDynamics {
    /// A second-order spool with natural frequency `f_hz` (the -90 degree point).
    pub fn second_order(f_hz: f64, zeta: f64) -> Self {
        SpoolDynamics::SecondOrder { w0: 2.0 * PI * f_hz, zeta }
    }

    pub fn rates(&self, x: f64, v: f64, reference: f64) -> SpoolRates {
        match *self {
            SpoolDynamics::SecondOrder { w0, zeta } => SpoolRates {
                dx: v,
                dv: w0 * w0 * (reference - x) - 2.0 * zeta * w0 * v,
                ddv_dx: -w0 * w0,
                ddv_dv: -2.0 * zeta * w0,
            },
            SpoolDynamics::RateLimited { gain, rate_away, rate_toward, pilot_lag } => {
                let demand = gain * (reference - x);
                let away = demand * x >= 0.0;
                let limit = if away { rate_away } else { rate_toward };
                let (v_demand, dvd_dx) =
                    if demand.abs() > limit { (limit.copysign(demand), 0.0) } else { (demand, -gain) };
                SpoolRates {
                    dx: v,
                    dv: (v_demand - v) / pilot_lag,
                    ddv_dx: dvd_dx / pilot_lag,
                    ddv_dv: -1.0 / pilot_lag,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrates the spool with small explicit steps (it is not stiff).
    fn run(d: SpoolDynamics, x0: f64, reference: f64, t_end: f64) -> Vec<(f64, f64)> {
        let (mut x, mut v, h) = (x0, 0.0, 1e-6);
        let mut out = Vec::new();
        let mut t = 0.0;
        while t < t_end {
            let r = d.rates(x, v, reference);
            x += r.dx * h;
            v += r.dv * h;
            t += h;
            out.push((t, x));
        }
        out
    }

    #[test]
    fn second_order_has_its_phase_lag_of_90_degrees_at_w0() {
        // Drive at w0 and find the lag of the steady response by correlation.
        let f = 150.0;
        let d = SpoolDynamics::second_order(f, 0.7);
        let w = 2.0 * PI * f;
        let (mut x, mut v, h) = (0.0, 0.0, 1e-7);
        let (mut sin_sum, mut cos_sum) = (0.0, 0.0);
        let n = (0.1 / h) as usize;
        for i in 0..n {
            let t = i as f64 * h;
            let r = d.rates(x, v, 0.05 * (w * t).sin());
            x += r.dx * h;
            v += r.dv * h;
            if t > 0.05 {
                sin_sum += x * (w * t).sin();
                cos_sum += x * (w * t).cos();
            }
        }
        let phase = cos_sum.atan2(sin_sum).to_degrees();
        assert!((phase + 90.0).abs() < 1.0, "phase at w0 = {phase:.2} deg");
        // Amplitude ratio at w0 is 1 / (2 zeta).
        let amp = 2.0 * (sin_sum.powi(2) + cos_sum.powi(2)).sqrt() / (n as f64 / 2.0) / 0.05;
        assert!((amp - 1.0 / 1.4).abs() < 0.02, "amplitude ratio {amp}");
    }

    #[test]
    fn pves_reaction_times_match_the_datasheet() {
        let d =
            SpoolDynamics::RateLimited { gain: 50.0, rate_away: 1.0 / 0.12, rate_toward: 1.0 / 0.09, pilot_lag: 0.005 };
        let first_at =
            |trace: &[(f64, f64)], pred: &dyn Fn(f64) -> bool| trace.iter().find(|(_, x)| pred(*x)).unwrap().0;
        let out = run(d, 0.0, 1.0, 0.3);
        let t_out = first_at(&out, &|x| x >= 0.95);
        let back = run(d, 1.0, 0.0, 0.3);
        let t_back = first_at(&back, &|x| x <= 0.05);
        // Datasheet: 0.12 s rated (0.05..0.2) out, 0.09 s rated (0.065..0.1) back.
        assert!((0.11..0.14).contains(&t_out), "neutral to 95 % travel in {t_out:.3} s");
        assert!((0.08..0.10).contains(&t_back), "back to 5 % in {t_back:.3} s");
    }
}
