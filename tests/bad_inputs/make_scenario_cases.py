#!/usr/bin/env python3
"""Writes the malformed-scenario corpus in tests/bad_inputs/scenarios/ from the shipped
scenarios/class_20a.toml, one defect per file, with cases.toml naming the message fragment each
must be refused with and where the message must point: `line`/`column` (the parser's
position), `field` (the key named), or `names` (for a plan the robot cannot do: what the
message names instead).

    python3 tests/bad_inputs/make_scenario_cases.py
"""
import json
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
OUT = ROOT / "tests" / "bad_inputs" / "scenarios"
# The same scenario, its URDF path seen from OUT.
BASE = (ROOT / "scenarios" / "class_20a.toml").read_text().replace(
    '"../urdf/', '"../../../urdf/')

CASES = []


def position(text, at):
    """1-based line and column of `at` in text: of its first character, or of the character
    after a `|` in it."""
    i = text.index(at.replace("|", "")) + max(at.find("|"), 0)
    line = text[:i].count("\n") + 1
    return line, i - (text.rfind("\n", 0, i) + 1) + 1


def edit(old, new):
    assert BASE.count(old) == 1, old
    return BASE.replace(old, new)


def case(file, text, message, at=None, field=None, names=None):
    """`at`: the text the parser's line:column points to (its first occurrence, see
    `position`)."""
    line, column = position(text, at) if at is not None else (None, None)
    CASES.append(dict(file=file, text=text, message=message, line=line, column=column,
                      field=field, names=names))


def append(table):
    return BASE + "\n" + table


# TOML syntax and structure.
case("broken_toml.toml", edit("[fire]", "[fire"), "unclosed table, expected `]`", at="\nclass")
case("duplicate_key.toml", edit("charge_kg = 6.0", "charge_kg = 6.0\ncharge_kg = 9.0"),
     "duplicate key", at="charge_kg = 9.0")
case("empty.toml", "", "missing field `seed`", at="", field="seed")
case("missing_table.toml", BASE[: BASE.index("[arm]")], "missing field `arm`", at="", field="arm")
case("unknown_key_top.toml", edit("seed = 20", "seed = 20\ncolour = \"red\""),
     "unknown field `colour`", at="colour", field="colour")
case("unknown_key_nested.toml", edit("speed_mps = 0.88", "speed_mps = 0.88\nspeed_kph = 3"),
     "unknown field `speed_kph`", at="speed_kph", field="chassis.speed_kph")
case("unknown_key_deep.toml", append("[fire.model]\nflame_temp_c = 900\n"),
     "unknown field `flame_temp_c`", at="flame_temp_c", field="fire.model.flame_temp_c")
case("unknown_table.toml", append("[nozzle]\ndiameter_mm = 8\n"), "unknown field `nozzle`",
     at="[|nozzle]", field="nozzle")
case("wrong_type_string.toml", edit("discharge_time_s = 15.0", 'discharge_time_s = "fifteen"'),
     'invalid type: string "fifteen", expected f64', at='"fifteen"',
     field="extinguisher.discharge_time_s")
case("wrong_type_rating.toml", edit("rating = 20", 'rating = "20A"'),
     'invalid type: string "20A", expected u32', at='"20A"', field="fire.rating")
case("wrong_type_table.toml",
     edit("[arm]\nnozzle_speed_mps = 1.4", "").replace("seed = 20", "seed = 20\narm = 1.4"),
     "invalid type: floating point `1.4`, expected struct ArmSpec", at="arm = |1.4", field="arm")
case("non_utf8.toml", edit("# The paper's case", "# The paper\xe9s case"),
     "not UTF-8 text (byte 0xe9)", at="\xe9")

# Values out of range.
case("zero_charge.toml", edit("charge_kg = 6.0", "charge_kg = 0.0"),
     "must be a finite number > 0, found 0", at="charge_kg = |0.0", field="extinguisher.charge_kg")
case("negative_discharge_time.toml", edit("discharge_time_s = 15.0", "discharge_time_s = -1"),
     "must be a finite number > 0, found -1", at="discharge_time_s = |-1", field="extinguisher.discharge_time_s")
case("negative_control_period.toml", append("[time]\ncontrol_period_s = -0.001\n"),
     "-0.001 is outside the range [1e-4, 0.01] s", at="control_period_s = -",
     field="time.control_period_s")
# Once accepted, and a run of 3600 s at 1 ns never ended.
case("tiny_control_period.toml", append("[time]\ncontrol_period_s = 1e-9\n"),
     "1e-9 is outside the range [1e-4, 0.01] s", at="control_period_s = 1e-9",
     field="time.control_period_s")
case("dotted_control_period.toml", BASE.replace("seed = 20", "seed = 20\ntime.control_period_s = 1e-9", 1),
     "1e-9 is outside the range [1e-4, 0.01] s", at="time.|control_period_s = 1e-9",
     field="time.control_period_s")
case("long_fire_period.toml", append("[time]\nfire_period_s = 5.0\n"),
     "at most 1 s", at="fire_period_s = 5.0", field="time.fire_period_s")
case("fire_period_not_a_multiple.toml", append("[time]\nfire_period_s = 0.0015\n"),
     "must be a whole multiple", at="fire_period_s = 0.0015", field="time.fire_period_s")
# The fire period left at its 0.01 s: the key that makes it wrong is the one the text sets.
case("control_period_not_dividing_fire_period.toml", append("[time]\ncontrol_period_s = 0.003\n"),
     "time.fire_period_s: 0.01 must be a whole multiple", at="control_period_s = 0.003",
     field="time.control_period_s")
case("negative_hold.toml", append("[time]\nhold_s = -180.0\n"),
     "-180 is outside the range [0, 3600] s", at="hold_s = -180.0", field="time.hold_s")
# The hold is simulated in 0.1 s steps: 1e300 s never ended.
case("endless_hold.toml", append("[time]\nhold_s = 1e300\n"),
     "1e300 is outside the range [0, 3600] s", at="hold_s = 1e300", field="time.hold_s")
# Once an allocation sized by it aborted the process.
case("max_sim_too_long.toml", append("[time]\nmax_sim_s = 1e12\n"), "must be in (0, 3600] s",
     at="max_sim_s = 1e12", field="time.max_sim_s")
case("nan_speed.toml", edit("speed_mps = 0.88", "speed_mps = nan"),
     "must be a finite number > 0, found NaN", at="speed_mps = |nan", field="chassis.speed_mps")
case("inf_nozzle_speed.toml", edit("nozzle_speed_mps = 1.4", "nozzle_speed_mps = inf"),
     "must be a finite number > 0, found inf", at="nozzle_speed_mps = |inf", field="arm.nozzle_speed_mps")
case("nan_spray_range.toml", append("[spray]\nrange_m = nan\n"),
     "must be a finite number > 0, found NaN", at="range_m = |nan", field="spray.range_m")
case("negative_stage2_dwell.toml", append("[stage2]\ndwell_s = -0.5\n"),
     "must be a finite number ≥ 0, found -0.5", at="dwell_s = |-0.5", field="stage2.dwell_s")
case("zero_spray_blend.toml", append("[spray]\nblend_s = 0.0\n"),
     "must be a finite number > 0, found 0", at="blend_s = |0.0", field="spray.blend_s")
case("negative_payload.toml", edit("payload_kg = 1.5", "payload_kg = -1.5"),
     "must be a finite number ≥ 0, found -1.5", at="payload_kg = |-1.5", field="robot.payload_kg")
case("negative_seed.toml", edit("seed = 20", "seed = -1"),
     "invalid value: integer `-1`, expected u64", at="seed = |-1", field="seed")
case("seed_too_big.toml", edit("seed = 20", "seed = 18446744073709551616"),
     "expected u64", at="18446744073709551616", field="seed")
case("zero_camera_width.toml", append("[camera]\nwidth = 0\n"), "an image size in 1..=8192",
     at="\n|width = 0", field="camera.width")
case("wide_camera_fov.toml", append("[camera]\nhfov_rad = 4.0\n"), "a field of view in (0, π) rad",
     at="hfov_rad = 4.0", field="camera.hfov_rad")
case("zero_record_rate.toml", append("[record]\nrate_3d_hz = 0.0\n"),
     "0 is outside the range [0.1, 1000] Hz", at="rate_3d_hz = 0.0", field="record.rate_3d_hz")
case("huge_record_rate.toml", append("[record]\nrate_3d_hz = 1e9\n"),
     "1e9 is outside the range [0.1, 1000] Hz", at="rate_3d_hz = 1e9", field="record.rate_3d_hz")
case("zero_plot_every.toml", append("[record]\nplot_every = 0\n"),
     "0 is outside the range [1, 10000] control steps", at="plot_every = 0",
     field="record.plot_every")
case("endless_model_hold.toml", append("[fire.model]\nhold_s = 1e300\n"),
     "a time in [0, 3600] s", at="hold_s = 1e300", field="fire.model.hold_s")
case("agent_cloud_fraction.toml", append("[agent]\ncloud_fraction = 2.0\n"), "a share in [0, 1]",
     at="cloud_fraction = 2.0", field="agent.cloud_fraction")
case("zero_effort_scale.toml", append("[faults]\neffort_scale = 0.0\n"), "0 is not in (0, 1]",
     at="effort_scale = 0.0", field="faults.effort_scale")
case("negative_fault_noise.toml", append("[faults.sensor_noise]\nq_rad = -0.1\n"),
     "is not a finite deviation ≥ 0", at="q_rad = -0.1", field="faults.sensor_noise.q_rad")
# [variation]: what differs between test fires.
case("variation_negative_noise.toml", append("[variation]\npose_sd_m = -0.01\n"),
     "is not a finite deviation ≥ 0", at="pose_sd_m = -0.01", field="variation.pose_sd_m")
case("variation_nan_noise.toml", append("[variation]\nyaw_rate_sd_radps = nan\n"),
     "NaN is not a finite deviation ≥ 0", at="yaw_rate_sd_radps = nan",
     field="variation.yaw_rate_sd_radps")
case("variation_friction_range.toml", append("[variation]\nground_friction = [0.5, 2.5]\n"),
     "is not a friction range within (0, 2]", at="ground_friction = [0.5, 2.5]",
     field="variation.ground_friction")
case("variation_zero_friction.toml", append("[variation]\nground_friction = [0.0, 0.8]\n"),
     "is not a friction range within (0, 2]", at="ground_friction = [0.0, 0.8]",
     field="variation.ground_friction")
case("variation_unknown_source.toml", append("[variation]\nvary = [\"rain\"]\n"),
     "unknown variant `rain`", at="\"rain\"", field="variation.vary")
# [chassis.startup_error]: where the chassis is put down at Home.
case("startup_error_far.toml", append("[chassis.startup_error]\nacross_m = 0.8\n"),
     "is not within ±0.5 m", at="across_m = 0.8", field="chassis.startup_error.across_m")
case("startup_error_nan.toml", append("[chassis.startup_error]\nheading_deg = nan\n"),
     "is not within ±15 °", at="heading_deg = nan", field="chassis.startup_error.heading_deg")
case("many_detection_frames.toml", append("[stage2.detect]\nframes = 50\n"), "must be in [1, 20]",
     at="frames = 50", field="stage2.detect.frames")
# The gains left at their defaults: the bound the text sets is where the fault is.
case("disturbance_above_gains.toml", append("[disturbances]\nchassis_max = [5.0, 5.0]\n"),
     "is below the disturbance it must dominate", at="chassis_max = [5.0, 5.0]",
     field="chassis.smc.p1")
# One source for each setting: the mission overwrote these in [plant] without a word.
case("plant_control_period.toml", append("[plant]\ncontrol_period_s = 0.002\n"),
     "the mission sets this from `time.control_period_s`; remove it from [plant]",
     at="control_period_s = 0.002", field="plant.control_period_s")
case("plant_seed.toml", append("[plant]\nseed = 7\n"),
     "the mission sets this from the scenario's `seed`", at="seed = 7", field="plant.seed")
case("plant_payload.toml", append("[plant]\npayload_kg = 3.0\n"),
     "the mission sets this from `robot.payload_kg`", at="payload_kg = 3.0",
     field="plant.payload_kg")
case("plant_obstacles.toml", append("[[plant.obstacles]]\ncenter_m = [0.0, 0.0, 0.5]\nhalf_extents_m = [0.1, 0.1, 0.1]\n"),
     "the mission sets this from the test fire's solid parts", at="|obstacles]]",
     field="plant.obstacles")
# The disturbance signal holds max_sim_s / knot_s knots.
case("tiny_disturbance_knot.toml", append("[disturbances]\nknot_s = 1e-9\n"),
     "1e-9 is outside the range [0.001, 10] s", at="knot_s = 1e-9", field="disturbances.knot_s")
case("zero_plant_substeps.toml", append("[plant]\nsubsteps = 0\n"), "must be in 1..=100",
     at="substeps = 0", field="plant.substeps")
case("negative_plant_noise.toml", append("[plant.sensor_noise]\nq_rad = -1.0\n"),
     "must be a finite number ≥ 0, found -1", at="q_rad = -1.0", field="plant.sensor_noise.q_rad")
case("negative_ground_friction.toml", append("[plant]\nground_friction = -0.7\n"),
     "must be a finite number ≥ 0, found -0.7", at="ground_friction = -0.7",
     field="plant.ground_friction")
case("negative_arm_gain.toml", append("[arm.smc]\nlambda = [-1.0, 20.0, 20.0, 20.0]\n"),
     "arm.smc.lambda[0] = -1", at="lambda = [-1.0", field="arm.smc.lambda")
# One gravity, for the plants and the controllers.
case("huge_gravity.toml", edit("seed = 20", "seed = 20\ngravity_mps2 = 98.1"),
     "98.1 is outside the range [1, 30] m/s²", at="gravity_mps2 = 98.1", field="gravity_mps2")
case("plant_gravity.toml", append("[plant]\ngravity_mps2 = 3.71\n"),
     "the mission sets this from the scenario's `gravity_mps2`", at="gravity_mps2 = 3.71",
     field="plant.gravity_mps2")
# Two keys that say the same thing and disagree: both named.
# A rated speed below the plan's: every run would exceed it.
case("chassis_speed_limit_below_plan.toml",
     edit("speed_mps = 0.88", "speed_mps = 0.88\nspeed_limit_mps = 0.8"),
     "0.8 is below the planned speed 0.88 m/s", at="speed_limit_mps = 0.8",
     field="chassis.speed_limit_mps")
case("nozzle_speed_limit_below_plan.toml",
     edit("nozzle_speed_mps = 1.4", "nozzle_speed_mps = 1.4\nnozzle_speed_limit_mps = 1.2"),
     "1.2 is below the planned speed 1.4 m/s", at="nozzle_speed_limit_mps = 1.2",
     field="arm.nozzle_speed_limit_mps")
case("path_speed_disagrees.toml", append("[chassis.path]\nspeed_mps = 0.5\n"),
     "0.5 disagrees with `chassis.speed_mps` = 0.88 (set at line", at="\n|speed_mps = 0.5",
     field="chassis.path.speed_mps")
case("pass_speed_disagrees.toml", append("[arm.pass]\nspeed_mps = 2.0\n"),
     "2.0 disagrees with `arm.nozzle_speed_mps` = 1.4 (set at line", at="\n|speed_mps = 2.0",
     field="arm.pass.speed_mps")
case("twist_loop_accel_disagrees.toml", append("[chassis.twist_loop]\ntrack_accel_mps2 = 3.0\n"),
     "3.0 disagrees with `plant.track_max_accel_mps2` = 4.0 (by default)",
     at="track_accel_mps2 = 3.0", field="chassis.twist_loop.track_accel_mps2")

# Names that do not exist.
case("unknown_rating.toml", edit("rating = 20", "rating = 7"),
     "unknown test fire 7A: valid class A ratings are 5A, 8A, 13A", at="rating = |7", field="fire.rating")
case("unknown_rating_class_b.toml", edit('class = "A"\nrating = 20', 'class = "B"\nrating = 20'),
     "unknown test fire 20B", at="rating = |20", field="fire.rating")
case("unknown_class.toml", edit('class = "A"', 'class = "C"'),
     "unknown variant `C`, expected `A` or `B`", at='"C"', field="fire.class")
case("unknown_agent.toml", edit('agent = "powder"', 'agent = "sand"'),
     "unknown variant `sand`", at='"sand"', field="extinguisher.agent")
case("missing_urdf.toml", edit('"../../../urdf/fire_manipulator.urdf"', '"../../../urdf/nope.urdf"'),
     "no URDF file at", at='"../../../urdf/nope.urdf"', field="robot.urdf")
case("urdf_is_a_directory.toml", edit('"../../../urdf/fire_manipulator.urdf"', '"../urdf"'),
     "is a directory, not a URDF file", at='"../urdf"', field="robot.urdf")

# Well-formed, but a mission the robot cannot do: refused before simulating.
case("out_of_reach.toml", append("[chassis.path]\nstandoff_m = 50.0\n"),
     "the robot cannot do Stage I on this fire", names="is not reachable")


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    for old in OUT.glob("*.toml"):
        old.unlink()
    manifest = ["# Generated by tests/bad_inputs/make_scenario_cases.py: one defect per file.", ""]
    for c in CASES:
        # latin-1 where the text says so: the non-UTF-8 case is a byte 0xe9 in a comment.
        data = c["text"].encode("latin-1" if c["file"] == "non_utf8.toml" else "utf-8")
        (OUT / c["file"]).write_bytes(data)
        manifest.append("[[case]]")
        for key in ("file", "message", "line", "column", "field", "names"):
            if c[key] is not None:
                manifest.append(f"{key} = " + json.dumps(c[key], ensure_ascii=False))
        manifest.append("")
    (OUT / "cases.toml").write_text("\n".join(manifest))


if __name__ == "__main__":
    main()
