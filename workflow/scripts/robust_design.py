"""Gather a design spec's confirmation: verdicts, figures, the recording and design.json."""

import json
import logging
import os
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.analysis.robust import load_spec, with_confirm_samples
from dualspin.io import atomic_path, read_table
from dualspin.model.integrate import Integrator
from dualspin.output.commands import robust_finish
from dualspin.output.recording import Live
from dualspin.output.robust_report import markdown

with script_log(snakemake):
    import pandas as pd

    logging.getLogger("fontTools").setLevel(logging.WARNING)  # its font subsetting chatter
    p, out = snakemake.params, snakemake.output
    spec = with_confirm_samples(load_spec(snakemake.input.spec), p.confirm_samples or None)
    result = json.loads(open(snakemake.input.search).read())
    table = read_table(snakemake.input.candidates)
    samples = pd.concat([read_table(f) for f in snakemake.input.chunks],
                        ignore_index=True)
    integ = Integrator(p.integrator["method"], p.integrator["rtol"], p.integrator["atol"])
    paths = {k: Path(out[k]) for k in ("json", "samples", "region_pdf", "region_png", "pareto_pdf",
                                 "pareto_png", "hist_pdf", "hist_png", "rrd")}
    result = robust_finish(spec, result, table, samples, paths, integ,
                           live=Live(connect=p.connect))
    md = Path(out.md)
    figures = {k: os.path.relpath(out[f"{key}_png"], md.parent)
               for k, key in (("region", "region"), ("pareto", "pareto"), ("histogram", "hist"))}
    with atomic_path(md) as tmp:
        tmp.write_text(markdown(result, figures))
