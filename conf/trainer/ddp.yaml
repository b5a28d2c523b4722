# Data-parallel training over processes: GPUs (NCCL) or, with trainer.accelerator=cpu, CPU
# processes (gloo). Multi-node: set trainer.num_nodes and launch through SLURM (see README).
defaults:
  - default

strategy: ddp
devices: 2
sync_batchnorm: true
use_distributed_sampler: true
