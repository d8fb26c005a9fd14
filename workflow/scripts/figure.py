"""Draw one figure: the rule name picks the dualspin.output.figures module and its tables."""

import json
import logging
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.io import read_table, write_json
from dualspin.output.figures import claims, epsilon, fig3, fig4, fig5_8, pointing, validity

with script_log(snakemake):
    inp, out, fig = snakemake.input, snakemake.output, snakemake.params.figures
    model, variant = fig["shape_model"], fig["variant"]
    files = {"out_pdf": out.pdf, "out_png": out.png}
    rule = snakemake.rule
    if rule == "fig3":
        info = fig3.fig3(read_table(inp.table), model, variant, **files)
    elif rule == "fig4":
        minima = json.loads(open(inp.minimum).read())
        info = fig4.fig4(read_table(inp.table), minima, model, variant, **files)
    elif rule == "fig5_8":
        var = {"5": "wx_bar", "6": "wy_bar", "7": "wz_bar", "8": "alpha_bar"}[snakemake.wildcards.n]
        info = fig5_8.fig5_8(read_table(inp.table), var, **files)
    elif rule == "fig_validity":
        summary = json.loads(open(inp.summary).read())
        info = validity.fig_validity(
            read_table(inp.numerical), read_table(inp.table), summary, **files
        )
    elif rule == "fig_epsilon":
        info = epsilon.fig_epsilon(read_table(inp.table), read_table(inp.slopes), **files)
    elif rule == "fig_pointing":
        design_point = json.loads(open(inp.design_point).read())
        info = pointing.fig_pointing(
            read_table(inp.table), read_table(inp.nutation), design_point, **files
        )
    elif rule == "fig_claims":
        info = claims.fig_claims(json.loads(open(inp.table).read()), **files)
    else:
        raise ValueError(f"no figure for rule {rule!r}")
    logging.info("%s: %s", rule, info)
    write_json(info, out.info)
