# Rerun recordings: every validated case on the long window, solutions overlaid, 3-D view.


rule record_case:
    input:
        case=lambda w: VALIDATION_CASES[w.case],
        table="results/validation/comparison_{case}_long.parquet",
    output:
        rrd="results/rerun/{case}.rrd",
    log:
        "logs/record_case/{case}.log",
    benchmark:
        "logs/benchmarks/record_case/{case}.tsv"
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=10,
    params:
        stride=RECORDING_STRIDE,
        integrator=config["integrator"],
        connect=config["recording"].get("connect") or None,
        code=code_digest("record_case.py"),
    script:
        "../scripts/record_case.py"


ALL_OUTPUTS += expand("results/rerun/{case}.rrd", case=VALIDATION_CASES)


rule record_map_point:
    input:
        case=config["case"],
        verdict="results/validation/integrators_verdict.json",
    output:
        rrd="results/rerun/map/{model}_k1_{k1}_k2_{k2}.rrd",
    log:
        "logs/record_map_point/{model}_k1_{k1}_k2_{k2}.log",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=10,
    params:
        sweep=config["sweep"],
        numerical_map=config["numerical_map"],
        integrator=config["integrator"],
        code=code_digest("record_map_point.py"),
    script:
        "../scripts/record_map_point.py"


ALL_OUTPUTS += [
    f"results/rerun/map/{config['numerical_map']['shape_model']}_k1_{k1:g}_k2_{k2:g}.rrd"
    for k1, k2 in config["numerical_map"].get("record_points", [])
]
