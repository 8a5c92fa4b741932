#!/usr/bin/env python3
"""Checks a firetwin recording against the report of the same run, with Rerun's own tools:
`rerun rrd verify`, then the chunks read back with rerun-sdk's RRD reader: the entities a
user looks for, the plotted maximum error equal to the report's, the nozzle error plotted
during the passes with the report's maxima and the passes marked, the detections' labels
shown only while their flames burn and refreshed, every plot's series named
and in colours of their own (references lighter and thinner), the thermal camera as a
colour-mapped temperature image with a frame at every look, the arm and the chassis in sync at
each K as the report states it, and on the Rapier plant a chassis that rolls and pitches.

    python3 tests/reference/check_recording.py RUN.rrd RUN.json
"""
import json
import re
import subprocess
import sys

from rerun.experimental import RrdReader

REQUIRED = [
    "/world/robot/chassis",
    "/world/robot/chassis/link_1/link_2/link_3/link_4/link_5/nozzle",
    "/world/fire/cells",
    "/world/paths/chassis_reference",
    "/world/paths/chassis_actual",
    "/world/paths/nozzle_actual",
    "/world/paths/nozzle_reference",
    "/world/points/A",
    "/world/points/K",
    "/log/mission",
    "/plots/joints",
    "/plots/nozzle",
    "/plots/nozzle_error/in_pass",
    "/plots/nozzle_error/off_pass",
    "/plots/passes",
    "/plots/joint_error",
    "/plots/torque",
    "/plots/chassis_error",
    "/plots/heading_error",
    "/plots/tracks",
    "/plots/chassis",
    "/plots/agent",
    "/plots/fire",
    "/camera/thermal",
    "/camera/thermal/detections",
]

PLOTS = [e for e in REQUIRED if e.startswith("/plots/")]

# A thermal frame shows at least this many distinct temperatures (the fire is not one colour).
MIN_THERMAL_VALUES = 64
# Frames in a run: the looks' and the recording's own at `record.thermal_hz` (1 Hz).
MIN_THERMAL_FRAMES = 5


def seconds(t):
    return t.total_seconds() if hasattr(t, "total_seconds") else t / 1e9


def series(chunks, entity, index=0):
    """(time_s, value) pairs of one series of a plot (its `index`th scalar), in time order."""
    rows = []
    for c in chunks:
        if c.entity_path != entity or "Scalars:scalars" not in c.to_record_batch().schema.names:
            continue
        batch = c.to_record_batch()
        times = batch.column("sim_time").to_pylist()
        values = batch.column("Scalars:scalars").to_pylist()
        for t, v in zip(times, values):
            rows.append((seconds(t), v[index]))
    rows.sort()
    return rows


def column(chunks, entity, name):
    """(time_s or None, value) of every row of `entity` that has component `name`."""
    rows = []
    for c in chunks:
        if c.entity_path != entity:
            continue
        batch = c.to_record_batch()
        if name not in batch.schema.names:
            continue
        times = (batch.column("sim_time").to_pylist() if "sim_time" in batch.schema.names
                 else [None] * batch.num_rows)
        for t, v in zip(times, batch.column(name).to_pylist()):
            if v is not None:
                rows.append((None if t is None else seconds(t), v))
    return rows


def check_plots(chunks):
    """Every plot: one name, colour and width per series, the colours distinct, each
    reference lighter (its channels at least its measured series') and thinner."""
    for plot in PLOTS:
        styles = column(chunks, plot, "SeriesLines:colors")
        assert styles, f"{plot}: no series colours"
        colors = styles[0][1]
        names = column(chunks, plot, "SeriesLines:names")[0][1]
        widths = column(chunks, plot, "SeriesLines:widths")[0][1]
        width = len(column(chunks, plot, "Scalars:scalars")[0][1])
        assert len(colors) == len(names) == len(widths) == width, (plot, colors, names, width)
        assert len(set(colors)) == len(colors), f"{plot}: series share a colour: {colors}"
        assert len(set(names)) == len(names), f"{plot}: series share a name: {names}"
        rgb = lambda c: [(c >> 24) & 255, (c >> 16) & 255, (c >> 8) & 255]
        for i, name in enumerate(names):
            if name.endswith("_ref"):
                j = names.index(name[: -len("_ref")])
                assert widths[i] < widths[j], f"{plot}: {name} is not thinner"
                assert all(a >= b for a, b in zip(rgb(colors[i]), rgb(colors[j]))) and \
                    sum(rgb(colors[i])) > sum(rgb(colors[j])), f"{plot}: {name} is not lighter"


# The plotted nozzle error during the passes against the report's `arm_tracking.max_abs_mm`.
NOZZLE_TOLERANCE_MM = 0.1


def check_nozzle_error(chunks, report):
    """The nozzle error in the passes is the report's: per axis its max |value| is the report's
    `arm_tracking.max_abs_mm` (within 0.1 mm); the passes are marked (`/plots/passes`, series
    "pass" 1 exactly where the in-pass series has values); the off-pass series has no values
    in a pass; each breaks where it stops (a `Clear`)."""
    def rows(entity):
        out = []
        for c in chunks:
            if c.entity_path != entity:
                continue
            batch = c.to_record_batch()
            if "Scalars:scalars" not in batch.schema.names:
                continue
            for t, v in zip(batch.column("sim_time").to_pylist(),
                            batch.column("Scalars:scalars").to_pylist()):
                out.append((seconds(t), v))
        return sorted(out, key=lambda r: r[0])

    in_pass = rows("/plots/nozzle_error/in_pass")
    off_pass = rows("/plots/nozzle_error/off_pass")
    names = column(chunks, "/plots/passes", "SeriesLines:names")[0][1]
    k = names.index("pass")
    marked = {round(t, 6) for t, v in rows("/plots/passes") if v[k] == 1.0}
    want = report["arm_tracking"]["max_abs_mm"]
    for i, axis in enumerate("xyz"):
        got = max((abs(v[i]) for _, v in in_pass), default=0.0)
        assert abs(got - want[axis]) <= NOZZLE_TOLERANCE_MM, \
            f"nozzle error {axis} in the passes: plotted max {got} mm, report {want[axis]} mm"
    times = {round(t, 6) for t, _ in in_pass}
    assert times == marked, \
        f"passes marked at {len(marked)} steps, the in-pass error at {len(times)}"
    inside = [t for t, _ in off_pass if round(t, 6) in marked]
    assert not inside, f"off-pass error plotted in a pass at {inside[:5]}"
    clears = column(chunks, "/plots/nozzle_error/in_pass", "Clear:is_recursive")
    if in_pass:
        assert clears, "the in-pass series never breaks"
    return want, len(times)


def check_thermal(chunks, report):
    """The thermal image: colour-mapped (a thermal map, with its range), many temperatures in
    a frame, a frame at Home and at the Stage II look, and enough frames in the run."""
    frames = column(chunks, "/camera/thermal", "DepthImage:buffer")
    assert len(frames) >= MIN_THERMAL_FRAMES, f"{len(frames)} thermal frames"
    colormaps = {v[0] for _, v in column(chunks, "/camera/thermal", "DepthImage:colormap")}
    assert colormaps == {2}, f"thermal colour map {colormaps} (2 = inferno)"
    ranges = column(chunks, "/camera/thermal", "DepthImage:depth_range")
    assert ranges and all(r[0][1] > r[0][0] for _, r in ranges), ranges
    fmt = column(chunks, "/camera/thermal", "DepthImage:format")[0][1][0]
    assert fmt["channel_datatype"] == 8, fmt  # u16: whole kelvin
    values = max(len(set(zip(v[0][0::2], v[0][1::2]))) for _, v in frames)
    assert values >= MIN_THERMAL_VALUES, f"at most {values} temperatures in a frame"
    times = sorted(t for t, _ in frames)
    assert times[0] == 0.0, f"no frame at Home (first at {times[0]} s)"
    looks = [t for t, v in column(chunks, "/log/mission", "TextLog:text")
             if "the camera finds" in v[0]]
    for t in looks:
        assert any(abs(f - t) < 1e-9 for f in times), f"no frame at the Stage II look ({t} s)"
    if report["flames"]["detected_stage2"] > 0:
        assert column(chunks, "/world/points/F", "Points3D:positions")


# A label on screen is logged again at least this often (s of simulated time).
LABEL_REFRESH_S = 2.0
# The entities that show detections, by the component that holds their items.
DETECTIONS = {
    "/camera/thermal/detections": "Boxes2D:centers",
    "/world/points/F": "Points3D:positions",
    "/world/points/hot_spots": "Points3D:positions",
}


def check_labels(chunks, report):
    """The detections live with their flames: while an entity shows some, it is logged again
    at least every 2 s of simulated time, with labels that give a temperature, and only while
    the fire burns; when the fire is out at the end, every one of them is cleared."""
    end = max(t for t, _ in series(chunks, "/plots/chassis_error"))
    burning = series(chunks, "/plots/fire")
    labelled = 0
    for entity, component in DETECTIONS.items():
        events = []  # (time, shown)
        for c in chunks:
            if c.entity_path != entity:
                continue
            batch = c.to_record_batch()
            names = batch.schema.names
            if "sim_time" not in names:
                continue
            times = [seconds(t) for t in batch.column("sim_time").to_pylist()]
            if component in names:
                for t, v in zip(times, batch.column(component).to_pylist()):
                    if v is not None:
                        events.append((t, len(v) > 0))
            if "Clear:is_recursive" in names:
                for t, v in zip(times, batch.column("Clear:is_recursive").to_pylist()):
                    if v is not None:
                        events.append((t, False))
            label_column = component.split(":")[0] + ":labels"
            if label_column in names:
                for v in batch.column(label_column).to_pylist():
                    for label in v or []:
                        assert re.fullmatch(r"[FH]\d+ \d+ K", label), f"{entity}: label {label!r}"
                        labelled += 1
        events.sort()
        for (t, shown), nxt in zip(events, events[1:] + [(end, None)]):
            if not shown:
                continue
            assert nxt[0] - t <= LABEL_REFRESH_S + 1e-9, \
                f"{entity}: shown at {t:.3f} s and not logged again until {nxt[0]:.3f} s"
            near = [b for s, b in burning if abs(s - t) <= 0.011]
            assert any(b > 0 for b in near), \
                f"{entity}: shown at {t:.3f} s with no cell burning"
        if report["flames"]["burning_cells"] == 0 and events:
            assert not events[-1][1], f"{entity}: still shown at the end ({events[-1][0]:.3f} s)"
    return labelled


# The visual meshes the shipped URDF names (assets/, made by assets/generate_meshes.py).
MESHES = {"/world/robot/chassis/visual_0", "/world/robot/chassis/visual_1",
          "/world/robot/chassis/link_1/visual_0",
          "/world/robot/chassis/link_1/link_2/link_3/link_4/link_5/nozzle/visual_0"}


def check_assets(chunks):
    """The meshes are in the recording as Asset3D with an OBJ's bytes (vertices and faces)."""
    found = {}
    for entity in MESHES:
        blobs = column(chunks, entity, "Asset3D:blob")
        assert blobs, f"{entity}: no mesh"
        text = bytes(blobs[0][1][0]).decode()
        assert text.count("\nv ") >= 8 and text.count("\nf ") >= 6, f"{entity}: not a mesh"
        found[entity] = len(text)
    return found


def check_chassis(chunks, report):
    """On the Rapier plant the chassis is drawn from the physics pose: it rolls or pitches."""
    quats = [q[0] for _, q in column(chunks, "/world/robot/chassis", "Transform3D:quaternion")]
    assert quats, "no chassis pose"
    tilt = max((qx * qx + qy * qy) ** 0.5 for qx, qy, _, _ in quats)
    if report["plant"] == "Rapier physics":
        assert tilt > 1e-5, f"the chassis never rolls or pitches (max |q_xy| {tilt})"
        assert column(chunks, "/world/contacts/forces", "Arrows3D:vectors"), "no contact forces"
    else:
        assert tilt == 0.0, f"a planar plant's chassis tilts ({tilt})"


def check_sync(chunks, report):
    """At each K of Stage I the mission log says, at the time the chassis reached it, when the
    arm was back in its carry pose: the report's `timing_s.edges`."""
    lines = [(t, v[0]) for t, v in column(chunks, "/log/mission", "TextLog:text")
             if v[0].startswith("sync: ")]
    edges = report["timing_s"]["edges"]
    assert len(lines) == len(edges), f"{len(lines)} sync lines for {len(edges)} edges"
    for i, e in enumerate(edges):
        want = (f"sync: K{i + 2}: the chassis at {e['chassis_at_k']:.3f} s, "
                f"the arm back in carry at {e['arm_done']:.3f} s")
        assert any(abs(t - e["chassis_at_k"]) < 1e-6 and v.startswith(want) for t, v in lines), \
            f"no '{want}' at {e['chassis_at_k']} s: {lines}"


def main():
    rrd, report_path = sys.argv[1], sys.argv[2]
    verify = subprocess.run(["rerun", "rrd", "verify", rrd], capture_output=True, text=True)
    assert verify.returncode == 0, verify.stdout + verify.stderr
    report = json.load(open(report_path))
    chunks = list(RrdReader(rrd).stream())
    entities = {c.entity_path for c in chunks}
    missing = [e for e in REQUIRED if e not in entities]
    assert not missing, f"missing entities: {missing}"
    start, end = report["sim"]["stage1_start_s"], report["sim"]["stage1_end_s"]
    e1 = [abs(v) for t, v in series(chunks, "/plots/chassis_error", 0)
          if start - 1e-9 <= t <= end + 1e-9]
    assert e1, "no e1 samples in Stage I"
    expected = report["chassis_tracking"]["max_e1_mm"]
    assert abs(max(e1) - expected) <= 1e-9 * max(1.0, expected), (max(e1), expected)
    steps = len(series(chunks, "/plots/chassis_error"))
    assert steps == report["sim"]["steps"], (steps, report["sim"]["steps"])
    check_plots(chunks)
    nozzle, pass_steps = check_nozzle_error(chunks, report)
    check_thermal(chunks, report)
    check_labels(chunks, report)
    check_sync(chunks, report)
    check_chassis(chunks, report)
    check_assets(chunks)
    print(f"{rrd}: verified; {len(entities)} entities; max |e1| {max(e1):.6f} mm = report; "
          f"{steps} plotted steps; nozzle max in the passes = report "
          f"({nozzle['x']:.3f}/{nozzle['y']:.3f}/{nozzle['z']:.3f} mm, {pass_steps} steps)")


if __name__ == "__main__":
    main()
