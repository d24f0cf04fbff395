#!/usr/bin/env bash
# How the learned agents act at evaluation time, measured with the shipped models.
#   hybrid_sac, eval_mode 0: sample the policy; 1: argmax and tanh(mean); 2: argmax, sampling
#   again after an unchanged state; 3: argmax, and in a state met earlier in the episode the best
#   object not chosen there yet.
#   dore, mask_revisits 0: greedy, a failed choice masked; 1: every choice made in a state met
#   earlier masked; each with corridor_m 0 (no corridor) and 0.11 m (placements kept out of the
#   target's way in); these with place_in_cell 1 (a blocked cell centre moved to the cell's
#   nearest clear point), and the shipped rules with place_in_cell 0 (cell centres only).
# The choice is made on the two validation sets of scripts/validation_sets.sh (screened like the
# kept sets, drawn from other seeds: 50 per N from seed 7 and 150 per N from seed 8), and shown
# on the kept sets too.
# Writes results/experiments/eval_mode/{val_*/, val8_*/, kept_*/, summary.csv, dore_summary.csv}
# and the validation sets results/experiments/{validation, validation8}/.
set -euo pipefail
cd "$(dirname "$0")/.."
out=results/experiments/eval_mode
source scripts/validation_sets.sh
validation_sets 5,10,15
# measure AGENT NAME CSV_PREFIX PARAM...: bench AGENT on both sets with the given --param values
# into $out/{val,kept}_NAME, appending "set,CSV_PREFIX,N,successes,episodes,success_rate" rows.
measure() {
  local agent=$1 name=$2 prefix=$3 csv=$4
  shift 4
  local params=()
  for p in "$@"; do params+=(--param "$agent.$p"); done
  for set in val val8 kept; do
    local instances=() episodes=50
    if [ "$set" = val ]; then instances=(--instances "$validation/validation"); fi
    if [ "$set" = val8 ]; then instances=(--instances "$validation/validation8"); episodes=150; fi
    run $ortamp bench --agents "$agent" "${params[@]}" "${instances[@]}" \
      --objects 5,10,15 --episodes "$episodes" --jobs "${ORTAMP_JOBS:-$(nproc)}" --no-plots \
      --overwrite --out "$out/${set}_$name"
    prune "$out/${set}_$name"
    /usr/bin/python3 - "$out/${set}_$name/summary.json" "$agent" "$set" "$prefix" >> "$csv" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["agents"][sys.argv[2]]
for n in sorted(s, key=int):
    c = s[n]
    print(f"{sys.argv[3]},{sys.argv[4]},{n},{c['successes']},{c['episodes']},{c['success_rate']:.2f}")
PY
  done
}
echo "set,eval_mode,N,successes,episodes,success_rate" > "$out/summary.csv.tmp"
for mode in 0 1 2 3; do
  measure hybrid_sac "mode$mode" "$mode" "$out/summary.csv.tmp" "eval_mode=$mode"
done
echo "set,mask_revisits,corridor_m,place_in_cell,N,successes,episodes,success_rate" \
  > "$out/dore_summary.csv.tmp"
for mask in 0 1; do
  for corridor in 0 0.11; do
    measure dore "dore_mask${mask}_corridor$corridor" "$mask,$corridor,1" \
      "$out/dore_summary.csv.tmp" "mask_revisits=$mask" "corridor_m=$corridor" "place_in_cell=1"
  done
done
measure dore "dore_mask1_corridor0.11_centres" "1,0.11,0" "$out/dore_summary.csv.tmp" \
  "mask_revisits=1" "corridor_m=0.11" "place_in_cell=0"
mv "$out/summary.csv.tmp" "$out/summary.csv"
mv "$out/dore_summary.csv.tmp" "$out/dore_summary.csv"
rm -f "$out/stderr.log"
cat "$out/summary.csv" "$out/dore_summary.csv" >&2
