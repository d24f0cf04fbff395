#!/usr/bin/env bash
# Trains the shipped models of a learned agent (results/models/AGENT/nNN/: hybrid_sac or dore)
# with the paper's step counts (Fig. 5: 40 K, 60 K and 100 K steps for N = 5, 10, 15), except
# hybrid_sac's N = 5 and N = 10, which run 250 K and 450 K (their success was still rising at the
# paper's counts; docs/experiments.md), and its N = 15 fine-tuning, 300 K; with the agent's one
# hyperparameter file (agents/AGENT.json).
# Each folder keeps the exact command (command.txt), the progress lines (train.log), the
# per-episode log (train_log.csv), the curves (curves.png) and the model. The checkpoints stay
# beside them but are not committed (they hold the replay buffer).
# hybrid_sac runs N = 5, then N = 15, on one core and N = 10 on the other (about an hour and a
# half on 2 cores, each training with a second one beside it; the times are in results/README.md).
# Its N = 15 is a curriculum over N: the N = 5 checkpoint's networks embedded for N = 15
# (`--init-from`: the actor acts on the target and the 4 obstacles nearest its way in as at
# N = 5), then fine-tuned at N = 15 for 300 K steps with the actor anchored to that start
# (`anchor_kl` = 2, about an hour on one core after N = 5). On both validation sets it beat the
# N = 5 model embedded as it is, which had beaten the model trained at N = 15 from scratch and
# every unanchored fine-tuning tried (scripts/eval_curriculum.sh, docs/experiments.md).
# dore trains at N = 5 (about 5 minutes on one core); its networks are fully convolutional, so
# its N = 10 and N = 15 models are the N = 5 model as it is (`--steps 0 --init-from`). On both
# validation sets that beat the model fine-tuned at N = 10 from it (60 K steps, epsilon from 0.5)
# and every fine-tuning at N = 15 tried (scripts/eval_curriculum.sh, docs/experiments.md).
#   scripts/train_models.sh [AGENT] [N ...]   (default hybrid_sac, every N; N = 10 and 15 of
#                                             dore, and N = 15 of hybrid_sac, start from the
#                                             agent's N = 5 model in results/)
set -euo pipefail
cd "$(dirname "$0")/.."
agent="${1:-hybrid_sac}"
[ $# -gt 0 ] && shift
case "$agent" in
  hybrid_sac | dore) ;;
  *) echo "train_models.sh: unknown agent '$agent' (hybrid_sac or dore)" >&2; exit 2 ;;
esac
for n in "$@"; do
  case "$n" in
    5 | 10 | 15) ;;
    *) echo "train_models.sh: N must be 5, 10 or 15, not '$n'" >&2; exit 2 ;;
  esac
done
only=" ${*:-5 10 15} "
seed=1
dir_of() { echo "results/models/$agent/$(printf 'n%02d' "$1")"; }
train() {
  local n=$1 steps=$2
  shift 2
  [[ "$only" == *" $n "* ]] || return 0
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
    train 10 0 --init-from "$(dir_of 5)/model.pt"
    train 15 0 --init-from "$(dir_of 5)/model.pt"
    ;;
  hybrid_sac)
    train 10 450000 &
    pid=$!
    train 5 250000
    if [[ "$only" == *" 15 "* && ! -f "$(dir_of 5)/checkpoint.pt" ]]; then
      echo "train_models.sh: hybrid_sac's N = 15 starts from $(dir_of 5)/checkpoint.pt, which is" \
        "not committed: train N = 5 first (scripts/train_models.sh hybrid_sac 5 15)" >&2
      exit 2
    fi
    train 15 300000 --init-from "$(dir_of 5)/checkpoint.pt" --param anchor_kl=2
    wait "$pid"
    ;;
esac
