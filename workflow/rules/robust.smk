# The robust design tool on each design spec: closed-form search -> full-equation
# confirmation in scatter chunks -> verdicts, figures, recording and design.json.


# The screening kernels compiled once per run (numba's disk cache), before the searches of
# the specs load them.
rule robust_jit:
    input:
        specs=list(ROBUST_SPECS.values()),
        bases=[spec_base(p) for p in ROBUST_SPECS.values()],
    output:
        kernels="results/robust/screen_kernels.json",
    log:
        "logs/robust/jit.log",
    benchmark:
        "logs/benchmarks/robust/jit.tsv"
    priority: 1  # the head of the longest chain (searches, confirmations, designs)
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=10,
    params:
        code=code_digest("robust_jit.py"),
    script:
        "../scripts/robust_jit.py"


rule robust_search:
    input:
        unpack(robust_spec_files),
        kernels="results/robust/screen_kernels.json",
    output:
        search="results/robust/{spec}/search.json",
        candidates="results/robust/{spec}/candidates.parquet",
    log:
        "logs/robust/{spec}_search.log",
    benchmark:
        "logs/benchmarks/robust/{spec}_search.tsv"
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        confirm_samples=ROBUST["confirm_samples"],
        code=code_digest("robust_search.py"),
    script:
        "../scripts/robust_search.py"


rule robust_confirm:
    input:
        unpack(robust_spec_files),
        search="results/robust/{spec}/search.json",
        verdict="results/validation/integrators_verdict.json",
    output:
        "results/robust/{spec}/confirm_{i}_of_{n}.parquet",
    log:
        "logs/robust/{spec}_confirm_{i}_of_{n}.log",
    benchmark:
        "logs/benchmarks/robust/{spec}_confirm_{i}_of_{n}.tsv"
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=20,
    params:
        confirm_samples=ROBUST["confirm_samples"],
        integrator=config["integrator"],
        code=code_digest("robust_confirm.py"),
    script:
        "../scripts/robust_confirm.py"


rule robust_design:
    input:
        unpack(robust_spec_files),
        search="results/robust/{spec}/search.json",
        candidates="results/robust/{spec}/candidates.parquet",
        chunks=expand(
            "results/robust/{{spec}}/confirm_{i}_of_{n}.parquet",
            i=ROBUST_CHUNKS,
            n=ROBUST["chunks"],
        ),
    output:
        json="results/robust/{spec}/design.json",
        md="results/robust/{spec}/design.md",
        samples="results/robust/{spec}/samples.parquet",
        region_pdf="results/figures/robust_{spec}_region.pdf",
        region_png="results/figures/robust_{spec}_region.png",
        pareto_pdf="results/figures/robust_{spec}_pareto.pdf",
        pareto_png="results/figures/robust_{spec}_pareto.png",
        hist_pdf="results/figures/robust_{spec}_histogram.pdf",
        hist_png="results/figures/robust_{spec}_histogram.png",
        rrd="results/rerun/robust/{spec}_worst.rrd",
    log:
        "logs/robust/{spec}_design.log",
    benchmark:
        "logs/benchmarks/robust/{spec}_design.tsv"
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        confirm_samples=ROBUST["confirm_samples"],
        integrator=config["integrator"],
        connect=config["recording"].get("connect") or None,
        code=code_digest("robust_design.py", "design_spec"),
    script:
        "../scripts/robust_design.py"


ALL_OUTPUTS += expand("results/robust/{spec}/design.json", spec=ROBUST_SPECS)
