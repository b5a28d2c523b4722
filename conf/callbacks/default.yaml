model_checkpoint:
  _target_: dotloc.training.last_checkpoint.EveryEpochCheckpoint   # last.ckpt after every validation
  dirpath: ${paths.output_dir}/checkpoints
  filename: "best-epoch{epoch:03d}"
  monitor: ${monitor.metric}
  mode: ${monitor.mode}
  save_top_k: 1
  save_last: true
  save_weights_only: true   # best-*.ckpt: weights + hyper-parameters; last.ckpt: all (resume=)
  auto_insert_metric_name: false
early_stopping:
  _target_: lightning.pytorch.callbacks.EarlyStopping
  monitor: ${monitor.metric}
  mode: ${monitor.mode}
  patience: ${monitor.patience}
lr_monitor:
  _target_: lightning.pytorch.callbacks.LearningRateMonitor
  logging_interval: step
progress_bar:
  _target_: lightning.pytorch.callbacks.RichProgressBar
prediction_samples:
  _target_: dotloc.training.media.PredictionSamples
  run_dir: ${paths.output_dir}
  n_images: 4
lap_plot:
  _target_: dotloc.training.media.LapPlot
  run_dir: ${paths.output_dir}
epoch_lines:
  _target_: dotloc.training.console.EpochLines   # one line per epoch when stdout is no terminal
  enabled: auto      # auto | true | false
  monitor: ${monitor.metric}
