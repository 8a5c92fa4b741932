#!/usr/bin/env bash
# Writes docs/settle/gains.md: how fast the Rapier plant's chassis SMC takes up the default
# start-up error (50 mm along, 50 mm across, 2°) on the shipped 20A case, for the physics
# gains' design rule (ChassisSmcGains::physics) at reaching rates Q = 4 (the shipped gains)
# to 16 1/s, and the distance the reference covers in the first second (the kinematic bound
# on a lateral correction). A few seconds a row on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${FIRETWIN:-target/release/firetwin}
out=docs/settle/gains.md
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sed -e "s#\"\.\./#\"$PWD/#g" scenarios/class_20a.toml > "$tmp/base.toml"
for q in 4 6 8 12 16; do
  # The design rule of ChassisSmcGains::physics with Q in place of 4 1/s: k1 = k3 = Q/2,
  # k2 = (V + k)²/(4V) at V = 0.88 m/s (critically damped on the surface), Φ = P/Q.
  python3 - "$q" >> "$tmp/q$q.toml" <<'PY'
import sys
q = float(sys.argv[1]); k = q / 2; v = 0.88
print(f"""
[chassis.physics_smc]
q1 = {q}
q2 = {q}
k1 = {k}
k3 = {k}
k2 = {(v + k) ** 2 / (4 * v)}
boundary_layer = [{0.3 / q}, {0.45 / q}]
sign_width_e1_m = 0.05""")
PY
  cat "$tmp/base.toml" "$tmp/q$q.toml" > "$tmp/s$q.toml"
  "$bin" run "$tmp/s$q.toml" --quiet --report "$tmp/r$q.json" --log "$tmp/l$q.csv" > /dev/null || true
done
python3 - "$tmp" "$(git describe --always --dirty)" "$($bin --version)" > "$tmp/gains.md" <<'PY'
import csv, json, math, sys
tmp, commit, version = sys.argv[1:4]
print("# Settle from the start-up error against the chassis gains (Rapier plant, 20A)\n")
print(f"Written by `docs/settle/gains.sh` on commit {commit} with {version}: the shipped")
print("`scenarios/class_20a.toml` with `[chassis.physics_smc]` set by the design rule of")
print("`ChassisSmcGains::physics` (k1 = k3 = Q/2, k2 = (V + k)²/(4V) at V = 0.88 m/s, Φ = P/Q) at")
print("reaching rate Q; Q = 4 1/s is what ships. Start-up error 50 mm along, 50 mm across, 2°;")
print("band 1 mm / 1 mm / 0.05°. e2 is the lateral error (mm) at the times named; the maxima are")
print("Stage I's, from K1 on.\n")
print("| Q (1/s) | settle_s | e2 at 1.0 s | e2 at 1.77 s (ramp's end) | e1, e2, e3 at K1 | max e1 / e2 (mm), e3 (°) | nozzle max Y in the passes (mm) | verdict |")
print("|---|---|---|---|---|---|---|---|")
first = None
for q in (4, 6, 8, 12, 16):
    r = json.load(open(f"{tmp}/r{q}.json"))
    rows = list(csv.DictReader(open(f"{tmp}/l{q}.csv")))
    first = first or rows
    def near(t):
        return min(rows, key=lambda x: abs(float(x["t_s"]) - t))
    t_k1 = r["timing_s"]["planned_k1"]
    k1 = near(t_k1)
    c = r["chassis_tracking"]
    settle = "none" if c["settle_s"] is None else f"{c['settle_s']:.3f}"
    print(f"| {q} | {settle} | {1e3*float(near(1.0)['e2_m']):.1f} | {1e3*float(near(1.77)['e2_m']):.1f} "
          f"| {1e3*float(k1['e1_m']):.2f} mm, {1e3*float(k1['e2_m']):.2f} mm, {math.degrees(float(k1['e3_rad'])):.3f}° "
          f"| {c['max_e1_mm']:.1f} / {c['max_e2_mm']:.1f}, {c['max_e3_deg']:.2f} "
          f"| {r['arm_tracking']['max_abs_mm']['y']:.1f} | {r['verdict']} |")
# The reference's travel in the first second, and what a 1.0 s settle would ask of the heading.
r0, r1 = first[0], min(first, key=lambda x: abs(float(x["t_s"]) - 1.0))
d = math.hypot(float(r1["x_ref_m"]) - float(r0["x_ref_m"]), float(r1["y_ref_m"]) - float(r0["y_ref_m"]))
e2 = abs(float(r0["e2_m"]))
print(f"\nThe reference covers {d:.3f} m in the first 1.0 s (the sin² ramp from rest). A tracked chassis")
print(f"takes up its {1e3*e2:.1f} mm lateral error only by driving at an angle to the path: over")
print(f"{d:.3f} m that is a mean heading offset of atan({1e3*e2:.1f} mm / {1e3*d:.0f} mm) = "
      f"{math.degrees(math.atan(e2 / d)):.1f}°, from which e3 would have to be back inside 0.05° by 1.0 s.")
PY
mv "$tmp/gains.md" "$out"
echo "wrote $out"
