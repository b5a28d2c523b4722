task_name: train
experiment_name: synthetic_reference_control
tags:
- synthetic_reference
- hard_negatives
variant: null
seed: 11
pd: true
resume: null
init_weights: /tmp/wt3/results/synthetic_reference/synthetic_reference.fp16.ckpt
skip_finished: false
test: true
targets:
  sigma: 0.5
  radius: 1
  subpixel: false
  sigma_mode: fixed
  head_px_at_1m: 325.5
  altitude_scale: 0.37
  knn: 3
  density_beta: 0.3
  min_sigma: 0.3
  max_sigma: 2.0
optimizer:
  name: adamw
  lr: 0.00015
  weight_decay: 0.01
scheduler:
  name: warmup_cosine
  eta_min: 0.0
  warmup_epochs: 1
extraction:
  threshold: 0.2
  kernel: 3
  offset: center
  refine: null
evaluation:
  mode: toolkit
  tiles: null
monitor:
  metric: val/lmap
  mode: max
  patience: 1000
nonfinite: raise
paths:
  root_dir: /tmp/wt3
  data_dir: /work/main/data
  log_dir: /tmp/wt3/logs
  output_dir: /tmp/runs/control_seed11
data:
  _target_: dotloc.data.DotDataModule
  _convert_: all
  dataset: synthetic
  root: /work/main/data/synthetic
  image_size:
  - 512
  - 288
  mask_size:
  - 128
  - 72
  frame_size:
  - 512
  - 288
  on_size_mismatch: raise
  pad_mode: pad
  mean: null
  std: null
  normalize_on_device: false
  batch_size: 8
  eval_batch_size: null
  num_workers: 1
  pin_memory: null
  prefetch_factor: 2
  cache: none
  cache_dir: null
  train_every_nth: 1
  fold: null
  on_error: raise
  max_samples: null
  predict_path: null
  drop_last: true
  train_crop:
  - 512
  - 256
  mosaic:
    p: 0.8
    split_range:
    - 0.3
    - 0.7
    partners: dataset
    recent_frames: 32
  augment:
    enabled: true
    photometric: device
    geometry: fused
    hflip_p: 0.5
    vflip_p: 0.5
    flip_mode: independent
    quarter_turn_p: 0.25
    rotate_p: 0.5
    rotate_limit: 30.0
    noise_p: 0.5
    iso_noise_weight: 0.5
    iso_color_shift:
    - 0.01
    - 0.05
    iso_intensity:
    - 0.1
    - 0.5
    gauss_noise_weight: 0.5
    gauss_std:
    - 0.0124
    - 0.0277
    color_p: 0.5
    color_jitter_weight: 0.7
    brightness: 0.8
    contrast: 0.2
    saturation: 0.2
    hue: 0.1
    rgb_shift_weight: 0.3
    rgb_shift: 30.0
    gamma_p: 0.8
    gamma_limit:
    - 40.0
    - 220.0
    crop_p: 0.4
    crop_scale:
    - 0.5
    - 1.0
    crop_ratio:
    - 1.0
    - 1.0
    canvas_p: 0.5
    canvas_min_fraction: 0.5
    canvas_fill: replicate
  test_styles: in_style
  synthetic:
    preset: small
    n_train_sequences: 24
    n_val_sequences: 6
    n_test_sequences: 12
    frames_per_sequence: 8
    eval_frames_per_sequence: 6
    seed: 0
    held_out:
    - palette:pastel
    - person:capsule
    - ground:coastal
    - lighting:hazy
    - distractors:market
    - sensor:action
    families: []
    held_out_test: true
    distractor_density: 1.0
    dense_sequence_fraction: 0.1
  stream:
    sequences: 64
    frames: 8
    group: 8
    flight_fraction: 0.25
    flight_length: 20
    empty_fraction: 0.1
    distractor_density: 1.5
    hard_negatives: 0.0
model:
  _target_: dotloc.models.build_model
  encoder: resnet18
  encoder_weights: null
  stem: pd
  factor: 4
  decoder_channels:
  - 256
  - 128
  - 64
  - 32
  - 16
  n_heads: 3
  decoder_attention: null
  stem_options: {}
  offset_head: true
  readout: sigmoid
  pad_mode: replicate
  channels_last: false
  compile: false
encoder:
  name: resnet18
  weights: null
loss:
  name: pdl
  w_neg: 0.25
  w_obj: 1.0
  w_reg: 2.0
  head_weights:
  - 1.0
  - 0.5
  - 0.25
  aux_neg_weight: 1.0
  alpha: 2.0
  beta: 4.0
  score_offset: 2.5
  match_score: 0.5
  warmup:
  - 0.1
  - 25.0
  - 0.2
  kernel: 3
  match_offset: center
  offset_weight: 1.0
trainer:
  _target_: lightning.pytorch.Trainer
  default_root_dir: /tmp/runs/control_seed11
  accelerator: auto
  strategy: auto
  devices: 1
  num_nodes: 1
  precision: 32-true
  sync_batchnorm: false
  max_epochs: 36
  min_epochs: null
  max_steps: -1
  min_steps: null
  max_time: null
  fast_dev_run: false
  limit_train_batches: null
  limit_val_batches: null
  limit_test_batches: null
  limit_predict_batches: null
  overfit_batches: 0.0
  val_check_interval: null
  check_val_every_n_epoch: 1
  num_sanity_val_steps: 1
  reload_dataloaders_every_n_epochs: 0
  accumulate_grad_batches: 1
  gradient_clip_val: null
  gradient_clip_algorithm: null
  log_every_n_steps: 10
  enable_checkpointing: null
  enable_progress_bar: null
  enable_model_summary: null
  deterministic: false
  benchmark: null
  inference_mode: true
  use_distributed_sampler: true
  profiler: null
  detect_anomaly: false
  barebones: false
logger:
  csv:
    _target_: lightning.pytorch.loggers.CSVLogger
    save_dir: /tmp/runs/control_seed11
    name: csv
    version: ''
  wandb:
    _target_: dotloc.training.wandb_logger.make_wandb_logger
    save_dir: /tmp/runs/control_seed11
    project: dotloc
    entity: null
    mode: auto
    name: null
    group: null
    tags:
    - synthetic_reference
    - hard_negatives
    job_type: train
callbacks:
  model_checkpoint:
    _target_: dotloc.training.last_checkpoint.EveryEpochCheckpoint
    dirpath: /tmp/runs/control_seed11/checkpoints
    filename: best-epoch{epoch:03d}
    monitor: val/lmap
    mode: max
    save_top_k: 1
    save_last: true
    save_weights_only: true
    auto_insert_metric_name: false
  early_stopping:
    _target_: lightning.pytorch.callbacks.EarlyStopping
    monitor: val/lmap
    mode: max
    patience: 1000
  lr_monitor:
    _target_: lightning.pytorch.callbacks.LearningRateMonitor
    logging_interval: step
  progress_bar:
    _target_: lightning.pytorch.callbacks.RichProgressBar
  prediction_samples:
    _target_: dotloc.training.media.PredictionSamples
    run_dir: /tmp/runs/control_seed11
    n_images: 4
  lap_plot:
    _target_: dotloc.training.media.LapPlot
    run_dir: /tmp/runs/control_seed11
  epoch_lines:
    _target_: dotloc.training.console.EpochLines
    enabled: auto
    monitor: val/lmap
  ema:
    _target_: dotloc.training.ema.EMAWeightAveraging
    decay: 0.995
    start_step: 128
