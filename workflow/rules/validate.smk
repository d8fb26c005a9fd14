# Integrator validation, the closed form against the full equations (Figs 5-8), order of accuracy.


# The gate: every integrating rule waits for its verdict on the settings it uses.
# The batch integrator's kernel compiled once per run (numba's disk cache), before the gate
# and the maneuver studies, which run in parallel at the start of a run, load it.
rule batch_jit:
    input:
        case=config["case"],
    output:
        kernel="results/validation/batch_kernel.json",
    log:
        "logs/batch_jit.log",
    benchmark:
        "logs/benchmarks/batch_jit.tsv"
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=10,
    params:
        code=code_digest("batch_jit.py"),
    script:
        "../scripts/batch_jit.py"


rule validate_integrators:
    input:
        cases=list(VALIDATION_CASES.values()),
        kernel="results/validation/batch_kernel.json",
    output:
        table="results/validation/integrators_gate.csv",
        reference="results/validation/integrator_reference.parquet",
        verdict="results/validation/integrators_verdict.json",
    log:
        "logs/validate_integrators.log",
    benchmark:
        "logs/benchmarks/validate_integrators.tsv"
    priority: 1  # the gate of every integrating rule: first
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=20,
    params:
        validation=config["validation"],
        integrator=config["integrator"],
        code=code_digest("validate_integrators.py"),
    script:
        "../scripts/validate_integrators.py"


# The method study (no integrating rule waits for it): the full table of the report.
rule integrator_study:
    input:
        cases=list(VALIDATION_CASES.values()),
        gate="results/validation/integrators_gate.csv",
        reference="results/validation/integrator_reference.parquet",
    output:
        table=report(
            "results/validation/integrators.csv",
            caption="../report/integrators.rst",
            category="Validation",
        ),
    log:
        "logs/integrator_study.log",
    benchmark:
        "logs/benchmarks/integrator_study.tsv"
    priority: 1  # long (~1 min on one core): started early
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=30,
    params:
        validation=config["validation"],
        integrator=config["integrator"],
        code=code_digest("integrator_study.py"),
    script:
        "../scripts/integrator_study.py"


rule comparison:
    input:
        case=lambda w: VALIDATION_CASES[w.case],
        verdict="results/validation/integrators_verdict.json",
    output:
        table="results/validation/comparison_{case}_{window}.parquet",
    log:
        "logs/comparison/{case}_{window}.log",
    benchmark:
        "logs/benchmarks/comparison/{case}_{window}.tsv"
    wildcard_constraints:
        window="figure|long",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=10,
    params:
        tau_end=lambda w: config["paper_case"][f"{w.window}_tau_end"],
        dtau=config["paper_case"]["dtau"],
        integrator=config["integrator"],
        boresight=config["pointing"]["boresight"],
        code=code_digest("comparison.py"),
    script:
        "../scripts/comparison.py"


rule fit_metrics:
    input:
        case=config["case"],
        figure=f"results/validation/comparison_{CASE_NAME}_figure.parquet",
        long=f"results/validation/comparison_{CASE_NAME}_long.parquet",
    output:
        fit=report(
            "results/validation/fit_metrics.csv",
            caption="../report/fit_metrics.rst",
            category="Figs 5-8",
        ),
        fit_long="results/validation/fit_metrics_long.csv",
        frequencies=report(
            "results/validation/frequencies.csv",
            caption="../report/frequencies.rst",
            category="Figs 5-8",
        ),
    log:
        "logs/fit_metrics.log",
    benchmark:
        "logs/benchmarks/fit_metrics.tsv"
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        code=code_digest("fit_metrics.py"),
    script:
        "../scripts/fit_metrics.py"


rule epsilon_study:
    input:
        case=config["case"],
        verdict="results/validation/integrators_verdict.json",
    output:
        table="results/validation/epsilon_study.csv",
        slopes=report(
            "results/validation/epsilon_slopes.csv",
            caption="../report/epsilon_slopes.rst",
            category="Beyond the paper",
        ),
    log:
        "logs/epsilon_study.log",
    benchmark:
        "logs/benchmarks/epsilon_study.tsv"
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=10,
    params:
        study=config["epsilon_study"],
        integrator=config["integrator"],
        code=code_digest("epsilon_study.py"),
    script:
        "../scripts/epsilon_study.py"


ALL_OUTPUTS += [
    "results/validation/integrators.csv",
    "results/validation/fit_metrics.csv",
    "results/validation/frequencies.csv",
    "results/validation/epsilon_slopes.csv",
]
