# SLURM: pip install snakemake-executor-plugin-slurm==2.8.0, then
#   snakemake --workflow-profile profiles/slurm --set-scatter numerical=64 sweep=16
# The sweeps are scattergather chunks; each chunk is one SLURM job (or an array element with
# --slurm-array-jobs=numerical_map_chunk,sweep_chunk). Edit account/partition for your site.
executor: slurm
jobs: 100
latency-wait: 60
rerun-triggers: [mtime, params, input, code]
default-resources:
  slurm_account: "your_account"
  slurm_partition: "standard"
  runtime: 30
  mem_mb: 2000
  cpus_per_task: 1
set-resources:
  sweep_chunk:
    runtime: 10
    mem_mb: 1000
  numerical_map_chunk:
    runtime: 60
    mem_mb: 2000
  validate_integrators:
    runtime: 30
  epsilon_study:
    runtime: 30
  derive_kbm:
    runtime: 30
    mem_mb: 4000
