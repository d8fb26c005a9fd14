# The reproduction at a glance: paper and reproduction side by side.


rule report:
    input:
        unpack(lambda w: report_inputs(CASE_NAME, PEER_CASES if PEER_ON else ())),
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
        config={"figures": config["figures"], "paper_case": config["paper_case"]},
        code=PKG_DIGEST,
    script:
        "../scripts/report.py"


ALL_OUTPUTS += ["results/report.md", "results/report.html"]
