#!/usr/bin/env bash
# The paper's ablation on the synthetic benchmark at CPU size: three small encoders x
# {MSE without PD, PDL without PD, PDL with PD}, each the quickstart recipe (9 runs).
#   sweeps/synthetic_ablation.sh [trainer.max_epochs=20] [hydra/launcher=local_parallel]
# Then: python src/runs.py report <the printed multirun directory>
set -euo pipefail
cd "$(dirname "$0")/.."
python src/train.py -m experiment=quickstart logger=csv \
  encoder=resnet18,mit_b0,efficientnet_b0 ablation=mse,pdl,pdl_pd "$@"
