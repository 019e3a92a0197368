# Loaded implicitly by `snakemake` run from the project folder. An interrupted campaign is
# finished by running the same command again: incomplete batches are recomputed, finished
# ones are kept.
rerun-incomplete: true
keep-going: true
latency-wait: 10
show-failed-logs: true
