#!/usr/bin/env bash
# Beyond the paper, each switch against the paper's recipe, equal training budget (synthetic):
#   paper           the quickstart recipe (PDL + PD, 3x3 targets on cell corners)
#   subpixel        sub-pixel targets + quadratic refinement + cell-centre offset
#   offset_head     a trained sub-cell offset head (CenterNet L1)
#   altitude_sigma  Gaussian size from the expected head size at the frame's altitude
#   scse / cbam     decoder attention
#   no_ca           Pixel Distill without Coordinate Attention
#   sweeps/beyond_paper.sh [trainer.max_epochs=...]
set -euo pipefail
cd "$(dirname "$0")/.."
sweep=logs/train/multiruns/beyond_$(date +%Y-%m-%d_%H-%M-%S)
common=(experiment=quickstart logger=csv "$@")
run() { name=$1; shift; python src/train.py "${common[@]}" "$@" tags="[beyond,$name]" hydra.run.dir="$sweep/$name"; }
run paper
run subpixel targets.subpixel=true extraction.offset=center extraction.refine=quadratic
run offset_head loss.offset_weight=1.0 extraction.offset=center
run altitude_sigma targets.sigma_mode=altitude
run scse model.decoder_attention=scse
run cbam model.decoder_attention=cbam
run no_ca +model.stem_options.coordinate_attention=false
echo "python src/runs.py report $sweep"
