#!/usr/bin/env python3
"""Reads TensorBoard event files with the real `tensorboard` package and prints them as JSON.

The independent reader behind crates/events/tests/tensorboard.rs (which runs it; set
SASRA_PYTHON to pick the interpreter). Needs only `pip install tensorboard` (no TensorFlow).

    python3 tools/read_tfevents.py events PATH...   # PATH: an event file or a run directory
    python3 tools/read_tfevents.py crc HEX...       # TensorBoard's CRC-32C of each hex string

`events` prints, for each PATH:
  - "files": each event file (a PATH itself, or the `*tfevents*` files of a directory in name
    order), read record by record with TensorBoard's own TFRecord reader
    (tensorboard.compat.tensorflow_stub.pywrap_tensorflow.PyRecordReader_New, which checks both
    CRCs) and parsed with its protobuf classes (tensorboard.compat.proto.event_pb2). Each record
    gives wall_time and step, file_version, the summary values, the record's bytes and
    protobuf's own serialization of the parsed event (equal when the writer encodes canonically).
    "error" is the reader's message where it stopped early (a truncated or corrupt record).
  - "accumulator": what TensorBoard loads for PATH with its EventAccumulator (every scalar, no
    sampling): tag -> [{step, wall_time_bits, value_bits}] in load order.
  - "plugin_accumulator": the same through plugin_event_accumulator, the loader that migrates
    simple_value into the scalars plugin's tensors: tag -> {plugin_name, points: [...]}.

Floats are also given as their IEEE bits (f64 wall times as u64, f32 values as u32) so that the
test compares them exactly, NaN included.
"""
import json
import os
import struct
import sys

from tensorboard.backend.event_processing import event_accumulator
from tensorboard.backend.event_processing import plugin_event_accumulator
from tensorboard.compat.proto import event_pb2
from tensorboard.compat.tensorflow_stub import errors
from tensorboard.compat.tensorflow_stub import pywrap_tensorflow
from tensorboard.util import tensor_util


def f64_bits(x):
    return struct.unpack("<Q", struct.pack("<d", x))[0]


def f32_bits(x):
    return struct.unpack("<I", struct.pack("<f", x))[0]


def event_files(path):
    if os.path.isdir(path):
        names = sorted(n for n in os.listdir(path) if "tfevents" in n)
        return [os.path.join(path, n) for n in names]
    return [path]


def read_records(path):
    reader = pywrap_tensorflow.PyRecordReader_New(path.encode(), 0, None, None)
    records, error = [], None
    while True:
        try:
            reader.GetNext()
        except errors.OutOfRangeError:
            break
        except errors.DataLossError as e:
            error = e.message
            break
        data = reader.record()
        event = event_pb2.Event.FromString(data)
        what = event.WhichOneof("what")
        values = []
        if what == "summary":
            for v in event.summary.value:
                kind = v.WhichOneof("value")
                values.append(
                    {
                        "tag": v.tag,
                        "kind": kind,
                        "simple_value_bits": f32_bits(v.simple_value)
                        if kind == "simple_value"
                        else None,
                    }
                )
        records.append(
            {
                "wall_time_bits": f64_bits(event.wall_time),
                "step": event.step,
                "what": what,
                "file_version": event.file_version if what == "file_version" else None,
                "values": values,
                "record_hex": data.hex(),
                "canonical_hex": event.SerializeToString().hex(),
            }
        )
    return {"path": path, "records": records, "error": error}


def accumulate(path):
    acc = event_accumulator.EventAccumulator(
        path, size_guidance={event_accumulator.SCALARS: 0}
    )
    acc.Reload()
    return {
        tag: [
            {
                "step": s.step,
                "wall_time_bits": f64_bits(s.wall_time),
                "value_bits": f32_bits(s.value),
            }
            for s in acc.Scalars(tag)
        ]
        for tag in sorted(acc.Tags()[event_accumulator.SCALARS])
    }


def accumulate_plugin(path):
    acc = plugin_event_accumulator.EventAccumulator(
        path, size_guidance={plugin_event_accumulator.TENSORS: 0}
    )
    acc.Reload()
    out = {}
    for tag in sorted(acc.Tags()[plugin_event_accumulator.TENSORS]):
        points = []
        for t in acc.Tensors(tag):
            value = tensor_util.make_ndarray(t.tensor_proto)
            points.append(
                {
                    "step": t.step,
                    "wall_time_bits": f64_bits(t.wall_time),
                    "dtype": str(value.dtype),
                    "shape": list(value.shape),
                    "value_bits": f32_bits(float(value)) if value.size == 1 else None,
                }
            )
        out[tag] = {
            "plugin_name": acc.SummaryMetadata(tag).plugin_data.plugin_name,
            "points": points,
        }
    return out


def crc(hexes):
    return [
        {
            "hex": h,
            "crc32c": pywrap_tensorflow.crc32c(bytes.fromhex(h)),
            "masked": pywrap_tensorflow.masked_crc32c(bytes.fromhex(h)),
        }
        for h in hexes
    ]


def main(argv):
    if len(argv) < 2 or argv[0] not in ("events", "crc"):
        sys.exit(__doc__)
    if argv[0] == "crc":
        out = crc(argv[1:])
    else:
        out = [
            {
                "path": p,
                "files": [read_records(f) for f in event_files(p)],
                "accumulator": accumulate(p),
                "plugin_accumulator": accumulate_plugin(p),
            }
            for p in argv[1:]
        ]
    json.dump(out, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main(sys.argv[1:])
