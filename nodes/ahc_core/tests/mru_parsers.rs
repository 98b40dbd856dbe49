//! Fuzzing the MRU parsers with proptest: arbitrary bytes, valid frames
//! mutated (bytes flipped, cut, spliced), and arbitrary chunkings of a
//! stream. Nothing may panic, and nothing bad may come out valid: every
//! sample a decoder yields is finite, and the conditioner never marks a
//! non-finite or out-of-limit heave valid.

use ahc_core::heave::mru::kmb::{self, Kmb};
use ahc_core::heave::mru::psxn::{self, Psxn};
use ahc_core::heave::mru::tss1::{self, Tss1, Tss1Accel};
use ahc_core::heave::mru::{csv, Conditioner, Decoded, Decoder, MruFormat, MruSample, Quality};
use ahc_core::heave::MruParams;
use proptest::prelude::*;

const FORMATS: [MruFormat; 3] = [MruFormat::Tss1, MruFormat::Psxn, MruFormat::Kmb];

fn sample_is_finite(s: &MruSample) -> bool {
    let opt = |v: Option<f64>| v.is_none_or(f64::is_finite);
    s.heave.is_finite()
        && s.roll.is_finite()
        && s.pitch.is_finite()
        && opt(s.heave_rate)
        && opt(s.heave_accel)
        && opt(s.roll_rate)
        && opt(s.pitch_rate)
}

/// Decodes `bytes` cut at `cuts` (as datagrams when `datagrams`), checking every sample.
fn decode_all(format: MruFormat, bytes: &[u8], cuts: &[usize], datagrams: bool) -> Vec<Decoded> {
    let mut d = Decoder::new(format, Tss1Accel::GravityIncluded);
    let mut out = Vec::new();
    let mut start = 0;
    let mut points: Vec<usize> = cuts.iter().map(|c| c % (bytes.len() + 1)).collect();
    points.sort_unstable();
    points.push(bytes.len());
    for p in points {
        out.extend(d.push(&bytes[start..p.max(start)]));
        if datagrams {
            out.extend(d.end_of_datagram());
        }
        start = p.max(start);
    }
    out.extend(d.end_of_datagram());
    for o in &out {
        if let Decoded::Sample(s) = o {
            assert!(sample_is_finite(s), "{format:?} gave {s:?}");
        }
    }
    out
}

fn valid_stream() -> Vec<(MruFormat, Vec<u8>)> {
    let t = Tss1 { horizontal_accel: 0.2, vertical_accel: 9.9, heave: -0.37, status: b'F', roll: 0.03, pitch: -0.02 };
    let tss = tss1::encode(&t).unwrap().repeat(3).into_bytes();
    let a = Psxn::Attitude { roll: 0.01, pitch: 0.02, heading: 1.0, heave: 0.25 };
    let q = Psxn::Quality {
        horizontal: Quality::Normal,
        height: Quality::Reduced,
        heading: Quality::Normal,
        roll_pitch: Quality::Normal,
    };
    let r = Psxn::Rates { roll_rate: 0.0, pitch_rate: 0.01, heading_rate: 0.0, heave_rate: 0.3 };
    let nmea = format!("{}{}{}{}", psxn::encode(&q), psxn::encode(&r), psxn::encode(&a), psxn::encode(&a)).into_bytes();
    let k = Kmb {
        version: 1,
        latitude: 63.0,
        longitude: 10.0,
        heave_down: 0.2,
        roll: 1.0,
        delayed_heave: Some((0, 0, 0.1)),
        ..Kmb::default()
    };
    let bin = [kmb::encode(&k), kmb::encode(&k)].concat();
    vec![(MruFormat::Tss1, tss), (MruFormat::Psxn, nmea), (MruFormat::Kmb, bin)]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400),
                                   cuts in proptest::collection::vec(any::<usize>(), 0..6),
                                   datagrams in any::<bool>()) {
        let _ = tss1::parse(&bytes).map(|t| t.to_sample(Tss1Accel::GravityRemoved));
        let _ = psxn::parse(&bytes);
        let _ = kmb::parse(&bytes).map(|k| k.to_sample());
        let _ = csv::parse(&String::from_utf8_lossy(&bytes));
        for f in FORMATS {
            decode_all(f, &bytes, &cuts, datagrams);
        }
    }

    #[test]
    fn ascii_lines_never_panic(line in "[:$*,.0-9A-Za-z +-]{0,90}") {
        let _ = tss1::parse(line.as_bytes());
        let _ = psxn::parse(line.as_bytes());
        let _ = csv::parse_line(&line);
        // With a correct checksum the parser gets past it to the fields.
        if let Some(body) = line.strip_prefix('$') {
            let _ = psxn::parse(psxn::with_checksum(body).as_bytes());
        }
    }

    #[test]
    fn mutated_frames_never_panic_and_stay_finite(which in 0usize..3,
                                                  flips in proptest::collection::vec((any::<usize>(), any::<u8>()), 0..8),
                                                  cut in any::<usize>(), splice in any::<usize>(),
                                                  cuts in proptest::collection::vec(any::<usize>(), 0..6)) {
        let (format, mut bytes) = valid_stream().swap_remove(which);
        for (at, value) in flips {
            let i = at % bytes.len();
            bytes[i] = value;
        }
        let cut = cut % (bytes.len() + 1);
        let splice = splice % (bytes.len() + 1);
        let mut mutated = bytes[..cut].to_vec();
        mutated.extend_from_slice(&bytes[splice..]);
        let out = decode_all(format, &mutated, &cuts, false);
        // Feed whatever came out to a conditioner: a valid heave is always sane.
        let p = MruParams::default();
        let mut c = Conditioner::new(&p).unwrap();
        for (i, o) in out.into_iter().enumerate() {
            let t = i as f64 * 0.01;
            match o {
                Decoded::Sample(s) => {
                    let h = c.sample(t, s);
                    if h.valid {
                        prop_assert!(h.heave.z.abs() <= p.max_heave && h.heave.rate.is_finite() && h.heave.accel.is_finite());
                    }
                }
                Decoded::Error(e) => c.bad_frame(t, e),
                Decoded::Ignored(_) => c.ignored(t),
            }
        }
    }

    #[test]
    fn encodings_round_trip(heave in -99.0f64..99.0, roll in -1.5f64..1.5, pitch in -1.5f64..1.5,
                            status in prop::sample::select(b"UGHFughf".to_vec())) {
        let t = Tss1 { horizontal_accel: 1.0, vertical_accel: -3.0, heave, status, roll, pitch };
        let back = tss1::parse(tss1::encode(&t).unwrap().as_bytes()).unwrap();
        prop_assert!((back.heave - heave).abs() <= 0.005 + 1e-9);
        prop_assert!((back.roll - roll).abs() <= 0.005f64.to_radians() + 1e-9);
        let a = Psxn::Attitude { roll, pitch, heading: 2.0, heave };
        let psxn::Sentence::Psxn(Psxn::Attitude { heave: h, .. }) = psxn::parse(psxn::encode(&a).as_bytes()).unwrap() else {
            panic!("not an attitude sentence");
        };
        prop_assert!((h - heave).abs() <= 0.0005 + 1e-9);
        let k = Kmb { version: 1, heave_down: -heave as f32, roll: roll.to_degrees() as f32, ..Kmb::default() };
        let s = kmb::parse(&kmb::encode(&k)).unwrap().to_sample().unwrap();
        prop_assert!((s.heave - heave).abs() < 1e-5 * heave.abs().max(1.0));
    }

    #[test]
    fn the_conditioner_never_passes_bad_values(values in proptest::collection::vec(
            (prop_oneof![any::<f64>(), -30.0f64..30.0], prop_oneof![any::<f64>(), -1.0f64..1.0],
             proptest::option::of(any::<f64>()), proptest::option::of(-5.0f64..5.0), 0u8..3, 0.0f64..0.5), 1..200)) {
        let p = MruParams::default();
        let mut c = Conditioner::new(&p).unwrap();
        let mut t = 0.0;
        for (heave, roll, rate, accel, q, dt) in values {
            t += dt;
            let quality = [Quality::Normal, Quality::Reduced, Quality::Invalid][q as usize];
            let s = MruSample { heave, roll, heave_rate: rate, heave_accel: accel, heave_quality: quality, ..MruSample::default() };
            let out = c.sample(t, s);
            if out.valid {
                prop_assert!(quality != Quality::Invalid);
                prop_assert!(heave.abs() <= p.max_heave && roll.abs() <= p.max_angle);
                prop_assert!(out.heave.z.is_finite() && out.heave.rate.is_finite() && out.heave.accel.is_finite());
                prop_assert!(out.heave.rate.abs() <= p.max_heave_rate || rate.is_none());
            }
            if let Some(w) = c.watchdog(t + 1.0) {
                prop_assert!(!w.valid);
            }
        }
    }
}
