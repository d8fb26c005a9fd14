"""The conclusions: the closed form as a design tool for pointing (the least peak nutation)."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from dualspin.output.claims.base import Claim, finite, grid_spacing, template
from dualspin.verdict import Outcome, Verdict


def _pointing_check(results: Mapping) -> Outcome:
    info = results["pointing_design"]
    m = info["minimum"]
    lo, hi = info["k2_range"]
    edge = m["k2"] in (lo, hi)
    num = results["numerical_map"]
    if "shape_model" in num:
        num = num[num.shape_model == info["shape_model"]]
    trust = float(results["validity"]["trust"])
    col = f"err_{info['variant']}"
    k1_gap = (num.k1 - m["k1"]).abs()
    on_cut = num[k1_gap == k1_gap.min()] if len(num) else num
    values = {"m": m, "edge": edge, "range": [lo, hi], "trust": trust,
              "rigid": info["theta_rigid_deg"], "local": info["local_minima_k2"],
              "variant": info["variant"], "covered": False}
    if len(on_cut):
        j = int(np.argmin(np.abs(on_cut.k2.to_numpy(float) - m["k2"])))
        near = on_cut.iloc[j]
        h1, h2 = (grid_spacing(num[k]) if num[k].nunique() > 1 else math.inf
                  for k in ("k1", "k2"))
        values |= {"near": {"k1": float(near.k1), "k2": float(near.k2), "err": float(near[col])},
                   "covered": (abs(float(near.k2) - m["k2"]) <= h2
                               and abs(float(near.k1) - m["k1"]) <= h1 and finite(near[col]))}
    valid = values["covered"] and values["near"]["err"] < trust
    values["valid"] = valid
    return Outcome(Verdict.REPRODUCED if valid and not edge else Verdict.INCONCLUSIVE, values)


POINTING_CLAIM = Claim(
    key="pointing",
    statement="Conclusions: the closed form can 'locate local minima of the perturbations in "
    "parameter space, a design tool' for accurate pointing; here the least peak nutation along "
    "k1 = 0",
    paper="a minimum of the perturbation as a design point",
    reads=("pointing_design: minimum, k2_range, local_minima_k2, theta_rigid_deg",
           "numerical_map: k1, k2, err_<variant>", "validity: trust"),
    tolerance="decided only where the validity map (the full equations against the closed "
    "form) has a point within one map spacing whose error is below the map's trust level; a "
    "least value on the edge of the grid is not a minimum",
    template=template("pointing"),
    check=_pointing_check,
)
