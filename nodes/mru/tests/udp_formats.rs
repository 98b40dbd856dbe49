//! Each MRU format over UDP on loopback, end to end: frames encoded from
//! known motion are sent to ahc-mru, and the heave, roll, pitch, rate and
//! validity it publishes are checked against that motion.

mod common;

use ahc_mru::emit::{frame, EmitFormat};
use common::*;
use std::time::Duration;

const RATE: f64 = 100.0;
const SECONDS: f64 = 8.0;

/// Sends the known motion in `format` to `port` in real time, one datagram a sample.
async fn send(format: EmitFormat, port: u16) -> Vec<(f64, ahc_core::heave::VesselSample)> {
    let sent = known_motion(RATE, SECONDS);
    let socket = tokio::net::UdpSocket::bind("127.0.0.1:0").await.unwrap();
    let start = tokio::time::Instant::now();
    for (k, (t, v)) in sent.iter().enumerate() {
        tokio::time::sleep_until(start + Duration::from_secs_f64(*t)).await;
        socket.send_to(&frame(format, *t, v, k == 0), ("127.0.0.1", port)).await.unwrap();
    }
    sent
}

async fn check(format: EmitFormat, name: &str, tol: (f64, f64), measured_rate: bool) {
    let port = free_udp_port();
    let mru = MruNode::start(&[
        ("mru.source", "udp"),
        ("mru.format", name),
        ("mru.port", &port.to_string()),
        ("mru.bind_address", "127.0.0.1"),
    ]);
    let probe = probe(&format!("probe_{name}"));
    let sub = heave_subscription(&probe, &mru, false);
    connected(&sub, &mru).await;
    // Let the node's reader match the probe before the motion starts.
    tokio::time::sleep(Duration::from_millis(500)).await;
    let receiving = tokio::spawn({
        let sub = sub;
        async move { collect(&sub, Duration::from_secs_f64(SECONDS + 1.0)).await }
    });
    let sent = send(format, port).await;
    let got = receiving.await.unwrap();
    let from_mru: Vec<_> = got.into_iter().filter(|m| m.source != 0 || m.valid).collect();
    let pairs = match_in_order(&from_mru, &sent, tol);
    assert!(
        pairs.len() as f64 > 0.9 * sent.len() as f64,
        "{name}: {} of {} samples came back; log:\n{}",
        pairs.len(),
        sent.len(),
        mru.log_text()
    );
    let settle = if measured_rate { 0.0 } else { 1.0 };
    let mut worst_rate: f64 = 0.0;
    for (k, (m, s)) in pairs.iter().enumerate() {
        let t = sent.iter().find(|(_, v)| std::ptr::eq(v, *s)).map(|(t, _)| *t).unwrap();
        if t > settle + 0.1 {
            assert!(m.valid, "{name}: sample at {t} s invalid");
            if k > 10 {
                worst_rate = worst_rate.max((m.heave_rate - s.centre.rate).abs());
            }
        } else if t < settle - 0.1 {
            assert!(!m.valid, "{name}: sample at {t} s valid before the estimator settled");
        }
    }
    // KMB carries the rate (f32); the others are estimated by the Kalman filter.
    let rate_tol = if measured_rate { 1e-5 } else { 0.1 };
    assert!(worst_rate < rate_tol, "{name}: heave rate off by {worst_rate} m/s");
    println!("{name}: {} of {} samples matched, worst rate error {worst_rate:.4} m/s", pairs.len(), sent.len());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn tss1_over_udp() {
    check(EmitFormat::Tss1, "tss1", (0.0051, 0.0051f64.to_radians()), false).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn psxn_over_udp() {
    check(EmitFormat::Psxn, "psxn", (0.00051, 0.0051f64.to_radians()), false).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn kmb_over_udp() {
    check(EmitFormat::Kmb, "kmb", (1e-6, 1e-6), true).await;
}
