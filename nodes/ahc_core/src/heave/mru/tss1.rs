//! Teledyne TSS1: `:XXAAAASMHHHHQMRRRRSMPPPP<CR><LF>`, 27 characters.
//!
//! `XX` horizontal acceleration (hex, 3.835 cm/s^2 a bit), `AAAA` vertical
//! acceleration (16-bit two's complement hex, 0.0625 cm/s^2 a bit), `MHHHH`
//! heave in cm, positive up, `Q` status (`U` unaided, `G` velocity aided, `H`
//! heading aided, `F` fully aided; lower case while settling), `MRRRR` roll
//! and `MPPPP` pitch in 0.01 deg, port up and bow up positive. `M` is a space
//! (or `+`) for positive, `-` for negative.
//!
//! Vendors disagree on the vertical acceleration: some include gravity
//! (about +9.8 m/s^2 at rest), some remove it, so its use is configured
//! ([`Tss1Accel`]).

use super::number::{digits, hex};
use super::{excerpt, FrameError, MruSample, Quality};
use serde::{Deserialize, Serialize};

/// Length of a sentence without its CR LF.
pub const LEN: usize = 25;
const HORIZONTAL_ACCEL_BIT: f64 = 0.03835;
const VERTICAL_ACCEL_BIT: f64 = 0.000625;
/// Standard gravity, m/s^2, removed from an acceleration that includes it.
const STANDARD_GRAVITY: f64 = 9.80665;

/// What the `AAAA` field holds on the MRU in use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tss1Accel {
    /// Not used: the heave acceleration is estimated from the heave.
    Ignore,
    /// Specific force including gravity (about +9.8 m/s^2 at rest).
    GravityIncluded,
    /// Heave acceleration with gravity removed.
    GravityRemoved,
}

/// A TSS1 sentence's fields in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tss1 {
    /// m/s^2, 0..9.78.
    pub horizontal_accel: f64,
    /// m/s^2, -20.48..20.48, as sent.
    pub vertical_accel: f64,
    /// m, up, -99.99..99.99.
    pub heave: f64,
    /// `U`, `G`, `H`, `F` or their lower case.
    pub status: u8,
    /// rad.
    pub roll: f64,
    pub pitch: f64,
}

fn signed(sign: u8, magnitude: &[u8], what: &str, line: &[u8]) -> Result<f64, FrameError> {
    let m = digits(magnitude)
        .ok_or_else(|| FrameError::malformed(format!("TSS1 {what} is not 4 digits in `{}`", excerpt(line, 40))))?;
    match sign {
        b' ' | b'+' => Ok(f64::from(m)),
        b'-' => Ok(-f64::from(m)),
        _ => Err(FrameError::malformed(format!("TSS1 {what} sign is not ' ', '+' or '-' in `{}`", excerpt(line, 40)))),
    }
}

/// Parses one sentence (a trailing CR, LF or both are allowed).
pub fn parse(line: &[u8]) -> Result<Tss1, FrameError> {
    let line = line.strip_suffix(b"\n").unwrap_or(line);
    let line = line.strip_suffix(b"\r").unwrap_or(line);
    if line.len() != LEN {
        return Err(FrameError::malformed(format!(
            "TSS1 sentence is {} characters, not {LEN}: `{}`",
            line.len(),
            excerpt(line, 40)
        )));
    }
    if line[0] != b':' || line[7] != b' ' || line[19] != b' ' {
        return Err(FrameError::malformed(format!(
            "TSS1 layout is not `:XXAAAA MHHHHQMRRRR MPPPP`: `{}`",
            excerpt(line, 40)
        )));
    }
    let bad_hex = || FrameError::malformed(format!("TSS1 acceleration is not hexadecimal: `{}`", excerpt(line, 40)));
    let horizontal = hex(&line[1..3]).ok_or_else(bad_hex)?;
    let vertical = hex(&line[3..7]).ok_or_else(bad_hex)? as u16 as i16;
    let heave_cm = signed(line[8], &line[9..13], "heave", line)?;
    let status = line[13];
    if !b"UGHFughf".contains(&status) {
        return Err(FrameError::malformed(format!("TSS1 status `{}` is not one of UGHF/ughf", excerpt(&[status], 4))));
    }
    let roll = signed(line[14], &line[15..19], "roll", line)?;
    let pitch = signed(line[20], &line[21..25], "pitch", line)?;
    Ok(Tss1 {
        horizontal_accel: f64::from(horizontal) * HORIZONTAL_ACCEL_BIT,
        vertical_accel: f64::from(vertical) * VERTICAL_ACCEL_BIT,
        heave: heave_cm * 0.01,
        status,
        roll: (roll * 0.01).to_radians(),
        pitch: (pitch * 0.01).to_radians(),
    })
}

impl Tss1 {
    /// The sample in the suite's convention. Lower-case status (settling)
    /// marks heave and attitude invalid.
    pub fn to_sample(&self, accel: Tss1Accel) -> Result<MruSample, FrameError> {
        // Four digits of 0.01 deg reach 99.99 deg; an MRU's attitude cannot pass 90.
        if self.roll.abs() > std::f64::consts::FRAC_PI_2 || self.pitch.abs() > std::f64::consts::FRAC_PI_2 {
            return Err(FrameError::out_of_range(format!(
                "TSS1 roll {:.2} or pitch {:.2} deg beyond 90 deg",
                self.roll.to_degrees(),
                self.pitch.to_degrees()
            )));
        }
        let quality = if self.status.is_ascii_uppercase() { Quality::Normal } else { Quality::Invalid };
        Ok(MruSample {
            heave: self.heave,
            roll: self.roll,
            pitch: self.pitch,
            heave_accel: match accel {
                Tss1Accel::Ignore => None,
                Tss1Accel::GravityIncluded => Some(self.vertical_accel - STANDARD_GRAVITY),
                Tss1Accel::GravityRemoved => Some(self.vertical_accel),
            },
            heave_quality: quality,
            attitude_quality: quality,
            ..MruSample::default()
        })
    }
}

fn sign_digits(v: f64, scale: f64) -> Option<String> {
    let n = (v * scale).round();
    if !n.is_finite() || n.abs() > 9999.0 {
        return None;
    }
    Some(format!("{}{:04}", if n < 0.0 { '-' } else { ' ' }, n.abs() as u32))
}

/// The sentence for `t`, with CR LF; `None` when a value does not fit the format.
pub fn encode(t: &Tss1) -> Option<String> {
    let horizontal = (t.horizontal_accel / HORIZONTAL_ACCEL_BIT).round();
    let vertical = (t.vertical_accel / VERTICAL_ACCEL_BIT).round();
    if !(0.0..=255.0).contains(&horizontal) || !(-32768.0..=32767.0).contains(&vertical) {
        return None;
    }
    if !b"UGHFughf".contains(&t.status) {
        return None;
    }
    Some(format!(
        ":{:02X}{:04X} {}{}{} {}\r\n",
        horizontal as u8,
        vertical as i16 as u16,
        sign_digits(t.heave, 100.0)?,
        t.status as char,
        sign_digits(t.roll.to_degrees(), 100.0)?,
        sign_digits(t.pitch.to_degrees(), 100.0)?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_documented_example() {
        // SBG's example: 0.997 m/s^2, 11.43 m/s^2, heave -0.16 m, heading aided, roll 4.29, pitch -6.80 deg.
        let t = parse(b":1A4770 -0016H 0429 -0680\r\n").unwrap();
        assert!((t.horizontal_accel - 0.997).abs() < 1e-3);
        assert!((t.vertical_accel - 11.43).abs() < 1e-3);
        assert_eq!(t.heave, -0.16);
        assert_eq!(t.status, b'H');
        assert!((t.roll.to_degrees() - 4.29).abs() < 1e-9 && (t.pitch.to_degrees() + 6.80).abs() < 1e-9);
        let s = t.to_sample(Tss1Accel::GravityIncluded).unwrap();
        assert_eq!(s.heave_quality, Quality::Normal);
        assert!((s.heave_accel.unwrap() - (11.43 - 9.80665)).abs() < 1e-3);
        // NovAtel's example, negative vertical acceleration, positive pitch with two spaces.
        let t = parse(b":00FFCA -0003F-0325  0319").unwrap();
        assert!((t.vertical_accel + 54.0 * 0.000625).abs() < 1e-12);
        assert_eq!((t.heave, t.status), (-0.03, b'F'));
        assert!((t.pitch.to_degrees() - 3.19).abs() < 1e-9);
    }

    #[test]
    fn settling_status_is_invalid_and_encoding_round_trips() {
        let t =
            Tss1 { horizontal_accel: 0.5, vertical_accel: -1.25, heave: 1.23, status: b'f', roll: 0.05, pitch: -0.1 };
        let line = encode(&t).unwrap();
        assert_eq!(line.len(), 27);
        let back = parse(line.as_bytes()).unwrap();
        assert!((back.heave - 1.23).abs() < 1e-12 && (back.roll - 0.05).abs() < 0.9e-4);
        assert_eq!(back.to_sample(Tss1Accel::Ignore).unwrap().heave_quality, Quality::Invalid);
        assert!(encode(&Tss1 { heave: 100.0, ..t }).is_none());
    }

    #[test]
    fn rejects_what_is_not_tss1() {
        for bad in [
            &b":1A4770 -0016H 0429 -068"[..],
            b":1A4770 -0016X 0429 -0680",
            b":1A47Z0 -0016H 0429 -0680",
            b";1A4770 -0016H 0429 -0680",
            b":1A4770 *0016H 0429 -0680",
            b":1A4770 -00a6H 0429 -0680",
        ] {
            assert!(parse(bad).is_err(), "{:?}", std::str::from_utf8(bad));
        }
        let steep = parse(b":1A4770 -0016H 9100 -0680").unwrap();
        assert_eq!(steep.to_sample(Tss1Accel::Ignore).unwrap_err().kind, super::super::ErrorKind::OutOfRange);
    }
}
