#!/usr/bin/env bash
# A curriculum over N for the learned agents, measured with the shipped models: the model for a
# smaller N used for N = 10 or 15 as it is (`ortamp train --steps 0 --init-from`): dore's
# networks do not depend on N; hybrid_sac's actor is embedded so that it acts on the target and
# the obstacles nearest its way in as at its own N. Against the shipped model of that N (whatever
# it was made from: train_run.json says). Scored on the two validation sets (scripts/validation_sets.sh,
# the same as eval_modes.sh's: 50 per N from seed 7, 150 per N from seed 8), never on
# bench/instances.
# Writes results/experiments/curriculum/{AGENT_from_nSS/, val_*/, val8_*/, summary.csv} and the
# validation sets results/experiments/{validation, validation8}/.
set -euo pipefail
cd "$(dirname "$0")/.."
out=results/experiments/curriculum
source scripts/validation_sets.sh
validation_sets 5,10,15
csv="$out/summary.csv.tmp"
echo "set,agent,source,N,successes,episodes,success_rate" > "$csv"
# score AGENT MODELS_DIR SOURCE N: bench AGENT's model for N in MODELS_DIR on both sets.
score() {
  local agent=$1 dir=$2 source=$3 n=$4
  for set in val val8; do
    local instances="$validation/validation" episodes=50
    if [ "$set" = val8 ]; then instances="$validation/validation8"; episodes=150; fi
    local bench="$out/${set}_${agent}_${source}_n$n"
    run $ortamp bench --agents "$agent" --models "$dir" --instances "$instances" --objects "$n" \
      --episodes "$episodes" --jobs "${ORTAMP_JOBS:-$(nproc)}" --no-plots --overwrite --out "$bench"
    prune "$bench"
    /usr/bin/python3 - "$bench/summary.json" "$set" "$agent" "$source" >> "$csv" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["agents"][sys.argv[3]]
for n in sorted(s, key=int):
    c = s[n]
    print(f"{sys.argv[2]},{sys.argv[3]},{sys.argv[4]},{n},{c['successes']},{c['episodes']},"
          f"{c['success_rate']:.2f}")
PY
  done
}
for agent in hybrid_sac dore; do
  for pair in "5 10" "5 15" "10 15"; do
    read -r from n <<< "$pair"
    source="n$(printf '%02d' "$from")"
    dir="$out/${agent}_from_$source"
    target="$dir/$agent/$(printf 'n%02d' "$n")"
    rm -rf "$target"
    run $ortamp train --agent "$agent" --objects "$n" --steps 0 --seed 1 \
      --init-from "results/models/$agent/$source/model.pt" --out "$target"
    rm -f "$target/checkpoint.pt"  # no replay, nothing learned: nothing worth keeping
    score "$agent" "$dir" "$source" "$n"
  done
  for n in 10 15; do
    score "$agent" results/models shipped "$n"
  done
done
mv "$csv" "$out/summary.csv"
rm -f "$out/stderr.log"
cat "$out/summary.csv" >&2
