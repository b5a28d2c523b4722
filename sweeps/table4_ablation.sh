#!/usr/bin/env bash
# The paper's Table 4 on UP-COUNT: three encoders x {MSE without PD, PDL without PD, PDL with PD}
# (9 runs). Extra arguments go to Hydra, e.g. a launcher:
#   sweeps/table4_ablation.sh data.root=/datasets/UP-COUNT hydra/launcher=slurm
# DroneCrowd: replace experiment=upcount_paper by experiment=dronecrowd_paper.
# Then: python src/runs.py report logs/train/multiruns/<date>_<time>
set -euo pipefail
cd "$(dirname "$0")/.."
python src/train.py -m experiment=upcount_paper \
  encoder=resnet50,efficientnet_b2,mit_b2 ablation=mse,pdl,pdl_pd "$@"
