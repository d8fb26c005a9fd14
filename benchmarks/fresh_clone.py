"""Wall time of the README's two commands from a fresh clone, with the machine's load.

    python benchmarks/fresh_clone.py ci|reproduce [--ref HEAD] [--out docs/bench.json]
        [--configfile config/test.yaml] [--keep]

``git clone`` of this repository at ``--ref`` into a temporary directory, then, in the clone,
``ci``: ``.ci/run`` (SLURM up, ``python3 bootstrap.py test``, the docs build, SLURM down) or
``reproduce``: ``python3 bootstrap.py reproduce`` (with ``--configfile`` when given), timed
from the clone to the command's exit. The load average (1, 5, 15 min) is recorded before and
after, and the 1-minute load sampled every 10 s while the command runs, because the machine
may be shared. The entry goes to the ``fresh_clone`` section of ``--out`` (other sections are
kept), under the command's name; ``benchmarks/performance_table.py`` renders it into the
README. The clone's ``.venv`` is built by bootstrap.py from the hashed locks; uv's wheel
cache (``~/.cache/uv``) is the user's and is not cleared (``uv_cache`` says whether it
existed). The command's output is kept in ``<clone>.log`` beside the clone.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from datetime import UTC, datetime
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COMMANDS = {
    "ci": ["bash", ".ci/run"],
    "reproduce": [sys.executable, "bootstrap.py", "reproduce"],
}
SAMPLE_S = 10.0


class LoadSampler(threading.Thread):
    """The 1-minute load average every ``SAMPLE_S`` seconds until stopped."""

    def __init__(self):
        super().__init__(daemon=True)
        self.samples: list[float] = []
        self._stop_event = threading.Event()

    def run(self):
        while not self._stop_event.wait(SAMPLE_S):
            self.samples.append(os.getloadavg()[0])

    def stop(self) -> list[float]:
        self._stop_event.set()
        self.join()
        return self.samples


def machine_fields(load_before, load_after, samples, uv_cache: bool, log_path) -> dict:
    """The entry fields that describe the machine while a command ran: the load average
    before and after, the 1-minute load sampled during, cores, nice level (the command's is
    this process's), platform, whether uv's wheel cache existed, and the log's path."""
    return {
        "load_average_before": [round(x, 2) for x in load_before],
        "load_average_after": [round(x, 2) for x in load_after],
        "load_1min_during": {
            "mean": round(sum(samples) / len(samples), 2) if samples else None,
            "max": round(max(samples), 2) if samples else None,
            "samples": len(samples),
        },
        "cpu_count": os.cpu_count(),
        "niceness": os.nice(0),
        "platform": platform.platform(),
        "uv_cache": uv_cache,
        "log": str(log_path),
    }


def clean_env() -> dict[str, str]:
    """This environment without the caller's virtual environment or source path."""
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH")}
    venv = os.environ.get("VIRTUAL_ENV")
    if venv:
        parts = env.get("PATH", "").split(os.pathsep)
        env["PATH"] = os.pathsep.join(p for p in parts if not p.startswith(venv))
    return env


def _pytest_summary(log: str) -> dict:
    """Counts and time of the last pytest summary line in ``log`` (empty if none)."""
    lines = re.findall(r"^=+ ((?:\d+ \w+, )*\d+ \w+ in ([\d.]+)s[^=]*?) =+$", log, re.M)
    if not lines:
        return {}
    text, seconds = lines[-1]
    return {"summary": text, "pytest_s": float(seconds)}


def _snakemake_run(clone: Path) -> dict:
    """Wall time and job count of the clone's last Snakemake run (from ``.snakemake/log``)."""
    logs = sorted((clone / ".snakemake" / "log").glob("*.snakemake.log"))
    if not logs:
        return {}
    log = logs[-1]
    start = datetime.strptime(log.name.split(".")[0], "%Y-%m-%dT%H%M%S")
    text = log.read_text(errors="replace")
    done = re.findall(r"(\d+) of (\d+) steps \(100%\) done", text)
    return {
        "snakemake_s": round(log.stat().st_mtime - start.timestamp(), 1),
        "jobs": int(done[-1][1]) if done else None,
    }


def measure(command: str, ref: str, configfile: str | None, keep: bool) -> dict:
    """Clone at ``ref``, run ``command`` there, return the timing entry."""
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", ref], check=True,
                            capture_output=True, text=True).stdout.strip()
    base = Path(tempfile.mkdtemp(prefix=f"dualspin-fresh-{command}-"))
    clone = base / "dualspin"
    subprocess.run(["git", "clone", "-q", "--no-hardlinks", str(ROOT), str(clone)], check=True)
    subprocess.run(["git", "-C", str(clone), "checkout", "-q", commit], check=True)
    cmd = list(COMMANDS[command])
    if command == "reproduce" and configfile:
        cmd += ["--configfile", configfile]
    uv_cache = (Path.home() / ".cache" / "uv").is_dir()
    load_before = list(os.getloadavg())
    sampler = LoadSampler()
    sampler.start()
    t0 = time.monotonic()
    started = datetime.now(UTC)
    res = subprocess.run(cmd, cwd=clone, env=clean_env(), capture_output=True, text=True)
    wall = time.monotonic() - t0
    samples = sampler.stop()
    load_after = list(os.getloadavg())
    log = res.stdout + res.stderr
    log_path = base.with_suffix(".log")
    log_path.write_text(log)
    entry = {
        "command": " ".join(["python3", *cmd[1:]] if cmd[0] == sys.executable else cmd),
        "commit": commit,
        "started_utc": started.strftime("%Y-%m-%dT%H:%M:%SZ"),
        "wall_s": round(wall, 1),
        "returncode": res.returncode,
        **machine_fields(load_before, load_after, samples, uv_cache, log_path),
    }
    if command == "ci":
        entry.update(_pytest_summary(log))
    else:
        entry.update(_snakemake_run(clone))
        if "snakemake_s" in entry:
            entry["setup_s"] = round(wall - entry["snakemake_s"], 1)
    if not keep:
        shutil.rmtree(base, ignore_errors=True)
    return entry


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("command", choices=sorted(COMMANDS))
    ap.add_argument("--ref", default="HEAD", help="commit to clone (default HEAD)")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "bench.json")
    ap.add_argument("--configfile", default=None,
                    help="reproduce only: passed to snakemake (e.g. config/test.yaml)")
    ap.add_argument("--keep", action="store_true", help="keep the clone")
    args = ap.parse_args(argv)
    entry = measure(args.command, args.ref, args.configfile, args.keep)
    print(json.dumps(entry, indent=1))
    bench = json.loads(args.out.read_text()) if args.out.exists() else {}
    bench.setdefault("fresh_clone", {})[args.command] = entry
    args.out.write_text(json.dumps(bench, indent=2, allow_nan=False) + "\n")
    return 0 if entry["returncode"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
