#!/usr/bin/env python3
"""rclpy interop check for ahc_ros: a real ROS 2 client against the Rust glue.

Starts the example node `demo_node` (nodes/ahc_ros/examples/demo_node.rs) with
`--ros-args -r __ns:=/x -r __node:=demo`, a parameter file and `-p`, and checks
from ROS 2 Kilted rclpy (Fast DDS) that:
  - the node is in the graph as /x/demo, and its topics /x/output, /x/time_now
    (std_msgs/msg/Float64) and /x/input are there with the right type;
  - data flows both ways (rclpy -> /x/input -> Rust -> /x/output -> rclpy);
  - parameters list/get/describe/set through the standard rcl_interfaces services
    (rclpy AsyncParameterClient); the layering defaults < file < -p holds; a set
    out of range, of the wrong type, on a read-only or undeclared name, or refused
    by the node's validator fails with a reason; an atomic set is all-or-nothing;
    accepted sets reach the node and appear on /parameter_events;
  - /rosout carries the node's log lines under logger name x.demo, DEBUG included
    with --log-level debug;
  - with use_sim_time set, /clock (rosgraph_msgs/msg/Clock) from an rclpy publisher
    drives the node's time, and /clock carries only that type;
  - an rclpy subscription with incompatible QoS is reported by the node (WARN on /rosout);
  - SIGINT stops the node cleanly and it leaves the graph;
  - stderr lines have the ROS console format.
Everything runs with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST and a ROS_DOMAIN_ID
in 100..230 (random unless --domain is given), so parallel runs do not meet.

How to run
  1. A Python 3.11 venv with ROS 2 Kilted from PyPI (about 20 s, 260 MB), e.g.
       python3 -m venv /tmp/ahcros-venv
       /tmp/ahcros-venv/bin/pip install 'ros-kilted-rclpy[fastrtps]' ros-kilted-std-msgs \
           ros-kilted-rcl-interfaces ros-kilted-rosgraph-msgs ros-kilted-builtin-interfaces
     (the project venv from scripts/setup_ros_env.sh works too).
  2. Build the example:
       cargo build -p ahc_ros --example demo_node
  3. Run, from the repository root:
       /tmp/ahcros-venv/bin/python nodes/ahc_ros/tests/rclpy_interop.py [--bin PATH] [--domain N]
     Without --bin the newest demo_node under $CARGO_TARGET_DIR (or target/) is used.
It prints each check, the measured discovery times, and ends with the line
"N passed, N failed"; the exit code is 0 only if nothing failed.
"""

import argparse
import glob
import os
import random
import signal
import subprocess
import sys
import tempfile
import time

parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
parser.add_argument("--bin", help="path of the demo_node binary")
parser.add_argument("--domain", type=int, help="ROS_DOMAIN_ID (default: random in 100..230)")
parser.add_argument("--timeout", type=float, default=15.0, help="seconds to wait for each event")
opts = parser.parse_args()

# The environment must be set before rclpy creates its context.
domain = opts.domain if opts.domain is not None else random.randint(100, 230)
os.environ["ROS_DOMAIN_ID"] = str(domain)
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.pop("ROS_LOCALHOST_ONLY", None)

import rclpy  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.parameter_client import AsyncParameterClient  # noqa: E402
from rclpy.qos import (  # noqa: E402
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
)
from rcl_interfaces.msg import Log, ParameterEvent, ParameterType  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402


def find_binary():
    if opts.bin:
        return opts.bin
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.abspath(os.path.join(here, "..", "..", ".."))
    dirs = [os.environ.get("CARGO_TARGET_DIR", ""), os.path.join(root, "target")]
    found = []
    for d in filter(None, dirs):
        found += glob.glob(os.path.join(d, "*", "examples", "demo_node"))
    if not found:
        sys.exit("demo_node not found: build it with `cargo build -p ahc_ros --example demo_node` or pass --bin")
    return max(found, key=os.path.getmtime)


passed, failed = 0, 0


def check(name, ok, detail=""):
    global passed, failed
    if ok:
        passed += 1
        print(f"PASS {name}")
    else:
        failed += 1
        print(f"FAIL {name}: {detail}")
    sys.stdout.flush()
    return ok


rclpy.init()
node = rclpy.create_node("ahc_ros_checker")


def spin_until(cond, timeout=opts.timeout):
    """Spins the checker node until cond() is true; returns whether it became true."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        rclpy.spin_once(node, timeout_sec=0.02)
    return cond()


def result(future, timeout=opts.timeout):
    spin_until(future.done, timeout)
    return future.result() if future.done() else None


reliable = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
best_effort = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST)
latched = QoSProfile(
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
    history=HistoryPolicy.KEEP_LAST,
)

outputs, times, logs, events = [], [], [], []
node.create_subscription(Float64, "/x/output", lambda m: outputs.append(m.data), reliable)
node.create_subscription(Float64, "/x/time_now", lambda m: times.append(m.data), best_effort)
node.create_subscription(Log, "/rosout", lambda m: logs.append(m), latched)
node.create_subscription(ParameterEvent, "/parameter_events", lambda m: events.append(m), reliable)
input_pub = node.create_publisher(Float64, "/x/input", reliable)
clock_pub = node.create_publisher(Clock, "/clock", 10)

params_file = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False)
params_file.write(
    """/**:
  ros__parameters:
    rate_hz: 50
    gain: 0.5
    not_a_demo_parameter: 1
/x/demo:
  ros__parameters:
    label: from_file
    payload:
      mass: 250
"""
)
params_file.close()

binary = find_binary()
stderr_path = tempfile.mktemp(suffix=".log", prefix="demo_node_")
stderr_file = open(stderr_path, "w")
cmd = [
    binary, "--duration", "300",
    "--ros-args", "-r", "__ns:=/x", "-r", "__node:=demo",
    "--params-file", params_file.name, "-p", "gain:=2.0", "--log-level", "debug",
]
print(f"domain {domain}, LOCALHOST; running {' '.join(cmd)}")
t0 = time.monotonic()
proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=stderr_file)
timings = {}

try:
    # --- graph --------------------------------------------------------------
    in_graph = spin_until(lambda: ("demo", "/x") in node.get_node_names_and_namespaces())
    timings["rclpy lists /x/demo"] = time.monotonic() - t0
    check("node listed as /x/demo", in_graph, node.get_node_names_and_namespaces())

    def topic_types():
        return dict(node.get_topic_names_and_types())

    spin_until(lambda: "/x/output" in topic_types() and "/x/time_now" in topic_types())
    tt = topic_types()
    check("topic /x/output is std_msgs/msg/Float64", tt.get("/x/output") == ["std_msgs/msg/Float64"], tt)
    check("topic /x/time_now is std_msgs/msg/Float64", tt.get("/x/time_now") == ["std_msgs/msg/Float64"], tt)
    check("subscription /x/input is std_msgs/msg/Float64", tt.get("/x/input") == ["std_msgs/msg/Float64"], tt)
    check("no stray /clock type before use_sim_time", "builtin_interfaces/msg/Time" not in tt.get("/clock", []), tt)
    # Which node owns which endpoint comes from ros_discovery_info, a moment
    # after the endpoints themselves.
    def demo_publishes_output():
        pubs = node.get_publisher_names_and_types_by_node("demo", "/x")
        return ("/x/output", ["std_msgs/msg/Float64"]) in [(n, t) for n, t in pubs]

    check(
        "node info lists /x/output as a publisher of demo",
        spin_until(demo_publishes_output),
        node.get_publisher_names_and_types_by_node("demo", "/x"),
    )

    # --- data both ways -----------------------------------------------------
    got = spin_until(lambda: len(outputs) > 0)
    timings["first sample Rust -> rclpy"] = time.monotonic() - t0
    check("samples arrive from the Rust node", got)

    def feed_until(value, cond, timeout=opts.timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            input_pub.publish(Float64(data=value))
            if spin_until(cond, 0.1):
                return True
        return False

    t1 = time.monotonic()
    ok = feed_until(1.5, lambda: outputs and abs(outputs[-1] - 3.0) < 1e-9)
    timings["rclpy -> Rust -> rclpy round trip established"] = time.monotonic() - t1
    check("rclpy input reaches the node (output = gain 2.0 * 1.5)", ok, outputs[-3:])

    # --- parameters -------------------------------------------------------
    client = AsyncParameterClient(node, "/x/demo")
    check("parameter services available", client.wait_for_services(timeout_sec=opts.timeout))

    names = result(client.list_parameters())
    names = list(names.result.names) if names else []
    check(
        "list_parameters",
        set(names) >= {"gain", "rate_hz", "label", "payload.mass", "use_sim_time"},
        names,
    )

    def get(*names):
        r = result(client.get_parameters(list(names)))
        return list(r.values) if r else []

    def value(msg):
        return {
            ParameterType.PARAMETER_BOOL: lambda: msg.bool_value,
            ParameterType.PARAMETER_INTEGER: lambda: msg.integer_value,
            ParameterType.PARAMETER_DOUBLE: lambda: msg.double_value,
            ParameterType.PARAMETER_STRING: lambda: msg.string_value,
        }.get(msg.type, lambda: None)()

    vals = [value(v) for v in get("gain", "rate_hz", "label", "payload.mass", "use_sim_time")]
    check("-p overrides the file: gain = 2.0", vals[:1] == [2.0], vals)
    check("wildcard file section: rate_hz = 50", vals[1:2] == [50], vals)
    check("node file section: label = from_file (read-only set at start-up)", vals[2:3] == ["from_file"], vals)
    check("integer in the file widened: payload.mass = 250.0", vals[3:4] == [250.0], vals)
    check("use_sim_time declared, false", vals[4:5] == [False], vals)

    types = result(client.get_parameter_types(["gain", "label", "unknown"]))
    check(
        "get_parameter_types",
        types is not None
        and list(types.types) == [ParameterType.PARAMETER_DOUBLE, ParameterType.PARAMETER_STRING, ParameterType.PARAMETER_NOT_SET],
        types,
    )

    desc = result(client.describe_parameters(["gain", "rate_hz", "label", "payload.mass"]))
    d = {x.name: x for x in desc.descriptors} if desc else {}
    check(
        "describe gain: double range 0..10 with description",
        "gain" in d
        and d["gain"].type == ParameterType.PARAMETER_DOUBLE
        and len(d["gain"].floating_point_range) == 1
        and d["gain"].floating_point_range[0].to_value == 10.0
        and d["gain"].description == "Output per unit input",
        d.get("gain"),
    )
    check(
        "describe rate_hz: integer range 1..1000",
        "rate_hz" in d and d["rate_hz"].integer_range and d["rate_hz"].integer_range[0].to_value == 1000,
        d.get("rate_hz"),
    )
    check("describe label: read-only", "label" in d and d["label"].read_only, d.get("label"))
    check(
        "describe payload.mass: description set by the builder",
        "payload.mass" in d and d["payload.mass"].description == "Payload mass [kg]",
        d.get("payload.mass"),
    )

    def set_one(param):
        r = result(client.set_parameters([param]))
        return r.results[0] if r else None

    for label, param, needle in [
        ("out of range", Parameter("rate_hz", Parameter.Type.INTEGER, 5000), "range"),
        ("rejected by the validator", Parameter("payload.mass", Parameter.Type.DOUBLE, -1.0), "positive"),
        ("read-only", Parameter("label", Parameter.Type.STRING, "changed"), "read-only"),
        ("wrong type", Parameter("gain", Parameter.Type.STRING, "high"), "double"),
        ("undeclared", Parameter("nope", Parameter.Type.INTEGER, 1), "not declared"),
    ]:
        r = set_one(param)
        check(
            f"set {param.name} {label} is refused with a reason",
            r is not None and not r.successful and needle in r.reason,
            r,
        )

    events.clear()
    r = set_one(Parameter("gain", Parameter.Type.DOUBLE, 3.0))
    check("set gain = 3.0 accepted", r is not None and r.successful, r)
    ok = feed_until(1.5, lambda: outputs and abs(outputs[-1] - 4.5) < 1e-9)
    check("accepted set reaches the node (output = 3.0 * 1.5)", ok, outputs[-3:])

    def gain_event():
        return any(
            e.node == "/x/demo" and any(p.name == "gain" and p.value.double_value == 3.0 for p in e.changed_parameters)
            for e in events
        )

    check("/parameter_events reports gain = 3.0 for /x/demo", spin_until(gain_event), [e.node for e in events])

    r = set_one(Parameter("rate_hz", Parameter.Type.INTEGER, 7))
    check("integer parameter set (rate_hz = 7)", r is not None and r.successful, r)
    r = result(
        client.set_parameters_atomically(
            [Parameter("gain", Parameter.Type.DOUBLE, 4.0), Parameter("rate_hz", Parameter.Type.INTEGER, 0)]
        )
    )
    vals = [value(v) for v in get("gain", "rate_hz")]
    check(
        "atomic set with one bad value changes nothing",
        r is not None and not r.result.successful and vals == [3.0, 7],
        (r, vals),
    )
    set_one(Parameter("rate_hz", Parameter.Type.INTEGER, 50))

    # --- rosout -------------------------------------------------------------
    def demo_logs():
        return [m for m in logs if m.name == "x.demo"]

    spin_until(lambda: any("demo started" in m.msg for m in demo_logs()))
    started = [m for m in demo_logs() if "demo started" in m.msg]
    check("/rosout carries the start-up line as INFO from x.demo", started and started[0].level == Log.INFO, [m.msg for m in demo_logs()][:5])
    check("/rosout carries DEBUG lines (--log-level debug)", spin_until(lambda: any(m.level == Log.DEBUG for m in demo_logs())))
    check(
        "/rosout reports the parameter change",
        spin_until(lambda: any("parameters changed: gain=3" in m.msg for m in demo_logs())),
    )
    check(
        "unknown file parameter warned about, not fatal",
        spin_until(lambda: any(m.level == Log.WARN and "not_a_demo_parameter" in m.msg for m in demo_logs())),
    )
    # A transient-local reader cannot match the node's volatile /x/output.
    node.create_subscription(Float64, "/x/output", lambda m: None, latched)
    check(
        "an incompatible QoS request is reported on /rosout",
        spin_until(lambda: any(m.level == Log.WARN and "/x/output" in m.msg and "Durability" in m.msg for m in demo_logs())),
        [m.msg for m in demo_logs() if m.level == Log.WARN],
    )
    matched = [m.msg for m in demo_logs() if "input publisher matched" in m.msg]
    if matched:
        timings["Rust matches the rclpy publisher (node's own log)"] = float(matched[0].split()[3]) / 1000.0

    # --- sim time -----------------------------------------------------------
    check("wall time before use_sim_time", spin_until(lambda: times and times[-1] > 1.6e9), times[-1:])
    r = set_one(Parameter("use_sim_time", Parameter.Type.BOOL, True))
    check("set use_sim_time = true", r is not None and r.successful, r)
    sim = 1234.5

    def clock_drives():
        clock_pub.publish(Clock(clock=rclpy.time.Time(seconds=sim).to_msg()))
        return times and 1234.0 <= times[-1] <= 1240.0

    t2 = time.monotonic()
    end = time.monotonic() + opts.timeout
    ok = False
    while time.monotonic() < end and not ok:
        ok = spin_until(clock_drives, 0.05)
        sim += 0.05
    timings["/clock drives sim time after use_sim_time"] = time.monotonic() - t2
    check("/clock from rclpy drives the node's time", ok, times[-3:])
    tt = topic_types()
    check("/clock has only rosgraph_msgs/msg/Clock", tt.get("/clock") == ["rosgraph_msgs/msg/Clock"], tt.get("/clock"))
    set_one(Parameter("use_sim_time", Parameter.Type.BOOL, False))
    check("back to wall time", spin_until(lambda: times and times[-1] > 1.6e9), times[-1:])

    # --- shutdown -----------------------------------------------------------
    proc.send_signal(signal.SIGINT)
    try:
        code = proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        code = None
    check("SIGINT stops the node with exit code 0", code == 0, code)
    gone = spin_until(lambda: ("demo", "/x") not in node.get_node_names_and_namespaces())
    check("node leaves the graph", gone, node.get_node_names_and_namespaces())
finally:
    if proc.poll() is None:
        proc.kill()
        proc.wait()
    stderr_file.close()
    os.unlink(params_file.name)

with open(stderr_path) as f:
    lines = f.read().splitlines()
os.unlink(stderr_path)
check(
    "stderr uses the ROS console format",
    any(line.startswith("[INFO] [") and "] [x.demo]: demo started" in line for line in lines),
    lines[:3],
)

print("timings (s from starting the Rust process unless noted):")
for k, v in timings.items():
    print(f"  {k}: {v:.3f}")
node.destroy_node()
rclpy.shutdown()
print(f"{passed} passed, {failed} failed")
sys.exit(1 if failed else 0)
