//! The RustDDS side of `tests/python/test_dds_interop.py`: one small node per
//! interop property of the vendored RustDDS (nodes/vendor/README.md), driven
//! by stock rclpy (ROS 2 Kilted, Fast DDS).
//!
//! ```text
//! dds_interop params N            # N declared parameters: replies of many KB
//! dds_interop sub TOPIC           # std_msgs/Bool, reliable volatile depth 10
//! dds_interop types PREFIX        # REP-2011: PREFIX/bool (std_msgs/Bool subscription),
//!                                 # PREFIX/float (std_msgs/Float64 publisher),
//!                                 # PREFIX/string (std_msgs/String raw subscription),
//!                                 # PREFIX/encoder (ahc_msgs/Encoder publisher)
//! dds_interop pub TOPIC RATE SECS [PREFILL]
//!                                 # std_msgs/Float64 data = 1, 2, 3, ...: PREFILL samples
//!                                 # at once (before `ready`), then RATE Hz for SECS s
//!                                 # (reliable, volatile, keep last 100, WhenFull::Fail)
//! dds_interop latched TOPIC RATE  # std_msgs/Float64 data = 1, 2, 3, ... at RATE Hz,
//!                                 # latched as driver/status (reliable, transient
//!                                 # local, keep last 1)
//! ```
//! Every mode prints `ready` once its endpoints exist, and stops on SIGINT or
//! SIGTERM (`pub` also after SECS). Lines are flushed as written:
//! - `sub`: `recv <wall s> <RustDDS receive stamp s> <data>` for each sample;
//! - `pub`: `stats <written> <refused> <subscriptions>` every second and
//!   `final <written> <refused> <max write gap ms>` at the end (refused =
//!   writes after the prefill that failed with `WouldBlock`: such a sample
//!   reaches no one, so a reader sees a gap in data; max write gap = longest
//!   time between two writes); it stays one more second so that readers get
//!   the last samples;
//! - `latched`: `wrote <wall s> <data>` for each sample.
//!
//! `--ros-args` work as for any node (`-r __node:=...`).

use ahc_core::params::ParamValue;
use ahc_ros::msg::{Bool, Float64};
use ahc_ros::{qos, Node, ParamSpec, Range, RosArgs};
use std::io::Write;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

fn wall() -> f64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_secs_f64()).unwrap_or(0.0)
}

macro_rules! say {
    ($($arg:tt)*) => {{
        let mut out = std::io::stdout().lock();
        let _ = writeln!(out, $($arg)*);
        let _ = out.flush();
    }};
}

#[tokio::main]
async fn main() -> std::process::ExitCode {
    match run().await {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("dds_interop: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

async fn run() -> Result<(), Box<dyn std::error::Error>> {
    let (ros, rest) = RosArgs::from_env()?;
    let arg = |i: usize| rest.get(i + 1).map(String::as_str); // rest[0] is the program
    match arg(0) {
        Some("params") => params(&ros, arg(1).ok_or("params N")?.parse()?).await,
        Some("sub") => sub(&ros, arg(1).ok_or("sub TOPIC")?).await,
        Some("types") => types(&ros, arg(1).ok_or("types PREFIX")?).await,
        Some("pub") => {
            let usage = "pub TOPIC RATE SECS [PREFILL]";
            let prefill = arg(4).map(str::parse).transpose()?.unwrap_or(0);
            publish(&ros, arg(1).ok_or(usage)?, arg(2).ok_or(usage)?.parse()?, arg(3).ok_or(usage)?.parse()?, prefill)
                .await
        }
        Some("latched") => {
            let usage = "latched TOPIC RATE";
            latched(&ros, arg(1).ok_or(usage)?, arg(2).ok_or(usage)?.parse()?).await
        }
        _ => Err(
            "usage: dds_interop params N | sub TOPIC | types PREFIX | pub TOPIC RATE SECS [PREFILL] | latched TOPIC RATE"
                .into(),
        ),
    }
}

/// Parameter `i` of [`params`]: the test rebuilds the same names, types and
/// descriptions to check the replies.
fn param_spec(i: usize) -> ParamSpec {
    let name = format!("group_{:02}.parameter_with_a_long_name_{i:04}", i / 10);
    let description = format!("Parameter {i} of the interop node: a description long enough to count");
    match i % 3 {
        0 => ParamSpec::new(name, ParamValue::Double(i as f64 * 0.5)).range(Range::double(-1e6, 1e6)),
        1 => ParamSpec::new(name, ParamValue::Integer(i as i64)).range(Range::integer(-1_000_000, 1_000_000)),
        _ => ParamSpec::new(name, ParamValue::String(format!("value {i}"))),
    }
    .description(description)
}

async fn params(ros: &RosArgs, n: usize) -> Result<(), Box<dyn std::error::Error>> {
    let node = Node::builder("dds_interop_params", "/", ros).declare_all((0..n).map(param_spec)).build()?;
    say!("ready {} {} parameters", node.fully_qualified_name(), node.params().len());
    ahc_ros::shutdown_signal().await;
    Ok(())
}

async fn sub(ros: &RosArgs, topic: &str) -> Result<(), Box<dyn std::error::Error>> {
    let node = Node::builder("dds_interop_sub", "/", ros).build()?;
    // As rclcpp/rclpy's default QoS, what `ros2 topic pub` offers.
    let input = node.subscription::<Bool>(topic, qos::default_publisher())?;
    say!("ready {}", input.topic());
    let shutdown = ahc_ros::shutdown_signal();
    tokio::pin!(shutdown);
    loop {
        tokio::select! {
            _ = &mut shutdown => break,
            r = input.recv() => match r {
                Some(r) => say!("recv {:.6} {:.6} {}", wall(), r.received_wall.as_secs_f64(), r.msg.data),
                None => break,
            },
        }
    }
    Ok(())
}

/// One endpoint of each kind the node makes, each announcing its type hash
/// (the node does it, as for every endpoint), and `~/get_type_description`.
async fn types(ros: &RosArgs, prefix: &str) -> Result<(), Box<dyn std::error::Error>> {
    let node = Node::builder("dds_interop_types", "/", ros).build()?;
    let _bool = node.subscription::<Bool>(&format!("{prefix}/bool"), qos::default_publisher())?;
    let _float = node.publisher::<Float64>(&format!("{prefix}/float"), qos::default_publisher())?;
    let q = qos::default_publisher();
    let _string = node.raw_subscription(&format!("{prefix}/string"), "std_msgs/msg/String", &q, &|_| None)?;
    let _encoder = node.publisher::<ahc_msgs::Encoder>(&format!("{prefix}/encoder"), qos::default_publisher())?;
    say!("ready {}", node.fully_qualified_name());
    ahc_ros::shutdown_signal().await;
    Ok(())
}

async fn publish(
    ros: &RosArgs,
    topic: &str,
    rate: f64,
    secs: f64,
    prefill: u64,
) -> Result<(), Box<dyn std::error::Error>> {
    let node = Node::builder("dds_interop_pub", "/", ros).build()?;
    let output = node.publisher::<Float64>(topic, qos::command())?;
    // A writer that has run for a while (2.2 h at 1 kHz for 8 M samples).
    let started = Instant::now();
    // No reader is matched yet; a write is refused only while RustDDS's event
    // loop has not caught up with sending (the unsent backlog): retried.
    for i in 1..=prefill {
        while output.publish(Float64 { data: i as f64 }).is_err() {
            tokio::time::sleep(Duration::from_millis(1)).await;
        }
    }
    let refused_before = output.refused();
    say!("ready {} prefill {prefill} in {:.1} s", output.topic(), started.elapsed().as_secs_f64());
    let period = Duration::from_secs_f64(1.0 / rate);
    let mut tick = tokio::time::interval(period);
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Burst);
    let mut report = tokio::time::interval(Duration::from_secs(1));
    let end = tokio::time::Instant::now() + Duration::from_secs_f64(secs);
    let shutdown = ahc_ros::shutdown_signal();
    tokio::pin!(shutdown);
    let (mut written, mut max_gap, mut last) = (prefill, Duration::ZERO, Instant::now());
    loop {
        tokio::select! {
            _ = &mut shutdown => break,
            _ = tokio::time::sleep_until(end) => break,
            _ = report.tick() => say!("stats {written} {} {}", output.refused() - refused_before, output.subscription_count()),
            _ = tick.tick() => {
                written += 1;
                let t = Instant::now();
                let _ = output.publish(Float64 { data: written as f64 });
                max_gap = max_gap.max(t - last);
                last = Instant::now();
                if last - t > Duration::from_millis(5) {
                    say!("slow {written} {:.1} ms", (last - t).as_secs_f64() * 1e3);
                }
            }
        }
    }
    say!("final {written} {} {:.1}", output.refused() - refused_before, max_gap.as_secs_f64() * 1e3);
    tokio::time::sleep(Duration::from_secs(1)).await;
    Ok(())
}

/// A latched topic as the driver's status: a late joiner is owed the newest
/// sample only (nodes/vendor/README.md, `late-join-depth`).
async fn latched(ros: &RosArgs, topic: &str, rate: f64) -> Result<(), Box<dyn std::error::Error>> {
    let node = Node::builder("dds_interop_latched", "/", ros).build()?;
    let output = node.publisher::<Float64>(topic, qos::latched_status(1))?;
    say!("ready {}", output.topic());
    let mut tick = tokio::time::interval(Duration::from_secs_f64(1.0 / rate));
    let shutdown = ahc_ros::shutdown_signal();
    tokio::pin!(shutdown);
    for written in 1u64.. {
        tokio::select! {
            _ = &mut shutdown => break,
            _ = tick.tick() => {
                output.publish(Float64 { data: written as f64 })?;
                say!("wrote {:.6} {written}", wall());
            }
        }
    }
    Ok(())
}
