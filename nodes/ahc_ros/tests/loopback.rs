//! Two ahc_ros nodes in one process, over DDS on loopback (no ROS needed):
//! publish/subscribe with remapped names, a parameter set through the
//! standard service, and `/clock` driving simulated time.
//!
//! Discovery is LOCALHOST on a domain derived from the process id (100..229),
//! so concurrent runs and other ROS sessions on the machine do not meet.

use ahc_ros::msg::Float64;
use ahc_ros::{qos, DdsEnv, DiscoveryRange, Node, ParamSpec, ParamValue, Range, RosArgs, Time};
use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces as rcl;
use std::time::Duration;

fn env() -> DdsEnv {
    DdsEnv {
        domain_id: 100 + (std::process::id() % 130) as u16,
        range: DiscoveryRange::Localhost,
        unsupported_static_peers: vec![],
    }
}

fn args(a: &[&str]) -> RosArgs {
    let mut v = vec!["test", "--ros-args"];
    v.extend_from_slice(a);
    RosArgs::parse(v).unwrap().0
}

async fn eventually(what: &str, mut cond: impl FnMut() -> bool) {
    let end = tokio::time::Instant::now() + Duration::from_secs(20);
    while !cond() {
        assert!(tokio::time::Instant::now() < end, "timed out waiting for {what}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_nodes_talk_over_loopback() {
    let ns = format!("/it{}", std::process::id());
    let talker = Node::builder("talker", "/ahc", &args(&["-r", &format!("__ns:={ns}"), "-r", "out:=chatter"]))
        .declare(ParamSpec::new("gain", ParamValue::Double(1.0)).range(Range::double(0.0, 5.0)))
        .validator(|m| match m.get("gain") {
            Some(ParamValue::Double(g)) if *g != 4.0 => Ok(()),
            _ => Err("gain 4.0 is unlucky".into()),
        })
        .dds_env(env())
        .build()
        .unwrap();
    let listener = Node::builder("listener", &ns, &args(&["-p", "use_sim_time:=true"])).dds_env(env()).build().unwrap();
    assert_eq!(talker.fully_qualified_name(), format!("{ns}/talker"));
    assert!(listener.clock().is_sim());

    // Relative `out` remapped to `chatter` on the talker, relative `chatter` on the listener.
    let publisher = talker.publisher::<Float64>("out", qos::command()).unwrap();
    let subscription = listener.subscription::<Float64>("chatter", qos::command()).unwrap();
    assert_eq!(publisher.topic(), format!("{ns}/chatter"));
    assert_eq!(subscription.topic(), publisher.topic());
    assert!(publisher.wait_for_subscriptions(1, Duration::from_secs(20)).await, "no match");
    assert!(subscription.wait_for_publishers(1, Duration::from_secs(20)).await);

    // Simulated time on the listener follows /clock from the talker.
    let clock = talker.clock_publisher().unwrap();
    let mut ticks = listener.clock().ticks();
    let t = Time { sec: 1000, nanosec: 500_000_000 };
    let end = tokio::time::Instant::now() + Duration::from_secs(20);
    while *ticks.borrow_and_update() != t {
        assert!(tokio::time::Instant::now() < end, "/clock never arrived");
        clock.publish(t).unwrap();
        let _ = tokio::time::timeout(Duration::from_millis(50), ticks.changed()).await;
    }
    assert_eq!(listener.now(), t);

    for i in 0..5 {
        publisher.publish(Float64 { data: i as f64 }).unwrap();
    }
    let mut got = Vec::new();
    while got.len() < 5 {
        let r =
            tokio::time::timeout(Duration::from_secs(10), subscription.recv()).await.expect("samples lost").unwrap();
        assert_eq!(r.received, t, "receive stamp is the listener's (simulated) ROS time");
        assert!(r.received_wall.sec > 1_600_000_000);
        assert!(r.source_stamp.is_some());
        got.push(r.msg.data);
    }
    assert_eq!(got, [0.0, 1.0, 2.0, 3.0, 4.0]);

    // A set request through the standard service, from the listener's ros2-client node.
    let service = ros2_client::Name::new(&talker.fully_qualified_name(), "set_parameters").unwrap();
    let client = listener
        .ros2_node()
        .create_client::<rcl::SetParametersRequest, rcl::SetParametersResponse>(
            ros2_client::ServiceMapping::Enhanced,
            &service,
            &ros2_client::ServiceTypeName::new("rcl_interfaces", "SetParameters"),
            qos::parameter_services(),
            qos::parameter_services(),
        )
        .unwrap();
    let request = |g: f64| rcl::SetParametersRequest {
        parameter: vec![raw::Parameter { name: "gain".into(), value: ros2_client::ParameterValue::Double(g).into() }],
    };
    let call = |g: f64| {
        let client = &client;
        async move {
            for _ in 0..40 {
                if let Ok(Ok(r)) =
                    tokio::time::timeout(Duration::from_millis(500), client.async_call_service(request(g))).await
                {
                    return r.results[0].clone();
                }
            }
            panic!("set_parameters never answered");
        }
    };
    let mut updates = talker.param_updates();
    let r = call(2.5).await;
    assert!(r.successful, "{}", r.reason);
    tokio::time::timeout(Duration::from_secs(5), updates.changed()).await.unwrap().unwrap();
    assert_eq!(updates.borrow_and_update()["gain"], ParamValue::Double(2.5));
    let r = call(9.0).await;
    assert!(!r.successful && r.reason.contains("range"), "{}", r.reason);
    let r = call(4.0).await;
    assert!(!r.successful && r.reason.contains("unlucky"), "{}", r.reason);
    assert_eq!(talker.param("gain"), Some(ParamValue::Double(2.5)));

    // The program's own set follows the same rules.
    let mut m = ahc_ros::ParamMap::new();
    m.insert("gain".into(), ParamValue::Double(7.0));
    assert!(talker.set_params(&m).unwrap_err().contains("range"));

    // Dropping the talker's publisher: the subscription sees no publisher.
    drop(publisher);
    eventually("publisher to go", || subscription.publisher_count() == 0).await;
}

#[test]
fn build_fails_fast_on_bad_parameters() {
    let e = Node::builder("n", "/ahc", &args(&["-p", "gain:=fast"]))
        .declare(ParamSpec::new("gain", ParamValue::Double(1.0)))
        .dds_env(env())
        .build()
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("gain") && e.contains("double"), "{e}");
    let e = Node::builder("n", "/ahc", &RosArgs::default())
        .declare(ParamSpec::new("gain", ParamValue::Double(-1.0)))
        .validator(|_| Err("never".into()))
        .dds_env(env())
        .build()
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("never"), "{e}");
    let e = Node::builder("n", "/ahc", &RosArgs::default())
        .range("nope", Range::integer(0, 1))
        .dds_env(env())
        .build()
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("nope"), "{e}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn ahc_msgs_types_with_headers() {
    let ns = format!("/msgs{}", std::process::id());
    let a = Node::builder("a", &ns, &RosArgs::default()).dds_env(env()).build().unwrap();
    let b = Node::builder("b", &ns, &RosArgs::default()).dds_env(env()).build().unwrap();
    let p = a.publisher::<ahc_msgs::Encoder>("encoder", qos::sensor_data()).unwrap();
    let s = b.subscription::<ahc_msgs::Encoder>("encoder", qos::sensor_data()).unwrap();
    assert!(p.wait_for_subscriptions(1, Duration::from_secs(20)).await);
    let msg = ahc_msgs::Encoder {
        header: a.header("drum"),
        seq: 7,
        counts: -3,
        motor_angle: 1.5,
        motor_speed: -0.25,
        hook_position: 0.125,
    };
    // Best effort: repeat until one arrives.
    let got = loop {
        p.publish(msg.clone()).unwrap();
        if let Ok(Some(r)) = tokio::time::timeout(Duration::from_millis(100), s.recv()).await {
            break r.msg;
        }
    };
    assert_eq!(got, msg);
    assert_eq!(got.header.frame_id, "drum");
    assert!(got.header.stamp.sec > 1_600_000_000);
}
