"""Atomic output: a failed or interrupted run never leaves a half-written file that looks valid."""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from dualspin.errors import ParameterError

if TYPE_CHECKING:  # pandas is imported where used, so the command line starts fast
    import pandas as pd

TABLE_SUFFIXES = (".csv", ".parquet")
_UMASK = os.umask(0)
os.umask(_UMASK)


@contextlib.contextmanager
def atomic_paths(*paths: str | Path) -> Iterator[tuple[Path, ...]]:
    """Yield temporary paths beside ``paths``; rename all of them onto ``paths`` only when
    the block succeeds, so the outputs of one command appear together or not at all.

    On any exception (KeyboardInterrupt included) every temporary ``.part`` file is
    removed and no target is touched.
    """
    targets = [Path(p) for p in paths]
    tmps: list[Path] = []
    try:
        for path in targets:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
            os.close(fd)
            tmps.append(Path(tmp))
        yield tuple(tmps)
        for tmp in tmps:
            os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the usual permissions
        for tmp, path in zip(tmps, targets, strict=True):
            os.replace(tmp, path)
    finally:
        for tmp in tmps:
            tmp.unlink(missing_ok=True)


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` only on success."""
    with atomic_paths(path) as (tmp,):
        yield tmp


def check_output_path(path: str | Path, key: str, suffixes: tuple[str, ...]) -> Path:
    """An output path that can be written: allowed suffix, not a directory, and a parent
    directory that exists (or can be made) and accepts new files. Checked before any work,
    so a long run is never lost to an unwritable target; ``key`` names the flag."""
    path = Path(path)
    if path.suffix not in suffixes:
        allowed = f"be {suffixes[0]}" if len(suffixes) == 1 else f"be one of {suffixes}"
        raise ParameterError(key, f"{path}: suffix must {allowed}")
    if path.is_dir():
        raise ParameterError(key, f"{path} is a directory")
    if path.exists() and not path.is_file():
        raise ParameterError(key, f"{path} exists and is not a regular file")
    parent = path.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise ParameterError(key, f"{path}: {parent} is not a directory")
    try:
        fd, probe = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=parent)
    except OSError as exc:
        raise ParameterError(key, f"{path}: cannot write in {parent}: {exc.strerror}") from None
    os.close(fd)
    os.unlink(probe)
    return path


def check_table_suffix(path: str | Path, key: str = "path") -> Path:
    path = Path(path)
    if path.suffix not in TABLE_SUFFIXES:
        raise ParameterError(key, f"{path.name}: suffix must be one of {TABLE_SUFFIXES}")
    return path


def save_table(df: pd.DataFrame, tmp: str | Path, suffix: str) -> None:
    """Write CSV or Parquet (chosen by ``suffix``) to ``tmp`` as it is, not atomically:
    the writer inside :func:`write_table` or an :func:`atomic_paths` block."""
    if suffix == ".csv":
        df.to_csv(tmp, index=False, float_format="%.17g")
    else:
        df.to_parquet(tmp, index=False)


def write_table(df: pd.DataFrame, path: str | Path, key: str = "path") -> None:
    """Write CSV or Parquet by suffix, atomically; floats in CSV keep full precision."""
    path = check_table_suffix(path, key)
    with atomic_path(path) as tmp:
        save_table(df, tmp, path.suffix)


def read_table(path: str | Path) -> pd.DataFrame:
    import pandas as pd

    path = Path(path)
    return pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)


def _jsonable(obj, where: str, non_finite: dict):
    """Plain JSON types; a non-finite float becomes null and its reason goes to ``non_finite``."""
    if isinstance(obj, dict):
        return {str(k): _jsonable(v, f"{where}/{k}", non_finite) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v, f"{where}/{i}", non_finite) for i, v in enumerate(obj)]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist(), where, non_finite)
    if isinstance(obj, np.generic):
        return _jsonable(obj.item(), where, non_finite)
    if isinstance(obj, float) and not np.isfinite(obj):
        non_finite[where or "/"] = f"not a finite number ({obj})"
        return None
    return obj


NON_FINITE_KEY = "non_finite"  # top-level key: JSON pointer of each null -> why it is null


def to_json(obj) -> str:
    """Strict JSON text (RFC 8259: no NaN or Infinity). Numpy scalars and arrays become plain
    numbers and lists; a non-finite float becomes null, and an object gets a top-level
    ``non_finite`` entry naming each such value (JSON pointer) and what it was. Other
    containers cannot carry the reason, so a non-finite value in them is an error."""
    non_finite: dict[str, str] = {}
    out = _jsonable(obj, "", non_finite)
    if non_finite:
        if not isinstance(out, dict) or NON_FINITE_KEY in out:
            raise ValueError(f"non-finite values at {sorted(non_finite)} cannot be annotated")
        out[NON_FINITE_KEY] = non_finite
    return json.dumps(out, indent=2, allow_nan=False) + "\n"


def write_json(obj, path: str | Path) -> None:
    """Write :func:`to_json` text atomically: every JSON result goes through here."""
    write_text(to_json(obj), path)


def write_text(text: str, path: str | Path) -> None:
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text(text)
