#!/usr/bin/env bash
# Trains the shipped models of a learned agent (results/models/AGENT/nNN/: hybrid_sac or dore)
# with the paper's step counts (Fig. 5: 40 K, 60 K and 100 K steps for N = 5, 10, 15) and the
# agent's one hyperparameter file (agents/AGENT.json). Each folder keeps the exact command (command.txt), the progress lines
# (train.log), the per-episode log (train_log.csv), the curves (curves.png) and the model.
# The checkpoints stay beside them but are not committed (they hold the replay buffer).
# hybrid_sac runs N = 15 on one core and N = 5 then N = 10 on the other (about 25 minutes on 2
# cores, measured with a third training beside them). dore runs a curriculum, one after another
# (about 30 minutes on one core, measured the same way): its networks are
# fully convolutional, so N = 10 starts from the N = 5 model and N = 15 from the N = 10 one
# (`--init-from`), with epsilon from 0.5 instead of 1 since the starting Q-values already know the
# board.
#   scripts/train_models.sh [AGENT]   (default hybrid_sac)
set -euo pipefail
cd "$(dirname "$0")/.."
agent="${1:-hybrid_sac}"
seed=1
dir_of() { echo "results/models/$agent/$(printf 'n%02d' "$1")"; }
train() {
  local n=$1 steps=$2
  shift 2
  local dir
  dir="$(dir_of "$n")"
  # A retrain starts afresh (an interrupted one continues with the same command and --resume).
  rm -rf "$dir"
  mkdir -p "$dir"
  local cmd="build/ortamp train --agent $agent --objects $n --steps $steps --seed $seed --out $dir"
  [ $# -gt 0 ] && cmd="$cmd $*"
  echo "$cmd" > "$dir/command.txt"
  $cmd 2> "$dir/train.log"
  tail -n 1 "$dir/train.log" >&2
}
case "$agent" in
  dore)
    train 5 40000
    train 10 60000 --init-from "$(dir_of 5)/model.pt" --param eps_start=0.5
    train 15 100000 --init-from "$(dir_of 10)/model.pt" --param eps_start=0.5
    ;;
  *)
    train 15 100000 &
    pid=$!
    train 5 40000
    train 10 60000
    wait "$pid"
    ;;
esac
