"""Set up the pinned environment and run the reproduction or the tests (stdlib only).

    python3 bootstrap.py reproduce [snakemake args...]   # full reproduction, snakemake --cores all
    python3 bootstrap.py test [pytest args...]           # the test suite, in parallel
    python3 bootstrap.py lint                            # ruff, snakefmt, snakemake --lint
    python3 bootstrap.py docs [sphinx-build args...]     # the documentation site, docs/_build/html

Creates ``.venv`` next to this file; pip installs the pinned uv with its hashes from
``requirements/dev.txt``, then uv installs the hashed locks ``requirements.lock`` (runtime)
and ``requirements/dev.txt`` (tests, linters, the build backend) with ``--require-hashes``,
then the package with all its extras in editable mode (``--no-deps``, built by the locked
hatchling); re-installs only when a lock or pyproject.toml change. Every module is compiled to
bytecode when installed, as pip does (uv does not by default), and the package's own sources
before each command: a Python that may not write ``__pycache__`` (``PYTHONDONTWRITEBYTECODE``)
then still imports from bytecode instead of compiling every module in every process.
"""

import hashlib
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
BIN = VENV / "bin"
MARKER = VENV / ".installed"
LOCKS = ("requirements.lock", "requirements/dev.txt")


def _run(cmd, **kw):
    print("+", " ".join(map(str, cmd)), flush=True)
    return subprocess.run(list(map(str, cmd)), cwd=ROOT, **kw).returncode


def setup() -> None:
    if not (BIN / "python").exists():
        if _run([sys.executable, "-m", "venv", VENV]):
            sys.exit("bootstrap: could not create the virtual environment")
    digest = hashlib.sha256(
        b"".join((ROOT / f).read_bytes() for f in (*LOCKS, "pyproject.toml"))
    ).hexdigest()
    if MARKER.exists() and MARKER.read_text() == digest:
        return
    pin = VENV / "uv-pin.txt"
    pin.write_text(uv_pin((ROOT / LOCKS[1]).read_text()))
    pip = [BIN / "python", "-m", "pip", "install", "--disable-pip-version-check", "-q"]
    uv = [BIN / "uv", "pip", "install", "-q", "--python", BIN / "python"]
    locks = [arg for lock in LOCKS for arg in ("-r", lock)]
    if (
        _run([*pip, "--require-hashes", "-r", pin])
        or _run([*uv, "--require-hashes", "--compile-bytecode", *locks])
        or _run([*uv, "--no-deps", "--no-build-isolation", "-e", ".[all]"])
    ):
        sys.exit("bootstrap: installing the pinned environment failed")
    MARKER.write_text(digest)


def compile_sources() -> None:
    """Bytecode of the package's and the workflow's modules (only files changed since)."""
    if _run([BIN / "python", "-m", "compileall", "-q", "-j", "0", "src", "workflow/scripts"]):
        sys.exit("bootstrap: compiling the package's sources failed")


def uv_pin(lock: str) -> str:
    """The ``uv==...`` requirement of a hashed lock with its ``--hash`` lines."""
    lines = iter(lock.splitlines())
    for line in lines:
        if line.startswith("uv=="):
            block = [line]
            while block[-1].endswith("\\"):
                block.append(next(lines))
            return "\n".join(block).rstrip("\\ ") + "\n"
    sys.exit("bootstrap: requirements/dev.txt pins no uv")


def main(argv) -> int:
    if not argv or argv[0] not in ("reproduce", "test", "lint", "docs"):
        print(__doc__)
        return 2
    setup()
    compile_sources()
    os.environ["PATH"] = f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}"
    os.environ.setdefault("MPLBACKEND", "Agg")
    cmd, rest = argv[0], argv[1:]
    if cmd in ("test", "docs"):  # processes side by side on every core (test workers, notebook
        # kernels): one BLAS thread each, since on the package's small matrices a second one
        # only spins (the suite takes 10 % less CPU); Snakemake sets it per job from threads
        os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    if cmd == "reproduce":
        return _run([BIN / "snakemake", "--cores", "all", *rest])
    if cmd == "test":  # one pytest-xdist worker per core; a module's tests stay on one worker
        return _run([BIN / "python", "-m", "pytest", "-n", "auto", "--dist", "loadscope", *rest])
    if cmd == "docs":  # warnings are errors; notebooks re-run only when changed (cached),
        # side by side (docs/_ext/parallel_notebooks.py); pages read and written by one
        # process per core (every extension is parallel-safe; the pages are the same)
        return _run([BIN / "sphinx-build", "-W", "--keep-going", "-j", "auto", "-b", "html",
                     "docs", "docs/_build/html", *rest])
    return (
        _run([BIN / "ruff", "check", "src", "tests", "workflow", "benchmarks", "bootstrap.py"])
        or _run([BIN / "snakefmt", "--check", "Snakefile", "workflow/rules"])
        or _run([BIN / "snakemake", "--lint"])
    )


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
