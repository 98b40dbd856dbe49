//! Kongsberg Seapath NMEA sentences:
//! - `$PSXN,23,roll,pitch,heading,heave*hh`: degrees and metres, heave
//!   **positive down**, roll port up, pitch bow up;
//! - `$PSXN,20,horiz,height,heading,rp*hh`: quality of position, height
//!   (heave), heading and roll/pitch, 0 normal, 1 reduced, 2 invalid;
//! - `$PSXN,24,roll_rate,pitch_rate,heading_rate,vertical_velocity*hh`:
//!   deg/s and m/s, vertical velocity positive down.
//!
//! The checksum is the XOR of the characters between `$` and `*`, two hex
//! digits; a sentence without one is rejected (a heave source must not
//! guess).

use super::number::{decimal, hex};
use super::{excerpt, ErrorKind, FrameError, Quality};

/// A `$PSXN` sentence the heave source uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Psxn {
    /// `$PSXN,23`: rad, rad, rad, m **up** (already normalised).
    Attitude { roll: f64, pitch: f64, heading: f64, heave: f64 },
    /// `$PSXN,20`.
    Quality { horizontal: Quality, height: Quality, heading: Quality, roll_pitch: Quality },
    /// `$PSXN,24`: rad/s and m/s **up**.
    Rates { roll_rate: f64, pitch_rate: f64, heading_rate: f64, heave_rate: f64 },
}

/// What one NMEA line was.
#[derive(Debug, Clone, PartialEq)]
pub enum Sentence {
    Psxn(Psxn),
    /// A valid sentence of another kind (`$GPGGA`, `$PSXN,22`, ...): not an error.
    Other(String),
}

/// XOR of the bytes.
pub fn checksum(body: &[u8]) -> u8 {
    body.iter().fold(0, |c, b| c ^ b)
}

/// `$body*hh\r\n` for `body` (without `$`).
pub fn with_checksum(body: &str) -> String {
    format!("${body}*{:02X}\r\n", checksum(body.as_bytes()))
}

fn quality(field: &[u8], line: &[u8]) -> Result<Quality, FrameError> {
    match field {
        b"0" => Ok(Quality::Normal),
        b"1" => Ok(Quality::Reduced),
        b"2" => Ok(Quality::Invalid),
        _ => Err(FrameError::malformed(format!("PSXN,20 quality is not 0, 1 or 2: `{}`", excerpt(line, 80)))),
    }
}

/// Parses one NMEA line (trailing CR LF allowed).
pub fn parse(line: &[u8]) -> Result<Sentence, FrameError> {
    let line = line.strip_suffix(b"\n").unwrap_or(line);
    let line = line.strip_suffix(b"\r").unwrap_or(line);
    if line.first() != Some(&b'$') {
        return Err(FrameError::malformed(format!("NMEA sentence does not start with `$`: `{}`", excerpt(line, 80))));
    }
    if line.len() > 82 {
        return Err(FrameError::malformed(format!("NMEA sentence longer than 82 characters: `{}`", excerpt(line, 80))));
    }
    let star = line.iter().rposition(|&c| c == b'*').ok_or_else(|| {
        FrameError::malformed(format!("NMEA sentence has no `*hh` checksum: `{}`", excerpt(line, 80)))
    })?;
    let body = &line[1..star];
    let given = match &line[star + 1..] {
        hh if hh.len() == 2 => hex(hh),
        _ => None,
    }
    .ok_or_else(|| FrameError::malformed(format!("NMEA checksum is not two hex digits: `{}`", excerpt(line, 80))))?;
    if !body.iter().all(|c| (0x20..0x7f).contains(c) && *c != b'$' && *c != b'*') {
        return Err(FrameError::malformed(format!("NMEA sentence has invalid characters: `{}`", excerpt(line, 80))));
    }
    let computed = checksum(body);
    if u32::from(computed) != given {
        return Err(FrameError::new(
            ErrorKind::Checksum,
            format!("NMEA checksum {given:02X} but the sentence sums to {computed:02X}: `{}`", excerpt(line, 80)),
        ));
    }
    let fields: Vec<&[u8]> = body.split(|&c| c == b',').collect();
    if fields[0] != b"PSXN" || !matches!(fields.get(1), Some(&b"20") | Some(&b"23") | Some(&b"24")) {
        let id: Vec<u8> = fields.iter().take(2).flat_map(|f| f.iter().copied().chain([b','])).collect();
        return Ok(Sentence::Other(excerpt(id.strip_suffix(b",").unwrap_or(&id), 16)));
    }
    let id = fields[1];
    if fields.len() != 6 {
        return Err(FrameError::malformed(format!(
            "PSXN,{} has {} fields, not 4: `{}`",
            excerpt(id, 2),
            fields.len() - 2,
            excerpt(line, 80)
        )));
    }
    let number = |i: usize| {
        decimal(fields[i]).ok_or_else(|| {
            FrameError::malformed(format!(
                "PSXN,{} field {} is not a number: `{}`",
                excerpt(id, 2),
                i - 1,
                excerpt(line, 80)
            ))
        })
    };
    Ok(Sentence::Psxn(match id {
        b"23" => Psxn::Attitude {
            roll: number(2)?.to_radians(),
            pitch: number(3)?.to_radians(),
            heading: number(4)?.to_radians(),
            heave: -number(5)?,
        },
        b"24" => Psxn::Rates {
            roll_rate: number(2)?.to_radians(),
            pitch_rate: number(3)?.to_radians(),
            heading_rate: number(4)?.to_radians(),
            heave_rate: -number(5)?,
        },
        _ => Psxn::Quality {
            horizontal: quality(fields[2], line)?,
            height: quality(fields[3], line)?,
            heading: quality(fields[4], line)?,
            roll_pitch: quality(fields[5], line)?,
        },
    }))
}

fn flag(q: Quality) -> u8 {
    match q {
        Quality::Normal => 0,
        Quality::Reduced => 1,
        Quality::Invalid => 2,
    }
}

/// The sentence for `p` in Kongsberg's units and signs, with checksum and CR LF.
pub fn encode(p: &Psxn) -> String {
    with_checksum(&match *p {
        Psxn::Attitude { roll, pitch, heading, heave } => format!(
            "PSXN,23,{:.2},{:.2},{:.2},{:.3}",
            roll.to_degrees(),
            pitch.to_degrees(),
            heading.to_degrees(),
            -heave + 0.0 // + 0.0: no `-0.000` for a zero heave
        ),
        Psxn::Rates { roll_rate, pitch_rate, heading_rate, heave_rate } => format!(
            "PSXN,24,{:.3},{:.3},{:.3},{:.3}",
            roll_rate.to_degrees(),
            pitch_rate.to_degrees(),
            heading_rate.to_degrees(),
            -heave_rate + 0.0
        ),
        Psxn::Quality { horizontal, height, heading, roll_pitch } => {
            format!("PSXN,20,{},{},{},{}", flag(horizontal), flag(height), flag(heading), flag(roll_pitch))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_documented_samples() {
        let Sentence::Psxn(Psxn::Attitude { roll, pitch, heading, heave }) =
            parse(b"$PSXN,23,0.30,-0.97,298.57,0.13*1B\r\n").unwrap()
        else {
            panic!("not an attitude sentence")
        };
        assert!((roll.to_degrees() - 0.30).abs() < 1e-12 && (pitch.to_degrees() + 0.97).abs() < 1e-12);
        assert!((heading.to_degrees() - 298.57).abs() < 1e-9);
        assert_eq!(heave, -0.13, "Kongsberg's heave is positive down");
        let q = parse(b"$PSXN,20,0,0,0,0*3B").unwrap();
        assert_eq!(
            q,
            Sentence::Psxn(Psxn::Quality {
                horizontal: Quality::Normal,
                height: Quality::Normal,
                heading: Quality::Normal,
                roll_pitch: Quality::Normal
            })
        );
    }

    #[test]
    fn checksums_fields_and_other_sentences() {
        let e = parse(b"$PSXN,23,0.30,-0.97,298.57,0.13*1C").unwrap_err();
        assert_eq!(e.kind, ErrorKind::Checksum);
        assert!(e.to_string().contains("1C") && e.to_string().contains("1B"), "{e}");
        assert_eq!(parse(b"$PSXN,23,0.30,-0.97,298.57,0.13").unwrap_err().kind, ErrorKind::Malformed);
        let bad = with_checksum("PSXN,23,0.30,-0.97,298.57");
        assert_eq!(parse(bad.as_bytes()).unwrap_err().kind, ErrorKind::Malformed);
        let bad = with_checksum("PSXN,23,0.30,nan,298.57,0.1");
        assert_eq!(parse(bad.as_bytes()).unwrap_err().kind, ErrorKind::Malformed);
        let other = with_checksum("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,");
        assert_eq!(parse(other.as_bytes()).unwrap(), Sentence::Other("GPGGA,123519".into()));
        assert_eq!(parse(with_checksum("PSXN,22,1,2").as_bytes()).unwrap(), Sentence::Other("PSXN,22".into()));
        assert_eq!(parse(with_checksum("PSXN,20,0,3,0,0").as_bytes()).unwrap_err().kind, ErrorKind::Malformed);
    }

    #[test]
    fn encoding_round_trips() {
        for p in [
            Psxn::Attitude { roll: 0.02, pitch: -0.03, heading: 1.0, heave: 0.456 },
            Psxn::Rates { roll_rate: 0.01, pitch_rate: -0.02, heading_rate: 0.0, heave_rate: -0.5 },
            Psxn::Quality {
                horizontal: Quality::Reduced,
                height: Quality::Invalid,
                heading: Quality::Normal,
                roll_pitch: Quality::Reduced,
            },
        ] {
            let Sentence::Psxn(back) = parse(encode(&p).as_bytes()).unwrap() else { panic!("{p:?}") };
            match (p, back) {
                (Psxn::Attitude { heave: a, roll: r, .. }, Psxn::Attitude { heave: b, roll: s, .. }) => {
                    assert!((a - b).abs() < 1e-9 && (r - s).abs() < 1e-4)
                }
                (Psxn::Rates { heave_rate: a, .. }, Psxn::Rates { heave_rate: b, .. }) => assert!((a - b).abs() < 1e-9),
                (a, b) => assert_eq!(a, b),
            }
        }
    }
}
