#!/usr/bin/env bash
# A curriculum over N for hybrid_sac, measured with the shipped models: the actor of the model
# for a smaller N embedded in a model for N = 10 or 15 (`ortamp train --steps 0 --init-from`, so
# it acts on the target and the nearest obstacles as at its own N), against the shipped model of
# that N. Scored on the two validation sets of scripts/eval_modes.sh (the same commands and
# seeds: 50 per N from seed 7, 150 per N from seed 8), never on bench/instances.
# Writes results/curriculum/{validation/, validation8/, from_nSS/, val_*/, val8_*/, summary.csv}.
set -euo pipefail
cd "$(dirname "$0")/.."
ortamp=build/ortamp
out=results/curriculum
models=results/models/hybrid_sac
mkdir -p "$out"
# Progress goes to a log; on a failure the log is shown and the script stops.
run() { "$@" 2> "$out/stderr.log" || { cat "$out/stderr.log" >&2; exit 1; }; }
run $ortamp instances --objects 10,15 --count 50 --seed 7 --queries 1 --out "$out/validation"
run $ortamp instances --objects 10,15 --count 150 --seed 8 --queries 1 --out "$out/validation8"
csv="$out/summary.csv.tmp"
echo "set,source,N,successes,episodes,success_rate" > "$csv"
# score MODELS_DIR SOURCE N: bench hybrid_sac's model for N in MODELS_DIR on both sets.
score() {
  local dir=$1 source=$2 n=$3
  for set in val val8; do
    local instances="$out/validation" episodes=50
    if [ "$set" = val8 ]; then instances="$out/validation8"; episodes=150; fi
    run $ortamp bench --agents hybrid_sac --models "$dir" --instances "$instances" --objects "$n" \
      --episodes "$episodes" --jobs "${ORTAMP_JOBS:-$(nproc)}" --no-plots --overwrite \
      --out "$out/${set}_${source}_n$n"
    /usr/bin/python3 - "$out/${set}_${source}_n$n/summary.json" "$set" "$source" >> "$csv" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["agents"]["hybrid_sac"]
for n in sorted(s, key=int):
    c = s[n]
    print(f"{sys.argv[2]},{sys.argv[3]},{n},{c['successes']},{c['episodes']},{c['success_rate']:.2f}")
PY
  done
}
for pair in "5 10" "5 15" "10 15"; do
  read -r from n <<< "$pair"
  dir="$out/from_n$(printf '%02d' "$from")"
  target="$dir/hybrid_sac/$(printf 'n%02d' "$n")"
  rm -rf "$target"
  run $ortamp train --agent hybrid_sac --objects "$n" --steps 0 --seed 1 \
    --init-from "$models/$(printf 'n%02d' "$from")/model.pt" --out "$target"
  rm -f "$target/checkpoint.pt"  # fresh critics and an empty replay: nothing worth keeping
  score "$dir" "n$(printf '%02d' "$from")" "$n"
done
# The shipped models of each N, whatever they were made from (train_run.json says).
for n in 10 15; do
  score results/models shipped "$n"
done
mv "$csv" "$out/summary.csv"
rm -f "$out/stderr.log"
cat "$out/summary.csv" >&2
