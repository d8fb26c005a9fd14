# Rerun recordings: every validated case on the long window, solutions overlaid, 3-D view.


rule record_case:
    input:
        table="results/validation/comparison_{case}_long.parquet",
    output:
        rrd="results/rerun/{case}.rrd",
    log:
        "logs/record_case/{case}.log",
    benchmark:
        "benchmarks/record_case/{case}.tsv"
    conda:
        "../envs/pipeline.yaml"
    resources:
        mem_mb=2000,
    params:
        case=lambda w: VALIDATION_CASES[w.case],
        integrator=config["integrator"],
        code=PKG_DIGEST,
    script:
        "../scripts/record_case.py"


ALL_OUTPUTS += expand("results/rerun/{case}.rrd", case=VALIDATION_CASES)
