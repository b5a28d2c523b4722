# SLURM through Hydra's submitit launcher (pip install hydra-submitit-launcher):
#   python src/train.py -m hydra/launcher=slurm hydra.launcher.partition=gpu ...
# One job per sweep point; for multi-GPU DDP per job set trainer=ddp trainer.devices=N and
# hydra.launcher.gpus_per_node=N hydra.launcher.tasks_per_node=N (Lightning reads SLURM's
# environment); multi-node: also trainer.num_nodes=M hydra.launcher.nodes=M.
defaults:
  - submitit_slurm

timeout_min: 2880
nodes: 1
tasks_per_node: 1
gpus_per_node: 1
cpus_per_task: 16
mem_gb: 64
partition: null
name: dotloc-${hydra.job.name}
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
