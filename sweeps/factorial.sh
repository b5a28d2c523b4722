#!/usr/bin/env bash
# The full factorial behind Table 4: encoder x loss x PD = 3 x 2 x 2 = 12 runs.
#   sweeps/factorial.sh data.root=/datasets/UP-COUNT [hydra/launcher=local_parallel]
set -euo pipefail
cd "$(dirname "$0")/.."
python src/train.py -m experiment=upcount_paper \
  encoder=resnet50,efficientnet_b2,mit_b2 loss=mse,pdl pd=false,true "$@"
