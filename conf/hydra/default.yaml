# One directory per run under logs/<task>/runs/<date>_<time>, one per job under
# logs/<task>/multiruns/<date>_<time>/<job number> for sweeps.
run:
  dir: ${dotloc.first:${oc.select:resume,null},${paths.log_dir}/${task_name}/runs/${now:%Y-%m-%d}_${now:%H-%M-%S}}
sweep:
  dir: ${paths.log_dir}/${task_name}/multiruns/${now:%Y-%m-%d}_${now:%H-%M-%S}
  subdir: ${hydra.job.num}
job:
  chdir: false
