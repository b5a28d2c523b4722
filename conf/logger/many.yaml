# The local CSV log and W&B together (the default). Any set of loggers combines the same way on
# the command line: logger=[csv,mlflow,tensorboard] (or logger=[wandb,mlflow], ...).
defaults:
  - csv
  - wandb
