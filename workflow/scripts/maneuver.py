"""One maneuver study (the rule name picks it): tables of paths and a JSON of rows."""

import json
import logging
import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snakemake.iocontainers import snakemake

import _common  # noqa: F401 (the rule's log gets the traceback, stderr one line)

from dualspin.analysis import maneuver as mv
from dualspin.io import write_json, write_table, write_text
from dualspin.model.parameters import load_case
from dualspin.output import report_maneuver

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
cfg, out, rule = snakemake.params.maneuver, snakemake.output, snakemake.rule
theta = math.radians(cfg["theta_deg"])
coast = {"beats": mv.COAST_BEATS, "samples_per_period": mv.SAMPLES_PER_PERIOD,
         **cfg.get("coast", {})}
if rule == "maneuver_spin_up":
    s = cfg["spin_up"]
    case = load_case(snakemake.input.case)
    paths, rows = mv.spin_up(case, s["torques"], s["delta_h"], theta, s["samples"], **coast)
    h = paths["h_a"]
    curves = mv.steady_spin_curves(case, [h.min() - s["delta_h"], *sorted(h), h.max()])
    write_table(paths, out.paths)
    write_table(curves, out.curves)
    write_json(rows, out.rows)
elif rule == "maneuver_energy_sink":
    s = cfg["energy_sink"]
    crafts = {name: load_case(path) for name, path in zip(s["names"], snakemake.input.crafts,
                                                           strict=True)}
    series, rows = mv.energy_sink(crafts, s["zetas"], theta, s["spans"], s["samples"],
                                  coast["samples_per_period"])
    write_table(series, out.series)
    write_json(rows, out.rows)
elif rule == "maneuver_resonance":
    s = cfg["resonance"]
    series, rows = mv.resonance_passage(load_case(snakemake.input.case), tuple(s["gammas"]),
                                        s["torques"], theta, samples=s["samples"], **coast)
    write_table(series, out.series)
    write_json(rows, out.rows)
elif rule == "maneuver_claims":
    inp = snakemake.input
    rows = report_maneuver.evaluate({
        name: json.loads(open(path).read())
        for name, path in (("maneuver_spin_up", inp.spin_up),
                           ("maneuver_energy_sink", inp.energy_sink),
                           ("maneuver_resonance", inp.resonance))})
    write_json(report_maneuver.records(rows), out.claims)
    write_text(report_maneuver.render(rows, figure_dir="../figures"), out.markdown)
else:
    raise ValueError(f"no maneuver study for rule {rule!r}")
logging.info("%s done", rule)
