# The paper's Figs 3-8 and the figures beyond the paper; each rule draws one figure from tables.


rule fig3:
    input:
        table="results/sweep/kbm_map.parquet",
        style=STYLE,
    output:
        pdf="paper_figures/fig3.pdf",
        png=report(
            "paper_figures/fig3.png", caption="../report/fig3.rst", category="Figs 3-4"
        ),
        info="results/figures/fig3.json",
    log:
        "logs/figures/fig3.log",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        figures=config["figures"],
        code=code_digest("figure.py", "fig3"),
    script:
        "../scripts/figure.py"


rule fig4:
    input:
        table="results/sweep/cut_k1_0.parquet",
        minimum="results/sweep/minimum.json",
        style=STYLE,
    output:
        pdf="paper_figures/fig4.pdf",
        png=report(
            "paper_figures/fig4.png", caption="../report/fig4.rst", category="Figs 3-4"
        ),
        info="results/figures/fig4.json",
    log:
        "logs/figures/fig4.log",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        figures=config["figures"],
        code=code_digest("figure.py", "fig4"),
    script:
        "../scripts/figure.py"


rule fig5_8:
    input:
        table=f"results/validation/comparison_{CASE_NAME}_figure.parquet",
        style=STYLE,
    output:
        pdf="paper_figures/fig{n}.pdf",
        png=report(
            "paper_figures/fig{n}.png",
            caption="../report/fig5_8.rst",
            category="Figs 5-8",
        ),
        info="results/figures/fig{n}.json",
    log:
        "logs/figures/fig{n}.log",
    wildcard_constraints:
        n="[5-8]",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        figures=config["figures"],
        code=code_digest("figure.py", "fig5_8"),
    script:
        "../scripts/figure.py"


rule fig_validity:
    input:
        numerical="results/sweep/numerical_map.parquet",
        summary="results/sweep/validity.json",
        table="results/sweep/kbm_map.parquet",
        style=STYLE,
    output:
        pdf="results/figures/fig_validity.pdf",
        png=report(
            "results/figures/fig_validity.png",
            caption="../report/fig_validity.rst",
            category="Beyond the paper",
        ),
        info="results/figures/fig_validity.json",
    log:
        "logs/figures/fig_validity.log",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        figures=config["figures"],
        code=code_digest("figure.py", "validity"),
    script:
        "../scripts/figure.py"


rule fig_epsilon:
    input:
        table="results/validation/epsilon_study.csv",
        slopes="results/validation/epsilon_slopes.csv",
        style=STYLE,
    output:
        pdf="results/figures/fig_epsilon.pdf",
        png=report(
            "results/figures/fig_epsilon.png",
            caption="../report/fig_epsilon.rst",
            category="Beyond the paper",
        ),
        info="results/figures/fig_epsilon.json",
    log:
        "logs/figures/fig_epsilon.log",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        figures=config["figures"],
        code=code_digest("figure.py", "epsilon"),
    script:
        "../scripts/figure.py"


rule fig_pointing:
    input:
        table=f"results/validation/comparison_{CASE_NAME}_figure.parquet",
        nutation="results/pointing/nutation_map.parquet",
        design_point="results/pointing/design_point.json",
        style=STYLE,
    output:
        pdf="results/figures/fig_pointing.pdf",
        png=report(
            "results/figures/fig_pointing.png",
            caption="../report/fig_pointing.rst",
            category="Beyond the paper",
        ),
        info="results/figures/fig_pointing.json",
    log:
        "logs/figures/fig_pointing.log",
    conda:
        "../envs/pipeline.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        figures=config["figures"],
        code=code_digest("figure.py", "pointing"),
    script:
        "../scripts/figure.py"


ALL_OUTPUTS += expand("paper_figures/fig{n}.{ext}", n=range(3, 9), ext=("pdf", "png"))
ALL_OUTPUTS += expand(
    "results/figures/fig_{name}.png", name=("validity", "epsilon", "pointing")
)
