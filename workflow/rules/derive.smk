# The symbolic audit of the paper: first stage of the pipeline, guards the numerical code.


rule tip_inertia:
    output:
        json=report(
            "results/derivation/tip_inertia.json",
            caption="../report/tip_inertia.rst",
            category="Derivation",
        ),
    log:
        "logs/tip_inertia.log",
    benchmark:
        "logs/benchmarks/tip_inertia.tsv"
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        mass=config["sweep"]["mass"],
        density=config["sweep"]["density"],
        code=code_digest("tip_inertia.py"),
    script:
        "../scripts/tip_inertia.py"


rule derive_eom:
    input:
        case=config["case"],
    output:
        json="results/derivation/eom_audit.json",
    log:
        "logs/derive_eom.log",
    benchmark:
        "logs/benchmarks/derive_eom.tsv"
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        t_end=config["derivation"]["printed_eom_t_end"],
        code=code_digest("derive_eom.py"),
    script:
        "../scripts/derive_eom.py"


rule derive_kbm:
    output:
        json="results/derivation/kbm_audit.json",
    log:
        "logs/derive_kbm.log",
    benchmark:
        "logs/benchmarks/derive_kbm.tsv"
    priority: 1  # long (sympy), at the head of the errata, claims and report: first
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=1500,
        runtime=20,
    params:
        code=code_digest("derive_kbm.py"),
    script:
        "../scripts/derive_kbm.py"


rule errata:
    input:
        eom="results/derivation/eom_audit.json",
        kbm="results/derivation/kbm_audit.json",
    output:
        checks="results/derivation/checks.json",
        errata=report(
            "results/derivation/errata.md",
            caption="../report/errata.rst",
            category="Derivation",
        ),
    log:
        "logs/errata.log",
    benchmark:
        "logs/benchmarks/errata.tsv"
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        code=code_digest("errata.py"),
    script:
        "../scripts/errata.py"


ALL_OUTPUTS += [
    "results/derivation/checks.json",
    "results/derivation/errata.md",
    "results/derivation/tip_inertia.json",
]
