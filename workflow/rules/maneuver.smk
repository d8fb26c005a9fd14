# Maneuvers beyond the paper: spin-up (flexible, rigid, averaged), energy sink (decaying and
# growing nutation), passage through the torsion-precession resonance; claims and figures.


rule maneuver_spin_up:
    input:
        case=config["case"],
        kernel="results/validation/batch_kernel.json",
    output:
        paths="results/maneuver/spin_up.parquet",
        curves="results/maneuver/steady_spins.parquet",
        rows="results/maneuver/spin_up.json",
    log:
        "logs/maneuver/spin_up.log",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=15,
    params:
        maneuver=config["maneuver"],
        code=code_digest("maneuver.py"),
    script:
        "../scripts/maneuver.py"


rule maneuver_energy_sink:
    input:
        crafts=config["maneuver"]["energy_sink"]["crafts"],
        kernel="results/validation/batch_kernel.json",
    output:
        series="results/maneuver/energy_sink.parquet",
        rows="results/maneuver/energy_sink.json",
    log:
        "logs/maneuver/energy_sink.log",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=15,
    params:
        maneuver=config["maneuver"],
        code=code_digest("maneuver.py"),
    script:
        "../scripts/maneuver.py"


rule maneuver_resonance:
    input:
        case=config["case"],
        kernel="results/validation/batch_kernel.json",
    output:
        series="results/maneuver/resonance.parquet",
        rows="results/maneuver/resonance.json",
    log:
        "logs/maneuver/resonance.log",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=15,
    params:
        maneuver=config["maneuver"],
        code=code_digest("maneuver.py"),
    script:
        "../scripts/maneuver.py"


rule maneuver_claims:
    input:
        spin_up="results/maneuver/spin_up.json",
        energy_sink="results/maneuver/energy_sink.json",
        resonance="results/maneuver/resonance.json",
    output:
        claims="results/maneuver/claims.json",
        markdown="results/maneuver/claims.md",
    log:
        "logs/maneuver/claims.log",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        maneuver=config["maneuver"],
        code=code_digest("maneuver.py"),
    script:
        "../scripts/maneuver.py"


rule fig_maneuver:
    input:
        spin_up="results/maneuver/spin_up.parquet",
        curves="results/maneuver/steady_spins.parquet",
        spin_rows="results/maneuver/spin_up.json",
        sink="results/maneuver/energy_sink.parquet",
        sink_rows="results/maneuver/energy_sink.json",
        resonance="results/maneuver/resonance.parquet",
        resonance_rows="results/maneuver/resonance.json",
        style=STYLE,
    output:
        pdf="results/figures/fig_{name}.pdf",
        png=report(
            "results/figures/fig_{name}.png",
            caption="../report/fig_maneuver.rst",
            category="Maneuvers",
        ),
        info="results/figures/fig_{name}.json",
    log:
        "logs/figures/fig_{name}.log",
    wildcard_constraints:
        name="energy_momentum|nutation_envelope|spinup_torque|resonance",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        code=code_digest("figure_maneuver.py", "maneuver"),
    script:
        "../scripts/figure_maneuver.py"


rule record_maneuver:
    input:
        table="results/maneuver/{study}.parquet",
    output:
        rrd="results/rerun/maneuver/{study}.rrd",
    log:
        "logs/record_maneuver/{study}.log",
    wildcard_constraints:
        study="spin_up|energy_sink|resonance",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=5,
    params:
        max_points=config["maneuver"]["recording_points"],
        code=code_digest("record_maneuver.py"),
    script:
        "../scripts/record_maneuver.py"


ALL_OUTPUTS += [
    *expand(
        "results/rerun/maneuver/{study}.rrd",
        study=("spin_up", "energy_sink", "resonance"),
    ),
    "results/maneuver/claims.json",
    "results/maneuver/claims.md",
    *expand(
        "results/figures/fig_{name}.{ext}",
        name=("energy_momentum", "nutation_envelope", "spinup_torque", "resonance"),
        ext=("pdf", "png", "json"),
    ),
]


rule maneuvers:
    input:
        stage_outputs("maneuvers"),
    localrule: True
