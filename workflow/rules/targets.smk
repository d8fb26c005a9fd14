# Group targets: `snakemake audit|maps|validation|figures|recordings` builds one stage's
# outputs (and what they need); `snakemake report` is the report rule itself. A stage is the
# set of ALL_OUTPUTS under its directories, so every output belongs to exactly one stage.
_unstaged = [
    p for p in ALL_OUTPUTS if not any(p.startswith(d) for d in STAGE_DIRS.values())
]
if _unstaged:
    raise ValueError(f"outputs in no stage of STAGE_DIRS (common.smk): {_unstaged}")


rule audit:
    input:
        stage_outputs("audit"),
    localrule: True


rule maps:
    input:
        stage_outputs("maps"),
    localrule: True


rule validation:
    input:
        stage_outputs("validation"),
    localrule: True


rule figures:
    input:
        stage_outputs("figures"),
    localrule: True


rule recordings:
    input:
        stage_outputs("recordings"),
    localrule: True
