//! `ahc-valve-driver`: turns each valve command into the valve's electrical
//! signal (`valve/drive`), and behaves as a real drive does: neutral and a
//! fault when the command is stale (older than `driver.timeout`), not finite
//! or out of range; `estop` (std_msgs/Bool) true disables the valve until a
//! false re-arms it. A watchdog re-sends the output while it is faulted.

use ahc_core::control::{DriveFault, DriveOutput, ValveDriver};
use ahc_msgs::{Header, Time, ValveCommand, ValveDrive};
use ahc_ros::msg::Bool;
use ahc_ros::{ros_error, ros_info, ros_warn, Node};
use ahc_suite::convert::{self, Sequence};
use ahc_suite::{shell, topics};
use std::process::ExitCode;
use std::time::Duration;

fn main() -> ExitCode {
    shell::main("ahc-valve-driver", run)
}

async fn run() -> Result<(), String> {
    let shell = shell::start("valve_driver", &["driver.", "valve.kind"], &["driver.timeout"])?;
    let node = &shell.node;
    let err = |e: ahc_ros::Error| e.to_string();
    let kind = shell.config.valve.kind;
    let mut driver = ValveDriver::new(kind, &shell.config.driver).map_err(|e| e.to_string())?;
    let commands =
        node.subscription::<ValveCommand>(topics::VALVE_COMMAND.name, (topics::VALVE_COMMAND.qos)()).map_err(err)?;
    let estop = node.subscription::<Bool>(topics::ESTOP.name, (topics::ESTOP.qos)()).map_err(err)?;
    let drive = node.publisher::<ValveDrive>(topics::VALVE_DRIVE.name, (topics::VALVE_DRIVE.qos)()).map_err(err)?;
    let mut watchdog = tokio::time::interval(Duration::from_secs_f64(1.0 / shell.config.driver.watchdog_rate));
    watchdog.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    let mut params = node.param_updates();
    let mut seq = Sequence::default();
    let mut command_gaps = convert::Gaps::default();
    let mut last_fault = None;
    let mut send = |out: &DriveOutput, stamp: Time, last_fault: &mut Option<DriveFault>| {
        if *last_fault != Some(out.fault) {
            match out.fault {
                DriveFault::None if last_fault.is_some() => ros_info!(node.logger(), "valve drive enabled"),
                DriveFault::None => {}
                _ => ros_warn!(node.logger(), "{}", out.detail),
            }
            *last_fault = Some(out.fault);
        }
        let header = Header { stamp, frame_id: "valve".into() };
        if let Err(e) = drive.publish(convert::valve_drive(out, kind, header, seq.next())) {
            ros_error!(node.logger(), "{e}");
        }
    };
    ros_info!(node.logger(), "valve driver up: {kind:?}, timeout {:.0} ms", shell.config.driver.timeout * 1e3);
    let shutdown = ahc_ros::shutdown_signal();
    tokio::pin!(shutdown);
    loop {
        tokio::select! {
            Some(c) = commands.recv() => {
                command_gaps.add(c.msg.seq);
                let now = secs(node);
                driver.command(now, c.msg.demand);
                // Passed on with the command's stamp (the encoder sample it answers).
                send(&driver.output(now), c.msg.header.stamp, &mut last_fault);
            }
            Some(s) = estop.recv() => {
                driver.emergency_stop(s.msg.data);
                ros_warn!(node.logger(), "emergency stop {}", if s.msg.data { "engaged" } else { "re-armed" });
                send(&driver.output(secs(node)), node.now(), &mut last_fault);
            }
            _ = watchdog.tick() => {
                let out = driver.output(secs(node));
                if out.fault != DriveFault::None {
                    send(&out, node.now(), &mut last_fault);
                }
            }
            Ok(()) = params.changed() => {
                match shell.updated(&params.borrow_and_update()) {
                    Ok(c) => driver.set_timeout(c.driver.timeout),
                    Err(e) => ros_error!(node.logger(), "{e}"),
                }
            }
            _ = &mut shutdown => break,
        }
    }
    // Leave the valve at neutral.
    driver.emergency_stop(true);
    send(&driver.output(secs(node)), node.now(), &mut last_fault);
    ros_info!(
        node.logger(),
        "stopped; valve disabled; valve commands received {}, missing {}",
        command_gaps.received,
        command_gaps.missing
    );
    Ok(())
}

fn secs(node: &Node) -> f64 {
    node.now().as_secs_f64()
}
