"""Wall time of ``python3 bootstrap.py docs`` from a fresh clone, with the machine's load.

    python benchmarks/docs_build.py [--ref HEAD] [--out docs/bench.json] [--keep]
        [-- sphinx-build args...]

``git clone`` of this repository at ``--ref`` into a temporary directory, then, in the clone,
two timed steps: the virtual environment (``bootstrap.setup()``: the hashed locks and the
editable package, as the first ``bootstrap.py`` command of a clone does) and the docs build
(``python3 bootstrap.py docs``: warnings are errors). The build's output is read line by line
as it is printed, so each phase gets a wall time: the start (conf.py, the extensions,
autosummary's pages), the notebooks run side by side before reading
(``docs/_ext/parallel_notebooks.py``; without it myst-nb runs them while reading), reading
the sources, resolving and writing the pages. Each notebook's execution time is its
``Executed notebook in ... seconds`` line. The load average (1, 5,
15 min) is recorded before and after, and the 1-minute load sampled every 10 s during the
build, because the machine may be shared. The entry is written as the ``docs_build`` section
of ``--out`` (other sections are kept); the docs' performance page renders it. The output of
both steps is kept in ``<clone>.log`` beside the clone.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path

from fresh_clone import LoadSampler, clean_env, machine_fields

ROOT = Path(__file__).resolve().parents[1]
GOAL_S = 90.0  # python3 bootstrap.py docs from a fresh clone, on this 2-core machine
# Sphinx's phase banners (sphinx 9, English locale), in build order; "writing output..." is
# printed once before reading too (the message catalogues), so the write phase starts at its
# first document
PHASES = {
    "execute": re.compile(r"^executing \d+ notebooks"),  # docs/_ext/parallel_notebooks.py
    "read": re.compile(r"^reading sources\.\.\."),
    "resolve": re.compile(r"^looking for now-outdated"),
    "write": re.compile(r"^(copying assets|writing output\.\.\. \[)"),
    "finish": re.compile(r"^generating indices"),
}
# myst-nb: "<path>/docs/tutorials/design.md: Executed notebook in 13.80 seconds [mystnb]";
# docs/_ext/parallel_notebooks.py: "tutorials/design: Executed notebook in 13.80 seconds"
EXECUTED = re.compile(r"([^\s:]+?)(?:\.md|\.ipynb)?: Executed notebook in ([\d.]+) seconds")


def timed_lines(cmd: list[str], cwd: Path, env: dict) -> tuple[int, float, list[tuple[float, str]]]:
    """Run ``cmd``; its return code, wall time [s] and each output line with its time [s]."""
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, bufsize=1)
    lines = [(time.monotonic() - t0, line.rstrip("\n")) for line in proc.stdout]
    rc = proc.wait()
    return rc, time.monotonic() - t0, lines


def phases(lines: list[tuple[float, str]], wall: float) -> dict:
    """Wall time [s] of each Sphinx phase and each notebook's execution time [s]."""
    starts: dict[str, float] = {}
    notebooks: dict[str, float] = {}
    for t, line in lines:
        for name, pattern in PHASES.items():
            if name not in starts and pattern.search(line):
                starts[name] = t
        m = EXECUTED.search(line.replace("\\", "/"))
        if m:
            notebooks[m.group(1).rsplit("/docs/", 1)[-1]] = float(m.group(2))
    order = [n for n in PHASES if n in starts]
    out = {}
    for i, name in enumerate(order):
        end = starts[order[i + 1]] if i + 1 < len(order) else wall
        out[f"{name}_s"] = round(end - starts[name], 1)
    if order:  # interpreter, conf.py, extensions, autosummary's pages
        out["startup_s"] = round(starts[order[0]], 1)
    return {"phases": out, "notebooks_s": {k: round(v, 1) for k, v in notebooks.items()},
            "notebooks_sum_s": round(sum(notebooks.values()), 1)}


def duration(x: float) -> str:
    """Seconds as "S s", or "M min SS s" from a minute on."""
    m, sec = divmod(round(x), 60)
    return f"{m} min {sec:02d} s" if m else f"{sec} s"


def render(e: dict) -> str:
    """The docs build's timing as a paragraph of Markdown, from a ``docs_build`` entry.

    Parameters
    ----------
    e : dict
        The entry :func:`measure` writes (times in seconds, load averages per minute).

    Returns
    -------
    str
        The wall time against :data:`GOAL_S`, the venv set-up before it, the phases, each
        notebook's execution time, and the machine's load while it ran.
    """
    ph, d = e["phases"], duration
    nbs = ", ".join(f"{Path(k).name} {d(v)}"
                    for k, v in sorted(e["notebooks_s"].items(), key=lambda kv: -kv[1]))
    parts = [f"start {d(ph['startup_s'])}"]
    if "execute_s" in ph:
        parts.append(f"the {len(e['notebooks_s'])} notebooks side by side {d(ph['execute_s'])}")
    parts += [f"reading {d(ph['read_s'])}", f"writing {d(ph['write_s'] + ph['finish_s'])}"]
    during = e["load_1min_during"]
    load = (f"load average (1 min) {e['load_average_before'][0]:.1f} before, "
            f"{e['load_average_after'][0]:.1f} after")
    if during["mean"] is not None:
        load += f", {during['mean']:.1f} on average (max {during['max']:.1f}) while it ran"
    met = "met" if e["wall_s"] <= GOAL_S and e["returncode"] == 0 else "not met"
    return (f"`{e['command']}` from a fresh clone (`benchmarks/docs_build.py`, commit "
            f"{e['commit'][:7]}, {e['cpu_count']} cores, nice {e['niceness']}): "
            f"**{d(e['wall_s'])}** for {e['html_pages']} pages, warnings as errors (goal "
            f"≤ {d(GOAL_S)}: {met}); {'; '.join(parts)}. The notebooks' execution times: "
            f"{nbs}. The clone's `.venv` from the hashed locks took {d(e['setup_s'])} before "
            f"it (not counted). {load[0].upper() + load[1:]}.\n")


def measure(ref: str, keep: bool, extra: list[str]) -> dict:
    """Clone at ``ref``, set up its venv, build its docs; return the timing entry."""
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", ref], check=True,
                            capture_output=True, text=True).stdout.strip()
    base = Path(tempfile.mkdtemp(prefix="dualspin-fresh-docs-"))
    clone = base / "dualspin"
    subprocess.run(["git", "clone", "-q", "--no-hardlinks", str(ROOT), str(clone)], check=True)
    subprocess.run(["git", "-C", str(clone), "checkout", "-q", commit], check=True)
    env = {**clean_env(), "PYTHONUNBUFFERED": "1"}  # lines arrive as printed
    py = "python3"
    setup_rc, setup_s, setup_lines = timed_lines(
        [py, "-c", "import bootstrap; bootstrap.setup()"], clone, env)
    uv_cache = (Path.home() / ".cache" / "uv").is_dir()
    load_before = list(os.getloadavg())
    sampler = LoadSampler()
    sampler.start()
    started = datetime.now(UTC)
    rc, wall, lines = timed_lines([py, "bootstrap.py", "docs", *extra], clone, env)
    samples = sampler.stop()
    load_after = list(os.getloadavg())
    log_path = base.with_suffix(".log")
    log_path.write_text("\n".join(f"{t:8.1f} {line}" for t, line in setup_lines + lines) + "\n")
    pages = len(list((clone / "docs" / "_build" / "html").rglob("*.html")))
    entry = {
        "command": " ".join([py, "bootstrap.py", "docs", *extra]),
        "commit": commit,
        "started_utc": started.strftime("%Y-%m-%dT%H:%M:%SZ"),
        "wall_s": round(wall, 1),
        "returncode": rc,
        "setup_s": round(setup_s, 1),
        "setup_returncode": setup_rc,
        "html_pages": pages,
        **phases(lines, wall),
        **machine_fields(load_before, load_after, samples, uv_cache, log_path),
    }
    if not keep:
        shutil.rmtree(base, ignore_errors=True)
    return entry


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--ref", default="HEAD", help="commit to clone (default HEAD)")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "bench.json",
                    help="benchmark JSON to update (its docs_build section)")
    ap.add_argument("--no-write", action="store_true", help="print the entry only")
    ap.add_argument("--keep", action="store_true", help="keep the clone")
    ap.add_argument("extra", nargs="*", help="more sphinx-build arguments (after --)")
    args = ap.parse_args(argv)
    entry = measure(args.ref, args.keep, args.extra)
    print(json.dumps(entry, indent=1))
    if not args.no_write:
        bench = json.loads(args.out.read_text()) if args.out.exists() else {}
        bench["docs_build"] = entry
        args.out.write_text(json.dumps(bench, indent=2, allow_nan=False) + "\n")
    return 0 if entry["returncode"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
