# A W&B sweep over the Table 4 factorial, for teams that schedule with W&B agents:
#   wandb sweep sweeps/wandb_sweep.yaml        # prints a sweep id
#   wandb agent <entity>/<project>/<sweep id>  # on each machine
# The agent calls src/train.py with Hydra-style key=value arguments.
program: src/train.py
project: dotloc
method: grid
metric:
  name: test/lmap
  goal: maximize
parameters:
  experiment:
    value: upcount_paper
  encoder:
    values: [resnet50, efficientnet_b2, mit_b2]
  loss:
    values: [mse, pdl]
  pd:
    values: [false, true]
  logger:
    value: many
command:
  - ${env}
  - python
  - ${program}
  - ${args_no_hyphens}
