# One directory per run under logs/<task>/runs/<date>_<time>, one per job under
# logs/<task>/multiruns/<date>_<time>/<job number> for sweeps.
run:
  dir: ${dotloc.first:${oc.select:resume,null},${paths.log_dir}/${task_name}/runs/${now:%Y-%m-%d}_${now:%H-%M-%S}}
sweep:
  dir: ${paths.log_dir}/${task_name}/multiruns/${now:%Y-%m-%d}_${now:%H-%M-%S}
  subdir: ${hydra.job.num}
job:
  chdir: false
# Each log line once on the console: Lightning prints its own lines (its logger has a console
# handler of its own), so Hydra's console handler leaves them out; the log file keeps them all.
job_logging:
  filters:
    console_once:
      (): dotloc.log_filters.ConsoleOnce
  handlers:
    console:
      filters: [console_once]
