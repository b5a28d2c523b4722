# python src/train.py [experiment=...] [encoder=...] [loss=pdl|mse] [pd=true|false] [data=...] [key=value ...]
# Groups mirror the code (conf/README.md): model/ (the network), encoder/ (SMP/timm encoder),
# loss/ (PDL or MSE), data/ (dataset and augmentation), trainer/ (Lightning Trainer arguments),
# logger/, callbacks/, experiment/ (a whole recipe), ablation/ (a Table 4 row on top of it),
# switch/ (one change against the recipe, for the recipe sweeps).
defaults:
  - _self_
  - paths: default
  - hydra: default
  - data: synthetic
  - model: dot
  - encoder: mit_b2
  - loss: pdl
  - trainer: default
  - logger: many
  - callbacks: default
  - test_data: null
  - experiment: null
  - ablation: null       # a Table 4 row: mse, pdl, pdl_pd (or sliding_window)
  - switch: null         # one change against the recipe: cbam, offset_head, decay, ... (conf/switch/)

task_name: train
experiment_name: null
tags: []
variant: null        # set by a switch (conf/switch/): the row's name in runs.py report
seed: 42

# Pixel Distill stem (true) or bilinear interpolation to the mask size (false): the design
# card's shortcut for model.stem, which wins when set (dotloc.training.config.resolve_stem).
pd: true

# A run directory (logs/train/runs/<date>_<time>) to resume from its checkpoints/last.ckpt
# with the run's own saved config.
resume: null
# Fine-tuning: a dotloc checkpoint whose network weights start this training (a file, a
# src/export.py weights file, a training run's directory for its best checkpoint, or latest). The
# architecture must match; optimiser and schedule start afresh (resume= continues a run instead).
init_weights: null
# In a sweep with a fixed hydra.sweep.dir: a job whose directory already holds a finished run of
# the same configuration is skipped (its test metrics are returned), so running a sweep again
# completes the grid. A finished run of another configuration there is an error.
skip_finished: false
# Test the best checkpoint after fitting, on the training data's test split or, when
# test_data is set (test_data=dronecrowd), on that dataset's.
test: true

# Gaussian targets. The paper: 3x3 (radius 1), sigma 0.5 cells, on cell int(x / f).
targets:
  sigma: 0.5
  radius: 1
  subpixel: false       # centre each Gaussian on the exact point (for refine=quadratic)
  sigma_mode: fixed     # fixed | altitude (head size at the frame's altitude) | density (kNN)
  head_px_at_1m: 325.5  # altitude mode: head diameter in px times altitude in m (synthetic: dotloc.data.synthetic.camera.HEAD_PX_AT_1M)
  altitude_scale: 0.37  # sigma = scale * head diameter / f
  knn: 3                # density mode: sigma = beta * mean distance to the k nearest heads / f
  density_beta: 0.3
  min_sigma: 0.3
  max_sigma: 2.0

# By name from the registries of dotloc.training.optim: OPTIMIZERS (adamw, adam, sgd; further
# keys go to the torch class) and SCHEDULERS (further keys go to the builder).
optimizer:
  name: adamw
  lr: 3.0e-4
  weight_decay: 0.01    # torch's AdamW default, as in the authors' code

scheduler:
  name: cosine_epoch    # CosineAnnealingLR per step, T_max = steps per epoch // 2; warmup_cosine (+ warmup_epochs); or none
  eta_min: 0.0

# Point extraction in validation and test (and the default for eval / predict).
extraction:
  threshold: 0.2
  kernel: 3
  offset: 0.0           # 0 as the authors; "center" adds (f - 1) / 2
  refine: null          # null, quadratic or softargmax

evaluation:
  mode: toolkit         # toolkit (published numbers) or strict
  tiles: null           # [columns, rows]: validate and test with a sliding window (SW models)

# Checkpoint selection and early stopping: val/lmap (default) or val/f1@5 (the authors').
monitor:
  metric: val/lmap
  mode: max
  patience: 20

# A non-finite loss: raise (stop, naming the batch's images) or skip (skip the batch, count it).
nonfinite: raise
