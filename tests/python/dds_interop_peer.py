"""The stock-ROS 2 side of test_dds_interop.py: each run is a fresh rclpy process (a new Fast DDS
participant) that does one thing and prints one JSON line (times are wall clock, time.time()).

    dds_interop_peer.py params NODE TIMEOUT
        rclpy's AsyncParameterClient against NODE: list, then describe and get every name.
    dds_interop_peer.py pubonce TOPIC [hash]
        What `ros2 topic pub --once TOPIC std_msgs/msg/Bool` does: a publisher with the default
        QoS (reliable, volatile, keep last 10), wait for a matched subscription (checked every
        100 ms), publish once, exit 0.1 s later. With `hash`, also reports the type hashes rclpy
        sees on the topic's subscriptions (REP-2011 USER_DATA).
    dds_interop_peer.py types NODE PREFIX TIMEOUT
        REP-2011 against `dds_interop types PREFIX` (node NODE): rclpy endpoints of the same types
        on PREFIX/bool, /float, /string and /encoder (their hashes are what rclpy computes), the
        graph of those topics and /rosout as get_publishers_info_by_topic /
        get_subscriptions_info_by_topic show it, and NODE/get_type_description asked for each type
        (by the hash rclpy computes) and for one type NODE does not use.
    dds_interop_peer.py reader TOPIC DEPTH COUNT TIMEOUT QUIET
        A reliable volatile std_msgs/Float64 reader: prints `first` at its first sample, stops
        after COUNT samples, TIMEOUT s, or QUIET s without a sample after the first one, and
        reports what it received (the data are 1, 2, 3, ...: gaps are missing samples).
    dds_interop_peer.py estop NAMESPACE
        The suite's e-stop from a fresh process: a default-QoS publisher on NAMESPACE/estop and a
        reader of NAMESPACE/driver/status; once both match, publishes true, waits for the
        acknowledgement (estop_engaged), publishes false, waits for it to clear; reports the times.
    dds_interop_peer.py latejoin TOPIC SECS
        A late joiner of a latched std_msgs/Float64 topic (reliable, transient local) with a reader
        history of 10: reports its subscription's creation time and every (arrival, data) in SECS s.

ROS_DOMAIN_ID and ROS_AUTOMATIC_DISCOVERY_RANGE come from the environment.
"""

import json
import os
import sys
import time
from pathlib import Path

T_START = time.time()

import rclpy  # noqa: E402
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402

T_IMPORTED = time.time()


def emit(**kw):
    print(json.dumps(kw), flush=True)


def spin_future(node, future, timeout):
    rclpy.spin_until_future_complete(node, future, timeout_sec=timeout)
    return future.result() if future.done() else None


def params(node_name, timeout):
    from rclpy.parameter import parameter_value_to_python
    from rclpy.parameter_client import AsyncParameterClient
    from rclpy.serialization import serialize_message

    node = rclpy.create_node("dds_interop_param_client_%d" % os.getpid())
    client = AsyncParameterClient(node, node_name)
    out = dict(services=client.wait_for_services(timeout_sec=10.0))
    if not out["services"]:
        emit(**out)
        return
    t = time.monotonic()
    listed = spin_future(node, client.list_parameters(), timeout)
    out["list_s"] = time.monotonic() - t
    if listed is None:
        emit(**out)
        return
    names = list(listed.result.names)
    out.update(names=names, list_bytes=len(serialize_message(listed)))
    t = time.monotonic()
    described = spin_future(node, client.describe_parameters(names), timeout)
    out["describe_s"] = time.monotonic() - t
    if described is not None:
        out["describe_bytes"] = len(serialize_message(described))
        out["descriptors"] = [
            dict(name=d.name, type=d.type, description=d.description, read_only=d.read_only,
                 integer_range=[(r.from_value, r.to_value) for r in d.integer_range],
                 floating_point_range=[(r.from_value, r.to_value) for r in d.floating_point_range])
            for d in described.descriptors]
    t = time.monotonic()
    got = spin_future(node, client.get_parameters(names), timeout)
    out["get_s"] = time.monotonic() - t
    if got is not None:
        out["get_bytes"] = len(serialize_message(got))
        out["values"] = [parameter_value_to_python(v) for v in got.values]
    emit(**out)


def pubonce(topic, want_hash):
    from std_msgs.msg import Bool

    node = rclpy.create_node("dds_interop_pubonce_%d" % os.getpid())
    pub = node.create_publisher(Bool, topic, 10)
    t_ready = time.time()
    end = time.monotonic() + 10.0
    while pub.get_subscription_count() < 1:
        if time.monotonic() > end:
            emit(start=T_START, imported=T_IMPORTED, ready=t_ready, matched=None)
            sys.exit(3)
        time.sleep(0.1)
    t_matched = time.time()
    pub.publish(Bool(data=True))
    t_published = time.time()
    hashes = None
    if want_hash:
        hashes = [str(i.topic_type_hash) for i in node.get_subscriptions_info_by_topic(topic)]
    time.sleep(0.1)
    node.destroy_node()
    emit(start=T_START, imported=T_IMPORTED, ready=t_ready, matched=t_matched, published=t_published,
         subscription_type_hashes=hashes)


def endpoints(infos):
    return [dict(node=i.node_namespace.rstrip("/") + "/" + i.node_name, type=i.topic_type,
                 hash=str(i.topic_type_hash)) for i in infos]


def types(node_name, prefix, timeout):
    from ahc_msgs.msg import Encoder
    from rcl_interfaces.msg import Log
    from std_msgs.msg import Bool, Float64, String
    from type_description_interfaces.srv import GetTypeDescription

    node = rclpy.create_node("dds_interop_types_client_%d" % os.getpid())
    # key: (topic, type, whether the node publishes it). Ours: the opposite side of each of the
    # node's endpoints (/rosout: a publisher too, as every rclpy node has).
    topics = dict(bool=(prefix + "/bool", Bool, False), float=(prefix + "/float", Float64, True),
                  string=(prefix + "/string", String, False), encoder=(prefix + "/encoder", Encoder, True),
                  rosout=("/rosout", Log, True))
    for key, (topic, msg, theirs_publishes) in topics.items():
        if theirs_publishes and key != "rosout":
            node.create_subscription(msg, topic, lambda m: None, 10)
        elif not theirs_publishes:
            node.create_publisher(msg, topic, 10)

    def graph():
        g = {}
        for key, (topic, _, theirs_publishes) in topics.items():
            pubs = endpoints(node.get_publishers_info_by_topic(topic))
            subs = endpoints(node.get_subscriptions_info_by_topic(topic))
            theirs, own = (pubs, subs) if theirs_publishes else (subs, pubs)
            if key == "rosout":
                theirs, own = [e for e in pubs if e["node"] == node_name], [e for e in pubs if e["node"] != node_name]
            g[key], g["own_" + key] = theirs, own
        return g

    # Wait until the node's endpoints are in the graph, with their node known.
    t0 = time.monotonic()
    while True:
        rclpy.spin_once(node, timeout_sec=0.05)
        g = graph()
        theirs = [e for k in topics for e in g[k]]
        if (len(theirs) >= len(topics) and all(e["node"] == node_name for e in theirs)) \
                or time.monotonic() - t0 > timeout:
            break
    out = dict(graph=g, graph_s=time.monotonic() - t0)

    client = node.create_client(GetTypeDescription, node_name + "/get_type_description")
    out["service"] = client.wait_for_service(timeout_sec=timeout)
    asks = [(k, g["own_" + k][0]["type"], g["own_" + k][0]["hash"]) for k in topics if g["own_" + k]]
    header_hash = [h for h in json.loads((Path(sys.prefix) / "share/std_msgs/msg/Header.json").read_text())
                   ["type_hashes"] if h["type_name"] == "std_msgs/msg/Header"][0]["hash_string"]
    asks.append(("unused", "std_msgs/msg/Header", header_hash))
    replies = {}
    for key, type_name, type_hash in asks if out["service"] else []:
        req = GetTypeDescription.Request(type_name=type_name, type_hash=type_hash, include_type_sources=True)
        t = time.monotonic()
        r = spin_future(node, client.call_async(req), timeout)
        replies[key] = None if r is None else dict(
            s=time.monotonic() - t, successful=r.successful, failure_reason=r.failure_reason,
            type_name=r.type_description.type_description.type_name,
            fields=[f.name for f in r.type_description.type_description.fields],
            referenced=[d.type_name for d in r.type_description.referenced_type_descriptions],
            sources=[(s.type_name, s.encoding, s.raw_file_contents) for s in r.type_sources])
    out["replies"] = replies
    node.destroy_node()
    emit(**out)


def reader(topic, depth, count, timeout, quiet):
    from std_msgs.msg import Float64
    try:  # ships with Kilted's rclpy: far less CPU at 1 kHz
        from rclpy.experimental import EventsExecutor as Executor
    except ImportError:  # pragma: no cover
        from rclpy.executors import SingleThreadedExecutor as Executor

    node = rclpy.create_node("dds_interop_reader_%d" % os.getpid())
    got = []
    arrivals = []

    def on_msg(m):
        got.append(int(m.data))
        arrivals.append(time.time())
        if len(got) == 1:
            print("first", flush=True)

    qos = QoSProfile(depth=depth, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.VOLATILE)
    t_ready = time.time()
    node.create_subscription(Float64, topic, on_msg, qos)
    executor = Executor()
    executor.add_node(node)
    end = time.monotonic() + timeout
    while len(got) < count and time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)
        if arrivals and time.time() - arrivals[-1] > quiet:
            break
    gaps = [(a, b) for a, b in zip(got, got[1:]) if b != a + 1]
    emit(start=T_START, ready=t_ready, first_at=arrivals[0] if arrivals else None, n=len(got),
         first=got[0] if got else None, last=got[-1] if got else None, gaps=gaps[:20], n_gaps=len(gaps))
    executor.shutdown()
    node.destroy_node()


def estop(namespace):
    from ahc_msgs.msg import DriverStatus
    from std_msgs.msg import Bool

    node = rclpy.create_node("dds_interop_estop_%d" % os.getpid())
    status = []

    def on_status(m):
        status.append((time.time(), m.estop_engaged))

    latched = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    node.create_subscription(DriverStatus, namespace + "/driver/status", on_status, latched)
    pub = node.create_publisher(Bool, namespace + "/estop", 10)
    t_ready = time.time()
    out = dict(start=T_START, ready=t_ready)

    def spin_until(what, done, timeout=10.0):
        end = time.monotonic() + timeout
        while not done():
            if time.monotonic() > end:
                emit(failed="no %s within %.0f s" % (what, timeout), **out)
                sys.exit(3)
            rclpy.spin_once(node, timeout_sec=0.005)

    spin_until("matched e-stop subscription", lambda: pub.get_subscription_count() >= 1)
    out["matched"] = time.time()
    spin_until("driver status", lambda: status)
    if status[-1][1]:
        emit(failed="the e-stop is engaged already", **out)
        sys.exit(3)
    for engage, key in ((True, "acked"), (False, "cleared")):
        n = len(status)
        out[key.replace("ed", "_published")] = time.time()
        pub.publish(Bool(data=engage))
        spin_until("acknowledgement of %s" % engage, lambda: any(e == engage for _, e in status[n:]), 5.0)
        out[key] = next(t for t, e in status[n:] if e == engage)
    emit(**out)
    node.destroy_node()


def latejoin(topic, secs):
    """A late joiner of a latched topic, with a reader deeper than the writer's history (keep last 1)."""
    from std_msgs.msg import Float64

    node = rclpy.create_node("dds_interop_latejoin_%d" % os.getpid())
    got = []
    deep = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
    created = time.time()
    node.create_subscription(Float64, topic, lambda m: got.append((time.time(), int(m.data))), deep)
    end = time.monotonic() + secs
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.01)
    emit(created=created, got=got)
    node.destroy_node()


def main():
    rclpy.init()
    try:
        mode, args = sys.argv[1], sys.argv[2:]
        if mode == "params":
            params(args[0], float(args[1]))
        elif mode == "pubonce":
            pubonce(args[0], len(args) > 1)
        elif mode == "estop":
            estop(args[0])
        elif mode == "types":
            types(args[0], args[1], float(args[2]))
        elif mode == "latejoin":
            latejoin(args[0], float(args[1]))
        elif mode == "reader":
            reader(args[0], int(args[1]), int(args[2]), float(args[3]), float(args[4]))
        else:
            sys.exit("unknown mode %s" % mode)
    finally:
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
