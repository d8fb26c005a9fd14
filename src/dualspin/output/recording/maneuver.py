"""Rerun recordings of the maneuvers: full equations and averaged flow overlaid.

Conventions of :mod:`dualspin.output.recording` (duration timeline ``t`` in seconds, one
series entity per solution with its colour and legend name, deterministic content, atomic
write). Entities: ``/<run>/<quantity>/<solution>`` with ``<run>`` e.g. ``torque_2`` or
``paper_zeta_0.01``, ``<solution>`` one of ``full`` (the numerical look), ``averaged``,
``rigid``. Long runs are decimated to at most ``max_points`` samples per run (every k-th
sample, the last one kept): the series are smooth envelopes or oscillations already sampled
by the study, so this only bounds the file size.
"""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

import numpy as np
import pandas as pd

import dualspin
from dualspin.errors import ParameterError, missing_extra
from dualspin.io import atomic_path
from dualspin.output.recording.series import log_series
from dualspin.output.solutions import SOLUTIONS

try:
    import rerun as rr
except ModuleNotFoundError as exc:
    raise missing_extra(exc, "rerun") from None

LOOKS = {  # maneuver solution -> (colour of dualspin.output.solutions, label)
    "full": (SOLUTIONS["numerical"].rgb, "full equations"),
    "averaged": (SOLUTIONS["derived"].rgb, "averaged flow"),
    "rigid": (SOLUTIONS["unperturbed"].rgb, "rigid (tip locked)"),
}
_NAME = re.compile(r"[A-Za-z0-9_.]+\Z")


def decimate(df: pd.DataFrame, max_points: int) -> pd.DataFrame:
    """Every k-th row (k the least giving <= max_points rows) plus the last row."""
    if max_points < 2:
        raise ParameterError("max_points", f"must be >= 2, got {max_points}")
    k = max(1, -(-len(df) // (max_points - 1)))
    idx = np.unique(np.append(np.arange(0, len(df), k), len(df) - 1))
    return df.iloc[idx]


def write_maneuver_recording(path, title: str, runs: dict[str, pd.DataFrame],
                             series: dict[str, tuple[str, str]], max_points: int = 5000,
                             application_id: str = "dualspin") -> Path:
    """One ``.rrd``: for each run (label -> table with a ``t`` column) the columns named in
    ``series`` (column -> (quantity, solution)) as time series on the ``t`` timeline."""
    path = Path(path)
    for label, df in runs.items():
        if not _NAME.match(label):
            raise ParameterError("runs", f"run label {label!r} must match {_NAME.pattern}")
        missing = [c for c in ("t", *series) if c not in df.columns]
        if missing:
            raise ParameterError("runs", f"run {label!r} lacks columns {missing}")
    h = hashlib.sha256(title.encode())
    for label, df in sorted(runs.items()):
        h.update(label.encode())
        h.update(np.ascontiguousarray(df[["t", *series]].to_numpy(dtype=float)).tobytes())
    with atomic_path(path) as tmp:
        rec = rr.RecordingStream(application_id, recording_id=f"{title}-{h.hexdigest()[:16]}",
                                 send_properties=False)
        rec.save(tmp)
        try:
            rr.send_recording_name(title, recording=rec)
            rr.send_property("software", rr.AnyValues(
                dualspin=dualspin.__version__, rerun_sdk=rr.__version__), recording=rec)
            for label, df in runs.items():
                d = decimate(df, max_points)
                index = [rr.TimeColumn("t", duration=d["t"].to_numpy(dtype=float))]
                for col, (quantity, solution) in series.items():
                    colour, name = LOOKS[solution]
                    log_series(rec, f"{label}/{quantity}/{solution}", index,
                            d[col].to_numpy(dtype=float), colour, name,
                            width=2.5 if solution == "full" else 1.5)
        finally:
            rec.flush()
            rec.disconnect()
    return path
