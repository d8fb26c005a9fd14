# The design tool on every validation case: local minima over the tip shape, confirmed.


rule design:
    input:
        case=lambda w: VALIDATION_CASES[w.case],
        verdict="results/validation/integrators_verdict.json",
    output:
        json="results/design/{case}.json",
        grid="results/design/{case}_grid.parquet",
        pdf="results/figures/design_{case}.pdf",
        png="results/figures/design_{case}.png",
        rrd="results/rerun/design/{case}_best.rrd",
    log:
        "logs/design/{case}.log",
    benchmark:
        "logs/benchmarks/design/{case}.tsv"
    priority: 1  # long (~30 s on one core): started early, not last
    conda:
        "../envs/pipeline.yaml"
    # one: on two it takes as long, with 50 s of CPU instead of 29 (the BLAS threads spin)
    threads: 1
    resources:
        mem_mb=2000,
        runtime=15,
    params:
        design=config["design"],
        sweep=config["sweep"],
        shape_model=config["figures"]["shape_model"],
        integrator=config["integrator"],
        connect=config["recording"].get("connect") or None,
        code=code_digest("design.py", "design"),
    script:
        "../scripts/design.py"


ALL_OUTPUTS += expand("results/design/{case}.json", case=VALIDATION_CASES)
