//! Bytes of one format in, normalised samples out: framing, parsing and the
//! state a format spreads over several sentences (`$PSXN,20` quality and
//! `$PSXN,24` rates apply to the next `$PSXN,23`).

use super::psxn::{self, Psxn, Sentence};
use super::tss1::{self, Tss1Accel};
use super::{kmb, FrameError, KmbFramer, LineFramer, MruFormat, MruSample, Quality};

/// What a frame turned out to be.
#[derive(Debug, Clone, PartialEq)]
pub enum Decoded {
    Sample(MruSample),
    /// A good frame that carries no sample (quality, rates, another sentence).
    Ignored(String),
    Error(FrameError),
}

#[derive(Debug, Clone)]
pub struct Decoder {
    format: MruFormat,
    tss1_accel: Tss1Accel,
    lines: LineFramer,
    kmb: KmbFramer,
    /// Latest `$PSXN,20` (height, roll/pitch); normal until one says otherwise.
    psxn_quality: (Quality, Quality),
    /// `$PSXN,24` since the last `$PSXN,23`: (roll rate, pitch rate, heave rate).
    psxn_rates: Option<(f64, f64, f64)>,
    frames: Vec<Result<Vec<u8>, FrameError>>,
}

impl Decoder {
    pub fn new(format: MruFormat, tss1_accel: Tss1Accel) -> Self {
        Decoder {
            format,
            tss1_accel,
            lines: LineFramer::default(),
            kmb: KmbFramer::default(),
            psxn_quality: (Quality::Normal, Quality::Normal),
            psxn_rates: None,
            frames: Vec::new(),
        }
    }

    pub fn format(&self) -> MruFormat {
        self.format
    }

    /// Decodes the frames that `bytes` completes.
    pub fn push(&mut self, bytes: &[u8]) -> Vec<Decoded> {
        match self.format {
            MruFormat::Kmb => self.kmb.push(bytes, &mut self.frames),
            _ => self.lines.push(bytes, &mut self.frames),
        }
        self.decode_frames()
    }

    /// The end of a datagram (or of the stream) ends the last frame.
    pub fn end_of_datagram(&mut self) -> Vec<Decoded> {
        match self.format {
            MruFormat::Kmb => self.kmb.end_of_datagram(&mut self.frames),
            _ => self.lines.end_of_datagram(&mut self.frames),
        }
        self.decode_frames()
    }

    fn decode_frames(&mut self) -> Vec<Decoded> {
        let frames = std::mem::take(&mut self.frames);
        frames
            .into_iter()
            .map(|f| match f.and_then(|f| self.decode(&f)) {
                Ok(d) => d,
                Err(e) => Decoded::Error(e),
            })
            .collect()
    }

    fn decode(&mut self, frame: &[u8]) -> Result<Decoded, FrameError> {
        match self.format {
            MruFormat::Tss1 => Ok(Decoded::Sample(tss1::parse(frame)?.to_sample(self.tss1_accel)?)),
            MruFormat::Kmb => Ok(Decoded::Sample(kmb::parse(frame)?.to_sample()?)),
            MruFormat::Psxn => match psxn::parse(frame)? {
                Sentence::Other(id) => Ok(Decoded::Ignored(id)),
                Sentence::Psxn(Psxn::Quality { height, roll_pitch, .. }) => {
                    self.psxn_quality = (height, roll_pitch);
                    Ok(Decoded::Ignored("PSXN,20".into()))
                }
                Sentence::Psxn(Psxn::Rates { roll_rate, pitch_rate, heave_rate, .. }) => {
                    self.psxn_rates = Some((roll_rate, pitch_rate, heave_rate));
                    Ok(Decoded::Ignored("PSXN,24".into()))
                }
                Sentence::Psxn(Psxn::Attitude { roll, pitch, heave, .. }) => {
                    let limit = std::f64::consts::FRAC_PI_2;
                    if roll.abs() > limit || pitch.abs() > limit || heave.abs() > 100.0 {
                        return Err(FrameError::out_of_range(format!(
                            "PSXN,23 roll {:.2} deg, pitch {:.2} deg or heave {heave} m beyond what an MRU reports",
                            roll.to_degrees(),
                            pitch.to_degrees()
                        )));
                    }
                    let rates = self.psxn_rates.take();
                    Ok(Decoded::Sample(MruSample {
                        heave,
                        roll,
                        pitch,
                        heave_rate: rates.map(|r| r.2),
                        roll_rate: rates.map(|r| r.0),
                        pitch_rate: rates.map(|r| r.1),
                        heave_quality: self.psxn_quality.0,
                        attitude_quality: self.psxn_quality.1,
                        ..MruSample::default()
                    }))
                }
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::heave::mru::ErrorKind;

    #[test]
    fn psxn_quality_and_rates_apply_to_the_next_attitude() {
        let mut d = Decoder::new(MruFormat::Psxn, Tss1Accel::Ignore);
        let q = psxn::encode(&Psxn::Quality {
            horizontal: Quality::Normal,
            height: Quality::Invalid,
            heading: Quality::Normal,
            roll_pitch: Quality::Reduced,
        });
        let r = psxn::encode(&Psxn::Rates { roll_rate: 0.0, pitch_rate: 0.0, heading_rate: 0.0, heave_rate: 0.25 });
        let a = psxn::encode(&Psxn::Attitude { roll: 0.0, pitch: 0.0, heading: 0.0, heave: 0.5 });
        let out = d.push(format!("{q}{r}{a}{a}").as_bytes());
        assert_eq!(out.len(), 4);
        let Decoded::Sample(s) = &out[2] else { panic!("{out:?}") };
        assert_eq!(
            (s.heave_quality, s.attitude_quality, s.heave_rate),
            (Quality::Invalid, Quality::Reduced, Some(0.25))
        );
        let Decoded::Sample(s) = &out[3] else { panic!("{out:?}") };
        assert_eq!(s.heave_rate, None, "a $PSXN,24 serves one attitude sentence");
    }

    #[test]
    fn errors_do_not_stop_the_stream() {
        let mut d = Decoder::new(MruFormat::Tss1, Tss1Accel::Ignore);
        let out = d.push(b":1A4770 -0016H 0429 -0680\r\ngarbage\r\n:1A4770  0016H 0429 -0680\r\n");
        assert!(matches!(out[0], Decoded::Sample(_)) && matches!(out[2], Decoded::Sample(_)));
        assert!(matches!(&out[1], Decoded::Error(e) if e.kind == ErrorKind::Malformed));
    }
}
