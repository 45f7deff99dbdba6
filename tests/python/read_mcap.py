"""An MCAP reader itersteer did not write: Foxglove's `mcap` package with
`mcap-protobuf-support`. Opens a file with the index-driven SeekingReader,
checks the summary, statistics, chunk and message indexes, decodes every
message with the schema the file carries, and prints what it found as JSON.
Exits 1 with a message on the first problem."""

import json
import sys

from mcap.reader import SeekingReader, make_reader
from mcap.records import MessageIndex
from mcap.stream_reader import StreamReader
from mcap_protobuf.decoder import DecoderFactory
from mcap_ros2.decoder import DecoderFactory as Ros2DecoderFactory


def fail(message):
    print(f"read_mcap: {message}", file=sys.stderr)
    sys.exit(1)


def indexed_counts(f, summary):
    """Messages per channel according to the message indexes."""
    counts = {}
    for chunk in summary.chunk_indexes:
        if not chunk.message_index_offsets and chunk.message_end_time > 0:
            fail(f"chunk at {chunk.chunk_start_offset} has no message indexes")
        for channel_id, offset in chunk.message_index_offsets.items():
            f.seek(offset)
            record = next(StreamReader(f, skip_magic=True).records)
            if not isinstance(record, MessageIndex) or record.channel_id != channel_id:
                fail(f"no message index for channel {channel_id} at {offset}")
            counts[channel_id] = counts.get(channel_id, 0) + len(record.records)
    return counts


def main(path):
    with open(path, "rb") as f:
        reader = make_reader(
            f, validate_crcs=True, decoder_factories=[DecoderFactory(), Ros2DecoderFactory()]
        )
        if not isinstance(reader, SeekingReader):
            fail("not opened with the index-driven reader")
        summary = reader.get_summary()
        if summary is None:
            fail("no summary section")
        stats = summary.statistics
        if stats is None:
            fail("no statistics")
        if not summary.chunk_indexes:
            fail("no chunk indexes")
        indexed = indexed_counts(f, summary)
        decoded = {}
        last_time = -1
        time_fields = 0
        for schema, channel, message, proto in reader.iter_decoded_messages(log_time_order=False):
            if message.log_time < last_time:
                fail(f"{channel.topic}: message at {message.log_time} after {last_time}")
            last_time = message.log_time
            if message.publish_time != message.log_time:
                fail(f"{channel.topic}: publish_time differs from log_time")
            if schema.encoding == "ros2msg":
                # The signals: a ROS 2 Float64MultiArray of one dimension.
                if len(proto.data) != proto.layout.dim[0].size:
                    fail(f"{channel.topic}: {len(proto.data)} values, layout says otherwise")
                decoded[channel.id] = decoded.get(channel.id, 0) + 1
                continue
            if proto.DESCRIPTOR.full_name != schema.name:
                fail(f"{channel.topic}: decoded as {proto.DESCRIPTOR.full_name}")
            if "t" in proto.DESCRIPTOR.fields_by_name and channel.topic != "/plan/profile":
                if abs(proto.t * 1e9 - message.log_time) > 1.0:
                    fail(f"{channel.topic}: t = {proto.t} s at log time {message.log_time}")
                time_fields += 1
            decoded[channel.id] = decoded.get(channel.id, 0) + 1
        channels = {}
        for channel_id, channel in summary.channels.items():
            expected = stats.channel_message_counts.get(channel_id, 0)
            got = decoded.get(channel_id, 0)
            if got != expected or indexed.get(channel_id, 0) != expected:
                fail(
                    f"{channel.topic}: statistics {expected}, decoded {got}, "
                    f"indexed {indexed.get(channel_id, 0)}"
                )
            channels[channel.topic] = {
                "schema": summary.schemas[channel.schema_id].name,
                "messages": got,
            }
        if sum(decoded.values()) != stats.message_count:
            fail(f"decoded {sum(decoded.values())} of {stats.message_count} messages")
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        attachments = [
            {"name": a.name, "media_type": a.media_type, "bytes": len(a.data)}
            for a in reader.iter_attachments()
        ]
    print(
        json.dumps(
            {
                "messages": stats.message_count,
                "start_ns": stats.message_start_time,
                "end_ns": stats.message_end_time,
                "chunks": len(summary.chunk_indexes),
                "time_fields_checked": time_fields,
                "channels": channels,
                "metadata": metadata,
                "attachments": attachments,
            },
            indent=1,
            sort_keys=True,
        )
    )


if __name__ == "__main__":
    if len(sys.argv) != 2:
        fail("usage: read_mcap.py FILE.mcap")
    try:
        main(sys.argv[1])
    except Exception as e:  # any reader or decoder error fails the check
        fail(f"{type(e).__name__}: {e}")
