//! `ahc-mru`: publishes the suite's heave (`heave`, ahc_msgs/HeaveState) at
//! `mru.rate`: simulated from `heave.*`, or taken from `mru.input_topic`.

use ahc_core::heave::{Heave, MruSource};
use ahc_msgs::HeaveState;
use ahc_ros::{ros_error, ros_info};
use ahc_suite::convert::{heave_state, Sequence};
use ahc_suite::{shell, topics};
use std::process::ExitCode;
use std::time::Duration;

fn main() -> ExitCode {
    let rt = tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().expect("tokio runtime");
    match rt.block_on(run()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ahc-mru: {e}");
            ExitCode::from(2)
        }
    }
}

async fn run() -> Result<(), String> {
    let shell = shell::start("mru", &["mru.", "heave."], &["heave.amplitude", "heave.frequency"])?;
    let node = &shell.node;
    let mut cfg = shell.config.clone();
    let out = node.publisher::<HeaveState>(topics::HEAVE.name, (topics::HEAVE.qos)()).map_err(|e| e.to_string())?;
    let input = match cfg.mru.source {
        MruSource::Topic => Some(node.subscription::<HeaveState>(&cfg.mru.input_topic, (topics::HEAVE.qos)()).map_err(|e| e.to_string())?),
        MruSource::Simulated => None,
    };
    let mut heave = Heave::new(&cfg.heave).map_err(|e| e.to_string())?;
    let start = if cfg.sim.start_time > 0.0 { cfg.sim.start_time } else { node.now().as_secs_f64() };
    let mut seq = Sequence::default();
    let mut params = node.param_updates();
    let mut tick = tokio::time::interval(Duration::from_secs_f64(1.0 / cfg.mru.rate));
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    ros_info!(node.logger(), "heave from {:?} at {} Hz on {}", cfg.mru.source, cfg.mru.rate, out.topic());
    let shutdown = ahc_ros::shutdown_signal();
    tokio::pin!(shutdown);
    loop {
        tokio::select! {
            _ = tick.tick() => {
                let header = node.header("mru");
                let msg = match &input {
                    None => {
                        let t = header.stamp.as_secs_f64() - start;
                        heave_state(&heave.sample(t), true, source_of(&cfg.heave.kind), header, seq.next())
                    }
                    Some(sub) => match sub.latest() {
                        Some(r) => HeaveState { header, seq: seq.next(), source: HeaveState::SOURCE_TOPIC, ..r.msg },
                        None => continue,
                    },
                };
                if let Err(e) = out.publish(msg) {
                    ros_error!(node.logger(), "{e}");
                }
            }
            Ok(()) = params.changed() => {
                match shell.updated(&params.borrow_and_update()) {
                    Ok(c) => {
                        cfg = c;
                        heave = Heave::new(&cfg.heave).map_err(|e| e.to_string())?;
                    }
                    Err(e) => ros_error!(node.logger(), "{e}"),
                }
            }
            _ = &mut shutdown => break,
        }
    }
    ros_info!(node.logger(), "stopped after {} messages", seq.next());
    Ok(())
}

fn source_of(kind: &ahc_core::heave::HeaveKind) -> u8 {
    use ahc_core::heave::HeaveKind;
    match kind {
        HeaveKind::Sine => HeaveState::SOURCE_SINE,
        HeaveKind::Jonswap => HeaveState::SOURCE_JONSWAP,
        HeaveKind::None => HeaveState::SOURCE_NONE,
    }
}
