//! Cutting a byte stream into frames: lines for the ASCII formats, `#KMB`
//! frames by their declared length for the binary one. Bytes arrive in any
//! chunks (a serial read, a file block, a UDP datagram); a UDP datagram
//! also ends a frame ([`LineFramer::end_of_datagram`]).

use super::kmb;
use super::{excerpt, ErrorKind, FrameError};

/// Longest line kept (a TSS1 sentence is 27, an NMEA sentence at most 82).
const MAX_LINE: usize = 128;

/// Lines ending in LF (a CR before it is kept for the parser to strip).
#[derive(Debug, Default, Clone)]
pub struct LineFramer {
    line: Vec<u8>,
    /// Dropping an over-long line until its end.
    overlong: bool,
}

impl LineFramer {
    /// The lines completed by `bytes`, each a line or the error of an over-long one.
    pub fn push(&mut self, bytes: &[u8], out: &mut Vec<Result<Vec<u8>, FrameError>>) {
        for &b in bytes {
            if b == b'\n' {
                if self.overlong {
                    self.overlong = false;
                } else if !self.line.is_empty() {
                    out.push(Ok(std::mem::take(&mut self.line)));
                }
                self.line.clear();
            } else if !self.overlong {
                self.line.push(b);
                if self.line.len() > MAX_LINE {
                    out.push(Err(FrameError::malformed(format!(
                        "line longer than {MAX_LINE} bytes: `{}`",
                        excerpt(&self.line, 40)
                    ))));
                    self.line.clear();
                    self.overlong = true;
                }
            }
        }
    }

    /// A datagram ends its last line even without LF.
    pub fn end_of_datagram(&mut self, out: &mut Vec<Result<Vec<u8>, FrameError>>) {
        if !self.overlong && !self.line.iter().all(|&c| c == b'\r') {
            out.push(Ok(std::mem::take(&mut self.line)));
        }
        self.line.clear();
        self.overlong = false;
    }
}

/// `#KMB` frames from a byte stream, resynchronising on the magic after junk
/// or a cut frame.
#[derive(Debug, Default, Clone)]
pub struct KmbFramer {
    buf: Vec<u8>,
}

impl KmbFramer {
    pub fn push(&mut self, bytes: &[u8], out: &mut Vec<Result<Vec<u8>, FrameError>>) {
        self.buf.extend_from_slice(bytes);
        loop {
            let Some(start) = find(&self.buf, kmb::MAGIC) else {
                // Keep a possible partial magic at the end; the rest is junk.
                let keep = partial_magic_suffix(&self.buf);
                self.skip(self.buf.len() - keep, out);
                return;
            };
            self.skip(start, out);
            let Some(len) = kmb::declared_length(&self.buf) else { return };
            if !(kmb::LEN_BASE..=kmb::LEN_MAX).contains(&len) {
                out.push(Err(FrameError::malformed(format!(
                    "#KMB declares {len} bytes, not {}..{}",
                    kmb::LEN_BASE,
                    kmb::LEN_MAX
                ))));
                self.buf.drain(..1);
                continue;
            }
            // A magic inside the frame: this one was cut short and the next began.
            if let Some(next) = find(&self.buf[1..len.min(self.buf.len())], kmb::MAGIC) {
                out.push(Err(FrameError::new(
                    ErrorKind::Truncated,
                    format!("#KMB frame cut after {} of its {len} bytes by the next frame", next + 1),
                )));
                self.buf.drain(..next + 1);
                continue;
            }
            if self.buf.len() < len {
                return;
            }
            out.push(Ok(self.buf.drain(..len).collect()));
        }
    }

    /// A datagram or the stream ended: what is left is a cut frame (or junk).
    pub fn end_of_datagram(&mut self, out: &mut Vec<Result<Vec<u8>, FrameError>>) {
        if self.buf.starts_with(kmb::MAGIC) || (!self.buf.is_empty() && kmb::MAGIC.starts_with(&self.buf)) {
            let len = kmb::declared_length(&self.buf).map_or("?".to_string(), |l| l.to_string());
            out.push(Err(FrameError::new(
                ErrorKind::Truncated,
                format!("#KMB frame cut after {} of its {len} bytes", self.buf.len()),
            )));
            self.buf.clear();
        } else {
            let n = self.buf.len();
            self.skip(n, out);
        }
    }

    fn skip(&mut self, n: usize, out: &mut Vec<Result<Vec<u8>, FrameError>>) {
        if n > 0 {
            out.push(Err(FrameError::malformed(format!(
                "{n} bytes that are not a #KMB frame: `{}`",
                excerpt(&self.buf[..n], 16)
            ))));
            self.buf.drain(..n);
        }
    }
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

/// How many trailing bytes of `b` could begin the magic.
fn partial_magic_suffix(b: &[u8]) -> usize {
    (1..kmb::MAGIC.len()).rev().find(|&k| b.len() >= k && b[b.len() - k..] == kmb::MAGIC[..k]).unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::heave::mru::kmb::{encode, Kmb};

    #[test]
    fn lines_in_any_chunks() {
        let mut f = LineFramer::default();
        let mut out = Vec::new();
        for chunk in [&b":1A47"[..], b"70 -0016H 0429 -0680\r\n:1A", b"4770 -0016H 0429 -0680\r\n"] {
            f.push(chunk, &mut out);
        }
        assert_eq!(out.len(), 2);
        assert!(out.iter().all(|l| l.as_ref().unwrap().len() == 26));
        out.clear();
        f.push(&[b'x'; 300], &mut out);
        f.push(b"\nok\n", &mut out);
        assert_eq!(out.len(), 2);
        assert!(out[0].is_err() && out[1].as_ref().unwrap() == b"ok");
        out.clear();
        f.push(b"no newline", &mut out);
        f.end_of_datagram(&mut out);
        assert_eq!(out[0].as_ref().unwrap(), b"no newline");
    }

    #[test]
    fn kmb_frames_resynchronise() {
        let frame = encode(&Kmb { version: 1, ..Kmb::default() });
        let mut stream = b"junk".to_vec();
        stream.extend_from_slice(&frame[..60]); // cut short
        stream.extend_from_slice(&frame);
        stream.extend_from_slice(&frame[..3]);
        let mut f = KmbFramer::default();
        let mut out = Vec::new();
        for chunk in stream.chunks(7) {
            f.push(chunk, &mut out);
        }
        let kinds: Vec<_> = out.iter().map(|r| r.as_ref().map(Vec::len).map_err(|e| e.kind)).collect();
        assert_eq!(kinds, [Err(ErrorKind::Malformed), Err(ErrorKind::Truncated), Ok(frame.len())]);
        out.clear();
        f.end_of_datagram(&mut out);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].as_ref().unwrap_err().kind, ErrorKind::Truncated);
    }
}
