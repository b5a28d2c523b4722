#!/usr/bin/env bash
# The training-recipe and augmentation rows, each against the quickstart:
#   none              the quickstart unchanged: the authors' per-epoch cosine, quarter turns
#                     (p 0.25) and independent h / v flips
#   decay             one linear warm-up + one cosine decay over the run
#   stable            the decay + an EMA of the weights (experiment=quickstart_stable)
#   no_quarter_turns  no quarter turns, as the authors' code and the paper configs
#   authors_flip      the authors' A.Flip(): one of h / v / both with p 0.5
#   sweeps/recipe.sh seed=1,7,42 skip_finished=true hydra.sweep.dir=logs/train/multiruns/recipe_v4
# Then: python src/runs.py report <that directory> --against variant=none --budgets 10,20,30
set -euo pipefail
cd "$(dirname "$0")/.."
python src/train.py -m experiment=quickstart logger=csv \
  switch=none,decay,stable,no_quarter_turns,authors_flip "$@"
