"""Numba kernels compiled once between processes.

numba caches compiled kernels on disk beside their sources (``cache=True``), but two
processes that start together (test workers, pipeline jobs, notebook kernels) each compile a
kernel neither finds in the cache yet. :func:`compile_lock` serialises the compiles: the
second process waits, then loads the first one's compile from the cache.
"""

from __future__ import annotations

import hashlib
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def compile_lock() -> Iterator[None]:
    """An exclusive lock held while a kernel is compiled or loaded from the disk cache.

    On a file named after this package's directory (numba caches in its ``__pycache__``
    folders), shared by every process that imports the package from there. No lock where
    ``fcntl`` (POSIX) or the file is not available.
    """
    key = hashlib.sha256(str(Path(__file__).resolve().parent).encode()).hexdigest()[:16]
    try:
        import fcntl

        handle = open(Path(tempfile.gettempdir()) / f"dualspin-numba-{key}.lock", "a")
    except (ImportError, OSError):  # not POSIX, or no writable temporary directory
        handle = None
    if handle is None:
        yield
        return
    with handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
