# Lightning Trainer arguments (all of them, so that any can be overridden without "+":
# trainer.fast_dev_run=true, trainer.max_epochs=3, trainer.limit_train_batches=10, ...).
_target_: lightning.pytorch.Trainer
default_root_dir: ${paths.output_dir}

# hardware
accelerator: auto
strategy: auto
devices: 1
num_nodes: 1
precision: auto         # dotloc: 16-mixed on GPU, 32-true on CPU; or bf16-mixed, 32-true, ...
sync_batchnorm: false

# length and limits
max_epochs: 100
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

# optimisation
accumulate_grad_batches: 1
gradient_clip_val: null
gradient_clip_algorithm: null

# behaviour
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
