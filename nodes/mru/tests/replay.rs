//! Replay: each recorded sample file through ahc-mru, paced `fast` to a
//! reliable subscriber (every sample arrives, stamped with its record time)
//! or in real time. The suite compensating a replayed heave is
//! `nodes/ahc/tests/sources.rs`.

mod common;

use ahc_msgs::HeaveState;
use common::*;
use std::time::Duration;

async fn fast_replay(params: &[(&str, &str)], name: &str, tol: (f64, f64)) {
    let mru = MruNode::start(params);
    let probe = probe(&format!("replay_{name}"));
    let sub = heave_subscription(&probe, &mru, true);
    connected(&sub, &mru).await;
    let got = collect(&sub, Duration::from_secs(15)).await;
    let sent = known_motion(50.0, 30.0);
    // Every sample and the end marker, in order, stamped 20 ms apart.
    assert_eq!(got.len(), sent.len() + 1, "{name}: log:\n{}", mru.log_text());
    assert!(got.windows(2).all(|w| w[1].seq == w[0].seq + 1));
    assert!(!got.last().unwrap().valid, "the end of the replay is marked invalid");
    let samples = &got[..sent.len()];
    let t0 = samples[0].header.stamp.as_secs_f64();
    for (m, (t, v)) in samples.iter().zip(&sent) {
        assert!((m.header.stamp.as_secs_f64() - t0 - t).abs() < 1e-6, "{name}: stamp at {t}");
        assert!((m.heave - v.centre.z).abs() <= tol.0 && (m.roll - v.roll.value).abs() <= tol.1, "{name} at {t}");
        assert_eq!(m.source, HeaveState::SOURCE_FILE_REPLAY);
    }
    assert!(samples.iter().filter(|m| m.valid).count() > sent.len() - 110, "valid after the 1 s settling");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn raw_records_replay_fast_and_complete() {
    for (format, file, tol) in [
        ("tss1", "heave2_tss1.txt", (0.0051, 0.0051f64.to_radians())),
        ("psxn", "heave2_psxn.nmea", (0.00051, 0.0051f64.to_radians())),
        ("kmb", "heave2_kmb.bin", (1e-6, 1e-6)),
    ] {
        let path = data_file(file);
        let params = [
            ("mru.source", "file"),
            ("mru.format", format),
            ("mru.file", path.as_str()),
            ("mru.pacing", "fast"),
            ("mru.rate", "50.0"),
        ];
        fast_replay(&params, format, tol).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_csv_record_replays_fast_and_complete() {
    let path = data_file("heave2.csv");
    fast_replay(&[("mru.source", "csv"), ("mru.file", path.as_str()), ("mru.pacing", "fast")], "csv", (0.6e-6, 0.6e-6))
        .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_real_time_replay_keeps_the_record_s_pace() {
    let path = data_file("heave2.csv");
    let mru = MruNode::start(&[("mru.source", "csv"), ("mru.file", path.as_str())]);
    let probe = probe("replay_rt");
    let sub = heave_subscription(&probe, &mru, false);
    connected(&sub, &mru).await;
    let got: Vec<HeaveState> = collect(&sub, Duration::from_secs(3))
        .await
        .into_iter()
        .filter(|m| m.source == HeaveState::SOURCE_FILE_REPLAY)
        .collect();
    // 50 Hz for 3 s, whatever discovery took of it.
    assert!((100..=160).contains(&got.len()), "{} samples in 3 s", got.len());
    let span = got.last().unwrap().header.stamp.as_secs_f64() - got[0].header.stamp.as_secs_f64();
    assert!((span - (got.len() - 1) as f64 * 0.02).abs() < 0.2, "stamps span {span} s");
}
