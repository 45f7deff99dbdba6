"""A Foxglove WebSocket protocol client (subprotocol foxglove.sdk.v1, the
protocol foxglove.websocket.v1 was renamed to), independent
of the server: the `websockets` package for the transport, and Foxglove's
Python MCAP decoders (mcap-protobuf-support, mcap-ros2-support) for the
messages, built from the schemas the server advertises.

Usage: live_client.py ws://HOST:PORT EXPECTED_MESSAGES TIMEOUT_S [go]

With `go`, it prints "ready" on standard error once its imports are done
and connects when a line arrives on standard input, so that a test can
start several clients at one moment.

Subscribes to every advertised channel in one request, decodes every message
it receives with its channel's advertised schema, and stops after
EXPECTED_MESSAGES messages (or TIMEOUT_S seconds). Prints, as JSON, each
topic's schema, encoding, message count and log times in order of arrival,
whether the arrival order kept log time order, the time broadcasts seen,
the first decoded /state message, and the wall-clock span of the arrivals
against the span of their log times.
"""

import asyncio
import base64
import json
import struct
import sys
import time

import websockets
from mcap.records import Schema
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoders
from mcap_ros2.decoder import DecoderFactory as Ros2Decoders


def decoder(channel: dict):
    encoding = channel["schemaEncoding"]
    if encoding == "protobuf":
        data = base64.b64decode(channel["schema"])
        factory = ProtobufDecoders()
    elif encoding == "ros2msg":
        data = channel["schema"].encode()
        factory = Ros2Decoders()
    else:
        raise ValueError(f"{channel['topic']}: schema encoding {encoding}")
    schema = Schema(id=channel["id"], name=channel["schemaName"], encoding=encoding, data=data)
    decode = factory.decoder_for(channel["encoding"], schema)
    if decode is None:
        raise ValueError(f"{channel['topic']}: no decoder for {channel['encoding']}")
    return decode


def as_dict(message) -> dict:
    return {f.name: getattr(message, f.name) for f in message.DESCRIPTOR.fields if f.type == f.TYPE_DOUBLE}


async def run(url: str, expected: int, timeout: float) -> dict:
    topics: dict = {}
    by_subscription: dict = {}
    ordered = True
    last = -1
    received = 0
    times = 0
    first_state = None
    arrivals = []
    async with websockets.connect(
        url, subprotocols=["foxglove.sdk.v1"], max_size=None
    ) as ws:
        deadline = asyncio.get_running_loop().time() + timeout
        while received < expected:
            left = deadline - asyncio.get_running_loop().time()
            if left <= 0:
                break
            try:
                frame = await asyncio.wait_for(ws.recv(), left)
            except (asyncio.TimeoutError, websockets.ConnectionClosed):
                break
            if isinstance(frame, str):
                op = json.loads(frame)
                if op["op"] == "advertise":
                    subscriptions = []
                    for channel in op["channels"]:
                        sub = len(by_subscription) + 1
                        by_subscription[sub] = (channel, decoder(channel))
                        topics[channel["topic"]] = {
                            "schema": channel["schemaName"],
                            "encoding": channel["encoding"],
                            "messages": 0,
                            "log_times_sorted": True,
                            "last_ns": -1,
                        }
                        subscriptions.append({"id": sub, "channelId": channel["id"]})
                    await ws.send(json.dumps({"op": "subscribe", "subscriptions": subscriptions}))
                continue
            opcode = frame[0]
            if opcode == 2:  # time
                times += 1
                continue
            if opcode != 1:  # message data
                continue
            sub, log_time = struct.unpack_from("<IQ", frame, 1)
            channel, decode = by_subscription[sub]
            message = decode(frame[13:])
            topic = topics[channel["topic"]]
            topic["messages"] += 1
            if log_time < topic["last_ns"]:
                topic["log_times_sorted"] = False
            topic["last_ns"] = log_time
            if log_time < last:
                ordered = False
            last = log_time
            received += 1
            arrivals.append(time.monotonic())
            if channel["topic"] == "/state" and first_state is None:
                first_state = as_dict(message)
    return {
        "received": received,
        "arrival_in_log_time_order": ordered,
        "time_broadcasts": times,
        "topics": topics,
        "first_state": first_state,
        "arrival_span_s": arrivals[-1] - arrivals[0] if arrivals else 0.0,
        "log_span_s": last * 1e-9 if last > 0 else 0.0,
    }


def main() -> None:
    url, expected, timeout = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    if sys.argv[4:] == ["go"]:
        print("ready", file=sys.stderr, flush=True)
        sys.stdin.readline()
    print(json.dumps(asyncio.run(run(url, expected, timeout)), indent=1, sort_keys=True))


if __name__ == "__main__":
    main()
