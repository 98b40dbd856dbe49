//! A live MRU on a serial port, end to end: a pseudo-terminal pair stands in
//! for the cable; TSS1 from known motion goes into its master side, and
//! ahc-mru reads the slave device by name, as it would /dev/ttyUSB0.

mod common;

use ahc_mru::emit::{frame, EmitFormat};
use common::*;
use serialport::SerialPort;
use std::io::Write;
use std::time::Duration;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn tss1_on_a_serial_port() {
    let (mut master, slave) = serialport::TTYPort::pair().expect("a pseudo-terminal pair");
    let device = slave.name().expect("the slave's device name");
    let mru = MruNode::start(&[("mru.source", "serial"), ("mru.device", &device), ("mru.baud", "115200")]);
    let probe = probe("probe_serial");
    let sub = heave_subscription(&probe, &mru, false);
    connected(&sub, &mru).await;
    let end = tokio::time::Instant::now() + Duration::from_secs(10);
    while !mru.log_text().contains("open at 115200 baud") {
        assert!(tokio::time::Instant::now() < end, "the port never opened; log:\n{}", mru.log_text());
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    tokio::time::sleep(Duration::from_millis(300)).await;
    let receiving = tokio::spawn(async move { collect(&sub, Duration::from_secs(6)).await });
    let sent = known_motion(100.0, 5.0);
    let start = std::time::Instant::now();
    for (k, (t, v)) in sent.iter().enumerate() {
        if let Some(wait) = Duration::from_secs_f64(*t).checked_sub(start.elapsed()) {
            std::thread::sleep(wait);
        }
        master.write_all(&frame(EmitFormat::Tss1, *t, v, k == 0)).unwrap();
    }
    master.flush().unwrap();
    let got = receiving.await.unwrap();
    let pairs = match_in_order(&got, &sent, (0.0051, 0.0051f64.to_radians()));
    assert!(
        pairs.len() as f64 > 0.9 * sent.len() as f64,
        "{} of {} samples; log:\n{}",
        pairs.len(),
        sent.len(),
        mru.log_text()
    );
    let valid = pairs.iter().filter(|(m, _)| m.valid).count();
    assert!(valid as f64 > 0.5 * sent.len() as f64, "valid after the 1 s settling: {valid}");
    for (m, s) in pairs.iter().filter(|(m, _)| m.valid) {
        assert!((m.heave_rate - s.centre.rate).abs() < 0.1, "rate {} vs {}", m.heave_rate, s.centre.rate);
    }
    drop(slave);
}
