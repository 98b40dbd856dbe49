"""ahc_msgs through rclpy: the interface package builds, imports, and crosses processes.

Run with the project's venv (made by scripts/setup_ros_env.sh):

    .venv/bin/python -m pytest tests/python/test_msgs_roundtrip.py

The two-process test picks a random ROS_DOMAIN_ID in 100..200 and keeps discovery on loopback
(ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST), so it neither sees nor disturbs other ROS sessions.
"""

import json
import os
import random
import subprocess
import sys
import textwrap
import time

import pytest

try:
    import rclpy  # noqa: F401
    from rclpy.serialization import deserialize_message, serialize_message
    import ahc_msgs.msg as ahc
except ImportError as e:  # pragma: no cover - environment problem, not a test result
    pytest.fail(
        "rclpy/ahc_msgs not importable (%s): run `bash scripts/setup_ros_env.sh` and use "
        "the venv's python (.venv/bin/python -m pytest ...)" % e,
        pytrace=False,
    )

MESSAGES = [
    "Encoder",
    "HeaveState",
    "PayloadTruth",
    "RegulatorStatus",
    "RigPressures",
    "SpoolFeedback",
    "ValveCommand",
    "ValveDrive",
]

# Own topic per run: even a test run that drew the same domain id stays apart.
TOPIC = "/ahc_test/heave_state_%d_%d" % (os.getpid(), random.randint(0, 10**6))
N_WANTED = 5
MATCH_TIMEOUT_S = 20.0

# Values the publisher sends; seq is added per message.
SENT = dict(heave=1.25, heave_rate=-0.5, heave_accel=0.125, roll=0.01, pitch=-0.02,
            valid=True, source_const="SOURCE_JONSWAP", frame_id="mru", sec=12, nanosec=345)

PUBLISHER = textwrap.dedent(
    """
    import sys, time
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy, HistoryPolicy
    from ahc_msgs.msg import HeaveState
    v = {sent!r}
    rclpy.init()
    node = rclpy.create_node("ahc_test_heave_pub")
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
    pub = node.create_publisher(HeaveState, "{topic}", qos)
    deadline = time.monotonic() + {timeout}
    while pub.get_subscription_count() == 0:
        if time.monotonic() > deadline:
            print("publisher: no subscriber matched within {timeout} s", file=sys.stderr)
            sys.exit(3)
        time.sleep(0.05)
    seq = 0
    end = time.monotonic() + {timeout}
    while time.monotonic() < end:
        m = HeaveState()
        m.header.stamp.sec = v["sec"]
        m.header.stamp.nanosec = v["nanosec"]
        m.header.frame_id = v["frame_id"]
        m.seq = seq
        m.heave, m.heave_rate, m.heave_accel = v["heave"], v["heave_rate"], v["heave_accel"]
        m.roll, m.pitch, m.valid = v["roll"], v["pitch"], v["valid"]
        m.source = getattr(HeaveState, v["source_const"])
        pub.publish(m)
        seq += 1
        time.sleep(0.05)
    node.destroy_node()
    rclpy.shutdown()
    """
)

SUBSCRIBER = textwrap.dedent(
    """
    import json, sys, time
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy, HistoryPolicy
    from ahc_msgs.msg import HeaveState
    rclpy.init()
    node = rclpy.create_node("ahc_test_heave_sub")
    got = []
    def on_msg(m):
        got.append(dict(seq=m.seq, heave=m.heave, heave_rate=m.heave_rate,
                        heave_accel=m.heave_accel, roll=m.roll, pitch=m.pitch,
                        valid=m.valid, source=m.source, frame_id=m.header.frame_id,
                        sec=m.header.stamp.sec, nanosec=m.header.stamp.nanosec))
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
    node.create_subscription(HeaveState, "{topic}", on_msg, qos)
    t0 = time.monotonic()
    deadline = t0 + {timeout}
    while len(got) < {n} and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    types = dict(node.get_topic_names_and_types()).get("{topic}", [])
    print(json.dumps(dict(received=got, types=types, first_after_s=time.monotonic() - t0)))
    node.destroy_node()
    rclpy.shutdown()
    """
)


def ros_env():
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(random.randint(100, 200))
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.pop("ROS_STATIC_PEERS", None)
    env.pop("ROS_LOCALHOST_ONLY", None)
    return env


def test_every_message_imports_and_serializes():
    for name in MESSAGES:
        cls = getattr(ahc, name)
        m = cls()
        assert m.seq == 0
        m.seq = 2**64 - 1
        m.header.frame_id = "f"
        back = deserialize_message(serialize_message(m), cls)
        assert back == m, name
        fields = list(cls.get_fields_and_field_types())
        assert fields[:2] == ["header", "seq"], name


def test_constants():
    assert [ahc.HeaveState.SOURCE_NONE, ahc.HeaveState.SOURCE_TOPIC] == [0, 7]
    assert ahc.ValveDrive.FAULT_STALE == 1 and ahc.ValveDrive.FAULT_ESTOP == 4
    assert ahc.ValveDrive.UNIT_MILLIAMP == 1 and ahc.ValveDrive.VALVE_PVG120 == 1
    assert ahc.RegulatorStatus.MODE_OPEN_LOOP == 3


def test_heave_state_crosses_processes():
    env = ros_env()
    timeout = MATCH_TIMEOUT_S
    sub = subprocess.Popen(
        [sys.executable, "-c", SUBSCRIBER.format(topic=TOPIC, timeout=timeout, n=N_WANTED)],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    pub = subprocess.Popen(
        [sys.executable, "-c", PUBLISHER.format(topic=TOPIC, timeout=timeout, sent=SENT)],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        out, err = sub.communicate(timeout=timeout + 15)
    finally:
        for p in (sub, pub):
            if p.poll() is None:
                p.terminate()
                try:
                    p.wait(timeout=5)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
    pub_err = pub.stderr.read() if pub.stderr else ""
    assert sub.returncode == 0, "subscriber failed (domain %s):\n%s" % (env["ROS_DOMAIN_ID"], err)
    result = json.loads(out.strip().splitlines()[-1])
    got = result["received"]
    assert len(got) >= N_WANTED, (
        "received %d of %d HeaveState messages in %.0f s on ROS_DOMAIN_ID=%s\n"
        "subscriber stderr:\n%s\npublisher stderr:\n%s"
        % (len(got), N_WANTED, timeout, env["ROS_DOMAIN_ID"], err, pub_err)
    )
    assert result["types"] == ["ahc_msgs/msg/HeaveState"]
    seqs = [m["seq"] for m in got]
    assert seqs == sorted(seqs) and len(set(seqs)) == len(seqs), seqs
    # Reliable, keep-last 10, 20 Hz: nothing is lost once matched.
    assert seqs[-1] - seqs[0] == len(seqs) - 1, "lost messages: %s" % seqs
    for m in got:
        assert m["heave"] == SENT["heave"] and m["heave_rate"] == SENT["heave_rate"]
        assert m["heave_accel"] == SENT["heave_accel"]
        assert m["roll"] == SENT["roll"] and m["pitch"] == SENT["pitch"]
        assert m["valid"] is True
        assert m["source"] == ahc.HeaveState.SOURCE_JONSWAP
        assert (m["frame_id"], m["sec"], m["nanosec"]) == ("mru", 12, 345)
