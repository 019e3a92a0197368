# Run the campaign on a SLURM cluster:  snakemake --profile profiles/slurm [--configfile ...]
# Run it from the project folder, on a login/submit host. docs/cluster.md explains each key.
# profiles/default/ is still read as the workflow profile and wins on any key both set; it
# supplies rerun-incomplete, keep-going, nolock and show-failed-logs.
executor: slurm
# SLURM jobs queued or running at once.
jobs: 100
# Outputs written on a compute node can take a while to appear on a shared file system.
latency-wait: 60
# CPUs of one grouped job, and of the cheap local rules (collect, figures, report) on the
# submit host. The plugin runs a group's members one after the other (its --jobs 1 inside
# the job), so one CPU is what a group job uses: asking for more would leave them idle.
cores: 1
# Several batches (each one Python process of `batch_size` cases) per SLURM job, run in
# series: queueing and the job's own start-up are paid once per group, not once per batch.
groups:
  - run_batch=batches
group-components:
  - batches=4
default-resources:
  # run_batch sets its own runtime (from the batch's estimated cost) and mem_mb.
  runtime: 30
  mem_mb: 2000
  # slurm_partition: <partition>   # else the cluster's default partition
  # slurm_account: <account>       # then also drop `slurm-no-account` below
# A job lost to a node failure or preemption is resubmitted; failing cases are rows of
# data (status, message), never job failures, so a retry does not repeat a solver error.
retries: 2
# Without an accounting daemon (slurmdbd) sacct/sacctmgr do not work: query job states
# with squeue (MinJobAge must exceed 3x the first check interval, else the plugin falls
# back to sacct), and submit without -A (sbatch uses the user's default account).
slurm-status-command: squeue
slurm-init-seconds-before-status-checks: 20
slurm-no-account: true
# The job script is run by /bin/sh on the compute node, so the ${...} in `precommand`
# expands there (with --wrap it would expand on the submit host).
slurm-pass-command-as-script: true
# numba's kernel cache on node-local disk, named by user and vsi version; the first job
# on a node compiles under vsi.warm_cache()'s file lock, the others wait and load it.
# A NUMBA_CACHE_DIR set by the user wins; VSI_NODE_CACHE moves the root off /tmp.
precommand: >-
  export NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-${VSI_NODE_CACHE:-/tmp}/vsi-numba-$(id -u)/vsi-$(sed -n 's/^__version__ = "\(.*\)"$/\1/p' vsi/_version.py)}"
