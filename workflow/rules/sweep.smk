# Figs 3-4: the KBM perturbation map over the tip shape, and its numerical check.


# The map kernels compiled once (numba's disk cache) before the parallel chunks load them.
rule kbm_jit:
    input:
        case=config["case"],
    output:
        kernels="results/sweep/kbm_kernels.json",
    log:
        "logs/kbm_jit.log",
    benchmark:
        "logs/benchmarks/kbm_jit.tsv"
    priority: 1  # the head of the map's chain (chunks, gather, Figs 3-4, claims, report)
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=10,
    params:
        sweep=config["sweep"],
        code=code_digest("kbm_jit.py"),
    script:
        "../scripts/kbm_jit.py"


rule sweep_chunk:
    input:
        case=config["case"],
        kernels="results/sweep/kbm_kernels.json",
    output:
        table="results/sweep/chunks/{scatteritem}.parquet",
    log:
        "logs/sweep_chunk/{scatteritem}.log",
    benchmark:
        "logs/benchmarks/sweep_chunk/{scatteritem}.tsv"
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        sweep=config["sweep"],
        code=code_digest("sweep_chunk.py"),
    script:
        "../scripts/sweep_chunk.py"


rule sweep_gather:
    input:
        chunks=gather.sweep("results/sweep/chunks/{scatteritem}.parquet"),
    output:
        table="results/sweep/kbm_map.parquet",
    log:
        "logs/sweep_gather.log",
    benchmark:
        "logs/benchmarks/sweep_gather.tsv"
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        code=code_digest("sweep_gather.py"),
    script:
        "../scripts/sweep_gather.py"


rule sweep_cut:
    input:
        case=config["case"],
        kernels="results/sweep/kbm_kernels.json",
    output:
        table="results/sweep/cut_k1_0.parquet",
        minimum=report(
            "results/sweep/minimum.json",
            caption="../report/minimum.rst",
            category="Figs 3-4",
        ),
    log:
        "logs/sweep_cut.log",
    benchmark:
        "logs/benchmarks/sweep_cut.tsv"
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        sweep=config["sweep"],
        code=code_digest("sweep_cut.py"),
    script:
        "../scripts/sweep_cut.py"


rule numerical_map_chunk:
    input:
        case=config["case"],
        verdict="results/validation/integrators_verdict.json",
    output:
        table="results/sweep/numerical_chunks/{scatteritem}.parquet",
    log:
        "logs/numerical_map_chunk/{scatteritem}.log",
    benchmark:
        "logs/benchmarks/numerical_map_chunk/{scatteritem}.tsv"
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        sweep=config["sweep"],
        numerical_map=config["numerical_map"],
        integrator=config["integrator"],
        code=code_digest("numerical_map_chunk.py"),
    script:
        "../scripts/numerical_map_chunk.py"


rule numerical_map_gather:
    input:
        chunks=gather.numerical("results/sweep/numerical_chunks/{scatteritem}.parquet"),
    output:
        table="results/sweep/numerical_map.parquet",
    log:
        "logs/numerical_map_gather.log",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        code=code_digest("sweep_gather.py"),
    script:
        "../scripts/sweep_gather.py"


rule validity_summary:
    input:
        table="results/sweep/numerical_map.parquet",
    output:
        summary="results/sweep/validity.json",
    log:
        "logs/validity_summary.log",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        shape_model=config["numerical_map"]["shape_model"],
        trust=config["numerical_map"]["trust"],
        code=code_digest("validity_summary.py"),
    script:
        "../scripts/validity_summary.py"


ALL_OUTPUTS += [
    "results/sweep/kbm_map.parquet",
    "results/sweep/minimum.json",
    "results/sweep/numerical_map.parquet",
    "results/sweep/validity.json",
]
