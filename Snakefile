# vsi campaigns: a parameter sweep of vsi.simulate runs, a Parquet dataset and an HTML report.
# Run from the project folder:  snakemake --cores 2  [--configfile my-campaign.yaml]
# See config/README.md for the campaign keys; rules live in workflow/rules/.

configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/campaign.smk"
include: "workflow/rules/report.smk"


rule all:
    input:
        campaign_outputs(),
    default_target: True
