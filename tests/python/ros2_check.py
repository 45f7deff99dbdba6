"""ROS 2 readers itersteer did not write, on a bag it wrote:

- rosbags (Ternaris) opens the bag directory with its AnyReader, with the
  type store of the bag's distribution and the itersteer_msgs types
  registered from the shipped .msg files, and deserializes every message;
- mcap-ros2-support decodes every message of the bag's .mcap file on its
  own, with the schemas the file carries.

It compares the bag's own type definitions with the type store's (field
names and types; on Jazzy the RIHS01 hashes too), and the bag's values with
the default-format recording of the same run: the true pose, the state, the
command, the planner's statistics and plans, and the log lines.

Usage: ros2_check.py BAG_DIR DISTRO MSG_DIR DEFAULT.mcap [SAMPLE]
SAMPLE > 0 compares every SAMPLE-th message only (long routes). Prints its
findings as JSON; exits 1 with a message on the first problem.

       ros2_check.py --bags DISTRO MSG_DIR LIMIT BAG_DIR...
reads each bag with both readers, without a recording to compare with
(see read_bags). Prints {bag: {counts, rosbags_decoded,
mcap_ros2_decoded}}."""

import json
import math
import sys
from pathlib import Path

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from mcap_ros2.decoder import DecoderFactory as Ros2DecoderFactory
from mcap_ros2.reader import read_ros2_messages
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore


def fail(message):
    print(f"ros2_check: {message}", file=sys.stderr)
    sys.exit(1)


def typestore_of(distro, msg_dir):
    """The distribution's type store with itersteer_msgs registered."""
    store = get_typestore({"humble": Stores.ROS2_HUMBLE, "jazzy": Stores.ROS2_JAZZY}[distro])
    types = {}
    for path in sorted(Path(msg_dir).glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"itersteer_msgs/msg/{path.stem}"))
    store.register(types)
    return store


def check_definitions(reader, store, distro):
    """Each connection's schema parses to the type store's definition."""
    for conn in reader.connections:
        parsed = get_types_from_msg(conn.msgdef.data, conn.msgtype)
        for name, (consts, fields) in parsed.items():
            if store.fielddefs[name][1] != fields:
                fail(f"{conn.topic}: {name} in the bag differs from the type store's")
        if distro == "jazzy":
            expected = store.hash_rihs01(conn.msgtype)
            if conn.digest != expected:
                fail(f"{conn.topic}: type hash {conn.digest}, the type store says {expected}")


def yaw(q):
    return 2.0 * math.atan2(q.z, q.w)


def bag_values(reader, every):
    """Counts per topic and the values compared, deserializing everything."""
    counts, values = {}, {"pose": [], "state": [], "stats": [], "plans": [], "log": [], "cmd": []}
    for conn, _, raw in reader.messages():
        i = counts.get(conn.topic, 0)
        counts[conn.topic] = i + 1
        msg = reader.deserialize(raw, conn.msgtype)
        if every and i % every:
            continue
        if conn.topic == "/tf":
            t = msg.transforms[0]
            if (t.header.frame_id, t.child_frame_id) != ("odom", "base_link"):
                fail(f"/tf: {t.header.frame_id} -> {t.child_frame_id}")
            tr = t.transform.translation
            values["pose"].append([tr.x, tr.y, yaw(t.transform.rotation)])
        elif conn.topic == "/cmd_vel":
            values["cmd"].append([msg.twist.linear.x, msg.twist.angular.z])
        elif conn.topic == "/state":
            values["state"].append([msg.t, msg.s_true, msg.v_true, msg.v_measured, msg.v_reference])
        elif conn.topic == "/planner/stats":
            values["stats"].append([msg.t, msg.outcome, msg.kf_star, msg.lp_solves])
        elif conn.topic == "/plan/profile":
            values["plans"].append([msg.t_start, msg.kf_star, list(msg.v)])
        elif conn.topic == "/rosout":
            values["log"].append([msg.level, msg.name, msg.msg])
    return counts, values


LEVELS = {1: 10, 2: 20, 3: 30, 4: 40}


def default_values(path, every):
    """The same values from the default-format recording."""
    counts, values = {}, {"pose": [], "state": [], "stats": [], "plans": [], "log": [], "cmd": []}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        topics = {"/tf", "/state", "/planner/stats", "/plan/profile", "/events", "/cmd_vel"}
        for _, channel, _, m in reader.iter_decoded_messages(topics=topics):
            i = counts.get(channel.topic, 0)
            counts[channel.topic] = i + 1
            if every and i % every:
                continue
            if channel.topic == "/tf":
                t = m.transforms[0]
                values["pose"].append([t.translation.x, t.translation.y, yaw(t.rotation)])
            elif channel.topic == "/cmd_vel":
                values["cmd"].append([m.v, m.omega])
            elif channel.topic == "/state":
                values["state"].append([m.t, m.s_true, m.v_true, m.v_measured, m.v_reference])
            elif channel.topic == "/planner/stats":
                values["stats"].append([m.t, m.outcome, m.kf_star, m.lp_solves])
            elif channel.topic == "/plan/profile":
                values["plans"].append([m.t_start, m.kf_star, list(m.v)])
            elif channel.topic == "/events":
                values["log"].append([LEVELS[m.level], m.name, m.message])
    return counts, values


def close(a, b):
    if isinstance(a, list):
        return len(a) == len(b) and all(close(x, y) for x, y in zip(a, b))
    if isinstance(a, float):
        return abs(a - b) <= 1e-12 * max(1.0, abs(a))
    return a == b


def main(bag, distro, msg_dir, default, every=0):
    store = typestore_of(distro, msg_dir)
    with AnyReader([Path(bag)], default_typestore=store) as reader:
        check_definitions(reader, store, distro)
        counts, values = bag_values(reader, every)
        declared = {c.topic: c.msgcount for c in reader.connections}
    if counts != {t: n for t, n in declared.items() if n}:
        fail(f"rosbags counted {counts}, the bag declares {declared}")
    # mcap-ros2-support on the .mcap file alone.
    (mcap_file,) = Path(bag).glob("*.mcap")
    decoded = {}
    for m in read_ros2_messages(str(mcap_file)):
        decoded[m.channel.topic] = decoded.get(m.channel.topic, 0) + 1
    if decoded != counts:
        fail(f"mcap-ros2-support decoded {decoded}, rosbags {counts}")
    ref_counts, ref = default_values(default, every)
    for key, name in [("pose", "/tf"), ("state", "/state"), ("stats", "/planner/stats"),
                      ("plans", "/plan/profile"), ("log", "/rosout"), ("cmd", "/cmd_vel")]:
        if not close(values[key], ref[key]):
            first = next((i for i, (a, b) in enumerate(zip(values[key], ref[key]))
                          if not close(a, b)), min(len(values[key]), len(ref[key])))
            fail(f"{name}: differs from the default recording at message {first} "
                 f"({len(values[key])} against {len(ref[key])} compared)")
    print(json.dumps({
        "counts": counts,
        "declared": declared,
        "default_counts": ref_counts,
        "compared": {k: len(v) for k, v in values.items()},
    }, sort_keys=True))


def windows(start, end, width):
    """A time window of `width` ns in the middle of the bag."""
    mid = (start + end) // 2
    return [(mid, mid + width)]


def read_bags(distro, msg_dir, limit, bags, mcap_limit=0):
    """Each bag with both readers: rosbags deserializes every message of a
    bag of at most `limit` messages, and the messages of a 0.25 s window in
    the middle of a larger one (counted from its metadata); mcap-ros2-support
    decodes the window's messages from the .mcap file, counted from its
    statistics, or all of them in a bag of at most `mcap_limit` (the
    environment's ROS2_CHECK_MCAP_LIMIT, 0 unless set)."""
    store = typestore_of(distro, msg_dir)
    decoder = Ros2DecoderFactory()
    out = {}
    for bag in bags:
        with AnyReader([Path(bag)], default_typestore=store) as reader:
            check_definitions(reader, store, distro)
            declared = {c.topic: c.msgcount for c in reader.connections if c.msgcount}
            span = windows(reader.start_time, reader.end_time, 250_000_000)
            whole = sum(declared.values()) <= limit
            whole_mcap = sum(declared.values()) <= mcap_limit
            ranges = [(None, None)] if whole else span
            ours = {}
            for a, b in ranges:
                for conn, _, raw in reader.messages(start=a, stop=b):
                    ours[conn.topic] = ours.get(conn.topic, 0) + 1
                    reader.deserialize(raw, conn.msgtype)
        if whole and ours != declared:
            fail(f"{bag}: rosbags counted {ours}, the bag declares {declared}")
        (mcap_file,) = Path(bag).glob("*.mcap")
        theirs = {}
        with open(mcap_file, "rb") as f:
            mcap = make_reader(f)
            summary = mcap.get_summary()
            counts = {summary.channels[i].topic: n
                      for i, n in summary.statistics.channel_message_counts.items() if n}
            if counts != declared:
                fail(f"{bag}: the .mcap counts {counts}, metadata.yaml {declared}")
            decoders = {}
            for a, b in (ranges if whole_mcap else span):
                for schema, channel, message in mcap.iter_messages(starting_at=a, ending_before=b):
                    if schema.id not in decoders:
                        decoders[schema.id] = decoder.decoder_for(channel.message_encoding, schema)
                    decoders[schema.id](message.data)
                    theirs[channel.topic] = theirs.get(channel.topic, 0) + 1
        if not theirs:
            fail(f"{bag}: mcap-ros2-support decoded nothing")
        print(f"{Path(bag).name}: {sum(declared.values())} messages, rosbags decoded "
              f"{sum(ours.values())}, mcap-ros2-support {sum(theirs.values())}", file=sys.stderr)
        out[Path(bag).name] = {"counts": declared, "rosbags_decoded": sum(ours.values()),
                               "mcap_ros2_decoded": sum(theirs.values())}
    print(json.dumps(out, sort_keys=True))


if __name__ == "__main__":
    if sys.argv[1] == "--bags":
        import os
        mcap_limit = int(os.environ.get("ROS2_CHECK_MCAP_LIMIT", "0"))
        read_bags(sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5:], mcap_limit)
        sys.exit(0)
    main(sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4],
         int(sys.argv[5]) if len(sys.argv) > 5 else 0)
