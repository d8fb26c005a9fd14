"""The README's performance table, rendered from a benchmark JSON (docs/bench.json).

    python benchmarks/performance_table.py [--bench docs/bench.json] [--check]

Rewrites the block between :data:`BEGIN` and :data:`END` in README.md with the rows that
:mod:`run_benchmarks` measured (every figure, ratio and goal verdict is read from the JSON);
``--check`` exits 1 if the README's block differs from the rendering.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
BEGIN = ("<!-- performance table: rendered from docs/bench.json by "
         "benchmarks/performance_table.py -->")
END = "<!-- end of performance table -->"
SLOW_FLOW_GOAL = 1000.0  # the averaged flow against a full-equation spin-up
FRESH_GOALS_S = {"ci": 360.0, "reproduce": 180.0}  # fresh clone, idle 2-core machine


def _m(x: float) -> str:
    """Millions with one decimal."""
    return f"{x / 1e6:.1f} million"


def _s(x: float) -> str:
    """A duration: ms below 0.1 s, else s, three significant digits."""
    return f"{x * 1e3:.3g} ms" if x < 0.1 else f"{x:.3g} s"


def _x(r: float) -> str:
    """A ratio: no decimals from 100 on, with a thousands separator."""
    return f"{r:,.0f}×" if r >= 100 else f"{r:.2g}×" if r < 10 else f"{r:.0f}×"


def _e(x: float, digits: int = 1) -> str:
    """Scientific notation without leading zeros in the exponent: 1e-8, 3.1e-4."""
    mant, exp = f"{x:.{digits - 1}e}".split("e")
    return f"{mant}e{int(exp)}"


def _met(ok: bool) -> str:
    return "met" if ok else "**not met**"


def _kbm_row(b: dict) -> str:
    k, goal = b["kbm"], b["goals"]["kbm_points_per_s"]
    by_n = {r["n"]: r for r in k["sizes"]}
    top, mid = by_n[k["grid_n"]], by_n.get(101)
    fused = top.get("fused")
    numpy_ = top["numpy"]["points_per_s"]
    n = k["grid_n"]
    if fused is None:
        text = f"numpy path (numba not installed): **{_m(numpy_)} points/s**"
    else:
        loop = k["fused_loop"]
        text = (f"fused numba loop over the generated expressions, SIMD width "
                f"{loop['simd_doubles']} doubles (compiled once in {loop['compile_s']:.1f} s, "
                f"then cached): **{_m(fused['points_per_s'])} points/s**"
                + (f" ({_m(mid['fused']['points_per_s'])} at 101 × 101)" if mid else "")
                + f"; numpy path in the same run: {_m(numpy_)}"
                + (f" ({_m(mid['numpy']['points_per_s'])} at 101 × 101)" if mid else "")
                + f": {_x(fused['points_per_s'] / numpy_)}")
    return (f"| KBM coefficients + RMS, {n} × {n} grid, one core (`kbm.map_rms`) | {text} | "
            f"≥ {goal['target'] / 1e6:.0f} million: {_met(goal['met'])} |")


def _fast_path_row(b: dict) -> str:
    f, goal = b["fast_path"], b["goals"]["speedup_vs_baseline"]
    steps = ("same number of steps as scipy in every case" if all(f["nfev_equal_to_baseline"])
             else "step counts differ from scipy's in some cases")
    return ("| fast path `dualspin.model.batch` (Numba DOP853, same tableau, error norm and step "
            "control) against `solve_ivp` DOP853 with the plain Python right-hand side, "
            f"τ ∈ [0, 1000] | **{_x(f['speedup_vs_baseline'])}** the baseline; {steps} | "
            f"≥ {goal['target']:.0f}×: {_met(goal['met'])} |")


def _peer_row(b: dict) -> str:
    p = b["peer"]
    if "codes" not in p:
        return f"| the same trajectory in Basilisk | {p.get('note', 'not measured')} | — |"
    c, r = p["codes"], p["ratios"]
    return (f"| the same trajectory at the same accuracy ({p['case']}, {p['t_end_s']:.0f} s, "
            f"max rate error ≤ {_e(p['target_rad_s'])} rad/s against DOP853 at rtol 1e-13) | "
            f"Basilisk RKF78 (relTol {_e(c['basilisk_RKF78']['setting'])}) "
            f"**{_s(c['basilisk_RKF78']['wall_s'])}**, Basilisk RK4 (step "
            f"{_e(c['basilisk_RK4']['setting'], 2)} s) {_s(c['basilisk_RK4']['wall_s'])}, "
            f"`solve_ivp` DOP853 (rtol {_e(c['solve_ivp']['setting'])}) "
            f"{_s(c['solve_ivp']['wall_s'])}, batch fast path (rtol "
            f"{_e(c['batch']['setting'])}) {_s(c['batch']['wall_s'])}: Basilisk RKF78 is "
            f"{_x(r['basilisk_RKF78_over_solve_ivp'])} `solve_ivp` and "
            f"**{_x(r['basilisk_RKF78_over_batch'])}** the batch path (RK4: "
            f"{_x(r['basilisk_RK4_over_solve_ivp'])} and {_x(r['basilisk_RK4_over_batch'])}) | — |")


def _slow_flow_row(b: dict) -> str:
    s = b["slow_flow"]
    vs_base, vs_fast = s["speedup_vs_baseline"], s["speedup_vs_fast_path"]
    goal = f"≥ {SLOW_FLOW_GOAL:,.0f}×: " + (
        "met against both" if vs_fast >= SLOW_FLOW_GOAL else
        "met against `solve_ivp`, not against the batch path" if vs_base >= SLOW_FLOW_GOAL
        else "**not met**")
    what = s["what"].removeprefix("spin-up at ").removesuffix(", final nutation energy")
    return (f"| a whole spin-up ({what}): averaged slow flow against the full equations, "
            f"final nutation energy | {_s(s['averaged']['best_s'])} against "
            f"{_s(s['full_fast_path']['best_s'])} (batch path, {_x(vs_fast)}) and "
            f"{_s(s['full_baseline']['best_s'])} (`solve_ivp`, **{_x(vs_base)}**), final "
            f"nutation energies within {_e(s['averaged_relative_error'], 2)} (relative) | {goal} |")


def _robust_rows(b: dict) -> list[str]:
    """The robust design tool's three figures (absent from files written before it)."""
    r = b.get("robust")
    if not r:
        return []
    s, c, m, g = r["screening"], r["confirmation"], r["command"], r["goals"]
    load = r.get("machine", {}).get("load_average_end")
    where = f"; measured in its own run at load {load[0]:.1f}" if load else ""
    rows = [
        f"| robust screening through the closed form ({s['what']}{where}), one core | "
        f"**{_m(s['fused_per_s'])}**/s, {_x(s['speedup_vs_numpy'])} plain numpy "
        f"({_m(s['numpy_per_s'])}/s); whole search with the decay time "
        f"{s['search_per_s']:,.0f}/s | ≥ 10 million/s: {_met(g['screening_per_s']['met'])} |",
        f"| full-equation confirmation of {c['samples']} tolerance samples of one design, "
        f"2 threads | **{_s(c['wall_s'])}** | ≤ 60 s: {_met(g['confirmation_s']['met'])} |",
    ]
    if m is not None:
        rows.append(f"| `dualspin design` on a {m['variables']}-variable spec with "
                    f"{m['samples']} tolerance samples | **{_s(m['wall_s'])}** | ≤ 2 min: "
                    f"{_met(g['command_s']['met'])} |")
    return rows


def _min_s(x: float) -> str:
    """A wall time as "M min SS s" (or "S s" under a minute)."""
    m, sec = divmod(round(x), 60)
    return f"{m} min {sec:02d} s" if m else f"{sec} s"


def _load(e: dict) -> str:
    during = e["load_1min_during"]
    text = (f"load average (1 min) {e['load_average_before'][0]:.1f} before, "
            f"{e['load_average_after'][0]:.1f} after")
    if during["mean"] is not None:
        text += f", {during['mean']:.1f} on average (max {during['max']:.1f}) while it ran"
    return text


def _fresh_rows(b: dict) -> list[str]:
    """Rows of the fresh-clone timings (``fresh_clone`` of benchmarks/fresh_clone.py)."""
    fresh = b.get("fresh_clone", {})
    rows = []
    if "reproduce" in fresh:
        e = fresh["reproduce"]
        full = "--configfile" not in e["command"]
        parts = [f"{e['jobs']} Snakemake jobs {_min_s(e['snakemake_s'])}"] if e.get("jobs") else []
        if "setup_s" in e:
            parts.insert(0, f"`.venv` from the hashed locks {_min_s(e['setup_s'])}")
        goal = FRESH_GOALS_S["reproduce"]
        verdict = (_met(e["wall_s"] <= goal) if full
                   else "applies to the full config, not measured here")
        rows.append(f"| reproduction from a fresh clone, `{e['command']}` | "
                    f"**{_min_s(e['wall_s'])}** ({'; '.join(parts)}); {_load(e)} | "
                    f"≤ {goal / 60:.0f} min idle: {verdict} |")
    if "ci" in fresh:
        e = fresh["ci"]
        goal = FRESH_GOALS_S["ci"]
        tests = f" (pytest {_min_s(e['pytest_s'])}: {e['summary']})" if "pytest_s" in e else ""
        rows.append(f"| test suite from a fresh clone, `{e['command']}` (SLURM up, "
                    f"`python3 bootstrap.py test`, docs, SLURM down) | "
                    f"**{_min_s(e['wall_s'])}**{tests}; {_load(e)} | "
                    f"≤ {goal / 60:.0f} min idle: {_met(e['wall_s'] <= goal)} |")
    if not rows:
        return []
    commits = sorted({e["commit"][:7] for e in fresh.values()})
    return [
        f"The README's two commands from fresh clones (`benchmarks/fresh_clone.py`; commit "
        f"{', '.join(commits)}), wall time with the machine's load (the goals are for an idle "
        "machine):",
        "",
        "| what | measured | goal |",
        "|---|---|---|",
        *rows,
        "",
    ]


def render(b: dict) -> str:
    """The block: the machine, the table of measured rows, the load averages."""
    m, k = b["machine"], b["kbm"]
    ev, nm = k["evaluate"], b["numerical_map"]
    goal = b["goals"]["map101_seconds"]
    load = [*m["load_average_start"], *m["load_average_end"]]
    rows = [
        _kbm_row(b),
        f"| KBM solution at {ev['tau_values']} τ values per point | "
        f"{_m(ev['samples_per_s'])} samples/s | — |",
        _fast_path_row(b),
        f"| numerical validation map 101 × 101, τ ∈ [0, 200] | **{_s(nm['map101_seconds'])}** | "
        f"≤ {goal['target'] / 60:.0f} min: {_met(goal['met'])} |",
        _peer_row(b),
        _slow_flow_row(b),
        *_robust_rows(b),
    ]
    return "\n".join([
        BEGIN,
        *_fresh_rows(b),
        f"Measured on this {m['cpu_count']}-core machine ({m['cpu_model']}, Python "
        f"{m['python']}, numpy {m['numpy']}, numba {m['numba']}) by "
        "`benchmarks/run_benchmarks.py`, all rows side by side in one run (load average "
        f"{min(load):.1f} to {max(load):.1f}); the JSON is kept as `docs/bench.json`.",
        "",
        "| what | measured | goal |",
        "|---|---|---|",
        *rows,
        END,
    ])


def _block(text: str) -> str:
    if BEGIN not in text or END not in text:
        raise SystemExit(f"{README.name}: no block between {BEGIN!r} and {END!r}")
    return text[text.index(BEGIN):text.index(END) + len(END)]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bench", type=Path, default=ROOT / "docs" / "bench.json")
    ap.add_argument("--check", action="store_true", help="exit 1 if README.md differs")
    args = ap.parse_args(argv)
    table = render(json.loads(args.bench.read_text(encoding="utf-8")))
    text = README.read_text(encoding="utf-8")
    if args.check:
        if _block(text) != table:
            print(f"{README.name}: the performance table differs from {args.bench}; run "
                  "python benchmarks/performance_table.py", file=sys.stderr)
            return 1
        return 0
    README.write_text(text.replace(_block(text), table), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
