"""Atomic output: a failed or interrupted run never leaves a half-written file that looks valid."""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pandas as pd

from dualspin.errors import ParameterError

TABLE_SUFFIXES = (".csv", ".parquet")
_UMASK = os.umask(0)
os.umask(_UMASK)


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` only on success."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the usual permissions
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def check_table_suffix(path: str | Path, key: str = "--out") -> Path:
    path = Path(path)
    if path.suffix not in TABLE_SUFFIXES:
        raise ParameterError(key, f"{path.name}: suffix must be one of {TABLE_SUFFIXES}")
    return path


def write_table(df: pd.DataFrame, path: str | Path, key: str = "--out") -> None:
    """Write CSV or Parquet by suffix, atomically; floats in CSV keep full precision."""
    path = check_table_suffix(path, key)
    with atomic_path(path) as tmp:
        if path.suffix == ".csv":
            df.to_csv(tmp, index=False, float_format="%.17g")
        else:
            df.to_parquet(tmp, index=False)


def read_table(path: str | Path) -> pd.DataFrame:
    path = Path(path)
    return pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    return obj


def write_json(obj, path: str | Path) -> None:
    """Write JSON atomically (numpy scalars/arrays converted, non-finite floats -> null)."""
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(_jsonable(obj), indent=2, sort_keys=False) + "\n")


def write_text(text: str, path: str | Path) -> None:
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text(text)
