// Foxglove's own WebSocket protocol client (@foxglove/ws-protocol, pinned in
// package.json), the live tests' second independent reader: it connects under
// the subprotocol it is given, subscribes to every advertised channel, and
// decodes each message with its channel's advertised schema (protobufjs for
// protobuf, @lichtblick/rosmsg2-serialization for CDR).
//
// Usage: node live_client.js ws://HOST:PORT SUBPROTOCOL EXPECTED_MESSAGES TIMEOUT_S
//
// Prints, as JSON: the negotiated subprotocol, the advertised channels, the
// messages received and decoded per topic, the time broadcasts, the first
// /state message's fields and any decoding errors.

"use strict";

const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");
const protobuf = require("protobufjs");
const descriptor = require("protobufjs/ext/descriptor");
const { parse: parseRosmsg } = require("@lichtblick/rosmsg");
const { MessageReader } = require("@lichtblick/rosmsg2-serialization");

const [url, subprotocol, expectedText, timeoutText] = process.argv.slice(2);
const expected = Number(expectedText);
const report = { protocol: null, advertised: 0, received: 0, time_broadcasts: 0, topics: {}, errors: [] };

function decoderOf(channel) {
  if (channel.schemaEncoding === "protobuf") {
    const set = descriptor.FileDescriptorSet.decode(Buffer.from(channel.schema, "base64"));
    const type = protobuf.Root.fromDescriptor(set).lookupType(channel.schemaName);
    return (bytes) => type.toObject(type.decode(bytes), { longs: Number, defaults: true });
  }
  if (channel.schemaEncoding === "ros2msg") {
    const reader = new MessageReader(parseRosmsg(channel.schema, { ros2: true }));
    return (bytes) => reader.readMessage(bytes);
  }
  throw new Error(`${channel.topic}: schema encoding ${channel.schemaEncoding}`);
}

const ws = new WebSocket(url, [subprotocol]);
const client = new FoxgloveClient({ ws });
const channels = new Map();
const finish = () => {
  console.log(JSON.stringify(report));
  process.exit(0);
};
setTimeout(finish, Number(timeoutText) * 1000);

client.on("open", () => {
  report.protocol = ws.protocol;
});
client.on("error", (error) => report.errors.push(String(error && error.message ? error.message : error)));
client.on("close", finish);
client.on("time", () => {
  report.time_broadcasts += 1;
});
client.on("advertise", (advertised) => {
  for (const channel of advertised) {
    report.advertised += 1;
    const topic = { schema: channel.schemaName, encoding: channel.encoding, messages: 0, decoded: 0 };
    report.topics[channel.topic] = topic;
    try {
      channels.set(client.subscribe(channel.id), { topic, name: channel.topic, decode: decoderOf(channel) });
    } catch (error) {
      report.errors.push(String(error.message));
    }
  }
});
client.on("message", ({ subscriptionId, data }) => {
  const entry = channels.get(subscriptionId);
  if (!entry) return;
  entry.topic.messages += 1;
  report.received += 1;
  try {
    const message = entry.decode(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
    entry.topic.decoded += 1;
    if (entry.name === "/state" && !report.first_state) report.first_state = message;
  } catch (error) {
    report.errors.push(`${entry.name}: ${error.message}`);
  }
  if (report.received >= expected) {
    client.close();
  }
});
