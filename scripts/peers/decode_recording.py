"""Decodes a Holdfast recording as a viewer would, independently of the Rust code.

Reads every message with the `mcap` package, parses it as the channel's message encoding
says (json), validates it against the channel's JSON Schema with `jsonschema`, and prints a
JSON summary on stdout: per topic the schema name, message count, field names, the first and
last messages decoded, the first and last log times; the metadata records; attachment names.
Exit code 1 with the reason on stderr when anything does not decode or validate.
"""

import json
import sys

import jsonschema
from mcap.reader import make_reader


def main(path):
    topics = {}
    validators = {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        for schema, channel, message in reader.iter_messages():
            if schema is None or schema.encoding != "jsonschema":
                raise SystemExit(f"{channel.topic}: schema encoding is not jsonschema")
            if channel.message_encoding != "json":
                raise SystemExit(f"{channel.topic}: message encoding is not json")
            if schema.id not in validators:
                s = json.loads(schema.data)
                jsonschema.Draft202012Validator.check_schema(s)
                validators[schema.id] = jsonschema.Draft202012Validator(s)
            decoded = json.loads(message.data)
            errors = list(validators[schema.id].iter_errors(decoded))
            if errors:
                raise SystemExit(f"{channel.topic}: message {message.sequence}: {errors[0].message}")
            t = topics.setdefault(
                channel.topic,
                {
                    "schema": schema.name,
                    "count": 0,
                    "fields": sorted(decoded.keys()),
                    "first": decoded,
                    "first_log_time": message.log_time,
                },
            )
            t["count"] += 1
            t["last"] = decoded
            t["last_log_time"] = message.log_time
        f.seek(0)
        reader = make_reader(f)
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        attachments = [a.name for a in reader.iter_attachments()]
    out = {
        "topics": topics,
        "metadata": metadata,
        "attachments": attachments,
        "compression": sorted(
            {c.compression for c in summary.chunk_indexes} if summary else []
        ),
    }
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main(sys.argv[1])
