"""Decodes a Holdfast recording as a viewer would, independently of the Rust code.

Reads every message with the `mcap` package and decodes it as the channel's encodings say:
JSON validated against the channel's JSON Schema with `jsonschema` (a `null` stands for a number
that is not a number, as the recordings document: JSON has no NaN), protobuf with
`mcap-protobuf-support`'s decoder built from the schema's FileDescriptorSet (Foxglove's
well-known types). Prints a JSON summary on stdout: per topic the schema name, message count, field names, the first and
last messages decoded, the first and last log times; the metadata records; attachment names.
Exit code 1 with the reason on stderr when anything does not decode or validate.
"""

import json
import sys

import jsonschema
from google.protobuf.json_format import MessageToDict
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

# A recorded `null` where a number is declared is NaN (recorder/src/json.rs).
NUMBER_OR_NAN = jsonschema.Draft202012Validator.TYPE_CHECKER.redefine(
    "number",
    lambda checker, v: v is None
    or jsonschema.Draft202012Validator.TYPE_CHECKER.is_type(v, "number"),
)
Validator = jsonschema.validators.extend(
    jsonschema.Draft202012Validator, type_checker=NUMBER_OR_NAN
)


def main(path):
    topics = {}
    validators = {}
    decoders = {}
    protobuf = DecoderFactory()
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        for schema, channel, message in reader.iter_messages():
            if schema is None:
                raise SystemExit(f"{channel.topic}: no schema")
            if schema.encoding == "protobuf" and channel.message_encoding == "protobuf":
                if schema.id not in decoders:
                    decoders[schema.id] = protobuf.decoder_for("protobuf", schema)
                decoded = MessageToDict(
                    decoders[schema.id](message.data), preserving_proto_field_name=True
                )
            elif schema.encoding == "jsonschema" and channel.message_encoding == "json":
                if schema.id not in validators:
                    s = json.loads(schema.data)
                    jsonschema.Draft202012Validator.check_schema(s)
                    validators[schema.id] = Validator(s)
                decoded = json.loads(message.data)
                errors = list(validators[schema.id].iter_errors(decoded))
                if errors:
                    raise SystemExit(
                        f"{channel.topic}: message {message.sequence}: {errors[0].message}"
                    )
            else:
                raise SystemExit(
                    f"{channel.topic}: encodings {schema.encoding}/{channel.message_encoding}"
                )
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
