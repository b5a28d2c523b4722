#!/usr/bin/env bash
# The paper's ablation on the synthetic benchmark at CPU size: three small encoders x
# {MSE without PD, PDL without PD, PDL with PD}, each the quickstart recipe (9 runs).
#   sweeps/synthetic_ablation.sh [trainer.max_epochs=20] [hydra/launcher=local_parallel]
#   ENCODERS=resnet18 sweeps/synthetic_ablation.sh seed=1,7,42    (one encoder, three seeds)
# Equal budget: every row trains all its epochs (monitor.patience=1000). With the quickstart's
# patience of 20, a PDL row without PD whose validation L-mAP stays near 0 for its first 20
# epochs is stopped there with its epoch-0 checkpoint (seed 42 did, results/table4_v4/README.md).
#   ENCODERS=resnet18 sweeps/synthetic_ablation.sh seed=1,7,42 skip_finished=true hydra.sweep.dir=logs/train/multiruns/table4_v4
# Then: python src/runs.py report <the printed multirun directory>
set -euo pipefail
cd "$(dirname "$0")/.."
python src/train.py -m experiment=quickstart logger=csv monitor.patience=1000 \
  encoder="${ENCODERS:-resnet18,mit_b0,efficientnet_b0}" ablation=mse,pdl,pdl_pd "$@"
