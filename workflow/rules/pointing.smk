# Pointing accuracy beyond the paper: peak nutation over the tip shape from the closed form.


rule nutation_map:
    output:
        table="results/pointing/nutation_map.parquet",
    params:
        case=config["case"],
        sweep=config["sweep"],
        model=config["figures"]["shape_model"],
        pointing=config["pointing"],
        code=PKG_DIGEST,
    log:
        "logs/nutation_map.log",
    benchmark:
        "benchmarks/nutation_map.tsv"
    resources:
        mem_mb=2000,
    conda:
        "../envs/pipeline.yaml"
    script:
        "../scripts/nutation_map.py"


ALL_OUTPUTS += ["results/pointing/nutation_map.parquet"]
