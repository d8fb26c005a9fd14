"""Reading a recording back: scalar series and properties (no viewer needed)."""

from __future__ import annotations

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
from rerun.chunk import RrdReader

from dualspin.errors import DualspinError


def read_scalar_series(path, entity: str, timeline: str = "tau") -> tuple[np.ndarray, np.ndarray]:
    """Read one scalar series back from a recording.

    Parameters
    ----------
    path : str or pathlib.Path
        A ``.rrd`` file.
    entity : str
        The entity path, e.g. ``/omega_bar/x/numerical``.
    timeline : {"tau", "t"}, optional
        The timeline the times are read on.

    Returns
    -------
    times : ndarray
        Sorted, in the timeline's units (τ, or t [s]), to 1e-9.
    values : ndarray
        The series' values.

    Raises
    ------
    DualspinError
        If the recording has no such scalar series or timeline.
    """
    entity = "/" + entity.strip("/")
    ts, vs = [], []
    for ch in RrdReader(path).stream().filter(content=entity, is_static=False).to_chunks():
        rb = ch.to_record_batch()
        if "Scalars:scalars" not in rb.schema.names:
            continue
        if timeline not in rb.schema.names:
            raise DualspinError(f"{entity} in {path} has no timeline {timeline!r}")
        ts.append(rb.column(timeline).cast(pa.int64()).to_numpy())
        vs.append(pc.list_flatten(rb.column("Scalars:scalars")).to_numpy())
    if not ts:
        raise DualspinError(f"no scalar series {entity} in {path}")
    t, v = np.concatenate(ts), np.concatenate(vs)
    order = np.argsort(t, kind="stable")
    return t[order] / 1e9, v[order]


def read_properties(path) -> dict[str, dict]:
    """The recording properties of a ``.rrd`` file.

    Parameters
    ----------
    path : str or pathlib.Path
        A ``.rrd`` file.

    Returns
    -------
    dict
        Name (``case``, ``barred``, ``software``, ...) -> {key: value}, 1-element lists
        unwrapped.
    """
    out: dict[str, dict] = {}
    prefix = "/__properties/"
    for ch in RrdReader(path).stream().filter(content=prefix + "**").to_chunks():
        name = str(ch.entity_path)
        if not name.startswith(prefix):
            continue
        row = ch.to_record_batch().to_pylist()[-1]
        values = {k: (v[0] if isinstance(v, list) and len(v) == 1 else v)
                  for k, v in row.items() if not k.startswith("rerun.")}
        out.setdefault(name[len(prefix):], {}).update(values)
    return out
