#!/usr/bin/env python3
"""Checks a sweep's charts (`firetwin sweep … --rrd FILE`) against the sweep's JSON rows:
`rerun rrd verify`, then, read back with rerun-sdk, every figure of every row plotted against
its axis' timeline (the axis value times a power of ten) with the row's value.

    python3 tests/reference/check_sweep_recording.py SWEEP.rrd SWEEP.json
"""
import json
import math
import subprocess
import sys

from rerun.experimental import RrdReader


def main():
    rrd, rows_path = sys.argv[1], sys.argv[2]
    verify = subprocess.run(["rerun", "rrd", "verify", rrd], capture_output=True, text=True)
    assert verify.returncode == 0, verify.stdout + verify.stderr
    sweep = json.load(open(rows_path))
    axes = sweep["sweep"]["axes"]
    assert len(axes) == 1, "this check reads one-axis sweeps"
    key = axes[0]["key"]
    points = {}  # (entity, timeline value) -> scalars
    timelines = set()
    for chunk in RrdReader(rrd).stream():
        batch = chunk.to_record_batch()
        if "Scalars:scalars" not in batch.schema.names:
            continue
        names = [n for n in batch.schema.names if n.startswith(key)]
        assert len(names) == 1, (chunk.entity_path, batch.schema.names)
        timelines.add(names[0])
        for t, v in zip(batch.column(names[0]).to_pylist(), batch.column("Scalars:scalars").to_pylist()):
            points[(chunk.entity_path, t)] = v
    assert len(timelines) == 1, timelines
    timeline = timelines.pop()
    scale = int(timeline.split("×")[1]) if "×" in timeline else 1
    entity = f"/sweep/{key}/time_s"
    reach = f"/sweep/{key}/reach_m"
    for row in sweep["rows"]:
        t = round(row["values"][0] * scale)
        assert (entity, t) in points, f"no total time at {key} = {row['values'][0]}"
        total = points[(entity, t)][0]
        expected = (row["results"] or {}).get("total_s")
        if expected is None:
            assert math.isnan(total), (row, total)
        else:
            assert abs(total - expected) <= 1e-12 * max(1.0, abs(expected)), (total, expected)
        r_max = points[(reach, t)][1]
        assert abs(r_max - row["r_max_m"]) <= 1e-12, (r_max, row["r_max_m"])
    print(f"{rrd}: verified; {len(sweep['rows'])} variants charted over {timeline}")


if __name__ == "__main__":
    main()
