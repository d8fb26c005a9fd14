# The reproduction at a glance: paper and reproduction side by side.

REPORT_CONFIG = {"figures": config["figures"], "paper_case": config["paper_case"]}


rule claims:
    input:
        unpack(
            lambda w: report_inputs(
                CASE_NAME, PEER_CASES if PEER_ON else (), derived=False
            )
        ),
    output:
        table="results/claims.json",
    log:
        "logs/claims.log",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        config=REPORT_CONFIG,
        code=code_digest("claims.py"),
    script:
        "../scripts/claims.py"


rule fig_claims:
    input:
        table="results/claims.json",
        style=STYLE,
    output:
        pdf="results/figures/fig_claims.pdf",
        png=report(
            "results/figures/fig_claims.png",
            caption="../report/fig_claims.rst",
            category="Summary",
        ),
        info="results/figures/fig_claims.json",
    log:
        "logs/figures/fig_claims.log",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        figures=config["figures"],
        code=code_digest("figure.py", "claims"),
    script:
        "../scripts/figure.py"


rule report:
    input:
        unpack(
            lambda w: report_inputs(
                CASE_NAME, PEER_CASES if PEER_ON else (), ROBUST_SPECS
            )
        ),
        claims_figure="results/figures/fig_claims.png",
        robust_figures=expand(
            "results/figures/robust_{spec}_{kind}.png",
            spec=ROBUST_SPECS,
            kind=("region", "pareto", "histogram"),
        ),
        figures=expand("paper_figures/fig{n}.png", n=range(3, 9)),
        extra=expand(
            "results/figures/fig_{name}.png", name=("validity", "epsilon", "pointing")
        ),
        rrds=expand("results/rerun/{case}.rrd", case=VALIDATION_CASES),
        peer_figure=["results/figures/fig_peer.png"] if PEER_ON else [],
        maneuver_figures=expand(
            "results/figures/fig_{name}.png",
            name=(
                "energy_momentum",
                "spinup_torque",
                "nutation_envelope",
                "resonance",
            ),
        ),
    output:
        md="results/report.md",
        html=report(
            "results/report.html",
            caption="../report/report.rst",
            category="Summary",
        ),
    log:
        "logs/report.log",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        config=REPORT_CONFIG,
        code=code_digest("report.py"),
    script:
        "../scripts/report.py"


ALL_OUTPUTS += [
    "results/report.md",
    "results/report.html",
    "results/claims.json",
]  # the glance figure (rule fig_claims) is the report's input, not a figures-stage output
