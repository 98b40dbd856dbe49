//! MRU frames from known motion: the vessel of `heave.*` and `mru.rao.*`
//! encoded as a real MRU would send it, for `ahc-mru-emit`, the loopback
//! tests and the recorded sample files under `tests/data/`.

use ahc_core::heave::mru::kmb::{self, Kmb};
use ahc_core::heave::mru::psxn::{self, Psxn};
use ahc_core::heave::mru::tss1::{self, Tss1};
use ahc_core::heave::mru::Quality;
use ahc_core::heave::{HeaveKind, HeaveParams, LeverArm, RaoParams, VesselMotion, VesselSample};
use ahc_core::params::ParamError;
use serde::{Deserialize, Serialize};

/// What to emit: an MRU format, or the CSV record.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum EmitFormat {
    Tss1,
    Psxn,
    Kmb,
    Csv,
}

/// UTC seconds of the emitter's t = 0 in `#KMB` time stamps (2026-01-01).
pub const KMB_EPOCH: u32 = 1_767_225_600;
/// Standard gravity in TSS1's acceleration (emitted with gravity, as SBG does).
const GRAVITY: f64 = 9.80665;

/// The motion of the tests and sample files: heave 1 m at 0.2 Hz (the
/// thesis' Heave 2), ramped in over one period, waves from 46 deg off the
/// bow so that the vessel rolls (0.058 rad) and pitches (0.034 rad).
pub fn test_motion() -> (HeaveParams, RaoParams) {
    let sea = HeaveParams { kind: HeaveKind::Sine, amplitude: 1.0, frequency: 0.2, ..HeaveParams::default() };
    let rao = RaoParams { roll_gain: 0.5, pitch_gain: 0.3, wave_direction: 0.8, ..RaoParams::default() };
    (sea, rao)
}

/// The vessel's motion at the MRU (no lever arm).
pub fn motion(sea: &HeaveParams, rao: &RaoParams) -> Result<VesselMotion, ParamError> {
    VesselMotion::new(sea, rao, LeverArm::default())
}

/// The bytes an MRU sends for `v` at time `t` (s from the start); `first`
/// adds what a record starts with (the CSV header).
pub fn frame(format: EmitFormat, t: f64, v: &VesselSample, first: bool) -> Vec<u8> {
    let c = v.centre;
    match format {
        EmitFormat::Tss1 => tss1::encode(&Tss1 {
            horizontal_accel: 0.0,
            vertical_accel: c.accel + GRAVITY,
            heave: c.z,
            status: b'F',
            roll: v.roll.value,
            pitch: v.pitch.value,
        })
        .unwrap_or_default()
        .into_bytes(),
        EmitFormat::Psxn => {
            let q = Psxn::Quality {
                horizontal: Quality::Normal,
                height: Quality::Normal,
                heading: Quality::Normal,
                roll_pitch: Quality::Normal,
            };
            let a = Psxn::Attitude { roll: v.roll.value, pitch: v.pitch.value, heading: 1.5, heave: c.z };
            format!("{}{}", psxn::encode(&q), psxn::encode(&a)).into_bytes()
        }
        EmitFormat::Kmb => {
            let whole = t.max(0.0).floor();
            let seconds = KMB_EPOCH + whole as u32;
            let nanoseconds = (((t.max(0.0) - whole) * 1e9).round() as u32).min(999_999_999);
            kmb::encode(&Kmb {
                version: 1,
                seconds,
                nanoseconds,
                status: 0,
                latitude: 63.44,
                longitude: 10.40,
                roll: v.roll.value.to_degrees() as f32,
                pitch: v.pitch.value.to_degrees() as f32,
                heading: 86.0,
                heave_down: -c.z as f32,
                roll_rate: v.roll.rate.to_degrees() as f32,
                pitch_rate: v.pitch.rate.to_degrees() as f32,
                down_velocity: -c.rate as f32,
                down_accel: -c.accel as f32,
                heave_error: 0.05,
                delayed_heave: Some((seconds, nanoseconds, -c.z as f32)),
                ..Kmb::default()
            })
        }
        EmitFormat::Csv => {
            let row = format!("{t:.3},{:.6},{:.6},{:.6}\n", c.z, v.roll.value, v.pitch.value);
            if first {
                format!("t,heave,roll,pitch\n{row}").into_bytes()
            } else {
                row.into_bytes()
            }
        }
    }
}

/// A whole record: `duration` s at `rate` Hz.
pub fn record(
    format: EmitFormat,
    sea: &HeaveParams,
    rao: &RaoParams,
    rate: f64,
    duration: f64,
) -> Result<Vec<u8>, ParamError> {
    let mut m = motion(sea, rao)?;
    let n = (duration * rate).round() as usize;
    Ok((0..n)
        .flat_map(|k| {
            let t = k as f64 / rate;
            frame(format, t, &m.sample(t), k == 0)
        })
        .collect())
}
