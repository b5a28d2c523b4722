#!/usr/bin/env bash
# Beyond the paper: each switch (conf/switch/) against the quickstart recipe, equal budget:
#   none            the quickstart unchanged (the reference row)
#   subpixel        sub-pixel targets + quadratic refinement at the cell centre
#   offset_head     a trained sub-cell offset head (CenterNet L1)
#   altitude_sigma  Gaussian size from the expected head size at the frame's altitude
#   scse / cbam     decoder attention
#   no_ca           Pixel Distill without Coordinate Attention
# Seeds are one more axis, and a fixed sweep directory lets the same command finish the grid
# later (finished jobs are skipped):
#   sweeps/beyond_paper.sh seed=1,7,42 skip_finished=true hydra.sweep.dir=logs/train/multiruns/beyond_v4
# Then: python src/runs.py report <that directory> --against variant=none
set -euo pipefail
cd "$(dirname "$0")/.."
python src/train.py -m experiment=quickstart logger=csv \
  switch=none,subpixel,offset_head,altitude_sigma,scse,cbam,no_ca "$@"
