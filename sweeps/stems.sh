#!/usr/bin/env bash
# Table 3's stem comparison: Dot (interpolate), Dot + sliding window, Dot + PD.
# 1. train the interpolate and PD models, and a stem-less model on native-resolution tiles;
# 2. evaluate each with its strategy (full frame, or 4x4 tiles for 4K / 2x2 for Full HD).
#   sweeps/stems.sh upcount /datasets/UP-COUNT      (or: dronecrowd /datasets/DroneCrowd)
#   sweeps/stems.sh synthetic                        (the CPU-sized synthetic benchmark)
#   sweeps/stems.sh synthetic seed=1,7,42            (every extra argument goes to both sweeps)
set -euo pipefail
cd "$(dirname "$0")/.."
data=${1:-synthetic}; shift || true
case "$data" in
  upcount)    root=(data.root="$1"); shift; exp=experiment=upcount_paper; tile="[960,544]"; tiles="[4,4]" ;;
  dronecrowd) root=(data.root="$1"); shift; exp=experiment=dronecrowd_paper; tile="[960,544]"; tiles="[2,2]" ;;
  synthetic)  root=(); exp=experiment=quickstart; tile="[128,72]"; tiles="[4,4]" ;;
  *) echo "usage: $0 upcount|dronecrowd|synthetic [root] [hydra overrides]" >&2; exit 2 ;;
esac
sweep=logs/train/multiruns/stems_${data}_$(date +%Y-%m-%d_%H-%M-%S)
python src/train.py -m "$exp" "${root[@]}" ablation=pdl,pdl_pd hydra.sweep.dir="$sweep/full" "$@"
python src/train.py -m "$exp" "${root[@]}" ablation=sliding_window data.train_crop="$tile" \
  hydra.sweep.dir="$sweep/sliding_window" "$@"
for run in "$sweep"/full/*/; do
  python src/eval.py ckpt="$(ls "$run"checkpoints/best-*.ckpt)" data="$data" "${root[@]}" strategy=full \
    hydra.run.dir="$run"eval_full
done
for run in "$sweep"/sliding_window/*/; do
  python src/eval.py ckpt="$(ls "$run"checkpoints/best-*.ckpt)" data="$data" "${root[@]}" \
    strategy=sliding_window tiles="$tiles" hydra.run.dir="$run"eval_sliding_window
done
echo "evaluations: $sweep/*/*/eval_*/metrics.json"
