# SLURM: snakemake --workflow-profile profiles/slurm  (needs snakemake-executor-plugin-slurm,
# in the project's dev extra). Works as is on the single-node cluster of ci/slurm-up.sh
# (partition debug, no accounting); for a site, set slurm_partition (and slurm_account, or drop
# slurm-no-account) and, where accounting runs, drop slurm-status-command to use sacct.
# Threads, mem_mb and runtime (minutes) are declared by every rule; each job is its own SLURM
# job (or an array element with --slurm-array-jobs=numerical_map_chunk,sweep_chunk).
# Larger maps: --set-scatter numerical=64 sweep=16.
executor: slurm
jobs: 100
latency-wait: 60
rerun-triggers: [mtime, params, input, code]
default-resources:
  slurm_partition: debug
slurm-no-account: true
slurm-status-command: squeue
