#!/usr/bin/env python3
"""Compares the recorded values of two firetwin recordings of the same run: every entity's
every component, row by row in the order logged, with its sim_time. What Rerun stamps per
process (row and chunk ids, log_time, the recording's start time and id) is left out; the
files' bytes differ for those alone.

    python3 tests/reference/compare_recordings.py A.rrd B.rrd
"""
import sys

from rerun.experimental import RrdReader

# Set by Rerun per process or by the wall clock, not by the simulation.
IGNORED = {"rerun.controls.RowId", "log_time", "log_tick", "RecordingInfo:start_time"}


def values(rrd):
    """{(entity, component): [(sim_time, value), ...]} in the order the rows were logged."""
    rows = {}
    for chunk in RrdReader(rrd).stream():
        batch = chunk.to_record_batch()
        row_ids = batch.column("rerun.controls.RowId").to_pylist()
        times = (batch.column("sim_time").to_pylist() if "sim_time" in batch.schema.names
                 else [None] * batch.num_rows)
        for name in batch.schema.names:
            if name in IGNORED or name == "sim_time":
                continue
            for row_id, t, v in zip(row_ids, times, batch.column(name).to_pylist()):
                if v is not None:
                    rows.setdefault((chunk.entity_path, name), []).append((row_id, t, v))
    # Row ids grow in the order rows were logged; the chunking itself may differ between runs.
    return {k: [(t, v) for _, t, v in sorted(r, key=lambda x: x[0])] for k, r in rows.items()}


def main():
    a, b = values(sys.argv[1]), values(sys.argv[2])
    assert a, f"{sys.argv[1]}: nothing recorded"
    only = sorted(set(a) ^ set(b))
    assert not only, f"columns in one recording only: {only[:10]}"
    differ = [k for k in sorted(a) if a[k] != b[k]]
    assert not differ, f"recorded values differ in {len(differ)} columns, e.g. {differ[:5]}"
    print(f"{len(a)} columns, {sum(len(r) for r in a.values())} values, identical")


if __name__ == "__main__":
    main()
