//! Kongsberg binary `#KMB`, version 1, little endian (as Kongsberg's EM
//! datagram header describes it): `#KMB`, u16 datagram length, u16 version,
//! u32 UTC seconds, u32 nanoseconds, u32 status, f64 latitude and longitude
//! (deg), 21 f32 (ellipsoid height; roll, pitch, heading in deg; heave in m
//! **positive down**; roll, pitch, yaw rates in deg/s; north, east, down
//! velocities; errors of latitude, longitude, height, roll, pitch, heading,
//! heave, -1 = not available; north, east, down accelerations), then the
//! delayed heave (u32 s, u32 ns, f32 m). 132 bytes with the delayed heave,
//! 120 without.
//!
//! Status bits, set = invalid: 0 horizontal position and velocity, 1 roll
//! and pitch, 2 heading, 3 heave and vertical velocity, 4 acceleration, 5
//! error fields, 6 delayed heave; bits 16..22 the same items with reduced
//! performance. The format has no checksum: a frame is checked by its
//! length, version and the plausibility of every value.

use super::{ErrorKind, FrameError, MruSample, Quality};

pub const MAGIC: &[u8; 4] = b"#KMB";
/// Length without / with the delayed heave.
pub const LEN_BASE: usize = 120;
pub const LEN_FULL: usize = 132;
/// Longest frame accepted (later versions may append fields).
pub const LEN_MAX: usize = 1024;

pub mod status {
    pub const POSITION: u32 = 1 << 0;
    pub const ROLL_PITCH: u32 = 1 << 1;
    pub const HEADING: u32 = 1 << 2;
    pub const HEAVE: u32 = 1 << 3;
    pub const ACCELERATION: u32 = 1 << 4;
    pub const ERRORS: u32 = 1 << 5;
    pub const DELAYED_HEAVE: u32 = 1 << 6;
    /// The reduced-performance bit of an invalid bit.
    pub const fn reduced(bit: u32) -> u32 {
        bit << 16
    }
}

/// A `#KMB` frame, in Kongsberg's units and signs.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Kmb {
    pub version: u16,
    pub seconds: u32,
    pub nanoseconds: u32,
    pub status: u32,
    pub latitude: f64,
    pub longitude: f64,
    /// The 21 f32 fields in order (see the module doc).
    pub ellipsoid_height: f32,
    pub roll: f32,
    pub pitch: f32,
    pub heading: f32,
    pub heave_down: f32,
    pub roll_rate: f32,
    pub pitch_rate: f32,
    pub yaw_rate: f32,
    pub north_velocity: f32,
    pub east_velocity: f32,
    pub down_velocity: f32,
    pub latitude_error: f32,
    pub longitude_error: f32,
    pub height_error: f32,
    pub roll_error: f32,
    pub pitch_error: f32,
    pub heading_error: f32,
    pub heave_error: f32,
    pub north_accel: f32,
    pub east_accel: f32,
    pub down_accel: f32,
    /// The delayed heave, when the frame carries it: (s, ns, m down).
    pub delayed_heave: Option<(u32, u32, f32)>,
}

struct Reader<'a>(&'a [u8], usize);

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut b = [0; N];
        b.copy_from_slice(&self.0[self.1..self.1 + N]);
        self.1 += N;
        b
    }
    fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.take())
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }
    fn f32(&mut self) -> f32 {
        f32::from_le_bytes(self.take())
    }
    fn f64(&mut self) -> f64 {
        f64::from_le_bytes(self.take())
    }
}

/// The length a frame declares, from its first 6 bytes.
pub fn declared_length(head: &[u8]) -> Option<usize> {
    (head.len() >= 6 && head[..4] == MAGIC[..]).then(|| usize::from(u16::from_le_bytes([head[4], head[5]])))
}

/// Parses one whole frame: `frame` must be exactly the declared length.
pub fn parse(frame: &[u8]) -> Result<Kmb, FrameError> {
    if frame.len() < 6 || frame[..4] != MAGIC[..] {
        return Err(FrameError::new(
            ErrorKind::Truncated,
            format!("#KMB frame of {} bytes has no header", frame.len()),
        ));
    }
    let declared = usize::from(u16::from_le_bytes([frame[4], frame[5]]));
    if !(LEN_BASE..=LEN_MAX).contains(&declared) {
        return Err(FrameError::malformed(format!("#KMB declares {declared} bytes, not {LEN_BASE}..{LEN_MAX}")));
    }
    if frame.len() != declared {
        return Err(FrameError::new(
            ErrorKind::Truncated,
            format!("#KMB frame has {} of its {declared} bytes", frame.len()),
        ));
    }
    let mut r = Reader(frame, 6);
    let version = r.u16();
    if version != 1 {
        return Err(FrameError::malformed(format!("#KMB version {version}, only version 1 is known")));
    }
    let mut k = Kmb { version, seconds: r.u32(), nanoseconds: r.u32(), status: r.u32(), ..Kmb::default() };
    k.latitude = r.f64();
    k.longitude = r.f64();
    for v in k.f32_fields() {
        *v = r.f32();
    }
    if declared >= LEN_FULL {
        k.delayed_heave = Some((r.u32(), r.u32(), r.f32()));
    }
    if k.nanoseconds >= 1_000_000_000 {
        return Err(FrameError::malformed(format!("#KMB nanoseconds {} not below 1e9", k.nanoseconds)));
    }
    Ok(k)
}

fn check(name: &str, v: f32, limit: f32) -> Result<f64, FrameError> {
    if v.is_finite() && v.abs() <= limit {
        Ok(f64::from(v))
    } else {
        Err(FrameError::out_of_range(format!("#KMB {name} = {v} beyond +-{limit}")))
    }
}

fn quality(status: u32, bit: u32) -> Quality {
    if status & bit != 0 {
        Quality::Invalid
    } else if status & status::reduced(bit) != 0 {
        Quality::Reduced
    } else {
        Quality::Normal
    }
}

impl Kmb {
    /// The 21 `f32` fields in their order in the frame, after latitude and longitude.
    fn f32_fields(&mut self) -> [&mut f32; 21] {
        let k = self;
        [
            &mut k.ellipsoid_height,
            &mut k.roll,
            &mut k.pitch,
            &mut k.heading,
            &mut k.heave_down,
            &mut k.roll_rate,
            &mut k.pitch_rate,
            &mut k.yaw_rate,
            &mut k.north_velocity,
            &mut k.east_velocity,
            &mut k.down_velocity,
            &mut k.latitude_error,
            &mut k.longitude_error,
            &mut k.height_error,
            &mut k.roll_error,
            &mut k.pitch_error,
            &mut k.heading_error,
            &mut k.heave_error,
            &mut k.north_accel,
            &mut k.east_accel,
            &mut k.down_accel,
        ]
    }

    /// The sample in the suite's convention (heave, rate and acceleration up).
    /// Values a vessel cannot have are errors even when flagged invalid, as
    /// they mean a corrupt frame (the format has no checksum).
    pub fn to_sample(&self) -> Result<MruSample, FrameError> {
        let heave_quality = quality(self.status, status::HEAVE);
        let accel_ok = self.status & status::ACCELERATION == 0;
        let heave = -check("heave", self.heave_down, 100.0)?;
        let roll = check("roll", self.roll, 90.0)?.to_radians();
        let pitch = check("pitch", self.pitch, 90.0)?.to_radians();
        let roll_rate = check("roll rate", self.roll_rate, 1000.0)?.to_radians();
        let pitch_rate = check("pitch rate", self.pitch_rate, 1000.0)?.to_radians();
        let rate = -check("down velocity", self.down_velocity, 100.0)?;
        let accel = -check("down acceleration", self.down_accel, 100.0)?;
        check("heading", self.heading, 360.0)?;
        let on_earth = |v: f64, limit: f64| v.is_finite() && v.abs() <= limit;
        if !on_earth(self.latitude, 90.0) || !on_earth(self.longitude, 360.0) {
            return Err(FrameError::out_of_range(format!(
                "#KMB position {} {} is not on the earth",
                self.latitude, self.longitude
            )));
        }
        Ok(MruSample {
            heave,
            roll,
            pitch,
            heave_rate: (heave_quality != Quality::Invalid).then_some(rate),
            heave_accel: accel_ok.then_some(accel),
            roll_rate: Some(roll_rate),
            pitch_rate: Some(pitch_rate),
            heave_quality,
            attitude_quality: quality(self.status, status::ROLL_PITCH),
            device_time: Some(f64::from(self.seconds) + f64::from(self.nanoseconds) * 1e-9),
        })
    }
}

/// The frame for `k`: 132 bytes with the delayed heave, 120 without.
pub fn encode(k: &Kmb) -> Vec<u8> {
    let len = if k.delayed_heave.is_some() { LEN_FULL } else { LEN_BASE };
    let mut b = Vec::with_capacity(len);
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&(len as u16).to_le_bytes());
    b.extend_from_slice(&k.version.to_le_bytes());
    for v in [k.seconds, k.nanoseconds, k.status] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b.extend_from_slice(&k.latitude.to_le_bytes());
    b.extend_from_slice(&k.longitude.to_le_bytes());
    let mut fields = *k;
    for v in fields.f32_fields() {
        b.extend_from_slice(&v.to_le_bytes());
    }
    if let Some((s, ns, h)) = k.delayed_heave {
        b.extend_from_slice(&s.to_le_bytes());
        b.extend_from_slice(&ns.to_le_bytes());
        b.extend_from_slice(&h.to_le_bytes());
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> Kmb {
        Kmb {
            version: 1,
            seconds: 1_700_000_000,
            nanoseconds: 250_000_000,
            latitude: 63.4,
            longitude: 10.4,
            roll: 2.0,
            pitch: -1.5,
            heading: 180.0,
            heave_down: 0.42,
            roll_rate: 0.5,
            down_velocity: -0.3,
            down_accel: 0.25,
            heave_error: -1.0,
            delayed_heave: Some((1_700_000_000, 0, 0.40)),
            ..Kmb::default()
        }
    }

    #[test]
    fn round_trips_and_normalises_signs() {
        let bytes = encode(&frame());
        assert_eq!(bytes.len(), LEN_FULL);
        assert_eq!(declared_length(&bytes), Some(LEN_FULL));
        let k = parse(&bytes).unwrap();
        assert_eq!(k, frame());
        let s = k.to_sample().unwrap();
        assert!((s.heave + 0.42).abs() < 1e-6, "heave up = -heave down");
        assert!((s.heave_rate.unwrap() - 0.3).abs() < 1e-6 && (s.heave_accel.unwrap() + 0.25).abs() < 1e-6);
        assert!((s.roll.to_degrees() - 2.0).abs() < 1e-5 && (s.pitch.to_degrees() + 1.5).abs() < 1e-5);
        assert_eq!(s.device_time, Some(1_700_000_000.25));
        let short = encode(&Kmb { delayed_heave: None, ..frame() });
        assert_eq!(parse(&short).unwrap().delayed_heave, None);
    }

    #[test]
    fn status_bits_map_to_quality() {
        let k = Kmb { status: status::HEAVE | status::reduced(status::ROLL_PITCH), ..frame() };
        let s = k.to_sample().unwrap();
        assert_eq!((s.heave_quality, s.attitude_quality), (Quality::Invalid, Quality::Reduced));
        assert_eq!(s.heave_rate, None, "bit 3 covers the vertical velocity");
        let s = Kmb { status: status::ACCELERATION | status::reduced(status::HEAVE), ..frame() }.to_sample().unwrap();
        assert_eq!((s.heave_quality, s.heave_accel), (Quality::Reduced, None));
    }

    #[test]
    fn bad_frames_are_errors() {
        let bytes = encode(&frame());
        assert_eq!(parse(&bytes[..100]).unwrap_err().kind, ErrorKind::Truncated);
        let mut v2 = bytes.clone();
        v2[6] = 2;
        assert_eq!(parse(&v2).unwrap_err().kind, ErrorKind::Malformed);
        let nan = Kmb { heave_down: f32::NAN, ..frame() };
        assert_eq!(parse(&encode(&nan)).unwrap().to_sample().unwrap_err().kind, ErrorKind::OutOfRange);
        let far = Kmb { latitude: 123.0, ..frame() };
        assert_eq!(far.to_sample().unwrap_err().kind, ErrorKind::OutOfRange);
    }
}
