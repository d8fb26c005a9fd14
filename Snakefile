# dualspin: reproduction of Stabb & Schlack (1993), J. Guidance 16(4).
# derivation checks -> KBM sweeps -> integrator validation -> figures, recordings -> report
from snakemake.utils import min_version

min_version("9.12")


configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/derive.smk"


rule all:
    default_target: True
    input:
        ALL_OUTPUTS,
