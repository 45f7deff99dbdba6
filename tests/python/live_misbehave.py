"""Foxglove WebSocket protocol clients that misbehave, for the live server's
tests (tests/it/live.rs), on the `websockets` package.

Usage: live_misbehave.py MODE ws://HOST:PORT [ARG]

Each mode prints "ready" on standard error once its imports are done and
connects when a line arrives on standard input, so that a test can start
several clients at one moment. It prints a JSON report on standard output.

- bad EXPECTED: sends malformed JSON, an unknown op and a subscription to a
  channel that does not exist, collects the status messages they earn,
  then subscribes to every channel and counts EXPECTED messages (or until
  30 s pass). Reports the statuses and the messages per topic.
- stall: subscribes to every channel, then reads nothing until a second
  line arrives on standard input, through a receive buffer of 4 KiB, and
  then drops the connection. Reports the channels it subscribed to.
- read EXPECTED: subscribes to every channel and counts EXPECTED messages
  (or until 60 s pass) without decoding them, as fast as it can. Reports
  the messages per topic.
- leave COUNT: subscribes to every channel, receives COUNT messages and
  closes the connection. Reports what it received.
"""

import asyncio
import json
import socket
import sys
from urllib.parse import urlparse

import websockets

PROTOCOL = "foxglove.sdk.v1"


async def line() -> str:
    return await asyncio.get_running_loop().run_in_executor(None, sys.stdin.readline)


async def advertised(ws) -> list:
    while True:
        frame = await ws.recv()
        if isinstance(frame, str) and json.loads(frame)["op"] == "advertise":
            return json.loads(frame)["channels"]


async def subscribe(ws, channels: list) -> dict:
    """Subscription id -> topic."""
    subs = {i + 1: c for i, c in enumerate(channels)}
    request = [{"id": i, "channelId": c["id"]} for i, c in subs.items()]
    await ws.send(json.dumps({"op": "subscribe", "subscriptions": request}))
    return {i: c["topic"] for i, c in subs.items()}


async def count(ws, topics: dict, expected: int, timeout: float) -> dict:
    counts: dict = {}
    received = 0
    deadline = asyncio.get_running_loop().time() + timeout
    while received < expected:
        left = deadline - asyncio.get_running_loop().time()
        try:
            frame = await asyncio.wait_for(ws.recv(), max(left, 0))
        except (asyncio.TimeoutError, websockets.ConnectionClosed):
            break
        if isinstance(frame, bytes) and frame[0] == 1:
            topic = topics[int.from_bytes(frame[1:5], "little")]
            counts[topic] = counts.get(topic, 0) + 1
            received += 1
    return counts


async def statuses(ws, n: int) -> list:
    found = []
    while len(found) < n:
        frame = await asyncio.wait_for(ws.recv(), 10)
        if isinstance(frame, str):
            op = json.loads(frame)
            if op["op"] == "status":
                found.append({"level": op["level"], "message": op["message"]})
    return found


async def bad(url: str, expected: int) -> dict:
    async with websockets.connect(url, subprotocols=[PROTOCOL], max_size=None) as ws:
        channels = await advertised(ws)
        await ws.send("{not json")
        await ws.send(json.dumps({"op": "frobnicate"}))
        unknown = max(c["id"] for c in channels) + 1000
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": 1, "channelId": unknown}]}))
        found = await statuses(ws, 3)
        topics = await subscribe(ws, channels)
        return {"statuses": found, "unknown_channel": unknown, "topics": await count(ws, topics, expected, 30)}


def small_socket(url: str) -> socket.socket:
    where = urlparse(url)
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    # Before connecting, so that the window the server sees stays small.
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    sock.connect((where.hostname, where.port))
    return sock


async def stall(url: str) -> dict:
    # max_queue=1: the library stops reading the socket once one frame
    # waits, so the server's frames back up to it.
    ws = await websockets.connect(
        url, subprotocols=[PROTOCOL], max_size=None, max_queue=1, sock=small_socket(url)
    )
    topics = await subscribe(ws, await advertised(ws))
    await line()
    ws.transport.abort()
    return {"subscribed": len(topics)}


async def read(url: str, expected: int) -> dict:
    async with websockets.connect(url, subprotocols=[PROTOCOL], max_size=None) as ws:
        topics = await subscribe(ws, await advertised(ws))
        return {"topics": await count(ws, topics, expected, 60)}


async def leave(url: str, n: int) -> dict:
    async with websockets.connect(url, subprotocols=[PROTOCOL], max_size=None) as ws:
        topics = await subscribe(ws, await advertised(ws))
        counts = await count(ws, topics, n, 30)
    return {"received": sum(counts.values())}


async def main() -> None:
    mode, url = sys.argv[1], sys.argv[2]
    print("ready", file=sys.stderr, flush=True)
    await line()
    if mode == "bad":
        report = await bad(url, int(sys.argv[3]))
    elif mode == "stall":
        report = await stall(url)
    elif mode == "read":
        report = await read(url, int(sys.argv[3]))
    elif mode == "leave":
        report = await leave(url, int(sys.argv[3]))
    else:
        raise SystemExit(f"unknown mode {mode}")
    print(json.dumps(report, indent=1, sort_keys=True), flush=True)


if __name__ == "__main__":
    asyncio.run(main())
