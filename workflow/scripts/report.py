"""Write results/report.md and its self-contained HTML rendering."""

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

from _common import script_log

from dualspin.io import write_text
from dualspin.output.report import build_report

with script_log(snakemake):
    paths = dict(snakemake.input.items())
    paths["rrds"] = list(snakemake.input.rrds)
    paths["peer"] = list(snakemake.input.peer)
    paths["robust"] = list(snakemake.input.robust)
    paths["rrd_root"] = str(Path(snakemake.output.md).parent)
    md, html = build_report(paths, snakemake.params.config, Path(snakemake.output.md).parent)
    write_text(md, snakemake.output.md)
    write_text(html, snakemake.output.html)
