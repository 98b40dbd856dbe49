//! A small node exercising ahc_ros end to end; `tests/rclpy_interop.py`
//! drives it from rclpy.
//!
//! ```text
//! cargo run -p ahc_ros --example demo_node -- --duration 30 \
//!     --ros-args -r __ns:=/x -r __node:=demo -p gain:=2.0 --params-file p.yaml
//! ```
//!
//! Parameters: `gain` (double, 0..=10), `rate_hz` (integer, 1..=1000),
//! `label` (string, read-only), `payload.mass` (double; the validator wants it
//! positive), `use_sim_time`.
//! Topics (relative, so under the namespace): subscribes `input`
//! (`std_msgs/msg/Float64`, command QoS); publishes `output` = gain * last
//! input and `time_now` = the node's ROS time in seconds, at `rate_hz`.

use ahc_core::params::ParamValue;
use ahc_ros::msg::Float64;
use ahc_ros::{qos, ros_debug, ros_info, ros_warn, Node, ParamSpec, Range, RosArgs, TimeExt};
use std::time::{Duration, Instant};

#[tokio::main]
async fn main() -> std::process::ExitCode {
    match run().await {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("demo_node: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

async fn run() -> Result<(), Box<dyn std::error::Error>> {
    let (ros, rest) = RosArgs::from_env()?;
    // The node's own arguments (a real shell would use clap).
    let duration = match rest.iter().position(|a| a == "--duration") {
        Some(i) => Some(Duration::from_secs_f64(rest.get(i + 1).ok_or("--duration needs seconds")?.parse()?)),
        None => None,
    };

    let started = Instant::now();
    let node = Node::builder("ahc_ros_demo", "/ahc", &ros)
        .declare(
            ParamSpec::new("gain", ParamValue::Double(1.0))
                .description("Output per unit input")
                .range(Range::double(0.0, 10.0)),
        )
        .declare(
            ParamSpec::new("rate_hz", ParamValue::Integer(20))
                .description("Publish rate")
                .range(Range::integer(1, 1000)),
        )
        .declare(ParamSpec::new("label", ParamValue::String("demo".into())).read_only())
        .declare(ParamSpec::new("payload.mass", ParamValue::Double(500.0)))
        .describe("payload.mass", "Payload mass [kg]")
        .validator(|p| match p.get("payload.mass") {
            Some(ParamValue::Double(m)) if *m > 0.0 => Ok(()),
            _ => Err("payload.mass must be positive".into()),
        })
        .build()?;
    let log = node.logger().clone();

    let output = node.publisher::<Float64>("output", qos::command())?;
    let time_now = node.publisher::<Float64>("time_now", qos::sensor_data())?;
    let input = node.subscription::<Float64>("input", qos::command())?;
    let mut updates = node.param_updates();
    ros_info!(
        log,
        "demo started as {} in {:.0} ms, domain {}, params {:?}",
        node.fully_qualified_name(),
        started.elapsed().as_secs_f64() * 1e3,
        node.domain_id(),
        node.params()
    );

    let num = |name: &str| match node.param(name) {
        Some(ParamValue::Double(d)) => d,
        Some(ParamValue::Integer(i)) => i as f64,
        _ => 0.0,
    };
    let mut gain = num("gain");
    let mut period = Duration::from_secs_f64(1.0 / num("rate_hz"));
    let mut last_input = 0.0;
    let mut saw_publisher = false;
    let mut ticks = 0u64;
    let mut tick = tokio::time::interval(period);
    let end = duration.map(|d| tokio::time::Instant::now() + d);
    let shutdown = ahc_ros::shutdown_signal();
    tokio::pin!(shutdown);
    loop {
        tokio::select! {
            _ = &mut shutdown => break,
            _ = async { match end { Some(e) => tokio::time::sleep_until(e).await, None => std::future::pending().await } } => break,
            Some(r) = input.recv() => {
                last_input = r.msg.data;
                ros_debug!(log, "input {} received at {}", r.msg.data, r.received.display());
            }
            Ok(()) = updates.changed() => {
                let p = updates.borrow_and_update().clone();
                if let Some(ParamValue::Double(g)) = p.get("gain") { gain = *g; }
                if let Some(ParamValue::Integer(r)) = p.get("rate_hz") {
                    period = Duration::from_secs_f64(1.0 / *r as f64);
                    tick = tokio::time::interval(period);
                }
                ros_info!(log, "parameters changed: gain={gain} rate_hz={:.0}", 1.0 / period.as_secs_f64());
            }
            _ = tick.tick() => {
                ticks += 1;
                if !saw_publisher && input.publisher_count() > 0 {
                    saw_publisher = true;
                    ros_info!(log, "input publisher matched {:.0} ms after start", started.elapsed().as_secs_f64() * 1e3);
                }
                if let Err(e) = output.publish(Float64 { data: gain * last_input }) {
                    ros_warn!(log, "{e}");
                }
                if let Err(e) = time_now.publish(Float64 { data: node.now().as_secs_f64() }) {
                    ros_warn!(log, "{e}");
                }
                if ticks.is_multiple_of(20) {
                    ros_info!(log, "tick {ticks}: output {} sim={} now={}", gain * last_input, node.clock().is_sim(), node.now().display());
                }
            }
        }
    }
    ros_info!(log, "demo stopping after {ticks} ticks");
    Ok(())
}
