//! The vessel between the sea and the crane tip: a simple RAO turns the
//! wave elevation of `heave.*` into vessel heave, roll and pitch, and the
//! lever arm from the centre of motion (or the MRU) to the crane tip adds
//! the vertical motion that roll and pitch give a point away from it.
//!
//! - Heave RAO: second order, H(w) = 1 / (1 - r^2 + 2 i zeta r), r = w / w_n;
//!   a natural period of 0 makes it 1 (the vessel follows the sea).
//! - Roll and pitch: quasi-static, the wave slope k a (k = w^2 / g, deep
//!   water) times a gain, split by the wave direction beta (0: head seas,
//!   from the bow; pi/2: from port): pitch = g_p cos(beta) k a cos(wt + phi),
//!   roll = g_r sin(beta) k a cos(wt + phi), the surface slope toward bow
//!   and port.
//! - Lever arm r = (x forward, y to port, z up): the tip rises by
//!   x sin(theta) + y cos(theta) sin(phi) + z (cos(theta) cos(phi) - 1) for
//!   pitch theta (bow up) and roll phi (port up); its rate and acceleration
//!   follow by the chain rule.

use super::{Harmonics, HeaveKind, HeaveParams, HeaveSample, Ramp};
use crate::params::{check, ParamError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

const GRAVITY: f64 = crate::units::GRAVITY;

/// `mru.rao.*`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RaoParams {
    /// Heave natural period, s; 0: heave RAO of 1.
    pub heave_natural_period: f64,
    /// Heave damping ratio, -.
    pub heave_damping: f64,
    /// Roll and pitch per unit wave slope, -; 0: no roll or pitch.
    pub roll_gain: f64,
    pub pitch_gain: f64,
    /// Direction the waves come from, rad: 0 from the bow, pi/2 from port.
    pub wave_direction: f64,
}

impl Default for RaoParams {
    fn default() -> Self {
        RaoParams {
            heave_natural_period: 0.0,
            heave_damping: 0.2,
            roll_gain: 0.0,
            pitch_gain: 0.0,
            wave_direction: 0.0,
        }
    }
}

impl RaoParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        let p = self;
        check(
            "mru.rao.heave_natural_period",
            p.heave_natural_period,
            p.heave_natural_period >= 0.0,
            "must not be negative",
        )?;
        check(
            "mru.rao.heave_damping",
            p.heave_damping,
            p.heave_damping > 0.0 && p.heave_damping <= 2.0,
            "must be in (0, 2]",
        )?;
        check("mru.rao.roll_gain", p.roll_gain, p.roll_gain >= 0.0 && p.roll_gain <= 5.0, "must be in [0, 5]")?;
        check("mru.rao.pitch_gain", p.pitch_gain, p.pitch_gain >= 0.0 && p.pitch_gain <= 5.0, "must be in [0, 5]")?;
        check("mru.rao.wave_direction", p.wave_direction, p.wave_direction.abs() <= 2.0 * PI, "must be within +-2 pi")
    }

    /// Gain and phase (rad, negative = lag) of the heave RAO at w rad/s.
    pub fn heave(&self, w: f64) -> (f64, f64) {
        if self.heave_natural_period <= 0.0 {
            return (1.0, 0.0);
        }
        let r = w * self.heave_natural_period / (2.0 * PI);
        let (re, im) = (1.0 - r * r, 2.0 * self.heave_damping * r);
        (1.0 / re.hypot(im), -im.atan2(re))
    }
}

/// `mru.lever_arm.*`: from the centre of motion (simulated) or the MRU (live)
/// to the crane tip, m: x forward, y to port, z up.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LeverArm {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// An angle with its rates, rad, rad/s, rad/s^2.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Angle {
    pub value: f64,
    pub rate: f64,
    pub accel: f64,
}

impl LeverArm {
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, v) in [("x", self.x), ("y", self.y), ("z", self.z)] {
            check(&format!("mru.lever_arm.{name}"), v, v.abs() <= 500.0, "must be within +-500 m")?;
        }
        Ok(())
    }

    pub fn is_zero(&self) -> bool {
        self.x == 0.0 && self.y == 0.0 && self.z == 0.0
    }

    /// How far the tip rises for roll and pitch, m.
    pub fn offset(&self, roll: f64, pitch: f64) -> f64 {
        self.offset_of(pitch.sin_cos(), roll.sin_cos())
    }

    fn offset_of(&self, (sp, cp): (f64, f64), (sr, cr): (f64, f64)) -> f64 {
        self.x * sp + self.y * cp * sr + self.z * (cp * cr - 1.0)
    }

    /// The tip's motion from the motion at the reference point and the angles.
    pub fn tip(&self, at_reference: HeaveSample, roll: Angle, pitch: Angle) -> HeaveSample {
        if self.is_zero() {
            return at_reference;
        }
        let (x, y, z) = (self.x, self.y, self.z);
        let (sp, cp) = pitch.value.sin_cos();
        let (sr, cr) = roll.value.sin_cos();
        let f_p = x * cp - y * sp * sr - z * sp * cr;
        let f_r = y * cp * cr - z * cp * sr;
        let f_pp = -x * sp - y * cp * sr - z * cp * cr;
        let f_rr = -y * cp * sr - z * cp * cr;
        let f_pr = -y * sp * cr + z * sp * sr;
        let (pr, rr) = (pitch.rate, roll.rate);
        HeaveSample {
            z: at_reference.z + self.offset_of((sp, cp), (sr, cr)),
            rate: at_reference.rate + f_p * pr + f_r * rr,
            accel: at_reference.accel
                + f_p * pitch.accel
                + f_r * roll.accel
                + f_pp * pr * pr
                + 2.0 * f_pr * pr * rr
                + f_rr * rr * rr,
        }
    }
}

/// The wave components of `heave.*` as (amplitude m, w rad/s, phase rad),
/// and the ramp-in: the same synthesis as [`super::IrregularSea`] and
/// [`super::RampedSine`] (a test holds them equal).
pub fn sea_components(p: &HeaveParams) -> (Vec<(f64, f64, f64)>, Ramp) {
    match p.kind {
        HeaveKind::None => (Vec::new(), Ramp { duration: 0.0 }),
        HeaveKind::Sine => {
            (vec![(p.amplitude, 2.0 * PI * p.frequency, 0.0)], Ramp { duration: p.ramp_periods / p.frequency })
        }
        HeaveKind::Jonswap => {
            let n = p.components as usize;
            let wp = 2.0 * PI / p.tp;
            let (w_lo, w_hi) = (0.4 * wp, 4.0 * wp);
            let dw = (w_hi - w_lo) / n as f64;
            let mut rng = ChaCha8Rng::seed_from_u64(p.seed as u64);
            let parts = (0..n)
                .map(|i| {
                    let w = w_lo + dw * (i as f64 + rng.gen::<f64>());
                    let a = (2.0 * super::jonswap_spectrum(w, p.hs, p.tp, p.gamma) * dw).sqrt();
                    (a, w, 2.0 * PI * rng.gen::<f64>())
                })
                .collect();
            (parts, Ramp { duration: p.ramp_periods * p.tp })
        }
    }
}

/// What the vessel does at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct VesselSample {
    /// Heave at the centre of motion and at the crane tip, up.
    pub centre: HeaveSample,
    pub tip: HeaveSample,
    pub roll: Angle,
    pub pitch: Angle,
}

/// The simulated vessel in the sea of `heave.*`.
#[derive(Debug, Clone)]
pub struct VesselMotion {
    heave: Harmonics,
    roll: Harmonics,
    pitch: Harmonics,
    ramp: Ramp,
    lever_arm: LeverArm,
}

impl VesselMotion {
    pub fn new(sea: &HeaveParams, rao: &RaoParams, lever_arm: LeverArm) -> Result<Self, ParamError> {
        sea.validate()?;
        rao.validate()?;
        lever_arm.validate()?;
        let (parts, ramp) = sea_components(sea);
        // No gain, no harmonics: a closed loop samples this every tick.
        let slope = |gain: f64| {
            let parts = if gain == 0.0 { &[][..] } else { &parts[..] };
            Harmonics::new(parts.iter().map(|&(a, w, phi)| (gain * a * w * w / GRAVITY, w, phi + PI / 2.0)))
        };
        Ok(VesselMotion {
            heave: Harmonics::new(parts.iter().map(|&(a, w, phi)| {
                let (gain, phase) = rao.heave(w);
                (gain * a, w, phi + phase)
            })),
            roll: slope(rao.roll_gain * rao.wave_direction.sin()),
            pitch: slope(rao.pitch_gain * rao.wave_direction.cos()),
            ramp,
            lever_arm,
        })
    }

    pub fn sample(&mut self, t: f64) -> VesselSample {
        let ramp = self.ramp.at(t);
        let ramped = |h: &mut Harmonics| {
            let (v, r, a) = h.sample(t);
            Ramp::apply_at(ramp, v, r, a)
        };
        let centre = ramped(&mut self.heave);
        let angle = |s: HeaveSample| Angle { value: s.z, rate: s.rate, accel: s.accel };
        let roll = angle(ramped(&mut self.roll));
        let pitch = angle(ramped(&mut self.pitch));
        VesselSample { centre, tip: self.lever_arm.tip(centre, roll, pitch), roll, pitch }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::heave::Heave;

    fn jonswap() -> HeaveParams {
        HeaveParams { kind: HeaveKind::Jonswap, hs: 4.0, tp: 9.0, ..HeaveParams::default() }
    }

    #[test]
    fn with_defaults_it_is_the_heave_of_heave_params() {
        for p in [HeaveParams::default(), jonswap(), HeaveParams { kind: HeaveKind::None, ..HeaveParams::default() }] {
            let mut plain = Heave::new(&p).unwrap();
            let mut vessel = VesselMotion::new(&p, &RaoParams::default(), LeverArm::default()).unwrap();
            for k in 0..2000 {
                let t = k as f64 * 0.01;
                let (a, b) = (plain.sample(t), vessel.sample(t));
                assert_eq!(a, b.tip, "{:?} at {t}", p.kind);
                assert_eq!((b.roll.value, b.pitch.value), (0.0, 0.0));
            }
        }
    }

    #[test]
    fn heave_rao_resonates_and_filters() {
        let rao = RaoParams { heave_natural_period: 8.0, heave_damping: 0.1, ..RaoParams::default() };
        let wn = 2.0 * PI / 8.0;
        assert!((rao.heave(wn).0 - 5.0).abs() < 1e-9 && (rao.heave(wn).1 + PI / 2.0).abs() < 1e-12);
        assert!(rao.heave(0.01).0 > 0.999 && rao.heave(10.0 * wn).0 < 0.0102);
    }

    #[test]
    fn lever_arm_motion_is_the_derivative_of_its_offset() {
        let arm = LeverArm { x: 20.0, y: -8.0, z: 15.0 };
        let rao = RaoParams { roll_gain: 1.0, pitch_gain: 0.8, wave_direction: 0.6, ..RaoParams::default() };
        let mut v = VesselMotion::new(&jonswap(), &rao, arm).unwrap();
        let h = 1e-4;
        for t in [3.0, 11.0, 40.0] {
            let (a, b, c) = (v.sample(t - h), v.sample(t), v.sample(t + h));
            let rate = (c.tip.z - a.tip.z) / (2.0 * h);
            let accel = (c.tip.z - 2.0 * b.tip.z + a.tip.z) / (h * h);
            assert!((rate - b.tip.rate).abs() < 1e-6, "rate {rate} vs {}", b.tip.rate);
            assert!((accel - b.tip.accel).abs() < 1e-3, "accel {accel} vs {}", b.tip.accel);
            assert!(b.roll.value.abs() > 0.0 && b.pitch.value.abs() > 0.0);
        }
        // Small angles: x pitch + y roll.
        let s = arm.offset(0.01, 0.02);
        assert!((s - (20.0 * 0.02 - 8.0 * 0.01)).abs() < 0.01);
    }

    #[test]
    fn bow_up_raises_a_forward_tip_and_port_up_a_port_tip() {
        assert!(LeverArm { x: 10.0, ..LeverArm::default() }.offset(0.0, 0.1) > 0.0);
        assert!(LeverArm { y: 10.0, ..LeverArm::default() }.offset(0.1, 0.0) > 0.0);
        assert!(LeverArm { z: 10.0, ..LeverArm::default() }.offset(0.1, 0.1) < 0.0);
    }
}
