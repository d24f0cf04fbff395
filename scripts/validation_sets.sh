# Sourced by scripts/eval_modes.sh and scripts/eval_curriculum.sh (after they set $out): the
# one definition of the validation sets every evaluation choice is made on, and run().
# The sets are screened like the kept sets but drawn from other seeds (50 per N from seed 7, 150
# per N from seed 8); certificates are not needed for a choice, hence --queries 1.
ortamp=build/ortamp
mkdir -p "$out"
# Progress goes to a log; on a failure the log is shown and the script stops.
run() { "$@" 2> "$out/stderr.log" || { cat "$out/stderr.log" >&2; exit 1; }; }
# validation_sets N_LIST: writes $out/validation (seed 7) and $out/validation8 (seed 8).
validation_sets() {
  run $ortamp instances --objects "$1" --count 50 --seed 7 --queries 1 --out "$out/validation"
  run $ortamp instances --objects "$1" --count 150 --seed 8 --queries 1 --out "$out/validation8"
}
