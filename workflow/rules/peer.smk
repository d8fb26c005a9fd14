# The same craft in Basilisk (optional extra `peer`): state differences, convergence, verdicts.
import importlib.util

PEER = config["peer"]
if PEER["enabled"] == "auto":
    PEER_ON = importlib.util.find_spec("Basilisk") is not None
    if not PEER_ON:
        print(
            "dualspin: Basilisk peer check skipped: Basilisk is not installed "
            "(pip install 'dualspin[peer]')",
            file=sys.stderr,
        )
else:
    PEER_ON = bool(PEER["enabled"])
PEER_CASES = {Path(p).stem: p for p in PEER["cases"]}


rule peer_case:
    input:
        case=lambda w: PEER_CASES[w.case],
    output:
        table="results/peer/{case}_diff.parquet",
        summary="results/peer/{case}.json",
    log:
        "logs/peer_case/{case}.log",
    benchmark:
        "logs/benchmarks/peer_case/{case}.tsv"
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=15,
    params:
        peer={k: PEER[k] for k in ("t_end", "sample", "method", "ladder", "target")},
        integrator=config["integrator"],
        code=code_digest("peer_case.py"),
    script:
        "../scripts/peer_case.py"


rule fig_peer:
    input:
        tables=expand("results/peer/{case}_diff.parquet", case=PEER_CASES),
        summaries=expand("results/peer/{case}.json", case=PEER_CASES),
        style=STYLE,
    output:
        pdf="results/figures/fig_peer.pdf",
        png=report(
            "results/figures/fig_peer.png",
            caption="../report/fig_peer.rst",
            category="Beyond the paper",
        ),
        info="results/figures/fig_peer.json",
    log:
        "logs/figures/fig_peer.log",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        code=code_digest("peer_figure.py", "peer"),
    script:
        "../scripts/peer_figure.py"


if PEER_ON:
    ALL_OUTPUTS += ["results/figures/fig_peer.png"]
