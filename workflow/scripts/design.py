"""Design search for one case: JSON, grid table, figure and the best design's recording."""

import logging
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.analysis.design import TipFamily
from dualspin.model.integrate import Integrator
from dualspin.model.parameters import load_case
from dualspin.output.commands import DesignPaths, run_design
from dualspin.output.recording import Live

with script_log(snakemake):
    logging.getLogger("fontTools").setLevel(logging.WARNING)  # its font subsetting chatter
    p, out = snakemake.params, snakemake.output
    case = load_case(snakemake.input.case)
    # a case given by its tip inertias is searched with the sweep's tip family
    if case.shape is None:
        tip = TipFamily.of(case, p.sweep["mass"], p.sweep["density"], p.shape_model)
    else:
        tip = TipFamily.of(case)
    integ = Integrator(p.integrator["method"], p.integrator["rtol"], p.integrator["atol"])
    paths = DesignPaths(out.json, out.grid, out.pdf, out.png, out.rrd)
    run_design(case, tip, p.design, p.design["variant"], integ, paths,
               live=Live(connect=p.connect), threads=snakemake.threads)
