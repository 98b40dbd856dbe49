//! What the ahc-mru tests share: the node as a child process on its own
//! ROS domain (random in 100..230) with discovery on loopback, a probe node
//! that listens to it, free loopback ports, and the known motion.

#![allow(dead_code)]

use ahc_core::heave::VesselSample;
use ahc_mru::diagnostics::{self, DiagnosticArray, DiagnosticStatus};
use ahc_mru::emit;
use ahc_msgs::HeaveState;
use ahc_ros::{qos, DdsEnv, DiscoveryRange, Node, RosArgs, Subscription};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

/// One domain per test process, different between runs and processes.
pub fn domain_id() -> u16 {
    static ID: std::sync::OnceLock<u16> = std::sync::OnceLock::new();
    *ID.get_or_init(|| {
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().subsec_nanos();
        100 + ((std::process::id() ^ nanos) % 130) as u16
    })
}

/// A namespace of its own for each node started by this process.
pub fn namespace() -> String {
    static N: AtomicU32 = AtomicU32::new(0);
    format!("/mrutest{}_{}", std::process::id(), N.fetch_add(1, Ordering::Relaxed))
}

pub fn free_udp_port() -> u16 {
    std::net::UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

pub fn data_file(name: &str) -> String {
    format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The ahc-mru process; killed when dropped. Its log goes to a file.
pub struct MruNode {
    pub child: Child,
    pub namespace: String,
    pub log: std::path::PathBuf,
}

impl MruNode {
    /// Starts `ahc-mru --ros-args -r __ns:=<ns> -p <params>...`.
    pub fn start(params: &[(&str, &str)]) -> MruNode {
        let namespace = namespace();
        let log = std::env::temp_dir().join(format!("{}.log", namespace.trim_start_matches('/')));
        let mut args = vec!["--ros-args".to_string(), "-r".into(), format!("__ns:={namespace}")];
        for (k, v) in params {
            args.push("-p".into());
            args.push(format!("{k}:={v}"));
        }
        let out = std::fs::File::create(&log).unwrap();
        let child = Command::new(env!("CARGO_BIN_EXE_ahc-mru"))
            .args(&args)
            .env("ROS_DOMAIN_ID", domain_id().to_string())
            .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
            .stdout(out.try_clone().unwrap())
            .stderr(out)
            .stdin(Stdio::null())
            .spawn()
            .expect("ahc-mru starts");
        MruNode { child, namespace, log }
    }

    pub fn topic(&self, name: &str) -> String {
        format!("{}/{name}", self.namespace)
    }

    pub fn log_text(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }

    /// The node is still running (bad input must not end it).
    pub fn alive(&mut self) -> bool {
        matches!(self.child.try_wait(), Ok(None))
    }
}

impl Drop for MruNode {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

pub fn probe(name: &str) -> Node {
    Node::builder(name, "/", &RosArgs::default())
        .dds_env(DdsEnv { domain_id: domain_id(), range: DiscoveryRange::Localhost, unsupported_static_peers: vec![] })
        .build()
        .unwrap()
}

/// `reliable`: reliable, keep last 5000, so that a fast replay (which goes
/// as fast as DDS acknowledges) overflows no queue of the probe's.
pub fn heave_subscription(probe: &Node, mru: &MruNode, reliable: bool) -> Subscription<HeaveState> {
    use ahc_ros::ros2_client::qos::{History, Reliability, WhenFull};
    let q = if reliable {
        qos::command()
            .reliability(Reliability::Reliable { when_full: WhenFull::Fail })
            .history(History::KeepLast { depth: 5000 })
    } else {
        qos::sensor_data_depth(1000)
    };
    probe.subscription::<HeaveState>(&mru.topic("heave"), q).unwrap()
}

pub fn diagnostics_subscription(probe: &Node) -> Subscription<DiagnosticArray> {
    probe.subscription_as::<DiagnosticArray>(diagnostics::TOPIC, diagnostics::TYPE_NAME, qos::command()).unwrap()
}

/// Waits for the node's heave publisher to be discovered.
pub async fn connected(sub: &Subscription<HeaveState>, mru: &MruNode) {
    assert!(
        sub.wait_for_publishers(1, Duration::from_secs(30)).await,
        "ahc-mru never appeared; log:\n{}",
        mru.log_text()
    );
}

/// Every message that arrives within `d`.
pub async fn collect<M: Clone>(sub: &Subscription<M>, d: Duration) -> Vec<M> {
    let end = Instant::now() + d;
    let mut got = Vec::new();
    while let Some(left) = end.checked_duration_since(Instant::now()) {
        match tokio::time::timeout(left, sub.recv()).await {
            Ok(Some(r)) => got.push(r.msg),
            _ => break,
        }
    }
    got
}

/// The latest status of the node named `fqn` within `d`.
pub async fn latest_status(sub: &Subscription<DiagnosticArray>, fqn: &str, d: Duration) -> Option<DiagnosticStatus> {
    collect(sub, d).await.into_iter().flat_map(|a| a.status).rfind(|s| s.name.starts_with(fqn))
}

pub fn counter(s: &DiagnosticStatus, key: &str) -> u64 {
    s.value(key).and_then(|v| v.parse().ok()).unwrap_or_else(|| panic!("no counter {key} in {s:?}"))
}

/// The known motion sampled at `rate` Hz for `duration` s.
pub fn known_motion(rate: f64, duration: f64) -> Vec<(f64, VesselSample)> {
    let (sea, rao) = emit::test_motion();
    let mut m = emit::motion(&sea, &rao).unwrap();
    let n = (duration * rate).round() as usize;
    (0..n).map(|k| (k as f64 / rate, m.sample(k as f64 / rate))).collect()
}

/// Matches each received message, in order, to the sent sample it stands
/// for (heave, roll and pitch within `tol` m / rad); returns the pairs.
pub fn match_in_order<'a>(
    got: &'a [HeaveState],
    sent: &'a [(f64, VesselSample)],
    tol: (f64, f64),
) -> Vec<(&'a HeaveState, &'a VesselSample)> {
    let mut pairs = Vec::new();
    let mut j = 0;
    for m in got {
        let close = |s: &VesselSample| {
            (m.heave - s.centre.z).abs() <= tol.0
                && (m.roll - s.roll.value).abs() <= tol.1
                && (m.pitch - s.pitch.value).abs() <= tol.1
        };
        if let Some(k) = (j..sent.len()).take(50).find(|&k| close(&sent[k].1)) {
            pairs.push((m, &sent[k].1));
            j = k + 1;
        }
    }
    pairs
}
