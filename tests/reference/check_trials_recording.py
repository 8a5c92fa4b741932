#!/usr/bin/env python3
"""Checks the charts of `firetwin run SCENARIO --trials N --rrd FILE` against the trials' JSON
(`--report FILE`): `rerun rrd verify`, then, read back with rerun-sdk, on the `trial` timeline
every trial's figures with the spread's min / median / max beside them, its verdict, and the
pass probability with its interval; each chart's series named.

    python3 tests/reference/check_trials_recording.py TRIALS.rrd TRIALS.json
"""
import json
import math
import subprocess
import sys

from rerun.experimental import RrdReader

VERDICT = {"pass": 1.0, "fail": 0.0, "refused": -1.0}


def main():
    rrd, json_path = sys.argv[1], sys.argv[2]
    verify = subprocess.run(["rerun", "rrd", "verify", rrd], capture_output=True, text=True)
    assert verify.returncode == 0, verify.stdout + verify.stderr
    trials = json.load(open(json_path))
    points = {}  # (entity, trial) -> scalars
    names = {}  # entity -> series names
    for chunk in RrdReader(rrd).stream():
        batch = chunk.to_record_batch()
        cols = batch.schema.names
        if "Scalars:scalars" in cols:
            assert "trial" in cols, (chunk.entity_path, cols)
            for t, v in zip(batch.column("trial").to_pylist(),
                            batch.column("Scalars:scalars").to_pylist()):
                points[(chunk.entity_path, t)] = v
        if "SeriesLines:names" in cols:
            for n in batch.column("SeriesLines:names").to_pylist():
                if n is not None:
                    names[chunk.entity_path] = n
    spread = trials["spread"]
    assert spread, "no figures"
    lo, hi = trials["interval_95"]

    def same(got, want):
        assert len(got) == len(want), (got, want)
        for g, w in zip(got, want):
            assert (math.isnan(g) if w is None else g == float(w)), (got, want)

    for row in trials["rows"]:
        t = row["trial"]
        for figure, s in spread.items():
            entity = f"/trials/{figure}"
            assert (entity, t) in points, f"no {figure} for trial {t}"
            same(points[(entity, t)], [row.get(figure), s["min"], s["median"], s["max"]])
        same(points[("/trials/verdict", t)], [VERDICT[row["verdict"]]])
        same(points[("/trials/pass_probability", t)], [trials["pass_probability"], lo, hi])
    for figure in spread:
        entity = f"/trials/{figure}"
        assert names.get(entity) == [figure, "min", "median", "max"], (entity, names.get(entity))
    assert names["/trials/pass_probability"][0].startswith("pass probability"), names
    print(f"{rrd}: verified; {len(trials['rows'])} trials, {len(spread)} figures charted")


if __name__ == "__main__":
    main()
