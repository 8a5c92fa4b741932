#!/usr/bin/env bash
# Long sweeps hold steady: 2,000 model-only variants and 200 on the Rapier plant,
# resident memory logged per variant, growth from the 10th variant to the last at most 10 %,
# nothing left in the temp folder. Run from the repository:
#     benches/soak.sh [MODEL_VARIANTS [PHYSICS_VARIANTS]]      # default 2000 200
# Logs go to target/soak/{model,physics}.log; the exit code is 1 when a soak is not steady.
set -euo pipefail
cd "$(dirname "$0")/.."
model=${1:-2000}
physics=${2:-200}
out=target/soak
mkdir -p "$out"
cargo bench --bench soak --no-run
status=0
for run in "model $model" "physics $physics"; do
    set -- $run
    # A temp folder of its own, so that other programs' files do not count.
    tmp=$(mktemp -d "$out/tmp-$1.XXXXXX")
    TMPDIR="$PWD/$tmp" cargo bench --bench soak -- --plant "$1" --variants "$2" \
        | tee "$out/$1.log" | grep '^#' || status=1
    rmdir "$tmp" 2>/dev/null || { echo "left in $tmp:"; ls -la "$tmp"; status=1; }
done
exit $status
