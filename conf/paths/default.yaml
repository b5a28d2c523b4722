# Where things live. Override on the command line (paths.data_dir=/datasets) or with the
# DOTLOC_DATA / DOTLOC_LOGS environment variables.
root_dir: ${oc.env:PROJECT_ROOT,.}
data_dir: ${oc.env:DOTLOC_DATA,${paths.root_dir}/data}
log_dir: ${oc.env:DOTLOC_LOGS,${paths.root_dir}/logs}
# Hydra's run directory of this job; every record of a run is written below it.
output_dir: ${hydra:runtime.output_dir}
