"""Reads MCAP files written by `ssl-skills convert` (and `simulate game`) with the independent Python readers
(`mcap`, `mcap-protobuf-support`) and checks them against `ssl-skills info --format json`.

Usage: mcap_interop.py INFO_JSON MCAP [INFO_JSON MCAP ...]

Every message of a protobuf channel is decoded with the schema embedded in the file (the
FileDescriptorSet in the channel's schema record, through mcap_protobuf's DecoderFactory); raw
channels (`/ssl_log/type_<id>`, no schema) are counted; JSON channels (the game's
`/ssl_skills/decisions`) must carry a `jsonschema` schema that parses, and every message must
parse as JSON with the fields that schema names. Per-topic counts must equal the
`channels` of the info JSON, and some decoded fields must be sane. Exits non-zero on any failure.
"""

import json
import sys
from collections import Counter

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory


def check(info_path, mcap_path):
    with open(info_path) as f:
        info = json.load(f)
    expected = {c["topic"]: c["messages"] for c in info["channels"]}
    counts = Counter()
    teams = set()
    cameras = set()
    tracker_sources = set()
    decoders = {}
    json_schemas = {}
    factory = DecoderFactory()
    with open(mcap_path, "rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages():
            counts[channel.topic] += 1
            if channel.message_encoding == "json":
                assert schema is not None and schema.encoding == "jsonschema", channel.topic
                fields = json_schemas.setdefault(
                    schema.id, set(json.loads(schema.data)["properties"])
                )
                decoded = json.loads(message.data)
                assert fields >= set(decoded) and {"t_s", "robot", "behaviour"} <= set(decoded), (
                    channel.topic,
                    decoded,
                )
                continue
            if channel.message_encoding != "protobuf":
                assert schema is None, f"{channel.topic}: raw channel with a schema"
                assert channel.metadata.get("ssl_log_type"), channel.topic
                continue
            decoder = decoders.get(channel.id)
            if decoder is None:
                decoder = factory.decoder_for(channel.message_encoding, schema)
                assert decoder is not None, f"{channel.topic}: no decoder for {schema.name}"
                decoders[channel.id] = decoder
            decoded = decoder(message.data)
            if schema.name == "Referee":
                teams.add((decoded.yellow.name, decoded.blue.name))
            elif schema.name.endswith("SSL_WrapperPacket") and decoded.HasField("detection"):
                cameras.add(decoded.detection.camera_id)
            elif schema.name == "TrackerWrapperPacket":
                tracker_sources.add(decoded.source_name)
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    assert dict(counts) == expected, f"counts per topic {dict(counts)} != info {expected}"
    assert info["teams"]["yellow"] and (info["teams"]["yellow"], info["teams"]["blue"]) in teams, teams
    assert sorted(cameras) == info["cameras"], (sorted(cameras), info["cameras"])
    assert tracker_sources == {s["source_name"] for s in info["tracker_sources"]}, tracker_sources
    assert "source" in metadata and metadata["source"].get("file"), metadata
    total = sum(counts.values())
    print(
        f"ok: {mcap_path}: {total} messages decoded with the embedded schemas, "
        f"{len(counts)} topics, teams {sorted(teams)}, cameras {sorted(cameras)}"
    )


def main(argv):
    if len(argv) < 3 or len(argv) % 2 == 0:
        print(__doc__, file=sys.stderr)
        return 2
    for i in range(1, len(argv), 2):
        check(argv[i], argv[i + 1])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
