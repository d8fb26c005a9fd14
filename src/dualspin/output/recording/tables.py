"""Checks of the tables a recording is written from: trajectory, overlays, errors, properties."""

from __future__ import annotations

import re
from collections.abc import Mapping

import numpy as np
import pandas as pd

from dualspin.errors import ParameterError
from dualspin.model.integrate import (
    BARRED_COLUMNS,
)

OVERLAY_COLUMNS = ("tau", *BARRED_COLUMNS)
OVERLAY_PREFIX = "kbm_"  # overlay names: kbm_<variant> or a solution name of SOLUTIONS
NAME = re.compile(r"[a-z][a-z0-9_]*\Z")
_TAU_TOL = 1e-9  # overlay grids must match the trajectory's tau to this (absolute)


def check_table(df, columns, key: str) -> None:
    if not isinstance(df, pd.DataFrame):
        raise ParameterError(key, f"must be a pandas DataFrame, got {type(df).__name__}")
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise ParameterError(key, f"lacks columns {missing}")
    for c in columns:
        if not np.all(np.isfinite(df[c].to_numpy(dtype=float))):
            raise ParameterError(f"{key}.{c}", "contains NaN or inf")


def check_solutions(tables, traj, key: str) -> dict[str, pd.DataFrame]:
    if tables is None:
        return {}
    if not isinstance(tables, Mapping):
        raise ParameterError(key, f"must map solution names to DataFrames, got "
                             f"{type(tables).__name__}")
    tau = traj["tau"].to_numpy(dtype=float)
    out = {}
    for name, df in tables.items():
        k = f"{key}.{name}"
        if not isinstance(name, str) or not NAME.match(name) or name == "numerical":
            raise ParameterError(k, "solution names are lower-case identifiers other than "
                                 "'numerical' (e.g. kbm_derived)")
        check_table(df, OVERLAY_COLUMNS, k)
        other = df["tau"].to_numpy(dtype=float)
        if other.shape != tau.shape or np.max(np.abs(other - tau)) > _TAU_TOL:
            raise ParameterError(f"{k}.tau", f"must be the trajectory's tau grid ({len(tau)} "
                                 f"points, {tau[0]}..{tau[-1]})")
        out[name] = df
    return out


def check_properties(properties) -> dict[str, dict]:
    if properties is None:
        return {}
    if not isinstance(properties, Mapping):
        raise ParameterError("properties", "must map property names to mappings of values")
    out = {}
    for name, values in properties.items():
        if not isinstance(name, str) or not NAME.match(name) or name in ("case", "barred"):
            raise ParameterError(f"properties.{name}", "property names are lower-case "
                                 "identifiers other than 'case' and 'barred'")
        if not isinstance(values, Mapping) or not values:
            raise ParameterError(f"properties.{name}", "must be a non-empty mapping")
        for k, v in values.items():
            ok = isinstance(v, str | bool | int | float) or (
                isinstance(v, list | tuple) and all(isinstance(x, int | float) for x in v))
            if not ok or not isinstance(k, str):
                raise ParameterError(f"properties.{name}.{k}", "values must be strings, "
                                     f"numbers or lists of numbers, got {v!r}")
        out[name] = dict(values)
    return out
