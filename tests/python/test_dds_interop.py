"""The vendored RustDDS's interop fixes (nodes/vendor/README.md) against stock ROS 2 (rclpy, Kilted,
Fast DDS). The RustDDS side is the example node nodes/ahc_ros/examples/dds_interop.rs; the ROS 2 side
is tests/python/dds_interop_peer.py, each run a fresh rclpy process.

1. test_large_parameter_replies: rclpy's parameter client lists, describes and gets the 200
   parameters of a RustDDS node (replies of 10 to 32 KB, many DATA_FRAGs each) within 5 s each.
2. test_first_sample_of_a_fresh_publisher: ten times, a fresh rclpy process does what
   `ros2 topic pub --once` does (reliable volatile std_msgs/Bool: wait for a subscription, publish
   once, exit 0.1 s later); the RustDDS subscriber gets every sample within 500 ms of the publisher's
   creation (rclpy's start-up before that is reported, not judged). rclpy also sees the REP-2011
   type hash the RustDDS subscription announces (the node announces it, as for every endpoint).
3. test_reliable_writer_never_refuses: a RustDDS publisher that has written 1.2 M samples goes on at
   1 kHz (reliable, WhenFull::Fail) while 20 rclpy readers join and leave, one killed with SIGKILL;
   the publisher refuses no write and a persistent rclpy reader sees no gap in the sequence.
4. test_type_hashes_and_type_description: REP-2011 on a node of the suite's kind. rclpy's
   get_publishers_info_by_topic / get_subscriptions_info_by_topic show a RustDDS publisher, a
   subscription, a raw subscription (the logger's kind), an ahc_msgs publisher and the node's /rosout
   under the node's name, each with the RIHS01 hash rclpy computes for its type (its own endpoints'
   hashes, and share/<pkg>/msg/<T>.json); `~/get_type_description`
   (type_description_interfaces/srv/GetTypeDescription) from rclpy answers each of those types with
   its description, referenced types and .msg sources, and refuses a type the node does not use.

Each test runs on its own free ROS_DOMAIN_ID (random in AHC_DDS_TEST_DOMAINS, default 100-229) with
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST. The example binary comes from AHC_BIN_DIR/examples, else
$CARGO_TARGET_DIR/release/examples, else target/release/examples (`cargo test --workspace --release`
builds it; or `cargo build --release -p ahc_ros --example dds_interop`).

    .venv/bin/python -m pytest -v -s tests/python/test_dds_interop.py
"""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

import binaries
from domains import free_domain

PEER = Path(__file__).resolve().parent / "dds_interop_peer.py"


def example_binary():
    return binaries.require("examples/dds_interop") / "examples" / "dds_interop"


class Domain:
    """Processes on one domain; all of them are killed when the test ends."""

    def __init__(self):
        self.id = free_domain()
        self.env = dict(os.environ)
        self.env["ROS_DOMAIN_ID"] = str(self.id)
        self.env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        for k in ("ROS_LOCALHOST_ONLY", "ROS_STATIC_PEERS"):
            self.env.pop(k, None)
        self.procs = []
        print("ROS_DOMAIN_ID=%d" % self.id)

    def start(self, args):
        p = subprocess.Popen([str(a) for a in args], env=self.env, stdin=subprocess.DEVNULL,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
        p.lines = []
        p.stderr_lines = []
        p.reader = threading.Thread(target=self._read, args=(p, p.stdout, p.lines), daemon=True)
        p.reader.start()
        threading.Thread(target=self._read, args=(p, p.stderr, p.stderr_lines), daemon=True).start()
        self.procs.append(p)
        return p

    @staticmethod
    def _read(p, stream, lines):
        for line in stream:
            lines.append((time.time(), line.rstrip("\n")))

    def rust(self, *args):
        return self.start([example_binary(), *args])

    def peer(self, *args):
        return self.start([sys.executable, PEER, *args])

    @staticmethod
    def wait_line(p, prefix, timeout, start=0, fail=True):
        """(arrival time, line) of the first line from index `start` that starts with `prefix`; None on
        timeout if not `fail`."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for t, line in p.lines[start:]:
                if line.startswith(prefix):
                    return t, line
            if p.poll() is not None and not p.reader.is_alive():
                break
            time.sleep(0.005)
        if not fail:
            return None
        pytest.fail("expected a line `%s...` within %.0f s from %s; stdout:\n%s\nstderr:\n%s"
                    % (prefix, timeout, p.args, tail(p.lines), tail(p.stderr_lines)), pytrace=False)

    @staticmethod
    def result(p, timeout):
        """The JSON line a peer prints before it exits."""
        try:
            p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
        p.reader.join(timeout=5)
        for _, line in reversed(p.lines):
            if line.startswith("{"):
                return json.loads(line)
        pytest.fail("%s printed no result (exit %s); stdout:\n%s\nstderr:\n%s"
                    % (p.args, p.returncode, tail(p.lines), tail(p.stderr_lines)), pytrace=False)

    def stop(self, p, timeout=10):
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
            try:
                p.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        p.reader.join(timeout=5)

    def close(self):
        for p in self.procs:
            if p.poll() is None:
                try:
                    os.killpg(p.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                p.wait()


def tail(lines, n=20):
    return "\n".join(l for _, l in lines[-n:])


@pytest.fixture
def domain():
    d = Domain()
    yield d
    d.close()


# ---------------------------------------------------------------------------------------------
# 1. Service replies of many DATA_FRAGs

N_PARAMS = 200
REPLY_TIMEOUT = 5.0


def expected_param(i):
    """The parameters of `dds_interop params` (param_spec in dds_interop.rs)."""
    name = "group_%02d.parameter_with_a_long_name_%04d" % (i // 10, i)
    description = "Parameter %d of the interop node: a description long enough to count" % i
    kind = i % 3
    if kind == 0:
        return name, 3, i * 0.5, description, [], [(-1e6, 1e6)]  # PARAMETER_DOUBLE
    if kind == 1:
        return name, 2, i, description, [(-1_000_000, 1_000_000)], []  # PARAMETER_INTEGER
    return name, 4, "value %d" % i, description, [], []  # PARAMETER_STRING


def test_large_parameter_replies(domain):
    node = domain.rust("params", N_PARAMS)
    domain.wait_line(node, "ready", 20)
    t = time.monotonic()
    r = domain.result(domain.peer("params", "/dds_interop_params", REPLY_TIMEOUT), 60)
    took = time.monotonic() - t
    print("parameter client: services %s; list %s s (%s B), describe %s s (%s B), get %s s (%s B); %.1f s in all"
          % (r.get("services"), fmt(r.get("list_s")), r.get("list_bytes"), fmt(r.get("describe_s")),
             r.get("describe_bytes"), fmt(r.get("get_s")), r.get("get_bytes"), took))
    assert r["services"], "rclpy: the parameter services of /dds_interop_params did not appear within 10 s"
    expected = [expected_param(i) for i in range(N_PARAMS)]
    want = sorted([e[0] for e in expected] + ["use_sim_time"])
    assert "names" in r, "list_parameters: no reply within %.0f s (a reply of many DATA_FRAGs lost?)" % REPLY_TIMEOUT
    assert sorted(r["names"]) == want, "list_parameters: expected %d names, got %d: %s" % (
        len(want), len(r["names"]), sorted(set(want) ^ set(r["names"]))[:5])
    for what in ("list", "describe", "get"):
        assert r.get(what + "_s") is not None and r[what + "_s"] < REPLY_TIMEOUT, (
            "%s_parameters: expected a reply within %.0f s, saw %s" % (what, REPLY_TIMEOUT, r.get(what + "_s")))
    assert "descriptors" in r and "values" in r, "describe/get_parameters: no reply: %s" % sorted(r)
    by_name = {d["name"]: d for d in r["descriptors"]}
    values = dict(zip(r["names"], r["values"]))
    for name, ptype, value, description, irange, frange in expected:
        d = by_name.get(name)
        assert d is not None, "describe_parameters: no descriptor for %s" % name
        got = (d["type"], d["description"], [tuple(x) for x in d["integer_range"]],
               [tuple(x) for x in d["floating_point_range"]])
        assert got == (ptype, description, irange, frange), "describe %s: expected %s, got %s" % (
            name, (ptype, description, irange, frange), got)
        assert values[name] == value, "get %s: expected %r, got %r" % (name, value, values[name])
    assert min(r["list_bytes"], r["describe_bytes"], r["get_bytes"]) > 4000, "replies smaller than intended"


def fmt(x):
    return "%.3f" % x if isinstance(x, float) else str(x)


# ---------------------------------------------------------------------------------------------
# 2. A fresh publisher's first sample

N_PUBLISHERS = 10
FIRST_SAMPLE_DEADLINE = 0.500
LOST_AFTER = 5.0  # s after the publisher's exit: it is gone, nobody can repair the sample any more


def rosidl_type_hash(type_name):
    """The RIHS01 hash rosidl wrote for `pkg/msg/Name` into the ROS installation (the venv)."""
    pkg, rest = type_name.split("/", 1)
    desc = Path(sys.prefix) / "share" / pkg / (rest + ".json")
    hashes = json.loads(desc.read_text())["type_hashes"]
    return next(h["hash_string"] for h in hashes if h["type_name"] == type_name)


def bool_type_hash():
    return rosidl_type_hash("std_msgs/msg/Bool")


def test_first_sample_of_a_fresh_publisher(domain):
    topic = "/dds_interop/estop"
    want_hash = bool_type_hash()
    sub = domain.rust("sub", topic)
    domain.wait_line(sub, "ready", 20)
    time.sleep(0.5)
    rows = []
    for i in range(N_PUBLISHERS):
        n0 = len(sub.lines)
        t_spawn = time.time()
        peer = domain.peer("pubonce", topic, *(["hash"] if i == 0 else []))
        r = domain.result(peer, 30)
        assert r.get("matched"), "publisher %d: no subscription matched within 10 s: %s" % (i, r)
        got = domain.wait_line(sub, "recv", LOST_AFTER, start=n0, fail=False)
        rows.append(dict(spawn=t_spawn, **r, recv=float(got[1].split()[1]) if got else None))
        time.sleep(0.2)
    print("fresh rclpy publisher -> RustDDS subscriber, ms (python start-up = process start to publisher "
          "created; latency = publisher created to the sample in the RustDDS node):")
    print(" run  start-up  matched  published  received  | publish->receive  spawn->receive")
    for i, r in enumerate(rows):
        ms = lambda a, b: "%.0f" % ((r[b] - r[a]) * 1e3) if r[b] is not None else "lost"  # noqa: E731
        print(" %3d  %8s  %7s  %9s  %8s  | %16s  %14s" % (
            i, ms("spawn", "ready"), ms("ready", "matched"), ms("ready", "published"), ms("ready", "recv"),
            ms("published", "recv"), ms("spawn", "recv")))
    lat = sorted((r["recv"] - r["ready"]) for r in rows if r["recv"] is not None)
    if lat:
        print("latency (publisher created -> received): min %.0f, median %.0f, max %.0f ms; %d of %d lost" % (
            lat[0] * 1e3, lat[len(lat) // 2] * 1e3, lat[-1] * 1e3, len(rows) - len(lat), len(rows)))
    seen_hash = rows[0]["subscription_type_hashes"]
    print("type hash rclpy sees on the RustDDS subscription: %s" % seen_hash)
    assert seen_hash == [want_hash], (
        "REP-2011: expected rclpy to see the type hash %s on the RustDDS subscription, saw %s" % (want_hash, seen_hash))
    late = [(i, "lost" if r["recv"] is None else "%.0f ms" % ((r["recv"] - r["ready"]) * 1e3))
            for i, r in enumerate(rows) if r["recv"] is None or r["recv"] - r["ready"] > FIRST_SAMPLE_DEADLINE]
    assert not late, "expected every first sample within %.0f ms of the publisher's creation, late: %s" % (
        FIRST_SAMPLE_DEADLINE * 1e3, ", ".join("run %d %s" % x for x in late))


# ---------------------------------------------------------------------------------------------
# 3. A reliable writer and readers that come, go and die

PREFILL = 1_200_000  # more than ahc_ros's send window (qos::RELIABLE_SEND_WINDOW, 2^20)
RATE = 1000
N_READERS = 20
KILLED = 2  # the third reader is killed with SIGKILL
AFTER_KILL = 12.0  # s: RustDDS's default window (8192) would fill 8.2 s after the kill


def test_reliable_writer_never_refuses(domain):
    topic = "/dds_interop/seq"
    t0 = time.monotonic()
    pub = domain.rust("pub", topic, RATE, 120, PREFILL)
    domain.wait_line(pub, "ready", 60)
    t_ready = time.monotonic()
    persistent = domain.peer("reader", topic, 10000, 10**9, 120, 3.0)
    domain.wait_line(persistent, "first", 30)
    t_kill = None
    readers = []
    i = 0
    while i < N_READERS or any(p.poll() is None for p, _ in readers):
        running = [p for p, _ in readers if p.poll() is None]
        if i < N_READERS and len(running) < 2:
            killed = i == KILLED
            p = domain.peer("reader", topic, 10, 10**9 if killed else 50, 30, 5.0)
            readers.append((p, killed))
            i += 1
            if killed:
                domain.wait_line(p, "first", 30)
                os.killpg(p.pid, signal.SIGKILL)
                t_kill = time.monotonic()
        time.sleep(0.05)
        assert time.monotonic() - t0 < 90, "readers did not finish within 90 s"
    while time.monotonic() - t_kill < AFTER_KILL:
        time.sleep(0.1)
    t_stop = time.monotonic()
    domain.stop(pub)
    p_res = domain.result(persistent, 30)
    final = next((l for _, l in reversed(pub.lines) if l.startswith("final")), None)
    assert final is not None, "publisher: no `final` line; stdout:\n%s\nstderr:\n%s" % (
        tail(pub.lines), tail(pub.stderr_lines))
    written, refused, max_gap = final.split()[1:]
    written, refused, max_gap = int(written), int(refused), float(max_gap)
    results = [(domain.result(p, 30) if not killed else None) for p, killed in readers]
    got = [r["n"] for r in results if r is not None]
    joins = [r["first_at"] - r["ready"] for r in results if r is not None and r["first_at"]]
    print("publisher: prefill %d samples (%.1f s), then %d Hz for %.1f s: %d written, %d refused, longest "
          "interval between writes %.1f ms" % (PREFILL, t_ready - t0, RATE, t_stop - t_ready, written, refused,
                                              max_gap))
    print("readers: %d joined and left (one killed with SIGKILL %.1f s before the end), samples each %d..%d, "
          "subscription to first sample %.0f..%.0f ms" % (len(readers), t_stop - t_kill, min(got), max(got),
                                                          min(joins) * 1e3, max(joins) * 1e3))
    print("persistent reader: %d samples %s..%s, %d gaps %s" % (p_res["n"], p_res["first"], p_res["last"],
                                                                p_res["n_gaps"], p_res["gaps"]))
    assert refused == 0, "publisher: expected no refused (WouldBlock) write, saw %d of %d" % (refused, written)
    assert p_res["n_gaps"] == 0, "persistent reader: expected no gap in the sequence, saw %d: %s" % (
        p_res["n_gaps"], p_res["gaps"])
    assert p_res["last"] is not None and p_res["last"] >= written - 100 and p_res["n"] > 0.9 * RATE * (
        t_stop - t_ready - 5), "persistent reader: received %s..%s (%d) of %d written" % (
        p_res["first"], p_res["last"], p_res["n"], written)
    short = [(k, r) for k, r in enumerate(results) if r is not None and r["n"] < 50]
    assert not short, "readers that did not get their 50 samples: %s" % short


# ---------------------------------------------------------------------------------------------
# 4. REP-2011: type hashes on every endpoint, ~/get_type_description

TYPES_NODE = "/dds_interop_types"
TYPES = dict(bool="std_msgs/msg/Bool", float="std_msgs/msg/Float64", string="std_msgs/msg/String",
             encoder="ahc_msgs/msg/Encoder", rosout="rcl_interfaces/msg/Log")
# A line of each .msg, its fields, and the types it refers to (rcl lists them sorted by name).
SOURCE = dict(bool="bool data", float="float64 data", string="string data", encoder="float64 hook_position",
              rosout="string msg")
FIELDS = dict(bool=["data"], float=["data"], string=["data"],
              encoder=["header", "seq", "counts", "motor_angle", "motor_speed", "hook_position"],
              rosout=["stamp", "level", "name", "msg", "file", "function", "line"])
REFERENCED = dict(encoder=["builtin_interfaces/msg/Time", "std_msgs/msg/Header"],
                  rosout=["builtin_interfaces/msg/Time"])


def test_type_hashes_and_type_description(domain):
    prefix = "/dds_interop/types"
    node = domain.rust("types", prefix)
    domain.wait_line(node, "ready", 20)
    r = domain.result(domain.peer("types", TYPES_NODE, prefix, 15.0), 90)
    g = r["graph"]
    print("graph after %.1f s:" % r["graph_s"])
    for k in TYPES:
        print("  %s: RustDDS %s; rclpy's own %s" % (k, g[k], g["own_" + k]))
    for k, type_name in TYPES.items():
        want = rosidl_type_hash(type_name)
        topic = "/rosout" if k == "rosout" else "%s/%s" % (prefix, k)
        assert [e["hash"] for e in g["own_" + k]] == [want], (
            "%s: rclpy's own endpoint has hash %s, share/.../%s.json says %s" % (topic, g["own_" + k], type_name, want))
        assert g[k] == [dict(node=TYPES_NODE, type=type_name, hash=want)], (
            "%s: expected rclpy to see one endpoint of %s with %s hash %s, saw %s" % (
                topic, TYPES_NODE, type_name, want, g[k]))
    assert r["service"], "%s/get_type_description did not appear within 15 s" % TYPES_NODE
    replies = r["replies"]
    for k, q in sorted(replies.items()):
        print("  get_type_description %s: %s" % (k, "no reply" if q is None else "%.3f s, successful %s %r, %s %s, "
              "referenced %s, %d source(s)" % (q["s"], q["successful"], q["failure_reason"], q["type_name"],
                                               q["fields"], q["referenced"], len(q["sources"]))))
    for k, type_name in TYPES.items():
        q = replies.get(k)
        assert q is not None, "get_type_description(%s): no reply within 15 s" % type_name
        want = (True, type_name, FIELDS[k], REFERENCED.get(k, []))
        assert (q["successful"], q["type_name"], q["fields"], q["referenced"]) == want, (
            "get_type_description(%s): expected (successful, type, fields, referenced) %s, got %s" % (
                type_name, want, q))
        sources = {s[0]: s for s in q["sources"]}
        assert sorted(sources) == sorted([type_name] + REFERENCED.get(k, [])), (
            "get_type_description(%s): expected the sources of it and its references, got %s" % (
                type_name, sorted(sources)))
        assert sources[type_name][1] == "msg" and SOURCE[k] in sources[type_name][2], (
            "get_type_description(%s): expected its .msg source, got %s" % (type_name, sources[type_name]))
    unused = replies.get("unused")
    assert unused is not None and not unused["successful"] and unused["failure_reason"], (
        "get_type_description(std_msgs/msg/Header), a type the node does not use: expected a failure, got %s"
        % unused)


# ---------------------------------------------------------------------------------------------
# 5. A late joiner of a latched topic is handed the newest sample, not the writer's backlog

LATCHED_RATE = 10.0  # Hz, as the driver's status
LATE_JOINERS = 3


def test_late_joiner_gets_the_newest_sample_only(domain):
    """A latched topic (keep last 1, as driver/status) owes a late joiner one sample: the newest.
    RustDDS 0.15.1 sent it every sample still kept for repair (seconds of them), oldest first, so
    a KEEP_LAST 1 reader (the e-stop peer) could take a stale status first (late-join-depth)."""
    topic = "/dds_interop/latched"
    node = domain.rust("latched", topic, LATCHED_RATE)
    domain.wait_line(node, "ready", 20)
    time.sleep(2.0)
    for i in range(LATE_JOINERS):
        r = domain.result(domain.peer("latejoin", topic, 1.5), 60)
        wrote = [(float(line.split()[1]), int(line.split()[2])) for _, line in node.lines if line.startswith("wrote")]
        newest_before = max((d for t, d in wrote if t < r["created"]), default=0)
        got = [d for _, d in r["got"]]
        print("late joiner %d: newest sample at its creation %d, received %s" % (i, newest_before, got))
        assert got, "late joiner %d received nothing in 1.5 s" % i
        stale = [d for d in got if d < newest_before]
        assert not stale, "late joiner %d: handed samples older than the newest at its creation (%d): %s" % (
            i, newest_before, stale)
        assert got == list(range(got[0], got[0] + len(got))), "late joiner %d: samples out of order or missing: %s" % (
            i, got)
        time.sleep(0.7)
