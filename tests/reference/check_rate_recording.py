#!/usr/bin/env python3
"""Checks a rating ladder's charts (`firetwin rate … --rrd FILE`) against the ladder's JSON
rungs: `rerun rrd verify`, then, read back with rerun-sdk, every rung's figures over its
trials plotted on the `rating` timeline at the rung's rating, in its class' series, with the
rung's values (the pass probability and its interval, the medians); each chart's series named
with their class and coloured apart (within a chart and between the classes).

    python3 tests/reference/check_rate_recording.py LADDER.rrd LADDER.json
"""
import json
import math
import subprocess
import sys

from rerun.experimental import RrdReader

# Chart entity -> the row's figures in the order of its series (None: a gap).
VERDICT = {"pass": 1.0, "fail": 0.0, "refused": -1.0}
def spread(r, key, which):
    return r[key][which] if key in r else None


def interval(r, i):
    return r["interval_95"][i] if "interval_95" in r else None


CHARTS = {
    "time_s": lambda r: [spread(r, "total_s", "median"), spread(r, "total_s", "max"),
                         r["discharge_s"]],
    "agent_kg": lambda r: [spread(r, "agent_used_kg", "median")],
    "burning_cells": lambda r: [spread(r, "burning_cells", "median")],
    "pass_probability": lambda r: [r["pass_probability"], interval(r, 0), interval(r, 1)],
    "verdict": lambda r: [VERDICT[r["rule"]]],
}


def main():
    rrd, rows_path = sys.argv[1], sys.argv[2]
    verify = subprocess.run(["rerun", "rrd", "verify", rrd], capture_output=True, text=True)
    assert verify.returncode == 0, verify.stdout + verify.stderr
    ladder = json.load(open(rows_path))
    points = {}  # (entity, rating) -> scalars
    styles = {}  # entity -> (names, colors)
    for chunk in RrdReader(rrd).stream():
        batch = chunk.to_record_batch()
        names = batch.schema.names
        if "Scalars:scalars" in names:
            assert "rating" in names, (chunk.entity_path, names)
            for t, v in zip(batch.column("rating").to_pylist(), batch.column("Scalars:scalars").to_pylist()):
                points[(chunk.entity_path, t)] = v
        if "SeriesLines:names" in names:
            for n, c in zip(batch.column("SeriesLines:names").to_pylist(),
                            batch.column("SeriesLines:colors").to_pylist()):
                if n is not None:
                    styles[chunk.entity_path] = (n, c)
    for row in ladder["rungs"]:
        for chart, figures in CHARTS.items():
            entity = f"/rate/{chart}/{row['class']}"
            key = (entity, row["rating"])
            assert key in points, f"no {chart} for {row['fire']}"
            got = points[key]
            want = figures(row)
            assert len(got) == len(want), (entity, got, want)
            for g, w in zip(got, want):
                if w is None:
                    assert math.isnan(g), (row["fire"], chart, got, want)
                else:
                    assert g == float(w), (row["fire"], chart, got, want)
    classes = ladder["rate"]["classes"]
    for chart in CHARTS:
        colours = []
        for c in classes:
            entity = f"/rate/{chart}/{c}"
            assert entity in styles, f"{entity}: no series style"
            names, cols = styles[entity]
            assert all(n.endswith(f"({c})") for n in names), (entity, names)
            assert len(set(names)) == len(names) and len(set(cols)) == len(cols), (entity, names, cols)
            colours.extend(cols)
        assert len(set(colours)) == len(colours), f"{chart}: classes share a colour: {colours}"
    print(f"{rrd}: verified; {len(ladder['rungs'])} rungs charted over rating")


if __name__ == "__main__":
    main()
