# The reproduction at a glance: paper and reproduction side by side.


rule report:
    input:
        checks="results/derivation/checks.json",
        eom_audit="results/derivation/eom_audit.json",
        tip_inertia="results/derivation/tip_inertia.json",
        minimum="results/sweep/minimum.json",
        cut="results/sweep/cut_k1_0.parquet",
        fit="results/validation/fit_metrics.csv",
        fit_long="results/validation/fit_metrics_long.csv",
        frequencies="results/validation/frequencies.csv",
        slopes="results/validation/epsilon_slopes.csv",
        integrators="results/validation/integrators.csv",
        verdict="results/validation/integrators_verdict.json",
        numerical_map="results/sweep/numerical_map.parquet",
        comparison=f"results/validation/comparison_{CASE_NAME}_figure.parquet",
        fig_pointing="results/figures/fig_pointing.json",
        fig_validity="results/figures/fig_validity.json",
        design=f"results/design/{CASE_NAME}.json",
        figures=expand("paper_figures/fig{n}.png", n=range(3, 9)),
        extra=expand(
            "results/figures/fig_{name}.png", name=("validity", "epsilon", "pointing")
        ),
        rrds=expand("results/rerun/{case}.rrd", case=VALIDATION_CASES),
        peer=expand("results/peer/{case}.json", case=PEER_CASES) if PEER_ON else [],
        peer_figure=["results/figures/fig_peer.png"] if PEER_ON else [],
        maneuver_spin_up="results/maneuver/spin_up.json",
        maneuver_energy_sink="results/maneuver/energy_sink.json",
        maneuver_resonance="results/maneuver/resonance.json",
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
