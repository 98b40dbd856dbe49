//! The suite's safety behaviour at its nodes, over DDS on a private domain:
//! the valve driver's answer to NaN, out-of-range and good commands and to
//! the emergency stop; the regulator holding position without heave.

mod common;

use ahc_msgs::{Header, RegulatorStatus, Time, ValveCommand, ValveDrive};
use ahc_ros::msg::Bool;
use ahc_ros::{DdsEnv, Node, RosArgs};
use ahc_suite::topics;
use common::{bin_dir, private_domain, repo};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

const CASE: &str = "params/load_cases/rig_500kg_heave1.yaml";

fn test_node(domain: u16) -> Node {
    let env = DdsEnv::from_lookup(|k| match k {
        "ROS_DOMAIN_ID" => Some(domain.to_string()),
        "ROS_AUTOMATIC_DISCOVERY_RANGE" => Some("LOCALHOST".into()),
        _ => None,
    })
    .unwrap();
    Node::builder("safety_test", topics::NAMESPACE, &RosArgs::default()).dds_env(env).build().unwrap()
}

/// A node process that is killed when dropped.
struct Proc(Child);

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn start(binary: &str, domain: u16) -> Proc {
    Proc(
        Command::new(bin_dir().join(binary))
            .args(["--ros-args", "--params-file", CASE])
            .current_dir(repo())
            .env("ROS_DOMAIN_ID", domain.to_string())
            .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {binary}: {e}")),
    )
}

/// A command whose stamp marks it (the driver passes the stamp on).
fn command(demand: f64, seq: u64) -> ValveCommand {
    ValveCommand {
        header: Header { stamp: Time { sec: 7, nanosec: seq as u32 }, frame_id: String::new() },
        seq,
        demand,
        ffw: demand,
        fb: 0.0,
    }
}

/// The first valve drive within a second after `send` that `answers` picks.
async fn answer(
    drives: &ahc_ros::Subscription<ValveDrive>,
    send: impl FnOnce(),
    answers: impl Fn(&ValveDrive) -> bool,
) -> ValveDrive {
    drives.drain();
    send();
    let deadline = tokio::time::Instant::now() + Duration::from_secs(1);
    loop {
        let d =
            tokio::time::timeout_at(deadline, drives.recv()).await.expect("the valve drive within 1 s").unwrap().msg;
        if answers(&d) {
            return d;
        }
    }
}

fn to(seq: u32) -> impl Fn(&ValveDrive) -> bool {
    move |d| d.header.stamp == Time { sec: 7, nanosec: seq }
}

#[test]
fn valve_driver_refuses_bad_commands_and_obeys_the_emergency_stop() {
    let domain = private_domain(1);
    let _driver = start("ahc-valve-driver", domain);
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    rt.block_on(async {
        let node = test_node(domain);
        let commands =
            node.publisher::<ValveCommand>(topics::VALVE_COMMAND.name, (topics::VALVE_COMMAND.qos)()).unwrap();
        let estop = node.publisher::<Bool>(topics::ESTOP.name, (topics::ESTOP.qos)()).unwrap();
        let drives = node.subscription::<ValveDrive>(topics::VALVE_DRIVE.name, (topics::VALVE_DRIVE.qos)()).unwrap();
        assert!(
            commands.wait_for_subscriptions(1, Duration::from_secs(20)).await,
            "the driver subscribes to valve commands"
        );
        assert!(drives.wait_for_publishers(1, Duration::from_secs(20)).await);
        let good = answer(&drives, || commands.publish(command(0.5, 0)).unwrap(), to(0)).await;
        assert_eq!((good.fault, good.signal, good.enabled), (ValveDrive::FAULT_NONE, 5.0, true), "{good:?}");
        let nan = answer(&drives, || commands.publish(command(f64::NAN, 1)).unwrap(), to(1)).await;
        assert_eq!((nan.fault, nan.signal, nan.demand), (ValveDrive::FAULT_NOT_FINITE, 0.0, 0.0), "{nan:?}");
        assert!(nan.fault_detail.contains("not finite"), "{}", nan.fault_detail);
        let far = answer(&drives, || commands.publish(command(1.7, 2)).unwrap(), to(2)).await;
        assert_eq!((far.fault, far.signal), (ValveDrive::FAULT_OUT_OF_RANGE, 0.0), "{far:?}");
        let stop =
            answer(&drives, || estop.publish(Bool { data: true }).unwrap(), |d| d.fault == ValveDrive::FAULT_ESTOP)
                .await;
        assert_eq!((stop.fault, stop.enabled, stop.signal), (ValveDrive::FAULT_ESTOP, false, 0.0), "{stop:?}");
        let still = answer(&drives, || commands.publish(command(0.5, 3)).unwrap(), to(3)).await;
        assert_eq!(still.fault, ValveDrive::FAULT_ESTOP, "latched until re-armed: {still:?}");
        estop.publish(Bool { data: false }).unwrap();
        tokio::time::sleep(Duration::from_millis(100)).await;
        let again = answer(&drives, || commands.publish(command(-0.2, 4)).unwrap(), to(4)).await;
        assert_eq!((again.fault, again.signal), (ValveDrive::FAULT_NONE, -2.0), "re-armed: {again:?}");
    });
}

#[test]
fn regulator_holds_position_while_the_heave_is_missing() {
    let domain = private_domain(2);
    let _plant = start("ahc-plant", domain);
    let _regulator = start("ahc-regulator", domain);
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    rt.block_on(async {
        let node = test_node(domain);
        let status = node
            .subscription::<RegulatorStatus>(topics::REGULATOR_STATUS.name, (topics::REGULATOR_STATUS.qos)())
            .unwrap();
        let commands =
            node.subscription::<ValveCommand>(topics::VALVE_COMMAND.name, (topics::VALVE_COMMAND.qos)()).unwrap();
        let s =
            tokio::time::timeout(Duration::from_secs(30), status.recv()).await.expect("regulator status").unwrap().msg;
        assert_eq!(s.mode, RegulatorStatus::MODE_HOLD, "{s:?}");
        assert!(!s.heave_valid && s.detail.contains("holding position"), "{s:?}");
        commands.drain();
        let c =
            tokio::time::timeout(Duration::from_secs(5), commands.recv()).await.expect("valve commands").unwrap().msg;
        assert_eq!(c.ffw, 0.0, "no feedforward without heave: {c:?}");
    });
}
