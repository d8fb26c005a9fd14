"""Execute this site's MyST notebooks side by side before Sphinx reads them.

myst-nb (``nb_execution_mode = "cache"``) executes a notebook when Sphinx reads its page, one
after another; Sphinx's parallel read does not help, since the tutorials sort together into
one chunk. At ``builder-inited`` this extension reads every page with myst-nb's own reader
(so each notebook hashes as myst-nb will hash it), runs those whose code is not in the
jupyter cache in a process pool of one kernel per core, each in its own folder, and caches
each result as myst-nb does; myst-nb then finds them all in the cache. A notebook that fails
here is left to myst-nb, which runs it again and fails the build with its traceback.

The numba kernels are compiled on first use and cached beside their sources
(``cache=True``), so in a fresh clone the first notebook to call one compiles it (about 10-20
s of CPU each). Two notebooks running at once would both compile a kernel they share: the
config value ``parallel_notebooks_after`` (docname -> docnames) makes a notebook wait until
those it names are done, then it loads their kernels from the cache. The notebooks others
wait for start first; the rest start in name order as kernels come free.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path

SKIP = ("_build", "_generated", "_ext")  # folders of the docs that hold no pages


def run_notebook(path: str, notebook, timeout: int):
    """Execute one notebook in a kernel started in its folder: (notebook, seconds, error)."""
    from jupyter_cache.executors.utils import single_nb_execution

    result = single_nb_execution(notebook, cwd=str(Path(path).parent), timeout=timeout,
                                 allow_errors=False, meta_override=True)
    return notebook, result.time, (result.exc_string if result.err is not None else None)


def execute_notebooks(app) -> None:
    """Run every notebook of the source folder whose code is not in myst-nb's cache, one
    kernel per core side by side, into that cache."""
    from jupyter_cache import get_cache
    from jupyter_cache.base import CacheBundleIn
    from myst_nb.core.read import create_nb_reader
    from sphinx.util import logging

    log = logging.getLogger(__name__)
    nb_config = app.env.mystnb_config
    if nb_config.execution_mode != "cache":
        return
    cache = get_cache(nb_config.execution_cache_path)
    stale = []
    src = Path(app.srcdir)
    for path in sorted(src.rglob("*.md")):
        if path.relative_to(src).parts[0] in SKIP:
            continue
        text = path.read_text(encoding="utf-8")
        reader = create_nb_reader(str(path), app.env.myst_config, nb_config, text)
        if reader is None:  # a plain Markdown page
            continue
        notebook = reader.read(text)
        try:
            cache.match_cache_notebook(notebook)
        except KeyError:
            stale.append((path, notebook, reader.read_fmt))
    if not stale:
        return
    cores = (len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
             else os.cpu_count() or 1)  # the cores this process may use (Linux), else all
    workers = min(len(stale), cores)
    log.info(f"executing {len(stale)} notebooks, {workers} at a time")
    after = {k: set(v) for k, v in app.config.parallel_notebooks_after.items()}
    items = {_docname(src, path): (path, nb, read_fmt) for path, nb, read_fmt in stale}
    t0 = time.monotonic()
    with ProcessPoolExecutor(workers) as pool:
        def submit(name):
            path, nb, _ = items[name]
            return pool.submit(run_notebook, str(path), nb, nb_config.execution_timeout)

        for name, future in side_by_side(list(items), after, workers, submit):
            path, _, read_fmt = items[name]
            notebook, seconds, error = future.result()
            if error is not None:  # myst-nb runs it again when reading it, and fails there
                log.info(f"{name}: failed here, left to myst-nb")
                continue
            record = cache.add_nb_to_project(str(path), read_data=read_fmt)
            cache.cache_notebook_bundle(
                CacheBundleIn(notebook, record.uri, data={"execution_seconds": seconds}),
                check_validity=False, overwrite=True)
            log.info(f"{name}: Executed notebook in {seconds:.2f} seconds")
    log.info(f"notebooks executed in {time.monotonic() - t0:.1f} s")


def side_by_side(names: list[str], after: dict[str, set[str]], workers: int,
                 submit: Callable[[str], Future]) -> Iterator[tuple[str, Future]]:
    """Run ``names`` at most ``workers`` at a time, each once those it waits for are done.

    Parameters
    ----------
    names : list of str
        The notebooks to run (docnames).
    after : dict of str to set of str
        Per notebook the notebooks it waits for; one that is not among ``names`` (already in
        the cache) is done. Those that others wait for start first, then the rest in name
        order.
    workers : int
        How many run at once (>= 1).
    submit : callable
        Starts one notebook, returns its future.

    Yields
    ------
    (str, Future)
        Each notebook and its finished future, in the order they finish.
    """
    gating = {d for v in after.values() for d in v}
    queue = sorted(names, key=lambda n: (n not in gating, n))
    done = gating - set(names)  # in the cache: nothing to wait for
    running: dict[Future, str] = {}
    while queue or running:
        for name in [n for n in queue if after.get(n, set()) <= done]:
            if len(running) == workers:
                break
            queue.remove(name)
            running[submit(name)] = name
        if not running:  # a cycle of waits: wait no more
            done |= {d for n in queue for d in after.get(n, ())}
            continue
        finished, _ = wait(running, return_when=FIRST_COMPLETED)
        for future in finished:
            name = running.pop(future)
            done.add(name)
            yield name, future


def _docname(src: Path, path: Path) -> str:
    return path.relative_to(src).with_suffix("").as_posix()


def setup(app):
    """Register the hook; myst-nb configures its cache at the same event, before it."""
    app.add_config_value("parallel_notebooks_after", {}, "env", types=[dict])
    app.connect("builder-inited", execute_notebooks, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
