#!/usr/bin/env bash
# How hybrid_sac acts at evaluation time (eval_mode 0: sample the policy; 1: argmax and tanh(mean);
# 2: argmax, sampling again after an unchanged state), measured with the shipped models.
# The choice is made on a validation set (screened like the kept sets, drawn from another seed;
# certificates are not needed here, hence --queries 1), and shown on the kept sets too.
# Writes results/eval_mode/{validation/, val_mode0..2/, kept_mode0..2/, summary.csv}.
set -euo pipefail
cd "$(dirname "$0")/.."
ortamp=build/ortamp
out=results/eval_mode
mkdir -p "$out"
# Progress goes to a log; on a failure the log is shown and the script stops.
run() { "$@" 2> "$out/stderr.log" || { cat "$out/stderr.log" >&2; exit 1; }; }
run $ortamp instances --objects 5,10,15 --count 50 --seed 7 --queries 1 --out "$out/validation"
echo "set,eval_mode,N,successes,episodes,success_rate" > "$out/summary.csv.tmp"
for mode in 0 1 2; do
  for set in val kept; do
    instances=()
    if [ "$set" = val ]; then instances=(--instances "$out/validation"); fi
    run $ortamp bench --agents hybrid_sac --param "hybrid_sac.eval_mode=$mode" "${instances[@]}" \
      --objects 5,10,15 --episodes 50 --jobs "${ORTAMP_JOBS:-$(nproc)}" --no-plots --overwrite \
      --out "$out/${set}_mode$mode"
    /usr/bin/python3 - "$out/${set}_mode$mode/summary.json" "$set" "$mode" >> "$out/summary.csv.tmp" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["agents"]["hybrid_sac"]
for n in sorted(s, key=int):
    c = s[n]
    print(f"{sys.argv[2]},{sys.argv[3]},{n},{c['successes']},{c['episodes']},{c['success_rate']:.2f}")
PY
  done
done
mv "$out/summary.csv.tmp" "$out/summary.csv"
rm -f "$out/stderr.log"
cat "$out/summary.csv" >&2
