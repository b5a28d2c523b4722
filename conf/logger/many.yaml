# The local CSV log and W&B together (the default).
defaults:
  - csv
  - wandb
