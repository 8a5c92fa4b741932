#!/usr/bin/env python3
"""Fails if any recorded number in a firetwin recording is NaN or infinite: every component of
every entity, nested lists included (images are stored as RGB bytes and carry no floats).

    python3 tests/reference/check_finite.py RUN.rrd [MORE.rrd ...]
"""
import math
import sys

import pyarrow as pa
from rerun.experimental import RrdReader


def bad(v):
    """The first non-finite float inside v, or None."""
    if isinstance(v, float):
        return None if math.isfinite(v) else v
    if isinstance(v, (list, tuple)):
        for x in v:
            b = bad(x)
            if b is not None:
                return b
    if isinstance(v, dict):
        return bad(list(v.values()))
    return None


def check(path):
    numbers = 0
    for chunk in RrdReader(path).stream():
        batch = chunk.to_record_batch()
        for name in batch.schema.names:
            column = batch.column(name)
            if pa.types.is_temporal(column.type):
                continue  # time stamps: integers, never NaN
            for v in column.to_pylist():
                b = bad(v)
                assert b is None, f"{chunk.entity_path} {name}: {b}"
                numbers += 1
    assert numbers > 0, f"{path}: nothing recorded"
    print(f"{path}: {numbers} recorded values, all finite")


def main():
    assert len(sys.argv) > 1, __doc__
    for path in sys.argv[1:]:
        check(path)


if __name__ == "__main__":
    main()
