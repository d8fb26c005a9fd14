"""The robust design tool's three speed figures, each beside its reference in the same run.

- ``screening``: candidate x tolerance-sample evaluations per second of the closed-form
  screening on one core (the fused kernel :func:`dualspin.kbm.screen.screen`: mask, the
  paper's measure and the pointing bound over all time, plus the resonance margin), beside
  the same bound computed with plain numpy (:func:`dualspin.kbm.solve` and the spectral
  bound :func:`dualspin.analysis.envelope.harmonic_bound`) and beside the whole search's
  rate (:func:`dualspin.analysis.robust.search`, with the damped linearisation's decay time).
- ``confirmation``: wall time of the full-equation confirmation of 1000 tolerance samples of
  one design over the spec's window (the batched integrator on 2 threads).
- ``command``: wall time of ``dualspin design SPEC.yaml`` in a fresh process on a
  3-variable spec with 200 tolerance samples (search, confirmation of every chosen design
  on 1000 samples each, figures, recording).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from dualspin import kbm
from dualspin.analysis import envelope, robust
from dualspin.kbm.screen import screen

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "config/designs/small_platform.yaml"
GOALS = {"screening_per_s": 1e7, "confirmation_s": 60.0, "command_s": 120.0}


def _best_of(fn, repeat: int) -> float:
    fn()  # compile / warm
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def screening(n_candidates: int, n_samples: int) -> dict:
    """Points per second of the closed-form screening, fused and plain numpy, and of the
    whole search, on the tolerance samples of the shipped small-platform spec."""
    spec = robust.load_spec(SPEC)
    cand = robust.candidates(spec)
    take = np.resize(np.arange(len(next(iter(cand.values())))), n_candidates)
    design = {k: v[take] for k, v in cand.items()}
    P = robust.points(spec, design, robust.draw(spec, n_samples, robust.SEARCH))
    bar, ini, _ = robust.barred_points(P, spec.base.epsilon)
    n = n_candidates * n_samples

    def fused():
        screen(bar, ini, spec.variant)
        g = bar["gamma"]
        np.minimum(np.abs(g - 1.0), np.abs(3.0 * g - 1.0))

    t_fused = _best_of(fused, 5)
    sub = {k: v[: max(1, 20_000 // n_samples)] for k, v in design.items()}
    P_sub = robust.points(spec, sub, robust.draw(spec, n_samples, robust.SEARCH))
    bar_s, ini_s, _ = robust.barred_points(P_sub, spec.base.epsilon)
    n_sub = bar_s["gamma"].size

    def plain_sub():
        with np.errstate(all="ignore"):
            sol = kbm.solve(bar_s, ini_s, spec.variant)
            envelope.harmonic_bound(sol)
            sol.rms()

    t_plain = _best_of(plain_sub, 3)
    t_search = _best_of(lambda: robust.search(spec), 3)
    search_points = spec.n_candidates * (spec.samples + 1)
    return {"points": n, "fused_per_s": n / t_fused, "numpy_per_s": n_sub / t_plain,
            "speedup_vs_numpy": (n / t_fused) / (n_sub / t_plain),
            "search_points": search_points, "search_per_s": search_points / t_search,
            "what": f"{spec.name}: {n_candidates} candidates x {n_samples} tolerance samples"}


def confirmation(samples: int = 1000) -> dict:
    """Wall time [s] of the full-equation confirmation of ``samples`` tolerance samples of the
    spec's best design, on 2 threads."""
    spec = robust.with_confirm_samples(robust.load_spec(SPEC), samples)
    result, _ = robust.search(spec)
    design = result["best"]["variables"]
    t0 = time.perf_counter()
    out = robust.confirm_samples(spec, design, 0, samples, threads=2)
    wall = time.perf_counter() - t0
    return {"samples": samples, "wall_s": wall, "valid": int(np.sum(out["valid"])),
            "what": f"{spec.name}, best design, window of whole beat periods"}


def command(samples: int = 200) -> dict:
    """Wall time [s] of ``dualspin design`` in a fresh process on the spec with ``samples``
    tolerance samples (3 variables)."""
    data = yaml.safe_load(SPEC.read_text())
    data["base"] = str((SPEC.parent / data["base"]).resolve())
    data["tolerances"]["samples"] = samples
    with tempfile.TemporaryDirectory() as tmp:
        spec_path = Path(tmp) / "spec.yaml"
        spec_path.write_text(yaml.safe_dump(data))
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "dualspin.cli", "design", str(spec_path),
                               "--out-dir", str(Path(tmp) / "out")], capture_output=True,
                              text=True, check=False)
        wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"dualspin design failed: {proc.stderr.strip()}")
    return {"variables": len(data["variables"]), "samples": samples, "wall_s": wall,
            "stdout": proc.stdout.strip().splitlines()}


def section(quick: bool) -> dict:
    """The ``robust`` section of the benchmark JSON with its three goals."""
    s = screening(200 if quick else 2000, 200)
    c = confirmation(100 if quick else 1000)
    m = None if quick else command(200)
    goals = {
        "screening_per_s": {"target": GOALS["screening_per_s"], "measured": s["fused_per_s"],
                            "met": s["fused_per_s"] >= GOALS["screening_per_s"]},
        "confirmation_s": {"target": GOALS["confirmation_s"], "measured": c["wall_s"],
                           "met": bool(c["samples"] >= 1000
                                       and c["wall_s"] <= GOALS["confirmation_s"])},
    }
    if m is not None:
        goals["command_s"] = {"target": GOALS["command_s"], "measured": m["wall_s"],
                              "met": m["wall_s"] <= GOALS["command_s"]}
    return {"screening": s, "confirmation": c, "command": m, "goals": goals}
