# @package _global_
# The paper's UP-COUNT model (Table 1, "Dot + PD"): MiT-B2 with Pixel Distill x4 and the PDL
# loss, 3840x2160 frames padded to 3840x2176, masks 960x544, batch 8, AdamW 3e-4 with the
# per-epoch cosine, up to 100 epochs with early stopping (patience 20) on validation F1 at
# 5 px, 16-bit mixed precision on GPU.
#   python src/train.py experiment=upcount_paper data.root=/datasets/UP-COUNT
# Ablation rows: encoder=resnet50 / efficientnet_b2, loss=mse, pd=false.
defaults:
  - override /data: upcount
  - override /encoder: mit_b2
  - override /loss: pdl

experiment_name: upcount_paper
tags: [paper, upcount]
pd: true
data:
  augment:
    # as the authors' code: A.Flip() (one of h / v / both, 50 % unflipped), no quarter turns
    # (on a 16:9 frame a quarter turn leaves 43.75 % of the canvas black)
    flip_mode: authors
    quarter_turn_p: 0.0
  batch_size: 8
trainer:
  max_epochs: 100
monitor:
  metric: val/f1@5
  mode: max
  patience: 20
