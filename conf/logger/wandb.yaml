# Weights & Biases; mode auto = online with an API key and a connection, else offline files
# under the run directory (upload later with `wandb sync`). Never prompts.
wandb:
  _target_: dotloc.training.wandb_logger.make_wandb_logger
  save_dir: ${paths.output_dir}
  project: dotloc
  entity: null
  mode: auto
  name: null            # null: the run directory's name
  group: null           # null: the sweep's name in multirun
  tags: ${tags}
  job_type: ${task_name}
