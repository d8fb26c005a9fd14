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
        code=code_digest("nutation_map.py"),
    script:
        "../scripts/nutation_map.py"


rule pointing_design_point:
    input:
        case=config["case"],
        table="results/pointing/nutation_map.parquet",
    output:
        json="results/pointing/design_point.json",
    log:
        "logs/pointing_design_point.log",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        figures=config["figures"],
        code=code_digest("pointing_design_point.py"),
    script:
        "../scripts/pointing_design_point.py"


ALL_OUTPUTS += [
    "results/pointing/nutation_map.parquet",
    "results/pointing/design_point.json",
]
