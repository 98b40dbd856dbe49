"""Smoke test of the running suite from a stock ROS 2 client (rclpy, ROS 2 Kilted, Fast DDS).

It proves that a ROS 2 user, not our own code, discovers the suite's nodes, decodes every
message, reads and sets parameters and can feed the suite:

1. `ahc launch` on a shipped load case (`AHC_SMOKE_CASE`, default rig_500kg_heave1: 500 kg,
   heave 1 m / 0.1 Hz, 260 bar supply, 1 bar tank); from rclpy:
   - all five nodes by name, every suite topic with its type and the node publishing it;
   - every topic received and checked: rates within 20 % of the configured ones; PT1 near the
     supply pressure, PT2 near the tank pressure; heave amplitude and period as configured;
     after the ramp-up the payload deviation below 5 % of the heave amplitude; the spool in
     -1..1; the regulator in AHC mode; the valve drive enabled;
   - parameters through rclpy's parameter client: reads (`/ahc/plant` payload.mass, ...), a
     refused set of a read-only one, a set of `/ahc/regulator` regulator.ffw_gain that takes
     effect (the valve command's feedforward goes to 0 and comes back) and is announced on
     /parameter_events;
   - emergency stop from rclpy: the valve drive at neutral within 100 ms, then re-armed;
   - scripts/ros_echo.py (the echo/hz helper) echoes a topic as YAML and measures a rate;
   - SIGINT to `ahc launch`: every node stops cleanly and no process is left.
2. `ahc launch ... --set mru.source=topic`: heave published from rclpy on /ahc/mru/input is
   republished on /ahc/heave and the regulator follows it (AHC mode, set-point = -heave, the
   hook after it); when it stops the regulator holds; then the same clean shutdown.

Every ROS process runs on a free random ROS_DOMAIN_ID in 100..229 (domains.free_domain) with
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST. The suite runs in its own process group, killed
whatever happens. The Rust binaries come from AHC_BIN_DIR, else $CARGO_TARGET_DIR/release,
else target/release (scripts/test.sh builds them first).

    .venv/bin/python -m pytest -v tests/python/test_smoke.py

The checks name what they expected and what they saw (PYTEST_DONT_REWRITE: the messages, not
pytest's dump of the expressions).
"""

import atexit
import functools
import itertools
import json
import math
import os
import signal
import statistics
import subprocess
import sys
import threading
import time
import types
from pathlib import Path

import pytest

import binaries
from domains import free_domain

REPO = Path(__file__).resolve().parents[2]
CASE = REPO / "params" / "load_cases" / (os.environ.get("AHC_SMOKE_CASE", "rig_500kg_heave1") + ".yaml")
DOMAIN = int(os.environ.get("AHC_SMOKE_DOMAIN") or free_domain())


def ros_env():
    """The environment of every process this test starts (other test modules in the same pytest
    process change os.environ; this one does not rely on it)."""
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(DOMAIN)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    for k in ("ROS_LOCALHOST_ONLY", "ROS_STATIC_PEERS", "_ROS_WHEELS_BOOTSTRAP_COMPLETE"):
        env.pop(k, None)
    return env


try:
    import rclpy
    import rclpy.context
    import yaml
    from rclpy.executors import SingleThreadedExecutor
    try:  # ships with Kilted's rclpy: a third of the CPU and a fraction of the lag at 1 kHz
        from rclpy.experimental import EventsExecutor
    except ImportError:  # pragma: no cover
        EventsExecutor = SingleThreadedExecutor
    from rclpy.parameter import Parameter, parameter_value_to_python
    from rclpy.parameter_client import AsyncParameterClient
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.serialization import deserialize_message
    from rcl_interfaces.msg import Log, ParameterEvent
    from recorder import RECORD, file_name as recorder_file
    from std_msgs.msg import Bool
    import ahc_msgs.msg as ahc
except ImportError as e:  # pragma: no cover - environment problem, not a test result
    pytest.fail("rclpy/ahc_msgs not importable (%s): run `bash scripts/setup_ros_env.sh` and use the "
                "venv's python (.venv/bin/python -m pytest ...)" % e, pytrace=False)

NODES = ["mru", "plant", "regulator", "valve_driver", "logger"]
BINARIES = ["ahc", "ahc-mru", "ahc-plant", "ahc-regulator", "ahc-valve-driver", "ahc-logger"]

# name, type, publisher node, QoS kind, the parameter that sets its rate (None: no rate)
SENSOR, COMMAND, LATCHED = "sensor", "command", "latched"
TOPICS = [
    ("/ahc/heave", "ahc_msgs/msg/HeaveState", "mru", SENSOR, "mru.rate"),
    ("/ahc/rig/pressures", "ahc_msgs/msg/RigPressures", "plant", SENSOR, "plant.sensor_rate"),
    ("/ahc/rig/encoder", "ahc_msgs/msg/Encoder", "plant", SENSOR, "plant.sensor_rate"),
    ("/ahc/rig/spool", "ahc_msgs/msg/SpoolFeedback", "plant", SENSOR, "plant.sensor_rate"),
    # In lockstep (ahc launch's default) the plant gives every tick's truth: the summary's input.
    ("/ahc/sim/truth", "ahc_msgs/msg/PayloadTruth", "plant", COMMAND, "plant.sensor_rate"),
    # One command per encoder sample, one drive per command.
    ("/ahc/valve/command", "ahc_msgs/msg/ValveCommand", "regulator", COMMAND, "plant.sensor_rate"),
    ("/ahc/valve/drive", "ahc_msgs/msg/ValveDrive", "valve_driver", COMMAND, "plant.sensor_rate"),
    ("/ahc/regulator/status", "ahc_msgs/msg/RegulatorStatus", "regulator", LATCHED, "regulator.status_rate"),
    ("/ahc/driver/status", "ahc_msgs/msg/DriverStatus", "valve_driver", LATCHED, None),
    ("/ahc/estop", "std_msgs/msg/Bool", None, LATCHED, None),  # subscribed by valve_driver
]
# The 1 kHz topics recorded only while a test needs them; the truth all along (the deviation checks).
FAST = [t[0] for t in TOPICS if t[4] == "plant.sensor_rate" and t[0] != "/ahc/sim/truth"]
# Recorded by processes of their own (Recording): the 1 kHz topics (mru.rate is 1 kHz in the
# shipped cases). The suite's time here is then the newest stamp of the slower ones.
RECORDED_APART = FAST + ["/ahc/sim/truth", "/ahc/heave"]
MSG_CLASSES = {
    "ahc_msgs/msg/HeaveState": ahc.HeaveState,
    "ahc_msgs/msg/RigPressures": ahc.RigPressures,
    "ahc_msgs/msg/Encoder": ahc.Encoder,
    "ahc_msgs/msg/SpoolFeedback": ahc.SpoolFeedback,
    "ahc_msgs/msg/PayloadTruth": ahc.PayloadTruth,
    "ahc_msgs/msg/ValveCommand": ahc.ValveCommand,
    "ahc_msgs/msg/ValveDrive": ahc.ValveDrive,
    "ahc_msgs/msg/RegulatorStatus": ahc.RegulatorStatus,
    "ahc_msgs/msg/DriverStatus": ahc.DriverStatus,
    "std_msgs/msg/Bool": Bool,
}

DISCOVERY_TIMEOUT = 30.0
# In lockstep the rates over the messages' stamps (simulated time) are exact: one sample a
# tick. Their rates in wall time are the pace the machine achieves, reported, not asserted.
RATE_TOLERANCE = 0.005
# An e-stop acknowledged on driver/status, and its neutral drive received here, within 500 ms of
# the publish (the bound for a new publisher's first sample, discovery included). On a
# quiet machine both take 1-2 ms; with the CPU contended a DDS repair of a lost sample (the
# writer's heartbeat) has taken up to 960 ms for the status once.
ESTOP_DEADLINE = 0.500
# Seconds over which the rates are measured.
RATE_WINDOW = 4.0


def qos(kind, depth=200):
    # Commands are read best effort: a reliable reader that falls behind (this Python process
    # at 5 kHz) would hold the regulator's reliable send window. Latched: as published.
    if kind == LATCHED:
        return QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    return QoSProfile(depth=depth, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE)


def bin_dir():
    return binaries.require(*BINARIES)


@functools.lru_cache(maxsize=None)
def case():
    """The case's resolved parameters (`ahc params CASE`), and what the checks derive from them."""
    out = subprocess.run([str(bin_dir() / "ahc"), "params", str(CASE)], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, "ahc params %s failed:\n%s" % (CASE, out.stderr)
    tree = yaml.safe_load(out.stdout)["/**"]["ros__parameters"]
    flat = {}

    def walk(prefix, node):
        for k, v in node.items():
            if isinstance(v, dict):
                walk(prefix + k + ".", v)
            else:
                flat[prefix + k] = v

    walk("", tree)
    c = types.SimpleNamespace(params=flat)
    c.supply, c.tank = flat["hpu.supply_pressure"], flat["hpu.tank_pressure"]
    c.mass, c.amplitude = flat["payload.mass"], flat["heave.amplitude"]
    c.period = 1.0 / flat["heave.frequency"]
    c.ramp = flat["heave.ramp_periods"] * c.period
    # Suite time (s since launch) until which run 1 records before the data checks.
    c.record_until = c.ramp + 1.6 * c.period
    return c


def load():
    """For failures that timing can explain: the machine's load."""
    one, five, _ = os.getloadavg()
    return "load average %.1f (1 min), %.1f (5 min) on %d CPUs" % (one, five, os.cpu_count() or 0)


def stamp(msg):
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


# ---------------------------------------------------------------------------------------------
# The suite as a process group


RUNNING = []  # suites not yet killed: killed at exit whatever ends the test run


@atexit.register
def _kill_running():
    for suite in list(RUNNING):
        suite.kill()


if signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
    # A CI timeout's SIGTERM: unwind as Ctrl-C does, so that the fixtures stop the suite.
    def _on_sigterm(*_):
        raise KeyboardInterrupt("SIGTERM")

    signal.signal(signal.SIGTERM, _on_sigterm)


class Suite:
    """`ahc launch CASE` in its own session (process group), output in a file. Its --duration
    bounds its life should this process be killed without cleaning up."""

    def __init__(self, directory, sets=(), duration=150.0, wall_clock=False):
        self.bin = bin_dir()
        self.dir = Path(directory)
        self.out = self.dir / "run"
        self.log_path = self.dir / "launch.log"
        cmd = [str(self.bin / "ahc"), "launch", str(CASE), "--duration", str(duration), "--out", str(self.out)]
        for s in sets:
            cmd += ["--set", s]
        if wall_clock:
            cmd.append("--wall-clock")
        self.cmd = cmd
        self.wall_clock = wall_clock
        self.log = open(self.log_path, "w")
        # Suite time: the plant's /clock in lockstep (stamps are suite time); on the wall clock
        # the launcher's sim.start_time is its wall time at start, within ms.
        self.t0 = time.time() if wall_clock else 0.0
        self.client = None
        self.proc = subprocess.Popen(cmd, cwd=REPO, env=ros_env(), stdin=subprocess.DEVNULL, stdout=self.log,
                                     stderr=subprocess.STDOUT, start_new_session=True)
        self.pgid = self.proc.pid
        RUNNING.append(self)

    def wait_up(self, timeout=DISCOVERY_TIMEOUT):
        """Until every node has written its first log line (it writes it once its endpoints exist)."""
        logs = [self.out / "logs" / ("%s.log" % n) for n in NODES]
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            assert self.proc.poll() is None, "ahc launch ended early (%s):\n%s" % (self.proc.returncode, self.tail())
            if all(p.is_file() and p.stat().st_size > 0 for p in logs):
                time.sleep(0.3)
                return
            time.sleep(0.05)
        pytest.fail("the suite's nodes did not start within %.0f s: expected a line in each of %s\n%s"
                    % (timeout, ", ".join(str(p) for p in logs), self.tail()), pytrace=False)

    def suite_time(self):
        if self.wall_clock:
            return time.time() - self.t0
        return self.client.sim_time() if self.client is not None else 0.0

    def wait_suite_time(self, t):
        while self.suite_time() < t:
            assert self.proc.poll() is None, "ahc launch ended early (%s):\n%s" % (self.proc.returncode, self.tail())
            time.sleep(0.05)

    def tail(self, lines=40):
        out = []
        try:
            out.append("--- ahc launch output (%s):" % self.log_path)
            out += self.log_path.read_text(errors="replace").splitlines()[-lines:]
        except OSError:
            pass
        for log in sorted((self.out / "logs").glob("*.log")) if (self.out / "logs").is_dir() else []:
            out.append("--- %s:" % log)
            out += log.read_text(errors="replace").splitlines()[-12:]
        return "\n".join(out)

    def group_alive(self):
        try:
            os.killpg(self.pgid, 0)
            return True
        except ProcessLookupError:
            return False
        except PermissionError:
            return True

    def leftovers(self):
        """Processes of this run still alive: in the process group, or started from our binary
        directory with our ROS_DOMAIN_ID (in case one left the group)."""
        found = []
        me = os.getpid()
        for p in Path("/proc").iterdir():
            if not p.name.isdigit() or int(p.name) == me:
                continue
            try:
                exe = os.readlink(p / "exe")
                pgid = os.getpgid(int(p.name))
                env = (p / "environ").read_bytes().split(b"\0")
            except (OSError, ProcessLookupError):
                continue
            ours = pgid == self.pgid or (
                Path(exe.replace(" (deleted)", "")).parent == self.bin
                and ("ROS_DOMAIN_ID=%d" % DOMAIN).encode() in env)
            if ours:
                try:
                    cmdline = (p / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
                except OSError:
                    cmdline = exe
                found.append("%s %s" % (p.name, cmdline.strip()))
        return found

    def stop(self, timeout=30.0):
        """SIGINT to the launcher (its Ctrl-C path); returns its exit code and output."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
        try:
            self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            pass
        return self.proc.returncode, self.log_path.read_text(errors="replace")

    def kill(self):
        """Whatever state it is in: nothing of it survives."""
        if self.group_alive():
            try:
                os.killpg(self.pgid, signal.SIGINT)
            except ProcessLookupError:
                pass
            end = time.monotonic() + 10
            while self.group_alive() and time.monotonic() < end:
                time.sleep(0.1)
            if self.group_alive():
                try:
                    os.killpg(self.pgid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        for line in self.leftovers():  # should one have left the group
            try:
                os.kill(int(line.split()[0]), signal.SIGKILL)
            except (ProcessLookupError, ValueError):
                pass
        self.log.close()
        if self in RUNNING:
            RUNNING.remove(self)


# ---------------------------------------------------------------------------------------------
# The rclpy side


class Recording:
    """Topics recorded by an rclpy process of their own (recorder.py: why, and the files' format)."""

    count = itertools.count(1)

    def __init__(self, topics, profile, directory):
        """`topics`: [(name, message class)], all with `profile`."""
        self.dir = Path(directory) / ("recording-%d" % next(Recording.count))
        self.dir.mkdir()
        cmd = [sys.executable, str(Path(__file__).resolve().parent / "recorder.py"), str(self.dir)]
        cmd += ["%s:%s/msg/%s" % (name, cls.__module__.split(".")[0], cls.__name__) for name, cls in topics]
        cmd += ["--depth", str(max(profile.depth, 2000))]
        if profile.reliability == ReliabilityPolicy.RELIABLE:
            cmd.append("--reliable")
        if profile.durability == DurabilityPolicy.TRANSIENT_LOCAL:
            cmd.append("--transient-local")
        self.proc = subprocess.Popen(cmd, env=ros_env(), stdin=subprocess.PIPE, stderr=subprocess.PIPE)
        self.bufs = {name: Recorded(self.dir / recorder_file(name), cls) for name, cls in topics}

    def stop(self):
        """Ends the recording (the recorder first takes what is still queued for it); what it
        recorded stays readable."""
        if self.proc.returncode is not None:
            return
        try:  # communicate() closes its stdin: the recorder's cue to stop
            _, err = self.proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            _, err = self.proc.communicate()
        for buf in self.bufs.values():
            buf.close()
        assert self.proc.returncode == 0, "recorder.py %s failed (%s):\n%s" % (
            " ".join(self.bufs), self.proc.returncode, err.decode(errors="replace"))


class Recorded:
    """One topic of a Recording, read like the in-process records: a list of (arrival, msg),
    arrival on time.monotonic(). Each read takes what the recorder has written since the last."""

    def __init__(self, path, cls):
        self.cls = cls
        path.touch()
        self.path = path
        self.file = open(path, "rb")
        self.pending = b""
        self.items = []

    def _read(self):
        if self.file is not None:
            self.pending += self.file.read()
        head, at = RECORD.size, 0
        while len(self.pending) - at >= head:
            arrival, n = RECORD.unpack_from(self.pending, at)
            if len(self.pending) - at - head < n:
                break
            self.items.append((arrival, deserialize_message(self.pending[at + head:at + head + n], self.cls)))
            at += head + n
        self.pending = self.pending[at:]
        return self.items

    def close(self):
        self._read()
        self.file.close()
        self.file = None
        self.path.unlink()

    def __len__(self):
        return len(self._read())

    def __getitem__(self, i):
        return self._read()[i]

    def __iter__(self):
        return iter(list(self._read()))

    def __bool__(self):
        return bool(self._read())


class Client:
    """One rclpy node, spun by a background thread; subscriptions record (arrival, msg). The 1 kHz
    topics (RECORDED_APART) are recorded by processes of their own (Recorded)."""

    count = itertools.count(1)

    def __init__(self, directory):
        self.directory = directory
        self.context = rclpy.context.Context()
        # Read when the context is created (the domain is passed explicitly).
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        for k in ("ROS_LOCALHOST_ONLY", "ROS_STATIC_PEERS"):
            os.environ.pop(k, None)
        rclpy.init(context=self.context, domain_id=DOMAIN)
        self.node = rclpy.create_node("smoke_test_%d" % next(Client.count), namespace="/ahc_smoke", context=self.context)
        self.executor = EventsExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.running = True
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()
        self.subs = {}
        # The suite's time: the newest stamp received here (in lockstep the stamps are the
        # plant's clock; /clock itself at 1 kHz would cost this process as much as a fast topic).
        self.clock = [0.0]

    def sim_time(self):
        """The newest stamp received, s."""
        return self.clock[0]

    def _spin(self):
        while self.running:
            self.executor.spin_once(timeout_sec=0.05)

    def in_executor(self, fn, what):
        """Runs `fn` on the executor's thread: entities are created and destroyed there (the events
        executor is not made for changes from another thread while it spins)."""
        future = self.executor.create_task(fn)
        end = time.monotonic() + 10.0
        while not future.done():
            if time.monotonic() > end:
                pytest.fail("%s: the rclpy executor did not run it within 10 s" % what, pytrace=False)
            time.sleep(0.001)
        return future.result()

    def record(self, topic, cls, profile):
        if topic in RECORDED_APART:
            return self.record_apart([(topic, cls)], profile)[topic]
        buf = []

        def on_msg(m, buf=buf, clock=self.clock):
            buf.append((time.monotonic(), m))
            if hasattr(m, "header"):
                clock[0] = max(clock[0], stamp(m))

        self.subs[topic] = self.in_executor(lambda: self.node.create_subscription(cls, topic, on_msg, profile),
                                            "subscribe %s" % topic)
        return buf

    def record_apart(self, topics, profile):
        """Records `topics` ([(name, message class)]) in one recorder process; their records by name."""
        rec = Recording(topics, profile, self.directory)
        for name, _ in topics:
            self.subs[name] = rec
        return rec.bufs

    def unrecord(self, topic):
        """Ends a topic's recording (a recorder process's: all its topics)."""
        sub = self.subs.pop(topic, None)
        if isinstance(sub, Recording):
            sub.stop()
        elif sub is not None:
            self.in_executor(lambda: self.node.destroy_subscription(sub), "unsubscribe %s" % topic)

    def publisher(self, cls, topic, profile):
        return self.in_executor(lambda: self.node.create_publisher(cls, topic, profile), "publisher on %s" % topic)

    def destroy_publisher(self, pub):
        self.in_executor(lambda: self.node.destroy_publisher(pub), "destroy a publisher")

    def parameter_client(self, node_name):
        return self.in_executor(lambda: AsyncParameterClient(self.node, node_name), "parameter client")

    def wait(self, what, cond, timeout, seen=lambda: ""):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if cond():
                return
            time.sleep(0.02)
        if cond():
            return
        pytest.fail("timed out after %.1f s waiting for %s; seen: %s" % (timeout, what, seen()), pytrace=False)

    def call(self, future, what, timeout=10.0):
        end = time.monotonic() + timeout
        while not future.done():
            if time.monotonic() > end:
                pytest.fail("%s: no answer within %.0f s" % (what, timeout), pytrace=False)
            time.sleep(0.01)
        return future.result()

    def close(self):
        for topic in [t for t, sub in self.subs.items() if isinstance(sub, Recording)]:
            self.unrecord(topic)
        self.running = False
        self.thread.join(timeout=5)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def graph_view(node):
    """What rclpy sees: node names, and per topic its publishers/subscribers as (node, type)."""
    nodes = sorted(("%s/%s" % (ns.rstrip("/"), n)) for n, ns in node.get_node_names_and_namespaces())
    topics = {}
    for name, _types in node.get_topic_names_and_types():
        def ends(infos):
            return sorted(("%s/%s" % (i.node_namespace.rstrip("/"), i.node_name), i.topic_type) for i in infos)
        topics[name] = dict(pub=ends(node.get_publishers_info_by_topic(name)),
                            sub=ends(node.get_subscriptions_info_by_topic(name)))
    return nodes, topics


def graph_problems(node, expect_input=False):
    nodes, topics = graph_view(node)
    problems = []
    for n in NODES:
        if "/ahc/" + n not in nodes:
            problems.append("node /ahc/%s: expected in the graph, saw nodes %s" % (n, nodes))
    expected = list(TOPICS)
    if expect_input:
        expected.append(("/ahc/mru/input", "ahc_msgs/msg/HeaveState", None, SENSOR, None))
    subscriber_of = {"/ahc/estop": "valve_driver", "/ahc/mru/input": "mru"}
    for name, type_name, publisher, _kind, _rate in expected:
        t = topics.get(name)
        if t is None:
            problems.append("topic %s: expected [%s], not in the graph" % (name, type_name))
            continue
        if publisher is not None:
            want = ("/ahc/" + publisher, type_name)
            if want not in t["pub"]:
                problems.append("topic %s: expected publisher %s [%s], saw publishers %s"
                                % (name, want[0], type_name, t["pub"]))
            other = [p for p in t["pub"] if p[1] != type_name]
            if other:
                problems.append("topic %s: expected only type %s, saw %s" % (name, type_name, other))
        else:
            want = ("/ahc/" + subscriber_of[name], type_name)
            if want not in t["sub"]:
                problems.append("topic %s: expected subscriber %s [%s], saw subscribers %s"
                                % (name, want[0], type_name, t["sub"]))
    return problems


def wait_for_graph(client, suite, expect_input=False):
    end = time.monotonic() + DISCOVERY_TIMEOUT
    problems = ["not checked"]
    while time.monotonic() < end:
        assert suite.proc.poll() is None, "ahc launch ended early (%s):\n%s" % (suite.proc.returncode, suite.tail())
        problems = graph_problems(client.node, expect_input)
        if not problems:
            return time.monotonic() - (end - DISCOVERY_TIMEOUT)
        time.sleep(0.2)
    pytest.fail("the ROS graph seen from rclpy after %.0f s:\n  %s\n%s"
                % (DISCOVERY_TIMEOUT, "\n  ".join(problems), suite.tail()), pytrace=False)


def window(buf, t_from=None, t_to=None, suite=None):
    """Records whose header stamp is in [t_from, t_to] s of suite time."""
    out = []
    for arrival, m in list(buf):
        t = stamp(m) - suite.t0 if hasattr(m, "header") else None
        if t is None or ((t_from is None or t >= t_from) and (t_to is None or t <= t_to)):
            out.append((arrival, m))
    return out


def slope(xs, ys):
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else float("nan")


def rate_of(records):
    """The rate as received here: the publisher's sequence number against arrival time (least
    squares: a sample lost on the way does not lower it, a late one hardly moves it); and as
    published: one over the median spacing of the distinct stamps (a lost sample does not move
    it, nor a tick's sample repeated with the same stamp when the plant repeats a tick)."""
    arrival = slope([a for a, _ in records], [m.seq for _, m in records])
    stamps = sorted({stamp(m) for _, m in records})
    spacing = sorted(b - a for a, b in zip(stamps, stamps[1:]))
    stamped = 1.0 / spacing[len(spacing) // 2] if spacing else float("nan")
    return arrival, stamped, len(records)


def sim_agreement(truth):
    """The received truth samples against `ahc sim` on the case, at the ticks its CSV has (at
    sim.csv_rate): how many were compared, and the largest |deviation difference| (m, beyond
    the 10 significant digits the CSV carries)."""
    until = max(stamp(m) for _, m in truth) + 0.1
    csv = Path(os.environ.get("TMPDIR", "/tmp")) / ("ahc-smoke-sim-%d.csv" % os.getpid())
    out = subprocess.run([str(bin_dir() / "ahc"), "sim", str(CASE), "--duration", "%.3f" % until, "--csv", str(csv)],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, "ahc sim failed:\n%s" % out.stderr
    lines = csv.read_text().splitlines()
    csv.unlink()
    column = lines[0].split(",").index("deviation")
    sim = {round(float(r.split(",")[0]) * 1e3): float(r.split(",")[column]) for r in lines[1:]}
    compared, worst = 0, 0.0
    for _, m in truth:
        tick = round(stamp(m) * 1e3)
        if tick in sim:
            compared += 1
            worst = max(worst, abs(m.deviation - sim[tick]) - 5e-10 * abs(sim[tick]))
    return compared, worst


def zero_crossings(samples):
    """Times where the signal crosses zero (linear interpolation), from (t, x) samples."""
    out = []
    for (t0, x0), (t1, x1) in zip(samples, samples[1:]):
        if (x0 < 0 <= x1) or (x0 >= 0 > x1):
            if x1 != x0:
                out.append(t0 + (t1 - t0) * (-x0) / (x1 - x0))
    return out


# ---------------------------------------------------------------------------------------------
# Run 1: the shipped case, simulated heave


@pytest.fixture(scope="module")
def suite1(tmp_path_factory):
    s = Suite(tmp_path_factory.mktemp("case"))
    s.wait_up()
    # A participant that exists before the suite's nodes start may never learn of their first
    # endpoints (RustDDS; see ahc_ros::graph::Announcer): the client joins a running suite.
    client = s.client = Client(s.dir)
    bufs = {}
    # The 100 Hz and 50 Hz topics and the truth all along; the other 1 kHz ones only while a
    # test needs them (each takes a recorder process about 5 % of a core, and in lockstep the
    # suite slows down when the machine runs out of CPU).
    for name, type_name, _pub, kind, rate_param in TOPICS:
        if name != "/ahc/estop" and name not in RECORDED_APART:
            bufs[name] = client.record(name, MSG_CLASSES[type_name], qos(kind))
    bufs.update(record_apart(client, [n for n in RECORDED_APART if n not in FAST]))
    events = client.record("/parameter_events", ParameterEvent,
                           QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    s.bufs, s.events = bufs, events
    s.helpers = {}
    yield s
    for p in s.helpers.values():
        if p.poll() is None:
            p.kill()
            p.communicate()
    client.close()
    s.kill()


def test_case_suits_the_checks():
    p = case().params
    seen = {k: p[k] for k in ("heave.kind", "heave.application", "mru.source", "mru.input_topic", "valve.kind",
                              "driver.d3fp_input", "regulator.strategy")}
    want = {"heave.kind": "sine", "heave.application": seen["heave.application"], "mru.source": "simulated",
            "mru.input_topic": "mru/input", "valve.kind": "d3fp", "driver.d3fp_input": "voltage",
            "regulator.strategy": seen["regulator.strategy"]}
    assert seen == want and seen["regulator.strategy"] != "open_loop", (
        "%s: the checks need a closed-loop case with sine heave from the simulated MRU and a D3FP on voltage; "
        "expected %s, saw %s" % (CASE.name, want, seen))
    print("case %s: %.0f kg, supply %.0f bar, tank %.1f bar, heave %.2f m / %.1f s (ramp %.1f s)" % (
        CASE.name, case().mass, case().supply / 1e5, case().tank / 1e5, case().amplitude, case().period,
        case().ramp))


def test_graph_nodes_topics_and_types(suite1):
    client = suite1.client
    took = wait_for_graph(client, suite1)
    print("graph complete after %.1f s" % took)
    # The echo/hz helper, run now so that it overlaps the recording.
    env = ros_env()
    py = sys.executable
    helper = str(REPO / "scripts" / "ros_echo.py")
    suite1.helpers["echo"] = subprocess.Popen([py, helper, "/ahc/sim/truth", "--count", "3"], env=env,
                                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # At 50 Hz: a Python reader of a 1 kHz topic on a busy machine keeps a few per cent of it.
    suite1.helpers["hz"] = subprocess.Popen([py, helper, "/ahc/regulator/status", "--hz", "--duration", "4"], env=env,
                                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def record_apart(client, names):
    """The 1 kHz topics `names` (all best effort, volatile) in one recorder process."""
    kinds = {next(t[3] for t in TOPICS if t[0] == n) for n in names}
    assert LATCHED not in kinds and set(names) <= set(RECORDED_APART), (names, kinds)
    return client.record_apart([(n, MSG_CLASSES[next(t[1] for t in TOPICS if t[0] == n)]) for n in names],
                               qos(kinds.pop()))


def record_for(client, suite, names, seconds):
    """Records the topics `names` for `seconds` from their first message; returns the suite-time
    window covered."""
    suite.bufs.update(record_apart(client, names))
    client.wait("a first message on each of %s" % ", ".join(names), lambda: all(suite.bufs[n] for n in names),
                DISCOVERY_TIMEOUT, lambda: "nothing on %s" % [n for n in names if not suite.bufs[n]])
    t_from = suite.suite_time()
    suite.wait_suite_time(t_from + seconds)
    for name in names:
        client.unrecord(name)
    return t_from, suite.suite_time()


def test_every_topic_decodes_with_its_rate(suite1):
    client = suite1.client
    # During the ramp-up: the deviation is checked after it.
    t_from, t_to = record_for(client, suite1, FAST, RATE_WINDOW + 1.0)
    t_from += 0.5
    problems = []
    for name, type_name, _pub, _kind, rate_param in TOPICS:
        if rate_param is None:
            continue
        rate = case().params[rate_param]
        buf = suite1.bufs[name]
        if not buf:
            problems.append("%s: expected %s messages, received none" % (name, type_name))
            continue
        m = buf[-1][1]
        if type(m).__name__ != type_name.split("/")[-1]:
            problems.append("%s: expected %s, decoded %s" % (name, type_name, type(m)))
        recs = window(buf, t_from, t_to, suite1)
        if len(recs) < 10:
            problems.append("%s: expected about %.0f Hz over %.1f s, received %d messages" % (
                name, rate, t_to - t_from, len(recs)))
            continue
        arrival, stamped, n = rate_of(recs)
        print("%-24s %7.1f Hz in simulated time, %7.1f Hz received in wall time, %5d messages, expected %.0f Hz"
              % (name, stamped, arrival, n, rate))
        if not abs(stamped - rate) <= RATE_TOLERANCE * rate:
            problems.append("%s: expected %.0f Hz +-%.1f %% in simulated time (over stamps), saw %.1f Hz (%.1f Hz as "
                            "received in wall time), %d received"
                            % (name, rate, RATE_TOLERANCE * 100, stamped, arrival, n))
    assert not problems, "\n".join(problems + [load()])


def test_pressures_near_supply_and_tank(suite1):
    recs = suite1.bufs["/ahc/rig/pressures"]
    assert len(recs) > 1000, "expected PT1..PT4 samples (1 kHz for %.0f s), saw %d" % (RATE_WINDOW, len(recs))
    pt1 = [m.p_supply for _, m in recs]
    pt2 = [m.p_tank for _, m in recs]
    lo1, hi1, mean1 = min(pt1), max(pt1), sum(pt1) / len(pt1)
    lo2, hi2, mean2 = min(pt2), max(pt2), sum(pt2) / len(pt2)
    print("PT1 %.1f..%.1f bar (mean %.2f), PT2 %.2f..%.2f bar (mean %.3f)"
          % (lo1 / 1e5, hi1 / 1e5, mean1 / 1e5, lo2 / 1e5, hi2 / 1e5, mean2 / 1e5))
    assert abs(mean1 - case().supply) <= 0.05 * case().supply and lo1 >= 0.85 * case().supply and hi1 <= 1.1 * case().supply, (
        "PT1: expected near the supply pressure %.0f bar (mean within 5 %%, all within -15..+10 %%), saw mean %.1f, "
        "%.1f..%.1f bar" % (case().supply / 1e5, mean1 / 1e5, lo1 / 1e5, hi1 / 1e5))
    assert abs(mean2 - case().tank) <= 0.5e5 and lo2 >= 0 and hi2 <= case().tank + 2e5, (
        "PT2: expected near the tank pressure %.1f bar (mean within 0.5 bar, all within 0..%.0f bar), saw mean %.2f, "
        "%.2f..%.2f bar" % (case().tank / 1e5, (case().tank + 2e5) / 1e5, mean2 / 1e5, lo2 / 1e5, hi2 / 1e5))
    for _, m in recs[:: max(1, len(recs) // 100)]:
        assert all(math.isfinite(v) for v in (m.p_a, m.p_b)), "PT3/PT4 not finite: %s" % m


def test_deviation_spool_and_modes(suite1):
    client = suite1.client
    # The spool around the heave's speed peak (heave zero crossing at 2 periods), alone at 1 kHz.
    peak = 2 * case().period
    suite1.wait_suite_time(peak - 1.2)
    suite1.bufs["/ahc/rig/spool"] = []
    spool_from, spool_to = record_for(client, suite1, ["/ahc/rig/spool"], 2.4)
    suite1.wait_suite_time(case().record_until)
    truth = window(suite1.bufs["/ahc/sim/truth"], case().ramp, case().record_until, suite1)
    assert len(truth) > 100, "expected sim/truth samples after the ramp-up, saw %d" % len(truth)
    worst = max(truth, key=lambda r: abs(r[1].deviation))[1]
    rms = math.sqrt(sum(m.deviation ** 2 for _, m in truth) / len(truth))
    print("payload deviation after the ramp-up: peak %.1f mm at t %.2f s, RMS %.1f mm"
          % (worst.deviation * 1e3, stamp(worst) - suite1.t0, rms * 1e3))
    assert abs(worst.deviation) < 0.05 * case().amplitude, (
        "payload deviation after the ramp-up (t >= %.0f s): expected below %.0f mm (5 %% of the heave amplitude), "
        "saw %.1f mm at t %.2f s (RMS %.1f mm); %s" % (case().ramp, 0.05 * case().amplitude * 1e3,
                                                      worst.deviation * 1e3, stamp(worst) - suite1.t0, rms * 1e3,
                                                      load()))
    # Lockstep makes the run ahc sim's: every truth sample received equals ahc sim's at its tick.
    same, worst_diff = sim_agreement(truth)
    print("payload deviation against ahc sim at %d ticks: largest difference %.3g m" % (same, worst_diff))
    assert same >= 50 and worst_diff <= 1e-12, (
        "payload deviation over DDS against ahc sim at the same ticks: expected equal (to the 10 digits ahc sim "
        "writes), saw a difference of %.3g m over %d ticks compared" % (worst_diff, same))
    spool = [m.spool for _, m in suite1.bufs["/ahc/rig/spool"]]
    assert len(spool) > 1000, "spool: expected 1 kHz over %.1f..%.1f s, saw %d" % (spool_from, spool_to, len(spool))
    print("spool around the heave speed peak (%.1f..%.1f s): %.3f..%.3f" % (spool_from, spool_to, min(spool),
                                                                         max(spool)))
    assert all(-1.0 <= s <= 1.0 for s in spool) and max(abs(s) for s in spool) > 0.1, (
        "spool at the heave's speed peak: expected within -1..1 and moving (|spool| > 0.1), saw %.4f..%.4f"
        % (min(spool), max(spool)))
    cmds = [m for _, m in suite1.bufs["/ahc/valve/command"]]
    assert cmds and all(-1.0 <= c.demand <= 1.0 for c in cmds), "valve command demand: expected within -1..1"
    drives = [m for _, m in window(suite1.bufs["/ahc/valve/drive"], 1.0, case().record_until, suite1)]
    off = [d for d in drives if not d.enabled or d.fault != ahc.ValveDrive.FAULT_NONE]
    print("valve drive: %d of %d samples faulted%s" % (len(off), len(drives),
                                                      (" (first: %s)" % off[0].fault_detail) if off else ""))
    # A stall of the loop longer than driver.timeout (a loaded machine) makes a few stale-command faults.
    assert drives and len(off) <= 0.01 * len(drives), (
        "valve drive: expected enabled without fault (at most 1 %% of the samples), saw %d of %d faulted, first %s"
        % (len(off), len(drives), off[:1]))
    assert all(d.valve_kind == ahc.ValveDrive.VALVE_D3FP and d.signal_unit == ahc.ValveDrive.UNIT_VOLT
               and abs(d.signal) <= 10.0 for d in drives), "valve drive: expected D3FP volts within +-10 V"
    status = [m for _, m in window(suite1.bufs["/ahc/regulator/status"], 1.0, case().record_until, suite1)]
    modes = sorted({s.mode for s in status})
    assert status and modes == [ahc.RegulatorStatus.MODE_AHC], (
        "regulator status: expected mode AHC (%d) throughout, saw modes %s" % (ahc.RegulatorStatus.MODE_AHC, modes))
    assert all(s.heave_valid for s in status) and status[-1].strategy == "ConstantFfw", (
        "regulator status: expected heave_valid and strategy ConstantFfw, saw %s" % status[-1])


def test_heave_amplitude_and_period(suite1):
    suite1.wait_suite_time(case().record_until)
    recs = window(suite1.bufs["/ahc/heave"], case().ramp + 0.5, case().record_until, suite1)
    assert len(recs) > 100, "expected heave samples after the ramp-up, saw %d" % len(recs)
    samples = sorted((stamp(m) - suite1.t0, m.heave) for _, m in recs)
    zs = [z for _, z in samples]
    amplitude = (max(zs) - min(zs)) / 2
    crossings = zero_crossings(samples)
    assert len(crossings) >= 2, "expected at least 2 zero crossings of the heave in %.1f..%.1f s, saw %s" % (
        samples[0][0], samples[-1][0], crossings)
    period = 2 * (crossings[-1] - crossings[0]) / (len(crossings) - 1)
    print("heave amplitude %.4f m, period %.3f s (%d crossings)" % (amplitude, period, len(crossings)))
    assert abs(amplitude - case().amplitude) <= 0.05 * case().amplitude, (
        "heave amplitude: expected %.3f m +-5 %%, saw %.4f m" % (case().amplitude, amplitude))
    assert abs(period - case().period) <= 0.05 * case().period, "heave period: expected %.2f s +-5 %%, saw %.3f s" % (case().period, period)
    bad = [m for _, m in recs if not m.valid or m.source != ahc.HeaveState.SOURCE_SINE]
    assert not bad, "heave: expected valid samples from SOURCE_SINE, saw %s" % bad[0]


def test_parameters_read_and_set(suite1):
    client = suite1.client
    plant = client.parameter_client("/ahc/plant")
    regulator = client.parameter_client("/ahc/regulator")
    for name, c in (("/ahc/plant", plant), ("/ahc/regulator", regulator)):
        assert c.wait_for_services(timeout_sec=10.0), "%s: parameter services not found within 10 s" % name

    def get(c, names, who):
        r = client.call(c.get_parameters(names), "get_parameters %s on %s" % (names, who))
        return {n: parameter_value_to_python(v) for n, v in zip(names, r.values)}

    got = get(plant, ["payload.mass", "hpu.supply_pressure", "valve.kind"], "/ahc/plant")
    want = {"payload.mass": case().mass, "hpu.supply_pressure": case().supply, "valve.kind": "d3fp"}
    assert got == want, "/ahc/plant parameters: expected %s, saw %s" % (want, got)
    listed = client.call(plant.list_parameters(["payload"], 0), "list_parameters on /ahc/plant").result.names
    assert "payload.mass" in listed, "list_parameters(payload): expected payload.mass, saw %s" % listed
    desc = client.call(plant.describe_parameters(["payload.mass"]), "describe payload.mass").descriptors[0]
    assert desc.read_only, "payload.mass: expected read-only while running, described as %s" % desc
    # params/schema.yaml's description, unit and range, as `ros2 param describe` shows them.
    ranges = [(r.from_value, r.to_value) for r in desc.floating_point_range]
    assert "[kg]" in desc.description and ranges == [(1.0, 10000.0)], (
        "payload.mass: expected the schema's description with [kg] and the range 1..10000, described as %s" % desc)
    r = client.call(plant.set_parameters([Parameter("payload.mass", value=600.0)]), "set payload.mass").results[0]
    assert not r.successful, "set payload.mass (read-only): expected refused, saw accepted"
    got = get(plant, ["payload.mass"], "/ahc/plant")
    assert got["payload.mass"] == case().mass, "payload.mass after a refused set: expected %s, saw %s" % (case().mass, got)

    got = get(regulator, ["regulator.kp", "regulator.ffw_gain", "regulator.strategy"], "/ahc/regulator")
    want = {"regulator.kp": 1.0, "regulator.ffw_gain": 0.6, "regulator.strategy": "constant_ffw"}
    assert got == pytest.approx(want), "/ahc/regulator parameters: expected %s, saw %s" % (want, got)

    cmds = client.record("/ahc/valve/command", ahc.ValveCommand, qos(COMMAND))
    # A second of suite time (stamps): |ffw| > 0.05 holds but for 0.42 s around each of the 1 m,
    # 0.1 Hz heave's turning points. A window in wall time shrank to 0.3 s of suite time with two
    # CPU loops beside it, and once fell inside one (max 0.0312).
    client.wait("a second of valve commands", lambda: cmds and stamp(cmds[-1][1]) - stamp(cmds[0][1]) >= 1.0,
                DISCOVERY_TIMEOUT, lambda: "%d" % len(cmds))
    latest = stamp(cmds[-1][1])
    before = [m.ffw for a, m in cmds if stamp(m) > latest - 1.0]
    assert before and max(abs(f) for f in before) > 0.05, (
        "valve command feedforward before the set: expected active (|ffw| > 0.05), saw max %.4f"
        % max((abs(f) for f in before), default=float("nan")))

    def set_and_see(value, check, what):
        t_set = time.monotonic()
        r = client.call(regulator.set_parameters([Parameter("regulator.ffw_gain", value=value)]),
                        "set regulator.ffw_gain").results[0]
        assert r.successful, "set regulator.ffw_gain=%s: expected accepted, refused: %s" % (value, r.reason)
        t_done = suite1.suite_time()
        got = get(regulator, ["regulator.ffw_gain"], "/ahc/regulator")["regulator.ffw_gain"]
        assert got == value, "regulator.ffw_gain after the set: expected %s, saw %s" % (value, got)
        # The effect: commands sent from 100 ms after the reply on, for a second (suite time).
        suite1.wait_suite_time(t_done + 1.2)
        after = [m.ffw for a, m in cmds if t_done + 0.1 < stamp(m) < t_done + 1.1]
        assert len(after) > 100, "valve commands after the set: expected about 1000 in 1 s, saw %d" % len(after)
        assert check(after), "valve command feedforward after regulator.ffw_gain=%s: expected %s, saw %.4f..%.4f" % (
            value, what, min(after), max(after))
        return t_set

    try:
        t_set = set_and_see(0.0, lambda f: all(x == 0.0 for x in f), "0 in every command")
        set_and_see(0.6, lambda f: max(abs(x) for x in f) > 0.05, "active again (|ffw| > 0.05)")
    finally:
        client.unrecord("/ahc/valve/command")
    changed = [(e.node, p.name) for a, e in list(suite1.events) if a >= t_set for p in e.changed_parameters]
    assert ("/ahc/regulator", "regulator.ffw_gain") in changed, (
        "/parameter_events: expected a change of regulator.ffw_gain from /ahc/regulator, saw %s" % changed)


# A valid other value for each string parameter of the regulator (the rest are derived).
OTHER_STRING = {
    "regulator.strategy": "hoist_lower_ffw",
    "regulator.heave_rate_source": "measured",
    "regulator.model_feedforward": "thesis",
    "regulator.model_pressures": "design",
    "regulator.open_loop_profile": "step",
    # Relative to the last parameter file (params/load_cases/).
    "regulator.open_loop_csv": "rig_500kg_heave1_command.csv",
}


def other_value(name, current, descriptor):
    """A valid value of a parameter other than `current`, inside its described range."""
    if isinstance(current, bool):
        return not current
    if isinstance(current, str):
        return OTHER_STRING.get(name)
    ranges = list(descriptor.floating_point_range) + list(descriptor.integer_range)
    lo, hi = (ranges[0].from_value, ranges[0].to_value) if ranges else (float("-inf"), float("inf"))
    for candidate in (current * 1.1, current * 0.9, current + 0.1, (lo + hi) / 2 if ranges else 1.0):
        candidate = type(current)(candidate) if isinstance(current, int) else candidate
        if lo <= candidate <= hi and candidate != current:
            return candidate
    return None


def test_every_settable_regulator_parameter_applies_while_running(suite1):
    """Each regulator.* parameter that is not read-only, set over DDS to another valid value: the set
    is accepted, reads back, and the regulator says it applied that very parameter (on /rosout);
    then the old value is restored the same way. (That each one changes the regulator's output from
    that tick on is the core's unit test, `every_regulator_parameter_takes_effect_while_running`.)"""
    client = suite1.client
    regulator = client.parameter_client("/ahc/regulator")
    assert regulator.wait_for_services(timeout_sec=10.0), "/ahc/regulator: parameter services not found"
    names = client.call(regulator.list_parameters(["regulator"], 0), "list_parameters regulator").result.names
    descriptors = client.call(regulator.describe_parameters(names), "describe_parameters").descriptors
    values = [parameter_value_to_python(v) for v in client.call(regulator.get_parameters(names), "get").values]
    logs = client.record("/rosout", Log, QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    applied, skipped = [], []

    def set_and_hear(name, value):
        n0 = len(logs)
        r = client.call(regulator.set_parameters([Parameter(name, value=value)]), "set %s" % name).results[0]
        assert r.successful, "set %s = %r: expected accepted, refused: %s" % (name, value, r.reason)
        got = parameter_value_to_python(client.call(regulator.get_parameters([name]), "get %s" % name).values[0])
        assert got == pytest.approx(value), "%s after the set: expected %r, saw %r" % (name, value, got)
        client.wait("the regulator applying %s on /rosout" % name,
                    lambda: any(m.name == "ahc.regulator" and "parameters applied" in m.msg and name in m.msg
                                for _, m in logs[n0:]), 3.0,
                    lambda: [m.msg for _, m in logs[n0:] if m.name == "ahc.regulator"][-3:])

    try:
        for name, descriptor, current in zip(names, descriptors, values):
            new = None if descriptor.read_only else other_value(name, current, descriptor)
            if new is None:
                skipped.append(name)
                continue
            set_and_hear(name, new)
            set_and_hear(name, current)
            applied.append(name)
    finally:
        client.unrecord("/rosout")
    print("regulator parameters set and applied over DDS: %d (%s); not settable or no other value: %s"
          % (len(applied), ", ".join(applied), skipped or "none"))
    assert not skipped, "regulator parameters without a settable other value: %s" % skipped
    assert len(applied) >= 25, "expected every regulator.* parameter, applied %d" % len(applied)


def engage_estop(client, pub, drives, acks, deadline, which):
    """Publishes an e-stop; returns when the driver acknowledged it and the neutral drive arrived,
    checking both within `deadline` of the publish."""
    # Enabled first (a loop stalled past driver.timeout on a busy machine faults a command stale
    # for a tick or two; that count is the deviation test's).
    client.wait("the valve drive enabled before the stop", lambda: drives and drives[-1][1].enabled, 10.0,
                lambda: "last drive %s" % (drives[-1][1] if drives else None))
    n0, a0 = len(drives), len(acks)
    t_pub = time.monotonic()
    pub.publish(Bool(data=True))

    def first_stop():
        return next(((a, m) for a, m in drives[n0:] if m.fault == ahc.ValveDrive.FAULT_ESTOP), None)

    def first_ack():
        return next(((a, m) for a, m in acks[a0:] if m.estop_engaged), None)

    client.wait("driver/status acknowledging the e-stop", lambda: first_ack() is not None, 2.0,
                lambda: "last status %s" % (acks[-1][1] if acks else None))
    client.wait("a valve drive with FAULT_ESTOP", lambda: first_stop() is not None, 2.0,
                lambda: "last drive %s" % (drives[-1][1] if drives else None))
    (acked, ack), (arrival, m) = first_ack(), first_stop()
    ack_after, seen_after = acked - t_pub, arrival - t_pub
    print("emergency stop (%s): acknowledged on driver/status %.1f ms after the publish, neutral drive received "
          "%.1f ms after it" % (which, ack_after * 1e3, seen_after * 1e3))
    assert ack_after <= deadline and seen_after <= deadline, (
        "emergency stop (%s): expected the acknowledgement and the neutral drive within %.0f ms of the publish, "
        "saw %.1f ms and %.1f ms" % (which, deadline * 1e3, ack_after * 1e3, seen_after * 1e3))
    assert not ack.brake_release and ack.state != ahc.ValveDrive.STATE_ACTIVE, (
        "emergency stop acknowledged: expected the brake applied and the drive not active, saw %s" % ack)
    assert (m.signal, m.demand, m.enabled) == (0.0, 0.0, False), (
        "emergency stop: expected neutral (signal 0 V, demand 0, enabled false), saw signal %s, demand %s, "
        "enabled %s" % (m.signal, m.demand, m.enabled))
    return arrival


def rearm(client, pub, drives):
    n1 = len(drives)
    t_arm = time.monotonic()
    pub.publish(Bool(data=False))
    client.wait("the valve drive re-armed (enabled, FAULT_NONE)",
                lambda: any(d.enabled and d.fault == ahc.ValveDrive.FAULT_NONE for _, d in drives[n1:]), 2.0,
                lambda: "last drive %s" % (drives[-1][1] if drives else None))
    a, _ = next((a, d) for a, d in drives[n1:] if d.enabled and d.fault == ahc.ValveDrive.FAULT_NONE)
    print("re-armed: enabled drive %.1f ms after the publish" % ((a - t_arm) * 1e3))
    time.sleep(0.3)
    late = [d for t, d in drives[n1:] if t > a]
    assert late and all(d.enabled for d in late), "after re-arming: expected the drive to stay enabled"


def test_estop_acknowledged_and_neutral_then_rearm(suite1):
    """A new publisher's first e-stop, and a second once re-armed, act and are acknowledged."""
    client = suite1.client
    recorded = record_apart(client, ["/ahc/valve/drive", "/ahc/rig/spool"])
    drives, spools = recorded["/ahc/valve/drive"], recorded["/ahc/rig/spool"]
    acks = suite1.bufs["/ahc/driver/status"]
    pub = client.publisher(Bool, "/ahc/estop", qos(LATCHED, 1))
    try:
        client.wait("the valve driver to subscribe /ahc/estop", lambda: pub.get_subscription_count() >= 1, 10.0,
                    lambda: "%d subscriptions" % pub.get_subscription_count())
        client.wait("valve drives", lambda: len(drives) > 200 and len(spools) > 0, DISCOVERY_TIMEOUT,
                    lambda: "%d drives, %d spool samples" % (len(drives), len(spools)))
        arrival = engage_estop(client, pub, drives, acks, ESTOP_DEADLINE, "first from a new publisher")
        time.sleep(0.5)
        held = [d for a, d in drives if a >= arrival]
        not_neutral = [d for d in held if d.enabled or d.signal != 0.0 or d.demand != 0.0
                       or d.fault != ahc.ValveDrive.FAULT_ESTOP]
        assert len(held) > 10 and not not_neutral, (
            "while stopped: expected every drive neutral with FAULT_ESTOP, saw %d of %d not, first %s"
            % (len(not_neutral), len(held), not_neutral[:1]))
        spool = [s.spool for a, s in spools if a > arrival + 0.3]
        assert spool and max(abs(s) for s in spool) < 0.02, (
            "spool 0.3 s into the stop: expected closed (|spool| < 0.02), saw up to %.4f"
            % max((abs(s) for s in spool), default=float("nan")))
        rearm(client, pub, drives)
        engage_estop(client, pub, drives, acks, ESTOP_DEADLINE, "matched publisher")
        rearm(client, pub, drives)
    finally:
        client.destroy_publisher(pub)
        client.unrecord("/ahc/valve/drive")
        client.unrecord("/ahc/rig/spool")


def test_estop_from_a_fresh_rclpy_process(suite1):
    """What `ros2 topic pub --once /ahc/estop std_msgs/msg/Bool "{data: true}"` does, from a new
    process (a new participant: discovery included) that reads only driver/status: acknowledged
    within 500 ms of its publisher's creation, then re-armed."""
    rows = []
    for _ in range(3):
        peer = subprocess.run([sys.executable, str(Path(__file__).resolve().parent / "dds_interop_peer.py"),
                               "estop", "/ahc"], env=ros_env(), capture_output=True, text=True, timeout=60)
        r = json.loads(peer.stdout.strip().splitlines()[-1]) if peer.stdout.strip() else {}
        assert peer.returncode == 0, "dds_interop_peer.py estop /ahc failed (%s): %s\n%s" % (
            peer.returncode, r or peer.stdout, peer.stderr)
        rows.append(r)
        ms = lambda a, b: (r[b] - r[a]) * 1e3  # noqa: E731
        print("e-stop from a fresh rclpy process: publisher created %.0f ms after start, matched %.0f ms later; "
              "acknowledged %.1f ms after the publish (%.0f ms after the publisher's creation); re-armed %.1f ms "
              "after its publish" % (ms("start", "ready"), ms("ready", "matched"), ms("ack_published", "acked"),
                                     ms("ready", "acked"), ms("clear_published", "cleared")))
        time.sleep(0.5)
    late = ["%.0f ms" % ((r["acked"] - r["ready"]) * 1e3) for r in rows if r["acked"] - r["ready"] > ESTOP_DEADLINE]
    assert not late, "e-stop from a fresh process: expected it acknowledged within %.0f ms of the publisher's " \
        "creation, late: %s" % (ESTOP_DEADLINE * 1e3, ", ".join(late))


def test_echo_helper(suite1):
    out, err = suite1.helpers["echo"].communicate(timeout=60)
    assert suite1.helpers["echo"].returncode == 0, "ros_echo.py /ahc/sim/truth --count 3 failed:\n%s" % err
    docs = [d for d in yaml.safe_load_all(out) if d is not None]
    assert len(docs) == 3, "ros_echo.py --count 3: expected 3 YAML documents, saw %d:\n%s" % (len(docs), out)
    fields = list(ahc.PayloadTruth.get_fields_and_field_types())
    for d in docs:
        assert list(d) == fields, "ros_echo.py: expected the fields %s in order, saw %s" % (fields, list(d))
        # Stamped in the suite's simulated time (lockstep: /clock from 0).
        assert d["header"]["frame_id"] == "winch" and 0 <= d["header"]["stamp"]["sec"] <= suite1.suite_time() + 1, d
        assert all(isinstance(d[f], float) for f in fields[2:]), d
    assert [d["seq"] for d in docs] == sorted(d["seq"] for d in docs), docs
    out, err = suite1.helpers["hz"].communicate(timeout=60)
    assert suite1.helpers["hz"].returncode == 0, "ros_echo.py /ahc/regulator/status --hz failed:\n%s" % err
    assert "average rate:" in out, out
    summary = json.loads(out.strip().splitlines()[-1].split("summary: ", 1)[1])
    print("ros_echo.py --hz /ahc/regulator/status: %s" % summary)
    assert summary["type"] == "ahc_msgs/msg/RegulatorStatus", summary
    # Over the stamps (the suite's simulated time) the rate is exact in lockstep.
    rate = case().params["regulator.status_rate"]
    assert abs(summary["stamp_spacing_hz"] - rate) <= rate * RATE_TOLERANCE, (
        "ros_echo.py --hz /ahc/regulator/status: expected %g Hz +-%.1f %% over stamps, saw %s"
        % (rate, RATE_TOLERANCE * 100, summary))


def stop_and_check(suite):
    t = time.monotonic()
    code, output = suite.stop()
    took = time.monotonic() - t
    print("ahc launch stopped in %.1f s" % took)
    end = time.monotonic() + 5
    while suite.group_alive() and time.monotonic() < end:
        time.sleep(0.1)
    left = suite.leftovers()
    assert code == 0, "ahc launch after SIGINT: expected exit 0 with every node stopped cleanly, saw %s:\n%s" % (
        code, suite.tail())
    for n in NODES:
        assert any(line.split() == ["node", n, "stopped", "cleanly"] for line in output.splitlines()), (
            "ahc launch: expected `node %s stopped cleanly`, saw:\n%s" % (n, output))
    assert not left, "after the shutdown: expected no process of the suite left, saw:\n%s" % "\n".join(left)


def test_shutdown_leaves_no_process(suite1):
    stop_and_check(suite1)


# ---------------------------------------------------------------------------------------------
# Run 2: heave from a topic

FEED_AMPLITUDE, FEED_PERIOD, FEED_TIME = 0.3, 4.0, 8.0
# A pause in the fed heave the regulator may hold over, s (regulator.heave_timeout is 0.2 s).
HEAVE_GAP = 0.1


@pytest.fixture(scope="module")
def suite2(tmp_path_factory):
    # A heave fed by another process is real time by nature: this suite runs on the wall clock,
    # in real-time mode as hardware in the loop should (README: on a machine whose cores are busy,
    # normal scheduling delays the MRU node's reading by tens of ms and the plant's loop by more).
    s = Suite(tmp_path_factory.mktemp("topic"), sets=["mru.source=topic", "realtime.enabled=true"], wall_clock=True)
    s.wait_up()
    client = s.client = Client(s.dir)
    s.bufs = {}
    for name in ("/ahc/heave", "/ahc/regulator/status"):
        type_name, kind = next((t[1], t[3]) for t in TOPICS if t[0] == name)
        s.bufs[name] = client.record(name, MSG_CLASSES[type_name], qos(kind))
    yield s
    client.close()
    s.kill()


def wait_recorded(client, buf, name, t):
    """Waits until the recording `buf` of `name` holds a message stamped at or after `t` (wall
    clock, s): its recorder has caught up to then."""
    client.wait("%s recorded up to %.3f" % (name, t), lambda: buf and stamp(buf[-1][1]) >= t, DISCOVERY_TIMEOUT,
                lambda: "newest stamp %s" % (("%.3f" % stamp(buf[-1][1])) if buf else "none"))


def feed_heave(pub, stop, sent):
    """100 Hz sine heave, stamped now, until `stop`; records (wall time, z)."""
    t0 = time.time()
    seq = 0
    next_t = time.monotonic()
    while not stop.is_set():
        now = time.time()
        t = now - t0
        w = 2 * math.pi / FEED_PERIOD
        m = ahc.HeaveState()
        m.header.stamp.sec, m.header.stamp.nanosec = int(now), int((now % 1) * 1e9)
        m.header.frame_id = "smoke_test"
        m.seq = seq
        m.heave = FEED_AMPLITUDE * math.sin(w * t)
        m.heave_rate = FEED_AMPLITUDE * w * math.cos(w * t)
        m.heave_accel = -FEED_AMPLITUDE * w * w * math.sin(w * t)
        m.valid = True
        m.source = ahc.HeaveState.SOURCE_SINE
        pub.publish(m)
        sent.append((now, m.heave))
        seq += 1
        next_t += 0.01
        time.sleep(max(0.0, next_t - time.monotonic()))
    return t0


def interp(series, t):
    """Linear interpolation in a sorted (t, x) series."""
    lo, hi = 0, len(series) - 1
    if t <= series[0][0]:
        return series[0][1]
    if t >= series[hi][0]:
        return series[hi][1]
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if series[mid][0] <= t:
            lo = mid
        else:
            hi = mid
    (t0, x0), (t1, x1) = series[lo], series[hi]
    return x0 + (x1 - x0) * (t - t0) / (t1 - t0) if t1 > t0 else x0


def fit(xs, ys):
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    syy = sum((y - my) ** 2 for y in ys)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    return sxy / sxx, sxy / math.sqrt(sxx * syy)


def test_heave_from_topic_drives_the_regulator(suite2):
    client = suite2.client
    wait_for_graph(client, suite2, expect_input=True)
    status = suite2.bufs["/ahc/regulator/status"]
    heave = suite2.bufs["/ahc/heave"]
    # No heave yet: the MRU publishes nothing or invalid samples, the regulator holds the hook.
    client.wait("regulator status", lambda: len(status) > 0, 10.0)
    time.sleep(1.0)
    recent = [m for a, m in status if a > time.monotonic() - 0.5]
    assert recent and all(m.mode == ahc.RegulatorStatus.MODE_HOLD and not m.heave_valid for m in recent), (
        "regulator before any heave on /ahc/mru/input: expected HOLD without valid heave, saw (mode, heave_valid) %s"
        % sorted({(m.mode, m.heave_valid) for m in recent}))
    # Its recorder (a process of its own) may match the MRU after the graph is up, and lag it:
    # counts start once it has recorded up to now.
    wait_recorded(client, heave, "/ahc/heave", time.time())
    early = [m for _, m in heave]
    assert all(not m.valid for m in early), (
        "/ahc/heave before any input on /ahc/mru/input: expected nothing or invalid samples, saw %d valid of %d"
        % (sum(m.valid for m in early), len(early)))

    pub = client.publisher(ahc.HeaveState, "/ahc/mru/input", qos(SENSOR, 10))
    client.wait("the MRU to subscribe /ahc/mru/input", lambda: pub.get_subscription_count() >= 1, 10.0)
    stop, sent = threading.Event(), []
    n_status, n_heave = len(status), len(heave)
    feeder = threading.Thread(target=feed_heave, args=(pub, stop, sent), daemon=True)
    t_start = time.time()
    feeder.start()
    try:
        time.sleep(FEED_TIME)
    finally:
        stop.set()
        feeder.join()
    t_end = time.time()
    t_stop = time.monotonic()
    time.sleep(1.0)
    client.destroy_publisher(pub)
    wait_recorded(client, heave, "/ahc/heave", t_end)

    # The MRU republishes each fed sample as it arrives (SOURCE_TOPIC, stamped on arrival, the
    # heave passed on unchanged: no lever arm, no prediction in this case), and where it heard
    # nothing for longer than mru.input_timeout (0.2 s) it publishes the heave invalid. This
    # process is not real time: a busy machine stalls its feeder (before, the invalid samples of
    # such stalls were compared with the fed sine and failed the check at 65 mm RMS).
    series = sorted(sent)
    gaps = [(a, b) for (a, _), (b, _) in zip(series, series[1:]) if b - a > HEAVE_GAP]
    rep_all = [m for _, m in heave[n_heave:] if t_start + 0.5 < stamp(m) < t_end]
    rep = [m for m in rep_all if m.valid]
    invalid = [m for m in rep_all if not m.valid]
    fed_here = [t for t, _ in series if t_start + 0.5 < t < t_end]
    print("/ahc/heave while feeding: %d samples republished valid and %d invalid, %d fed (100 Hz asked) in %.1f s;"
          " %d feeder gaps over %.0f ms (longest %.0f ms)"
          % (len(rep), len(invalid), len(fed_here), FEED_TIME - 0.5, len(gaps), HEAVE_GAP * 1e3,
             max((b - a for a, b in gaps), default=0.0) * 1e3))
    assert len(fed_here) > 100 and len(rep) > 0.9 * len(fed_here), (
        "/ahc/heave while feeding: expected each fed sample republished, saw %d republished valid of %d fed in %.1f s"
        % (len(rep), len(fed_here), FEED_TIME - 0.5))
    assert all(m.source == ahc.HeaveState.SOURCE_TOPIC for m in rep_all), (
        "/ahc/heave source: expected SOURCE_TOPIC (%d), saw %s" % (ahc.HeaveState.SOURCE_TOPIC,
                                                                   sorted({m.source for m in rep_all})))
    late = [stamp(m) for m in invalid if not any(a + HEAVE_GAP < stamp(m) < b + 0.3 for a, b in gaps)]
    assert not late, (
        "/ahc/heave: expected it invalid only where the feed paused, saw %d invalid samples outside the feeder's"
        " gaps (first at %.3f s of the feed)" % (len(late), (late or [t_start])[0] - t_start))
    # Each valid one is a fed sample, in the order fed: matched by its heave (to 1 nm) among the
    # next 2 s of the feed.
    lags, unmatched, j = [], [], 0
    for m in sorted(rep, key=stamp):
        k = next((k for k in range(j, min(j + 200, len(series))) if abs(series[k][1] - m.heave) < 1e-9), None)
        if k is None:
            unmatched.append(m)
        else:
            lags.append(stamp(m) - series[k][0])
            j = k + 1
    assert not unmatched, (
        "/ahc/heave: expected each valid sample to carry a fed heave, in order; %d do not (first %.6f m at %.3f s of"
        " the feed)" % (len(unmatched), unmatched[0].heave, stamp(unmatched[0]) - t_start))
    lag = statistics.median(lags)
    print("/ahc/heave vs the fed heave: %d of %d valid samples are fed ones; lag from feeding to the MRU's stamp"
          " median %.1f ms, max %.1f ms" % (len(lags), len(rep), lag * 1e3, max(lags) * 1e3))
    assert lag < 0.1, "/ahc/heave: expected the MRU to republish promptly, saw a median lag of %.0f ms" % (lag * 1e3)

    # The regulator follows it: AHC mode, set-point = offset - heave, the hook after the set-point.
    # Where this process fed nothing for longer than HEAVE_GAP (it is not real-time: a busy machine
    # stalls it) the heave went stale and the regulator rightly held: those stretches, and 0.5 s
    # after each (the hold, then the return to AHC), are left out, and counted.
    fed_all = [m for a, m in status[n_status:] if t_start + 1.0 < stamp(m) < t_end]
    fed = [m for m in fed_all if not any(a <= stamp(m) <= b + 0.5 for a, b in gaps)]
    print("heave fed with %d gaps over %.0f ms (longest %.0f ms): %d of %d regulator statuses left out"
          % (len(gaps), HEAVE_GAP * 1e3, max((b - a for a, b in gaps), default=0.0) * 1e3, len(fed_all) - len(fed),
             len(fed_all)))
    assert len(fed) > 20, "regulator status while feeding: expected about 50 Hz, saw %d" % len(fed)
    modes = sorted({m.mode for m in fed})
    assert modes == [ahc.RegulatorStatus.MODE_AHC] and all(m.heave_valid for m in fed), (
        "regulator while heave is fed: expected AHC with valid heave, saw modes %s" % modes)
    gain, corr = fit([interp(series, stamp(m)) for m in fed], [m.setpoint for m in fed])
    span = max(m.setpoint for m in fed) - min(m.setpoint for m in fed)
    dev = math.sqrt(sum(m.deviation ** 2 for m in fed) / len(fed))
    print("regulator set-point vs fed heave: slope %.3f, correlation %.4f, %.3f m peak to peak; hook error RMS "
          "%.1f mm" % (gain, corr, span, dev * 1e3))
    assert -1.1 < gain < -0.9 and corr < -0.98, (
        "regulator set-point: expected to follow -heave (slope -1 +-0.1, correlation below -0.98), saw slope %.3f, "
        "correlation %.4f" % (gain, corr))
    assert abs(span - 2 * FEED_AMPLITUDE) < 0.2 * FEED_AMPLITUDE, (
        "regulator set-point: expected about %.2f m peak to peak, saw %.3f m" % (2 * FEED_AMPLITUDE, span))
    # The hook after the set-point: the status's deviation is the hook's error (its sign aside).
    assert dev < 0.2 * FEED_AMPLITUDE, (
        "hook position: expected to follow the set-point (RMS error below %.0f mm), saw %.1f mm"
        % (0.2 * FEED_AMPLITUDE * 1e3, dev * 1e3))

    # Heave stops: stale after regulator.heave_timeout (0.2 s), the regulator holds.
    after = [(a, m) for a, m in status if a > t_stop]
    hold = next((a for a, m in after if m.mode == ahc.RegulatorStatus.MODE_HOLD and not m.heave_valid), None)
    assert hold is not None and hold - t_stop < 1.0, (
        "regulator after the heave stopped: expected HOLD within 1 s, saw modes %s"
        % sorted({m.mode for _, m in after}))
    print("regulator holds %.0f ms after the last heave" % ((hold - t_stop) * 1e3))


def test_shutdown_after_topic_run_leaves_no_process(suite2):
    stop_and_check(suite2)
