"""Foxglove WebSocket protocol clients that misbehave, for the live server's
tests (tests/it/live.rs), on the `websockets` package.

Usage: live_misbehave.py MODE ws://HOST:PORT [ARG]

Each mode prints "ready" on standard error once its imports are done and
connects when a line arrives on standard input, so that a test can start
several clients at one moment. It prints its findings as JSON on standard output.

- bad EXPECTED: sends malformed JSON, an unknown op and a subscription to a
  channel that does not exist, collects the status messages they earn,
  then subscribes to every channel and counts EXPECTED messages (or until
  30 s pass). Reports the statuses and the messages per topic.
- stall: subscribes to every channel, then reads nothing until a second
  line arrives on standard input, through a receive buffer of 4 KiB, and
  then drops the connection. Reports the channels it subscribed to.
- read EXPECTED: subscribes to every channel and counts EXPECTED messages
  (or until 60 s pass) without decoding them, as fast as it can: on a
  plain socket, parsing the frames itself (the protocol's framing is
  RFC 6455's), a few microseconds a message where the library takes tens.
  Reports the messages per topic.
- leave COUNT: subscribes to every channel, receives COUNT messages and
  closes the connection. Reports what it received.
"""

import asyncio
import base64
import json
import os
import socket
import struct
import sys
import time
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


def upgrade(url: str) -> socket.socket:
    """A plain socket after the WebSocket handshake."""
    where = urlparse(url)
    sock = socket.create_connection((where.hostname, where.port))
    key = base64.b64encode(os.urandom(16)).decode()
    sock.sendall(
        (
            f"GET / HTTP/1.1\r\nHost: {where.netloc}\r\nUpgrade: websocket\r\n"
            f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
            f"Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: {PROTOCOL}\r\n\r\n"
        ).encode()
    )
    head = b""
    while b"\r\n\r\n" not in head:
        head += sock.recv(1)
    if not head.startswith(b"HTTP/1.1 101"):
        raise SystemExit(f"handshake refused: {head!r}")
    return sock


def send_text(sock: socket.socket, text: str) -> None:
    """A masked text frame, as a client sends."""
    payload = text.encode()
    mask = os.urandom(4)
    n = len(payload)
    head = bytes([0x81]) + (
        bytes([0x80 | n]) if n < 126 else bytes([0x80 | 126]) + struct.pack(">H", n)
        if n < 65536 else bytes([0x80 | 127]) + struct.pack(">Q", n)
    )
    sock.sendall(head + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))


def frames(sock: socket.socket, deadline: float):
    """(opcode, payload) of each server frame until the deadline."""
    buf = bytearray()
    at = 0
    while time.monotonic() < deadline:
        sock.settimeout(max(deadline - time.monotonic(), 0.001))
        try:
            chunk = sock.recv(1 << 20)
        except socket.timeout:
            return
        if not chunk:
            return
        buf += chunk
        while True:
            if len(buf) - at < 2:
                break
            n = buf[at + 1] & 0x7F
            start = at + 2
            if n == 126:
                if len(buf) - at < 4:
                    break
                (n,) = struct.unpack_from(">H", buf, at + 2)
                start = at + 4
            elif n == 127:
                if len(buf) - at < 10:
                    break
                (n,) = struct.unpack_from(">Q", buf, at + 2)
                start = at + 10
            if len(buf) < start + n:
                break
            yield buf[at] & 0x0F, bytes(buf[start:start + n])
            at = start + n
        del buf[:at]
        at = 0


def read_plain(url: str, expected: int) -> dict:
    sock = upgrade(url)
    deadline = time.monotonic() + 60
    topics, counts, received = None, {}, 0
    for opcode, payload in frames(sock, deadline):
        if opcode == 1 and topics is None:
            op = json.loads(payload)
            if op["op"] == "advertise":
                subs = {i + 1: c for i, c in enumerate(op["channels"])}
                request = [{"id": i, "channelId": c["id"]} for i, c in subs.items()]
                send_text(sock, json.dumps({"op": "subscribe", "subscriptions": request}))
                topics = {i: c["topic"] for i, c in subs.items()}
        elif opcode == 2 and payload[0] == 1:
            topic = topics[int.from_bytes(payload[1:5], "little")]
            counts[topic] = counts.get(topic, 0) + 1
            received += 1
            if received == expected:
                break
    sock.close()
    return {"topics": counts}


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
        findings = await bad(url, int(sys.argv[3]))
    elif mode == "stall":
        findings = await stall(url)
    elif mode == "read":
        findings = read_plain(url, int(sys.argv[3]))
    elif mode == "leave":
        findings = await leave(url, int(sys.argv[3]))
    else:
        raise SystemExit(f"unknown mode {mode}")
    print(json.dumps(findings, indent=1, sort_keys=True), flush=True)


if __name__ == "__main__":
    asyncio.run(main())
