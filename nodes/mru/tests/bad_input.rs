//! Bad input over UDP: malformed sentences, failed checksums, values out of
//! range, a jump, frames the MRU flags invalid, truncated binary frames, and
//! silence. The node keeps running, logs each kind, counts it on
//! `/diagnostics`, and never publishes any of it as valid heave.

mod common;

use ahc_core::heave::mru::kmb::{self, Kmb};
use ahc_core::heave::mru::psxn::{self, Psxn};
use ahc_core::heave::mru::Quality;
use ahc_mru::diagnostics::DiagnosticStatus;
use ahc_mru::emit::{frame, EmitFormat};
use common::*;
use std::time::Duration;

async fn send_all(port: u16, datagrams: Vec<Vec<u8>>, period: f64) {
    let socket = tokio::net::UdpSocket::bind("127.0.0.1:0").await.unwrap();
    let start = tokio::time::Instant::now();
    for (k, d) in datagrams.iter().enumerate() {
        tokio::time::sleep_until(start + Duration::from_secs_f64(k as f64 * period)).await;
        socket.send_to(d, ("127.0.0.1", port)).await.unwrap();
    }
}

fn attitude(heave: f64, roll: f64) -> Vec<u8> {
    psxn::encode(&Psxn::Attitude { roll, pitch: 0.0, heading: 0.0, heave }).into_bytes()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_nmea_and_silence_never_pass_as_valid_heave() {
    let port = free_udp_port();
    let mut mru = MruNode::start(&[
        ("mru.source", "udp"),
        ("mru.format", "psxn"),
        ("mru.port", &port.to_string()),
        ("mru.status_period", "0.5"),
    ]);
    let probe = probe("probe_bad_nmea");
    let heave = heave_subscription(&probe, &mru, false);
    let status = diagnostics_subscription(&probe);
    connected(&heave, &mru).await;
    tokio::time::sleep(Duration::from_millis(500)).await;
    // 3 s of good motion, then 1 s of bad input between good sentences, then silence.
    let mut datagrams: Vec<Vec<u8>> =
        known_motion(100.0, 3.0).iter().enumerate().map(|(k, (t, v))| frame(EmitFormat::Psxn, *t, v, k == 0)).collect();
    let flagged = psxn::encode(&Psxn::Quality {
        horizontal: Quality::Normal,
        height: Quality::Invalid,
        heading: Quality::Normal,
        roll_pitch: Quality::Normal,
    });
    let normal = psxn::encode(&Psxn::Quality {
        horizontal: Quality::Normal,
        height: Quality::Normal,
        heading: Quality::Normal,
        roll_pitch: Quality::Normal,
    });
    for _ in 0..20 {
        datagrams.push(b"this is not NMEA\r\n".to_vec());
        datagrams.push(b"$PSXN,23,0.30,-0.97,298.57,0.13*1C\r\n".to_vec()); // checksum 1B
        datagrams.push(attitude(0.1, 95f64.to_radians())); // roll beyond 90 deg
                                                           // A 5 m jump in 10 ms; once no valid sample has come for
                                                           // mru.input_timeout, the new level is a new start (held invalid
                                                           // while the estimator settles).
        datagrams.push(attitude(5.0, 0.0));
        datagrams.push([flagged.as_bytes(), &attitude(1.5, 0.0)].concat()); // the MRU says invalid
        datagrams.push(normal.clone().into_bytes());
    }
    let receiving = tokio::spawn(async move { collect(&heave, Duration::from_secs(7)).await });
    send_all(port, datagrams, 0.01).await;
    tokio::time::sleep(Duration::from_secs(2)).await; // silence
    let got = receiving.await.unwrap();
    let last = latest_status(&status, &mru.namespace, Duration::from_secs(2)).await.expect("a status");
    assert!(mru.alive(), "bad input ended the node; log:\n{}", mru.log_text());

    for m in got.iter().filter(|m| m.valid) {
        assert!(m.heave.abs() <= 1.0 + 1e-3 && m.roll.abs() < 0.1, "bad input published valid: {m:?}");
    }
    let bad_phase_valid = got.iter().filter(|m| m.valid && (m.heave - 1.5).abs() < 1e-9).count();
    assert_eq!(bad_phase_valid, 0, "a sample flagged invalid by the MRU was published valid");
    let tail = &got[got.len().saturating_sub(20)..];
    assert!(tail.iter().all(|m| !m.valid), "after the input fell silent the heave must be invalid");

    let log = mru.log_text();
    for kind in ["malformed", "checksum", "out of range", "flags heave Invalid", "no MRU input"] {
        assert!(log.contains(kind), "no log line for {kind}:\n{log}");
    }
    for (key, at_least) in
        [("malformed", 20), ("checksum", 20), ("out_of_range", 21), ("flagged_invalid", 20), ("silent_events", 1)]
    {
        assert!(counter(&last, key) >= at_least, "{key} = {} in {last:?}", counter(&last, key));
    }
    assert_eq!(last.level, DiagnosticStatus::STALE, "{last:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn truncated_and_corrupt_kmb_frames_are_counted_not_used() {
    let port = free_udp_port();
    let mut mru = MruNode::start(&[
        ("mru.source", "udp"),
        ("mru.format", "kmb"),
        ("mru.port", &port.to_string()),
        ("mru.status_period", "0.5"),
    ]);
    let probe = probe("probe_bad_kmb");
    let heave = heave_subscription(&probe, &mru, false);
    let status = diagnostics_subscription(&probe);
    connected(&heave, &mru).await;
    tokio::time::sleep(Duration::from_millis(500)).await;
    let good = Kmb { version: 1, latitude: 63.0, longitude: 10.0, heave_down: -0.25, ..Kmb::default() };
    let mut datagrams = Vec::new();
    for k in 0..100 {
        datagrams.push(kmb::encode(&good));
        match k % 4 {
            0 => datagrams.push(kmb::encode(&good)[..100].to_vec()),
            1 => datagrams.push(kmb::encode(&Kmb { heave_down: f32::NAN, ..good })),
            2 => datagrams.push(kmb::encode(&Kmb { roll: 400.0, ..good })),
            _ => datagrams.push(b"#KMB\xff\xff garbage".to_vec()),
        }
    }
    let receiving = tokio::spawn(async move { collect(&heave, Duration::from_secs(4)).await });
    send_all(port, datagrams, 0.01).await;
    let got = receiving.await.unwrap();
    let last = latest_status(&status, &mru.namespace, Duration::from_secs(2)).await.expect("a status");
    assert!(mru.alive(), "bad frames ended the node; log:\n{}", mru.log_text());
    assert!(got.iter().filter(|m| m.valid).count() >= 90, "the good frames came through");
    assert!(got.iter().filter(|m| m.valid).all(|m| (m.heave - 0.25).abs() < 1e-6 && m.roll == 0.0));
    assert!(counter(&last, "truncated") >= 25, "{last:?}");
    assert!(counter(&last, "out_of_range") >= 50, "{last:?}");
    assert!(counter(&last, "malformed") >= 25, "{last:?}");
}
