"""Draw one maneuver figure: the name wildcard picks the dualspin.output.figures.maneuver
function and its tables."""

import json
import logging
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

import _common  # noqa: F401 (the rule's log gets the traceback, stderr one line)

from dualspin.io import read_table, write_json
from dualspin.output.figures import maneuver as fm

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
inp, out, name = snakemake.input, snakemake.output, snakemake.wildcards.name
files = {"out_pdf": out.pdf, "out_png": out.png}


def rows(path):
    return json.loads(open(path).read())


if name == "energy_momentum":
    info = fm.fig_energy_momentum(read_table(inp.spin_up), read_table(inp.curves), **files)
elif name == "nutation_envelope":
    info = fm.fig_nutation_envelope(read_table(inp.sink), rows(inp.sink_rows), **files)
elif name == "spinup_torque":
    info = fm.fig_spinup_torque(rows(inp.spin_rows), **files)
elif name == "resonance":
    info = fm.fig_resonance(read_table(inp.resonance), rows(inp.resonance_rows), **files)
else:
    raise ValueError(f"no maneuver figure {name!r}")
logging.info("%s: %s", name, info)
write_json(info, out.info)
