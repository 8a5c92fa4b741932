#!/usr/bin/env python3
"""MuJoCo stepping the comparable model (comparable.xml) bare: µs per 1 ms step.

    python3 benches/comparable/mujoco_step.py [--steps N] [--repeats R]

The loop runs in C (`mj_step(m, d, nstep)`), after a 1 s settle. Prints one JSON line:
the median and the range over the repeats, and the real-time factor of the median.
"""
import argparse
import json
import math
import os
import time

import mujoco

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    m = mujoco.MjModel.from_xml_path(os.path.join(HERE, "comparable.xml"))
    d = mujoco.MjData(m)
    # The arm folded forward as the plant's default initial state (URDF joint values).
    q = [0.0, math.radians(60), math.radians(-80), math.radians(20), math.radians(-30)]
    d.qpos[7:12] = q
    d.ctrl[:] = q
    mujoco.mj_forward(m, d)
    mujoco.mj_step(m, d, nstep=1000)
    times = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, nstep=args.steps)
        times.append((time.perf_counter() - t0) / args.steps * 1e6)
    times.sort()
    med = times[len(times) // 2]
    print(json.dumps({
        "engine": f"MuJoCo {mujoco.__version__} implicitfast",
        "us_per_step_median": round(med, 2),
        "us_per_step_min": round(times[0], 2),
        "us_per_step_max": round(times[-1], 2),
        "real_time_factor": round(1000.0 / med, 1),
        "contacts": int(d.ncon),
        "chassis_z_m": round(float(d.qpos[2]), 4),
    }))


if __name__ == "__main__":
    main()
