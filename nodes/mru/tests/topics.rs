//! The sources that come from ROS, end to end: the vessel's
//! `nav_msgs/Odometry` (from a Rust publisher and from rclpy, which checks
//! the Rust mirror's CDR layout, fixed `float64[36]` arrays included), another
//! node's HeaveState, and the simulated vessel with RAO and lever arm.

mod common;

use ahc_core::heave::{HeaveKind, HeaveParams, LeverArm, RaoParams, VesselMotion};
use ahc_mru::odometry::{self, Odometry};
use ahc_msgs::HeaveState;
use ahc_ros::qos;
use common::*;
use std::time::Duration;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn odometry_pose_z_is_the_heave() {
    let mru = MruNode::start(&[
        ("mru.source", "odometry"),
        ("mru.input_topic", "vessel/odom"),
        ("mru.odometry_twist", "true"),
    ]);
    let probe = probe("probe_odometry");
    let publisher =
        probe.publisher_as::<Odometry>(&mru.topic("vessel/odom"), odometry::TYPE_NAME, qos::sensor_data()).unwrap();
    let sub = heave_subscription(&probe, &mru, false);
    connected(&sub, &mru).await;
    assert!(publisher.wait_for_subscriptions(1, Duration::from_secs(30)).await);
    let sent = known_motion(50.0, 4.0);
    let receiving = tokio::spawn(async move { collect(&sub, Duration::from_secs(5)).await });
    let start = tokio::time::Instant::now();
    for (t, v) in &sent {
        tokio::time::sleep_until(start + Duration::from_secs_f64(*t)).await;
        let m = odometry::from_motion(probe.header("odom"), v.centre.z, v.roll.value, v.pitch.value, v.centre.rate);
        publisher.publish(m).unwrap();
    }
    let got: Vec<HeaveState> =
        receiving.await.unwrap().into_iter().filter(|m| m.source == HeaveState::SOURCE_TOPIC).collect();
    let pairs = match_in_order(&got, &sent, (1e-9, 1e-9));
    assert!(
        pairs.len() as f64 > 0.9 * sent.len() as f64,
        "{} of {}; log:\n{}",
        pairs.len(),
        sent.len(),
        mru.log_text()
    );
    for (m, s) in &pairs {
        assert!((m.heave_rate - s.centre.rate).abs() < 1e-9, "the twist's vertical part is the heave rate");
    }
    assert!(
        pairs.iter().filter(|(m, _)| m.valid).count() > sent.len() / 3,
        "valid once the acceleration estimate settled"
    );
}

/// The project's Python ROS environment, if it has been set up
/// (`scripts/setup_ros_env.sh`; `scripts/test.sh` does it before the Rust tests).
fn venv_python() -> Option<std::path::PathBuf> {
    let venv = std::env::var_os("AHC_VENV")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.venv"));
    let python = venv.join("bin/python");
    python.exists().then_some(python)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn odometry_from_rclpy_reads_the_same_cdr() {
    let Some(python) = venv_python() else {
        println!("no Python ROS environment (.venv): run scripts/setup_ros_env.sh for the rclpy half of this test");
        return;
    };
    let mru = MruNode::start(&[
        ("mru.source", "odometry"),
        ("mru.input_topic", "vessel/odom"),
        ("mru.odometry_twist", "true"),
    ]);
    let probe = probe("probe_rclpy_odometry");
    let sub = heave_subscription(&probe, &mru, false);
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/rclpy_odometry.py");
    let mut child = std::process::Command::new(python)
        .arg(script)
        .arg(mru.topic("vessel/odom"))
        .arg("12")
        .env("ROS_DOMAIN_ID", domain_id().to_string())
        .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        .spawn()
        .unwrap();
    connected(&sub, &mru).await;
    let got: Vec<HeaveState> = collect(&sub, Duration::from_secs(10))
        .await
        .into_iter()
        .filter(|m| m.source == HeaveState::SOURCE_TOPIC)
        .collect();
    let _ = child.kill();
    let _ = child.wait();
    // Before the first message the node publishes its (invalid) nothing.
    let got: Vec<HeaveState> = got.into_iter().skip_while(|m| m.heave == 0.0 && m.roll == 0.0).collect();
    assert!(got.len() > 50, "{} messages from rclpy's odometry; log:\n{}", got.len(), mru.log_text());
    for m in &got {
        assert!(m.heave.abs() <= 0.5 + 1e-9, "pose z {}: the layout is off", m.heave);
        assert!((m.roll - 0.05).abs() < 1e-9 && (m.pitch - 0.03).abs() < 1e-9, "roll {} pitch {}", m.roll, m.pitch);
        // The twist comes after the pose's float64[36]: right only if that has no length prefix.
        let vertical = 0.25 * 0.05f64.cos() * 0.03f64.cos();
        assert!((m.heave_rate - vertical).abs() < 1e-9, "heave rate {} vs {vertical}", m.heave_rate);
    }
    assert!(got.iter().any(|m| m.valid) && got.iter().any(|m| m.heave.abs() > 0.2));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn another_nodes_heave_state_is_republished() {
    let mru = MruNode::start(&[("mru.source", "topic"), ("mru.input_topic", "ship/heave")]);
    let probe = probe("probe_topic");
    let publisher = probe.publisher::<HeaveState>(&mru.topic("ship/heave"), qos::sensor_data()).unwrap();
    let sub = heave_subscription(&probe, &mru, false);
    connected(&sub, &mru).await;
    assert!(publisher.wait_for_subscriptions(1, Duration::from_secs(30)).await);
    let receiving = tokio::spawn(async move { collect(&sub, Duration::from_secs(3)).await });
    for k in 0..100 {
        let valid = k % 10 != 9;
        let m = HeaveState {
            header: probe.header("ship"),
            seq: k,
            heave: 0.01 * k as f64,
            heave_rate: 0.5,
            heave_accel: 0.0,
            roll: 0.01,
            pitch: -0.02,
            valid,
            source: HeaveState::SOURCE_KMB,
        };
        publisher.publish(m).unwrap();
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let got: Vec<HeaveState> =
        receiving.await.unwrap().into_iter().filter(|m| m.source == HeaveState::SOURCE_TOPIC).collect();
    assert!(got.len() > 80, "{} republished", got.len());
    for m in &got {
        let k = (m.heave / 0.01).round() as u64;
        assert_eq!(m.valid, k % 10 != 9, "validity carried over for {m:?}");
        assert!((m.heave_rate - 0.5).abs() < 1e-12 && m.roll == 0.01 && m.pitch == -0.02);
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_simulated_vessel_with_rao_and_lever_arm() {
    let start = (std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().as_secs() - 1) as f64;
    let start_s = format!("{start:.1}");
    let mru = MruNode::start(&[
        ("sim.start_time", &start_s),
        ("heave.kind", "jonswap"),
        ("mru.rao.heave_natural_period", "8.0"),
        ("mru.rao.roll_gain", "1.0"),
        ("mru.rao.pitch_gain", "0.8"),
        ("mru.rao.wave_direction", "0.7"),
        ("mru.lever_arm.x", "20.0"),
        ("mru.lever_arm.y", "-6.0"),
        ("mru.lever_arm.z", "12.0"),
    ]);
    let probe = probe("probe_simulated");
    let sub = heave_subscription(&probe, &mru, false);
    connected(&sub, &mru).await;
    let got = collect(&sub, Duration::from_secs(2)).await;
    assert!(got.len() > 150, "{} samples in 2 s at 100 Hz", got.len());
    let sea = HeaveParams { kind: HeaveKind::Jonswap, ..HeaveParams::default() };
    let rao = RaoParams {
        heave_natural_period: 8.0,
        roll_gain: 1.0,
        pitch_gain: 0.8,
        wave_direction: 0.7,
        ..RaoParams::default()
    };
    let arm = LeverArm { x: 20.0, y: -6.0, z: 12.0 };
    let mut vessel = VesselMotion::new(&sea, &rao, arm).unwrap();
    for m in &got {
        let v = vessel.sample(m.header.stamp.as_secs_f64() - start);
        assert!(m.valid && m.source == HeaveState::SOURCE_JONSWAP);
        assert!((m.heave - v.tip.z).abs() < 1e-9, "tip heave {} vs {}", m.heave, v.tip.z);
        assert!((m.roll - v.roll.value).abs() < 1e-12 && (m.pitch - v.pitch.value).abs() < 1e-12);
        assert!((m.heave_rate - v.tip.rate).abs() < 1e-6, "tip rate {} vs {}", m.heave_rate, v.tip.rate);
    }
}
