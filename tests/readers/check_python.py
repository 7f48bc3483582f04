"""Reads a trim-mcap file with the Python `mcap` package, CRCs validated, decodes every JSON
message and validates it against its channel's JSON Schema. With --foxglove-schemas FILE (the
output of foxglove_schemas.mjs), messages on foxglove.* schemas are validated against the
official @foxglove/schemas instead. Prints per-topic counts as JSON. Exit 1 on any failure."""
import json
import sys

import jsonschema
from mcap.reader import make_reader


def main(path: str, official: dict) -> int:
    counts: dict[str, int] = {}
    validators: dict[int, jsonschema.protocols.Validator] = {}
    first: dict[str, dict] = {}
    last_time = -1
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            if message.log_time < last_time:
                print(f"log_time out of order on {channel.topic}", file=sys.stderr)
                return 1
            last_time = message.log_time
            if schema.encoding != "jsonschema" or channel.message_encoding != "json":
                print(f"unexpected encodings on {channel.topic}", file=sys.stderr)
                return 1
            v = validators.get(schema.id)
            if v is None:
                s = json.loads(schema.data)
                if schema.name.startswith("foxglove."):
                    if schema.name not in official:
                        print(f"no official schema for {schema.name}", file=sys.stderr)
                        return 1
                    s = official[schema.name]
                cls = jsonschema.validators.validator_for(s)
                cls.check_schema(s)
                v = validators[schema.id] = cls(s)
            doc = json.loads(message.data)
            v.validate(doc)
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            first.setdefault(channel.topic, doc)
        meta = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        attachments = sorted(a.name for a in reader.iter_attachments())
    stats = summary.statistics
    total = sum(counts.values())
    if stats is not None and stats.message_count != total:
        print(f"statistics say {stats.message_count} messages, read {total}", file=sys.stderr)
        return 1
    json.dump({"counts": counts, "metadata": meta, "attachments": attachments, "first": first}, sys.stdout)
    return 0


if __name__ == "__main__":
    args = sys.argv[1:]
    official = {}
    if len(args) == 3 and args[1] == "--foxglove-schemas":
        with open(args[2]) as f:
            official = json.load(f)
    sys.exit(main(args[0], official))
