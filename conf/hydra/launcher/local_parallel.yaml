# Parallel local jobs through Hydra's joblib launcher (pip install hydra-joblib-launcher):
#   python src/train.py -m hydra/launcher=local_parallel hydra.launcher.n_jobs=4 ...
# Give each job its own GPU with CUDA_VISIBLE_DEVICES or keep jobs on the CPU.
defaults:
  - joblib

n_jobs: 2
backend: loky
