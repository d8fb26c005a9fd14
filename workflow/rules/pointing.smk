# Pointing accuracy beyond the paper: peak nutation over the tip shape from the closed form.


rule nutation_map:
    input:
        case=config["case"],
    output:
        table="results/pointing/nutation_map.parquet",
    log:
        "logs/nutation_map.log",
    benchmark:
        "logs/benchmarks/nutation_map.tsv"
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        sweep=config["sweep"],
        model=config["figures"]["shape_model"],
        pointing=config["pointing"],
        code=PKG_DIGEST,
    script:
        "../scripts/nutation_map.py"


ALL_OUTPUTS += ["results/pointing/nutation_map.parquet"]
