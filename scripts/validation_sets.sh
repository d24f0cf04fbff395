# Sourced by scripts/eval_modes.sh and scripts/eval_curriculum.sh (after they set $out): the
# one definition of the validation sets every evaluation choice is made on, run() and prune().
# The sets are screened like the kept sets but drawn from other seeds (50 per N from seed 7, 150
# per N from seed 8); certificates are not needed for a choice, hence --queries 1. Both scripts
# share the one copy under results/experiments/.
ortamp=build/ortamp
validation=results/experiments
mkdir -p "$out"
# Progress goes to a log; on a failure the log is shown and the script stops.
run() { "$@" 2> "$out/stderr.log" || { cat "$out/stderr.log" >&2; exit 1; }; }
# validation_sets N_LIST: writes $validation/validation (seed 7) and $validation/validation8
# (seed 8); the same seeds give the same files, so a second call rewrites them unchanged.
validation_sets() {
  run $ortamp instances --objects "$1" --count 50 --seed 7 --queries 1 --out "$validation/validation"
  run $ortamp instances --objects "$1" --count 150 --seed 8 --queries 1 --out "$validation/validation8"
}
# prune DIR: an experiment keeps its tables, summary.json and episodes.csv; the journal and the
# OMPL logs of its sweeps would make most of results/ (play --journal needs a rerun to replay).
prune() { rm -f "$1/episodes.jsonl" "$1"/ompl_n*.log "$1"/*.png; }
