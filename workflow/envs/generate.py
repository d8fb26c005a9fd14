"""Write workflow/envs/pipeline.yaml from requirements.lock (the runtime lock).

    python workflow/envs/generate.py [--check]

The conda environment of ``snakemake --sdm conda`` takes Python and pip from conda-forge and
every runtime package at the lock's exact version from PyPI, then the package itself; so it
cannot drift from the lock. ``--check`` exits 1 when the file differs from what the lock
gives (tests/workflow/test_envs.py runs it).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
LOCK = ROOT / "requirements.lock"
ENV = ROOT / "workflow/envs/pipeline.yaml"
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*(?:\[[^\]]*\])?)==([^\s\\;]+)", re.M)


def pins(lock: str) -> list[str]:
    """The ``name==version`` pins of a pip lock, in its order."""
    return [f"{name}=={version}" for name, version in PIN.findall(lock)]


def render(lock: str) -> str:
    """The conda environment file for the pins of ``lock``."""
    lines = [
        "# Generated from requirements.lock by workflow/envs/generate.py; do not edit.",
        "# Only used with `snakemake --sdm conda` (ignored in the default local run, which uses",
        "# the pinned virtual environment of bootstrap.py).",
        "channels: [conda-forge, nodefaults]",
        "dependencies:",
        "  - python=3.11",
        "  - pip",
        "  - pip:",
        *(f"      - {pin}" for pin in pins(lock)),
        "      - -e ../..",
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str]) -> int:
    text = render(LOCK.read_text())
    if argv == ["--check"]:
        if ENV.read_text() != text:
            print(f"{ENV.relative_to(ROOT)} differs from requirements.lock: "
                  "python workflow/envs/generate.py", file=sys.stderr)
            return 1
        return 0
    ENV.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
