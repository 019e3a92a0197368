"""Parameter campaigns: configuration, cases and batches, running a batch, the Parquet
dataset and the HTML report. The Snakemake workflow in ``workflow/`` is a thin layer over
this sub-package."""
