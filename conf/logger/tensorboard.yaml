# TensorBoard (Lightning's TensorBoardLogger): event files in the run directory's tensorboard/,
# browsed with `tensorboard --logdir logs`. Scalars per epoch, the hyper-parameters (HPARAMS,
# beside the L-mAPs), the run's tags (text), the L-AP plot and the sample overlays (images).
tensorboard:
  _target_: dotloc.training.loggers.make_tensorboard_logger
  save_dir: ${paths.output_dir}
  name: tensorboard
  version: ""
