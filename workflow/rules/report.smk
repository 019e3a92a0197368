"""Figures of the campaign and the self-contained HTML report."""

localrules:
    figures,
    report,


rule figures:
    input:
        cases="results/{campaign}/cases.parquet",
        spans="results/{campaign}/spans.parquet",
        histories="results/{campaign}/histories",
    output:
        **{
            name: report(
                f"results/{{campaign}}/figures/{name}.png",
                caption=f"../report/{name}.rst",
                category="Figures",
            )
            for name in FIGURES
        },
    params:
        config=CONFIG,
        numba_cache=NUMBA_CACHE,
    log:
        "results/{campaign}/logs/figures.log",
    conda:
        "../envs/vsi.yaml"
    script:
        "../scripts/figures.py"


rule report:
    input:
        cases="results/{campaign}/cases.parquet",
        figures=expand("results/{{campaign}}/figures/{name}.png", name=FIGURES),
    output:
        report("results/{campaign}/report.html", caption="../report/report.rst",
               category="Report"),
    params:
        config=CONFIG,
        config_hash=CONFIG_HASH,
        numba_cache=NUMBA_CACHE,
    log:
        "results/{campaign}/logs/report.log",
    conda:
        "../envs/vsi.yaml"
    script:
        "../scripts/report.py"
