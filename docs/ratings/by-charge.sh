#!/usr/bin/env bash
# Writes docs/ratings/by-charge.md: the shipped powder's ratings for 2, 6, 9 and 12 kg units,
# `firetwin rate --class both --trials 3` on the Rapier plant, every source of [variation]
# varied, from scenarios/unit_6kg.toml (the rated unit: class A laps paced to the discharge)
# with the charge and discharge time changed. 6 kg / 15 s is the calibration point (the powder
# fitted on its 27A 183B); the other charges are predictions: nothing was tuned per charge.
# Takes about 20-30 minutes on 2 cores.
#
# Discharge times (chosen, typical of stored-pressure ABC units' datasheets; EN 3-7's
# minimums rise with the rating and sources disagree on the steps): 2 kg 10 s, 6 kg 15 s,
# 9 kg 18 s, 12 kg 22 s. The unit's mass on the chassis follows its charge
# (mission::physics::extinguisher_mass_kg).
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${FIRETWIN:-target/release/firetwin}
out=docs/ratings/by-charge.md
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
{
  echo "# Ratings of the shipped powder by charge"
  echo
  echo "Written by \`docs/ratings/by-charge.sh\` on commit $(git describe --always --dirty) with $($bin --version)."
  echo "\`firetwin rate --class both --trials 3\`, Rapier plant, every source of \`[variation]\` varied."
  echo "From \`scenarios/unit_6kg.toml\` (class A laps paced to the discharge) with the charge and"
  echo "discharge time changed. The 6 kg / 15 s unit is the calibration point: the powder is fitted"
  echo "on its label, 27A 183B. Every other row is a prediction."
  echo
  echo "| charge | discharge | rating (two of three) | point estimate (90 %) | powder |"
  echo "|---|---|---|---|---|"
} > "$tmp/table.md"
for pair in "2 10" "6 15" "9 18" "12 22"; do
  set -- $pair
  scenario="$tmp/unit_${1}kg.toml"
  sed -e "s/^charge_kg = .*/charge_kg = $1.0/" \
      -e "s/^discharge_time_s = .*/discharge_time_s = $2.0/" \
      -e "s#\"\.\./#\"$PWD/#g" scenarios/unit_6kg.toml > "$scenario"
  "$bin" rate "$scenario" --class both --trials 3 --quiet --out "$tmp/rate_$1.json" > /dev/null
  python3 - "$tmp/rate_$1.json" "$1" "$2" >> "$tmp/table.md" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
powder = r["rate"].get("powder", "").split("; ", 1)[-1]
print(f"| {sys.argv[2]} kg | {sys.argv[3]} s | {r['rating'] or 'none'} | {r['point_estimate'] or 'none'} | {powder} |")
PY
done
mv "$tmp/table.md" "$out"
echo "wrote $out"
