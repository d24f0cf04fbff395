#!/usr/bin/env bash
# The main job: installs what is missing, builds, and writes everything under results/.
#   results/instances/   the fixed instance sets (N = 5, 10, 15; 50 each; seed 2023)
#   results/renders/     front and top renders of instance 0 of each set
#   results/bench/       the bench: table1.md, table2.md, episodes.csv, summary.json, plots, OMPL logs
#   results/generalisation/ hybrid_sac and dore on fresh sets (seed 31, 150 per N), as held out
#   results/timing/      hybrid_sac and vfh_plus alone on one worker: the planning-time targets
#   results/episode/     one vfh_plus episode, a frame per sub-action and a contact sheet
#   results/play/        a scripted episode (relocate the blocker, grasp the target) and its motions
#   results/calibration/ reach from the nominal and the best base, the gaps the gripper needs
#   results/scene/       the exported MJCF of an instance (the scene the checks run on)
#   results/bench_micro.json  the micro benchmarks (Google Benchmark JSON)
#   results/models/      the shipped hybrid_sac and dore models (benched as they are; --train
#                        retrains them first with scripts/train_models.sh, about an hour and a
#                        half on 2 cores: N = 5 then N = 15 on one, N = 10 on the other)
#   results/python/      the Python module's speed figures and a Python agent benched beside random
#   results/reproduce_timing.json  how long each stage of this run took, in seconds
# --experiments also reruns the sweeps docs/experiments.md quotes (scripts/eval_modes.sh and
# scripts/eval_curriculum.sh, into results/experiments/: about 3 minutes more on 2 cores; their
# time goes to results/experiments/reproduce_timing.json).
# Usage: scripts/reproduce.sh [--train] [--experiments]
set -euo pipefail
cd "$(dirname "$0")/.."
retrain=0
experiments=0
for arg in "$@"; do
  case "$arg" in
    --train) retrain=1 ;;
    --experiments) experiments=1 ;;
    *) echo "error: unknown option '$arg' (usage: scripts/reproduce.sh [--train] [--experiments])" >&2
       exit 2 ;;
  esac
done
scripts/setup.sh
scripts/build.sh
seed=2023
mkdir -p results/instances results/renders
# stage NAME: closes the previous stage's clock and starts NAME's (written by finish_timing).
timing=()
stage_name=""
stage_start=$SECONDS
run_start=$SECONDS
stage() {
  if [ -n "$stage_name" ]; then timing+=("\"$stage_name\": $((SECONDS - stage_start))"); fi
  stage_name=$1
  stage_start=$SECONDS
  if [ -n "$1" ]; then echo "== $1" >&2; fi
}
# finish_timing FILE FLAGS...: writes the stages' seconds and the total, atomically.
finish_timing() {
  local file=$1
  shift
  local flags="$*"
  stage ""
  local IFS=,
  printf '{"flags": "%s", "stages_s": {%s}, "total_s": %d}\n' "$flags" "${timing[*]}" \
    $((SECONDS - run_start)) > "$file.tmp"
  mv "$file.tmp" "$file"
}

stage "instance sets (seed $seed)"
# Screened by the real checks and certified by replayed plans (a few minutes); the summary lines
# (candidates drawn, rejected, certified, unknown) are kept in results/instances/instances.log.
build/ortamp instances --objects 5,10,15 --count 50 --seed "$seed" --out results/instances \
  2> results/instances/instances.stderr.tmp ||
  { cat results/instances/instances.stderr.tmp >&2; exit 1; }
tr '\r' '\n' < results/instances/instances.stderr.tmp | grep -E 'candidates drawn|^wrote' \
  > results/instances/instances.log.tmp
rm results/instances/instances.stderr.tmp
mv results/instances/instances.log.tmp results/instances/instances.log
cat results/instances/instances.log >&2
# The sets kept in bench/instances are the ones every agent is compared on: they must be these.
for n in 05 10 15; do
  cmp -s "results/instances/n$n.json" "bench/instances/n$n.json" ||
    { echo "error: results/instances/n$n.json differs from bench/instances/n$n.json" >&2; exit 1; }
done

stage "renders"
for n in 05 10 15; do
  for view in front top; do
    build/ortamp render --instance "bench/instances/n$n.json" --index 0 --view "$view" \
      --width 960 --height 720 --out "results/renders/n${n}_instance0_${view}.png"
  done
done
stage "scene calibration (a few minutes)"
mkdir -p results/calibration results/scene
build/ortamp calibrate --out results/calibration/scene_calibration.json > results/calibration/summary.txt
/usr/bin/python3 scripts/plot_calibration.py results/calibration/scene_calibration.json \
  results/calibration/reach.png
build/ortamp export --instance bench/instances/n10.json --index 0 --out results/scene/n10_instance0.xml
build/ortamp urdf --out results/scene/panda_husky.urdf
cmp -s results/scene/panda_husky.urdf scenes/panda_husky.urdf ||
  { echo "error: scenes/panda_husky.urdf is not the URDF of the scene; run ortamp urdf" >&2; exit 1; }

stage "scripted episode"
mkdir -p results/play
build/ortamp play --instance tests/data/one_blocker_instance.json --actions tests/data/one_blocker_actions.json \
  --trajectory results/play/one_blocker_trajectory.json > results/play/one_blocker_steps.jsonl.tmp
mv results/play/one_blocker_steps.jsonl.tmp results/play/one_blocker_steps.jsonl

if [ "$retrain" = 1 ]; then
  stage "training the hybrid_sac models (about an hour and a half on 2 cores)"
  scripts/train_models.sh hybrid_sac
  stage "training the dore models (about 5 minutes on one core)"
  scripts/train_models.sh dore
fi
stage "bench: Table 1 and Table 2 (a few minutes on 2 cores)"
build/ortamp bench --agents hybrid_sac,dore,vfh_plus,random,oracle,nearest_first --objects 5,10,15 --episodes 50 \
  --jobs "${ORTAMP_JOBS:-$(nproc)}" --overwrite --out results/bench
stage "generalisation: the learned agents on fresh sets from a seed no choice was made on"
# Seed 31 was used for nothing else: not for training (seed 1's own instance stream), not for a
# choice (the validation sets, seeds 7 and 8), not for the kept sets (2023). Screened like the
# kept sets; certificates are not needed to compare success, hence --queries 1.
rm -rf results/generalisation
mkdir -p results/generalisation
build/ortamp instances --objects 5,10,15 --count 150 --seed 31 --queries 1 \
  --out results/generalisation/instances 2> results/generalisation/instances.stderr.log ||
  { cat results/generalisation/instances.stderr.log >&2; exit 1; }
rm results/generalisation/instances.stderr.log
build/ortamp bench --agents hybrid_sac,dore --objects 5,10,15 --episodes 150 \
  --instances results/generalisation/instances --jobs "${ORTAMP_JOBS:-$(nproc)}" --overwrite \
  --no-plots --out results/generalisation/bench
stage "planning time on one core: hybrid_sac and vfh_plus alone, one worker, three runs"
# hybrid_sac's act takes microseconds, after environment steps that leave its weights out of the
# cache, so its median moves a lot from run to run (docs/experiments.md): the results README
# takes the median of the three runs' medians.
rm -rf results/timing
for run in 1 2 3; do
  build/ortamp bench --agents hybrid_sac,vfh_plus --objects 5,10,15 --episodes 50 --jobs 1 \
    --overwrite --no-plots --out results/timing/run$run
done

stage "one episode as pictures"
build/ortamp render-episode --agent vfh_plus --instance bench/instances/n05.json --index 2 --out results/episode

stage "the Python module: step overhead and VectorEnv throughput (about a minute)"
mkdir -p results/python
PYTHONPATH=build/python /usr/bin/python3 scripts/python_bench.py --out results/python/python_bench.json
PYTHONPATH=build/python /usr/bin/python3 -m ortamp.bench \
  --agents python:examples/python/random_agent.py:RandomAgent,random --objects 5 --episodes 50 \
  --overwrite --no-plots --out results/python/bench

stage "micro benchmarks (about a minute)"
build/bench_micro --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_out=results/bench_micro.json.tmp --benchmark_out_format=json
mv results/bench_micro.json.tmp results/bench_micro.json
finish_timing results/reproduce_timing.json "$@"
if [ "$experiments" = 1 ]; then
  timing=()
  run_start=$SECONDS
  stage "the learned agents at evaluation time: hybrid_sac's modes, dore's rules (2 minutes)"
  scripts/eval_modes.sh
  stage "a curriculum over N: the smaller-N models at N = 10 and 15 (1 minute)"
  scripts/eval_curriculum.sh
  finish_timing results/experiments/reproduce_timing.json "$@"
fi
/usr/bin/python3 scripts/results_readme.py results
echo "reproduce.sh: results written under results/ in $((SECONDS / 60)) min" >&2
