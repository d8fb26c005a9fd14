"""The docs' "What the reproduction finds": rendered from a claims table, never typed.

    python docs/_ext/findings.py snapshot RUN_CLONE [--out docs/claims_snapshot.json]

The claims table is ``results/claims.json`` (rule ``claims``,
:func:`dualspin.output.report.claims_table`): per claim its key, statement, verdict,
tolerance, and the glance figure's measure (label, quantity, paper value, reproduced value,
agreement band). ``conf.py`` renders the section (:func:`render`) from the table of the run
in this checkout when there is one, else from ``docs/claims_snapshot.json``: a copy of a
full-config run's table, written by the ``snapshot`` command above with the commit that run
was made at (``git rev-parse HEAD`` of ``RUN_CLONE``) and its configuration file, so the
page says which run its numbers are from.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
from datetime import UTC, datetime
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1]
ROOT = DOCS.parent
SNAPSHOT = DOCS / "claims_snapshot.json"
RUN_TABLE = Path("results") / "claims.json"
SYMBOLS = {"reproduced": "\u2713", "differs": "\u2717", "not reproducible": "\u2298",
           "inconclusive": "?"}  # as dualspin.output.badges shows the claim verdicts
ORDER = tuple(SYMBOLS)
TABLES = {"paper": "The paper's claims", "peer": "Against a second code (Basilisk)"}


def number(x) -> str:
    """A claims-table value as text: three significant digits; a dash when the table has
    none (``None``, e.g. a claim the paper gives no number for) or it is not finite."""
    if x is None or isinstance(x, bool) or not math.isfinite(float(x)):
        return "\u2014"
    return f"{float(x):.3g}"


def band(b) -> str:
    """The agreement band ``[lo, hi]`` as text; either end may be open (``None``), or the
    whole band (no band: the check is not a distance)."""
    if b is None or (b[0] is None and b[1] is None):
        return "\u2014"
    lo, hi = b
    if hi is None:
        return f"\u2265 {number(lo)}"
    if lo is None:
        return f"\u2264 {number(hi)}"
    return number(lo) if number(lo) == number(hi) else f"{number(lo)} to {number(hi)}"


def badge(verdict: str) -> str:
    """A verdict as the report writes it: symbol and bold word."""
    return f"{SYMBOLS[verdict]} **{verdict}**"


def _cell(text) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def render(table: list[dict], source: str, only: str | None = None) -> str:
    """The findings section's Markdown from a claims table.

    Parameters
    ----------
    table : list of dict
        The records of ``results/claims.json`` (``key``, ``table``, ``statement``,
        ``verdict``, ``tolerance``, ``label``, ``quantity``, ``paper``, ``reproduced``,
        ``band``; values in each claim's own ``quantity`` and its units).
    source : str
        Which run the table is from (one sentence, Markdown).
    only : str, optional
        One of the tables (``paper`` or ``peer``) alone, without the count of verdicts.

    Returns
    -------
    str
        A count of verdicts, then per table (the paper's claims, the Basilisk comparisons)
        one row per claim: statement, quantity, the paper's value, the reproduced value, the
        band counted as agreement, the verdict.

    Raises
    ------
    ValueError
        For a verdict that is not a claim verdict or a table that is neither ``paper`` nor
        ``peer`` (naming the claim's ``key``).
    """
    for r in table:
        if r["verdict"] not in SYMBOLS:
            raise ValueError(f"claim {r['key']}: verdict {r['verdict']!r} is not one of "
                             f"{', '.join(ORDER)}")
        if r["table"] not in TABLES:
            raise ValueError(f"claim {r['key']}: table {r['table']!r} is not one of "
                             f"{', '.join(TABLES)}")
    counts = [f"{sum(r['verdict'] == v for r in table)} {badge(v)}" for v in ORDER]
    lines = [source, ""]
    if only is None:
        lines += [f"Of {len(table)} claims: " + ", ".join(counts) + ".", ""]
    for name, title in TABLES.items():
        rows = [r for r in table if r["table"] == name and only in (None, name)]
        if not rows:
            continue
        lines += [f"**{title}**", "",
                  "| claim | quantity | paper | reproduced | agreement band | verdict |",
                  "|---|---|---|---|---|---|"]
        for r in rows:
            lines.append(f"| {_cell(r['statement'])} | "
                         f"{_cell(r['quantity'])} | {number(r['paper'])} | "
                         f"{number(r['reproduced'])} | {band(r['band'])} | "
                         f"{badge(r['verdict'])} |")
        lines.append("")
    return "\n".join(lines)


def section(root: Path = ROOT, snapshot: Path = SNAPSHOT, only: str | None = None) -> str:
    """The section from ``root``'s own run (``results/claims.json``) when it has one, else
    from the committed snapshot, with the sentence saying which (``only``: as in
    :func:`render`)."""
    own = root / RUN_TABLE
    if own.is_file():
        return render(json.loads(own.read_text(encoding="utf-8")),
                      f"From the claims table of the run in this checkout "
                      f"(`{RUN_TABLE.as_posix()}`), as the report of that run states them:",
                      only)
    snap = json.loads(snapshot.read_text(encoding="utf-8"))
    src = snap["source"]
    return render(snap["claims"],
                  f"From the claims table of a full run (`{src['configfile']}`, commit "
                  f"`{src['commit'][:7]}`), kept as `docs/{snapshot.name}`; your run's report "
                  f"recomputes each of them from its own result files:", only)


def snapshot(run: Path, out: Path, configfile: str) -> dict:
    """Copy ``run``'s ``results/claims.json`` into ``out`` with the commit it was made at."""
    table = json.loads((run / RUN_TABLE).read_text(encoding="utf-8"))
    commit = subprocess.run(["git", "-C", str(run), "rev-parse", "HEAD"], check=True,
                            capture_output=True, text=True).stdout.strip()
    dirty = subprocess.run(["git", "-C", str(run), "status", "--porcelain", "--",
                            "src", "workflow", "config", "Snakefile"], check=True,
                           capture_output=True, text=True).stdout.strip()
    if dirty:
        raise SystemExit(f"{run}: sources differ from commit {commit[:7]}: {dirty.splitlines()[0]}")
    data = {"source": {"commit": commit, "configfile": configfile,
                       "file": RUN_TABLE.as_posix(),
                       "copied_utc": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")},
            "claims": table}
    out.write_text(json.dumps(data, indent=1, ensure_ascii=False, allow_nan=False) + "\n",
                   encoding="utf-8")
    return data


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    sp = sub.add_parser("snapshot", help="copy a run's claims table with its commit")
    sp.add_argument("run", type=Path, help="the clone the run was made in")
    sp.add_argument("--out", type=Path, default=SNAPSHOT)
    sp.add_argument("--configfile", default="config/config.yaml",
                    help="the configuration the run used (default config/config.yaml)")
    args = ap.parse_args(argv)
    data = snapshot(args.run, args.out, args.configfile)
    print(f"{args.out}: {len(data['claims'])} claims of commit {data['source']['commit'][:7]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
