//! Spool dynamics: the spool position (-1..1) following its reference.
//!
//! The spool is driven by its reference only (nothing hydraulic acts back on
//! it in the thesis model), so over each control interval, with the reference
//! held, its trajectory is computed on its own and the plant sees it as a
//! known function of time: exactly for the linear D3FP, by fine Runge-Kutta
//! steps for the rate-limited PVES.

use std::f64::consts::PI;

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

/// Spool position (-1..1) and velocity (1/s).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SpoolState {
    pub x: f64,
    pub v: f64,
}

/// Largest Runge-Kutta step for the PVES, s (its fastest time constant is the 5 ms pilot lag).
const PVES_STEP: f64 = 2e-4;

impl SpoolDynamics {
    /// A second-order spool with natural frequency `f_hz` (the -90 degree point).
    pub fn second_order(f_hz: f64, zeta: f64) -> Self {
        SpoolDynamics::SecondOrder { w0: 2.0 * PI * f_hz, zeta }
    }

    /// d(state)/dt for a reference.
    pub fn rates(&self, s: SpoolState, reference: f64) -> SpoolState {
        match *self {
            SpoolDynamics::SecondOrder { w0, zeta } => {
                SpoolState { x: s.v, v: w0 * w0 * (reference - s.x) - 2.0 * zeta * w0 * s.v }
            }
            SpoolDynamics::RateLimited { gain, rate_away, rate_toward, pilot_lag } => {
                let demand = gain * (reference - s.x);
                let limit = if demand * s.x >= 0.0 { rate_away } else { rate_toward };
                SpoolState { x: s.v, v: (demand.clamp(-limit, limit) - s.v) / pilot_lag }
            }
        }
    }

    /// The trajectory from `start` at `t0` over `dt` with `reference` held.
    /// `known` are precomputed transitions (see [`SpoolDynamics::transitions`])
    /// for offsets the caller will ask for again and again.
    pub fn segment(
        &self,
        start: SpoolState,
        reference: f64,
        t0: f64,
        dt: f64,
        known: &KnownTransitions,
    ) -> SpoolSegment {
        match *self {
            SpoolDynamics::SecondOrder { w0, zeta } => {
                SpoolSegment::Linear { t0, start, reference, w0, zeta, known: *known }
            }
            SpoolDynamics::RateLimited { .. } => {
                let n = (dt / PVES_STEP).ceil().max(1.0);
                let h = dt / n;
                let mut s = start;
                for _ in 0..n as usize {
                    s = self.rk4(s, reference, h);
                }
                SpoolSegment::Hermite { t0, dt, start, end: s }
            }
        }
    }

    /// Transitions of the linear spool over the offsets `taus` (s), computed once.
    pub fn transitions(&self, taus: [f64; 2]) -> KnownTransitions {
        match *self {
            SpoolDynamics::SecondOrder { w0, zeta } => taus.map(|tau| (tau, transition(w0, zeta, tau))),
            SpoolDynamics::RateLimited { .. } => [(f64::NAN, [0.0; 4]); 2],
        }
    }

    fn rk4(&self, s: SpoolState, r: f64, h: f64) -> SpoolState {
        let add = |a: SpoolState, b: SpoolState, k: f64| SpoolState { x: a.x + k * b.x, v: a.v + k * b.v };
        let k1 = self.rates(s, r);
        let k2 = self.rates(add(s, k1, h / 2.0), r);
        let k3 = self.rates(add(s, k2, h / 2.0), r);
        let k4 = self.rates(add(s, k3, h), r);
        SpoolState {
            x: s.x + h / 6.0 * (k1.x + 2.0 * k2.x + 2.0 * k3.x + k4.x),
            v: s.v + h / 6.0 * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v),
        }
    }
}

/// e^{A tau} of the second-order spool, row-major, A = [0 1; -w0^2 -2 zeta w0]:
/// e^{s tau} [C + S zeta w0, S; -S w0^2, C - S zeta w0], s = -zeta w0, with
/// C, S = cos, sin(q tau)/q (or cosh, sinh) and q^2 = |w0^2 (zeta^2 - 1)|.
pub type Transition = [f64; 4];

/// (offset, transition) pairs computed ahead.
pub type KnownTransitions = [(f64, Transition); 2];

fn transition(w0: f64, zeta: f64, tau: f64) -> Transition {
    let q2 = w0 * w0 * (zeta * zeta - 1.0);
    let q = q2.abs().sqrt();
    let (c, s) = if q * tau < 1e-8 {
        (1.0, tau)
    } else if q2 < 0.0 {
        let (sn, cs) = (q * tau).sin_cos();
        (cs, sn / q)
    } else {
        ((q * tau).cosh(), (q * tau).sinh() / q)
    };
    let decay = (-zeta * w0 * tau).exp();
    let zw = zeta * w0;
    [decay * (c + s * zw), decay * s, -decay * s * w0 * w0, decay * (c - s * zw)]
}

/// The spool's motion over one control interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpoolSegment {
    /// The exact response of the second-order spool to a held reference.
    Linear { t0: f64, start: SpoolState, reference: f64, w0: f64, zeta: f64, known: KnownTransitions },
    /// Cubic Hermite between the interval's ends (position and velocity).
    Hermite { t0: f64, dt: f64, start: SpoolState, end: SpoolState },
}

impl SpoolSegment {
    /// The spool held still at `x`.
    pub fn at_rest(x: f64) -> Self {
        SpoolSegment::Hermite { t0: 0.0, dt: 1.0, start: SpoolState { x, v: 0.0 }, end: SpoolState { x, v: 0.0 } }
    }

    pub fn at(&self, t: f64) -> SpoolState {
        match *self {
            SpoolSegment::Linear { t0, start, reference, w0, zeta, known } => {
                let tau = t - t0;
                if tau == 0.0 {
                    return start;
                }
                // The solver's stage offsets differ from the precomputed ones
                // by the round-off of t0 + offset - t0, which grows with t.
                let round_off = 1e-12 * tau.abs() + 8.0 * f64::EPSILON * t.abs();
                let phi = known
                    .iter()
                    .find(|(k, _)| (tau - k).abs() <= round_off)
                    .map_or_else(|| transition(w0, zeta, tau), |(_, phi)| *phi);
                let e0 = start.x - reference;
                SpoolState { x: reference + phi[0] * e0 + phi[1] * start.v, v: phi[2] * e0 + phi[3] * start.v }
            }
            SpoolSegment::Hermite { t0, dt, start, end } => {
                let u = (t - t0) / dt;
                let (h00, h10, h01, h11) = (
                    2.0 * u.powi(3) - 3.0 * u * u + 1.0,
                    u.powi(3) - 2.0 * u * u + u,
                    -2.0 * u.powi(3) + 3.0 * u * u,
                    u.powi(3) - u * u,
                );
                let (d00, d10, d01, d11) =
                    (6.0 * u * u - 6.0 * u, 3.0 * u * u - 4.0 * u + 1.0, -6.0 * u * u + 6.0 * u, 3.0 * u * u - 2.0 * u);
                SpoolState {
                    x: h00 * start.x + h10 * dt * start.v + h01 * end.x + h11 * dt * end.v,
                    v: (d00 * start.x + d01 * end.x) / dt + d10 * start.v + d11 * end.v,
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
        let (mut s, h) = (SpoolState { x: x0, v: 0.0 }, 1e-6);
        let mut out = Vec::new();
        let mut t = 0.0;
        while t < t_end {
            let r = d.rates(s, reference);
            s = SpoolState { x: s.x + r.x * h, v: s.v + r.v * h };
            t += h;
            out.push((t, s.x));
        }
        out
    }

    #[test]
    fn second_order_has_its_phase_lag_of_90_degrees_at_w0() {
        // Drive at w0 and find the lag of the steady response by correlation.
        let f = 150.0;
        let d = SpoolDynamics::second_order(f, 0.7);
        let w = 2.0 * PI * f;
        let (mut s, h) = (SpoolState::default(), 1e-7);
        let (mut sin_sum, mut cos_sum) = (0.0, 0.0);
        let n = (0.1 / h) as usize;
        for i in 0..n {
            let t = i as f64 * h;
            let r = d.rates(s, 0.05 * (w * t).sin());
            s = SpoolState { x: s.x + r.x * h, v: s.v + r.v * h };
            if t > 0.05 {
                sin_sum += s.x * (w * t).sin();
                cos_sum += s.x * (w * t).cos();
            }
        }
        let phase = cos_sum.atan2(sin_sum).to_degrees();
        assert!((phase + 90.0).abs() < 1.0, "phase at w0 = {phase:.2} deg");
        // Amplitude ratio at w0 is 1 / (2 zeta).
        let amp = 2.0 * (sin_sum.powi(2) + cos_sum.powi(2)).sqrt() / (n as f64 / 2.0) / 0.05;
        assert!((amp - 1.0 / 1.4).abs() < 0.02, "amplitude ratio {amp}");
    }

    #[test]
    fn exact_segment_matches_fine_integration_for_all_dampings() {
        for zeta in [0.3, 0.7, 1.0, 1.6] {
            let d = SpoolDynamics::second_order(100.0, zeta);
            let start = SpoolState { x: 0.2, v: -30.0 };
            let seg = d.segment(start, 0.7, 2.0, 5e-3, &d.transitions([1e-3, 5e-3]));
            let uncached = d.segment(start, 0.7, 2.0, 5e-3, &d.transitions([f64::NAN; 2])).at(2.001);
            assert!((seg.at(2.001).x - uncached.x).abs() < 1e-12, "cached transition agrees");
            let mut s = start;
            for _ in 0..3_000 {
                s = d.rk4(s, 0.7, 1e-6);
            }
            let e = seg.at(2.003);
            assert!((e.x - s.x).abs() < 1e-10 && (e.v - s.v).abs() < 1e-7, "zeta {zeta}: {e:?} vs {s:?}");
        }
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
        // The segment reaches the same place as fine integration.
        let mut s = SpoolState::default();
        let mut t = 0.0;
        while t < 0.1 - 1e-12 {
            s = d.segment(s, 1.0, t, 1e-3, &d.transitions([1e-3; 2])).at(t + 1e-3);
            t += 1e-3;
        }
        let fine = run(d, 0.0, 1.0, 0.1).last().unwrap().1;
        assert!((s.x - fine).abs() < 1e-4, "{} vs {fine}", s.x);
    }
}
