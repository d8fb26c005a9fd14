# dualspin: reproduction of Stabb & Schlack (1993), J. Guidance 16(4).
# derivation checks -> KBM sweeps -> integrator validation -> figures, recordings -> report
from snakemake.utils import min_version

min_version("9.12")


configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/derive.smk"
include: "workflow/rules/sweep.smk"
include: "workflow/rules/validate.smk"
include: "workflow/rules/pointing.smk"
include: "workflow/rules/peer.smk"
include: "workflow/rules/rrd.smk"
include: "workflow/rules/design.smk"
include: "workflow/rules/robust.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/maneuver.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/targets.smk"


rule all:
    default_target: True
    input:
        ALL_OUTPUTS,
