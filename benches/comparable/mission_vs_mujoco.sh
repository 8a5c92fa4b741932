#!/bin/bash
# The whole physics 20A mission (physics, control, fire, camera; no recording) beside MuJoCo
# stepping the comparable model bare, alternating, in one run:
#     benches/comparable/mission_vs_mujoco.sh [RUNS]
# Prints each run and the ratio of the mission's real-time factor to MuJoCo's (the issue's
# figure: ≥ 0.4 now, 1 the long-term aim). Build first: cargo build --release.
# FIRETWIN_BIN=PATH measures another build of firetwin against the same MuJoCo loop.
set -euo pipefail
cd "$(dirname "$0")/../.."
runs=${1:-3}
bin=${FIRETWIN_BIN:-target/release/firetwin}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for i in $(seq 1 "$runs"); do
  "$bin" run scenarios/class_20a.toml --plant physics --quiet --report "$tmp/r$i.json" >/dev/null || true
  python3 benches/comparable/mujoco_step.py >"$tmp/m$i.json"
done
python3 - "$tmp" "$runs" <<'PY'
import json, statistics, sys
d, n = sys.argv[1], int(sys.argv[2])
rows = []
for i in range(1, n + 1):
    r = json.load(open(f"{d}/r{i}.json"))
    m = json.load(open(f"{d}/m{i}.json"))
    rows.append((r["perf"]["wall_s"], r["perf"]["real_time_factor"], m["us_per_step_median"], m["real_time_factor"]))
    print(f"run {i}: mission wall {rows[-1][0]:.3f} s, RTF {rows[-1][1]:.1f}x | MuJoCo {rows[-1][2]:.2f} us/step, RTF {rows[-1][3]:.1f}x | ratio {rows[-1][1] / rows[-1][3]:.3f}")
mission = statistics.median(r[1] for r in rows)
mj = statistics.median(r[3] for r in rows)
print(f"median: mission RTF {mission:.1f}x, MuJoCo RTF {mj:.1f}x, ratio {mission / mj:.3f}")
PY
