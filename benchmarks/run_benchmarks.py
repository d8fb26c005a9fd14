"""Performance benchmarks, measured side by side in one run (not part of the tests).

    python benchmarks/run_benchmarks.py [--out results/bench/bench.json] [--quick]

Sections (each a top-level key of the JSON):

- ``machine``: CPU, cores, library versions, thread settings, load average before and after.
- ``jit``: Numba compile times of the batch kernel, the KBM map loops and the screening loop
  (fresh cache directory) and the times to load them from the on-disk cache, each in a
  fresh interpreter.
- ``baseline``: one full-equation trajectory, tau in [0, 1000] (dtau 0.1) of the paper case,
  ``scipy.integrate.solve_ivp(dualspin.model.eom.rhs, method="DOP853", rtol=1e-10, atol=1e-12)``,
  i.e. :func:`dualspin.model.integrate.integrate_state`; plus a few random cases.
- ``fast_path``: :func:`dualspin.model.batch.solve_batch` on the same paper case (one thread) and on
  a batch of random cases (one thread, all threads), the ratio to the baseline, and the max
  difference from the baseline on the paper case and the random cases. An alternative
  (solve_ivp driving the Numba-compiled right-hand side) and a profile are recorded too.
- ``numerical_map``: run time and memory of the full-equation map over (k1, k2) for
  21^2, 51^2, 101^2, 201^2 points (the ``numerical_map`` settings of config/config.yaml), and
  the largest map this machine completes in 10 minutes.
- ``kbm``: the closed-form map (``dualspin.kbm``): points/s for coefficients + RMS (the numpy
  path and the fused loop) against grid size, the fused loop's compile time and SIMD width
  (from its LLVM IR), and points/s for evaluating the solution at 1000 tau values per point.
- ``peer``: the same trajectory (paper case, t in [0, peer.t_end], samples every
  ``peer.sample``) at the same accuracy (max rate error <= ``peer.target`` against DOP853 at
  rtol 1e-13) from Basilisk (RKF78 and RK4), ``solve_ivp`` and the batch fast path: each at
  the loosest setting of its ladder that reaches the accuracy, its run time, and the ratios.
  Skipped with a note when Basilisk is not installed.
- ``slow_flow``: a whole spin-up (the smallest ``maneuver.spin_up`` torque of config/config.yaml,
  adding ``delta_h``, from the nutation mode at ``theta_deg``): the final nutation energy from
  the averaged flow (:func:`dualspin.analysis.slowflow.slow_flow`) against the full equations
  on the batch fast path (one thread) and on the ``solve_ivp`` baseline; times, ratios and the
  averaged flow's relative error.
- ``snakemake``: wall time of the latest full run (``.snakemake/log``) and its slowest rules
  (the ``benchmarks/**/*.tsv`` files written by the rules' ``benchmark:`` directives).
- ``goals``: the three performance targets (``GOALS``), measured figure, target, met or not.

Timings are wall-clock best-of-n with the CPU time beside them (the machine may be shared:
see the load averages in ``machine``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numba
import numpy as np
import pandas as pd
import robust_design  # benchmarks/robust_design.py, beside this script
import scipy
import yaml
from scipy.integrate import solve_ivp

from dualspin import kbm
from dualspin.analysis.sweep import ShapeGrid, barred_arrays, numerical_map_chunk, random_cases
from dualspin.io import write_json
from dualspin.model import eom
from dualspin.model.batch import params_from_cases, solve_batch, t_from_tau, y0_from_cases
from dualspin.model.integrate import time_grid
from dualspin.model.parameters import Case, load_case
from dualspin.model.scaling import barred_initial, omega_z_prime, to_barred
from dualspin.model.shapes import realisable_k, tip_inertia

ROOT = Path(__file__).resolve().parents[1]
RTOL, ATOL = 1e-10, 1e-12
GOALS = {"kbm_points_per_s": 25e6, "speedup_vs_baseline": 100.0, "map101_seconds": 600.0}
MiB = 2**20


# -- helpers -------------------------------------------------------------------------------
def timed(fn, repeat: int = 1):
    """(result of the last call, {best wall s, median wall s, cpu s of the best run})."""
    walls, cpus, out = [], [], None
    for _ in range(repeat):
        c0, w0 = time.process_time(), time.perf_counter()
        out = fn()
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    best = int(np.argmin(walls))
    return out, {"best_s": walls[best], "median_s": float(np.median(walls)),
                 "cpu_s": cpus[best], "repeat": repeat}


def peak_traced(fn):
    """(result, peak MiB of Python/numpy allocations during fn) via tracemalloc."""
    tracemalloc.start()
    try:
        out = fn()
        peak = tracemalloc.get_traced_memory()[1] / MiB
    finally:
        tracemalloc.stop()
    return out, peak


def config() -> dict:
    return yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


def baseline_y(case: Case, t: np.ndarray):
    """The baseline: solve_ivp DOP853 with the plain Python right-hand side."""
    sol = solve_ivp(eom.rhs, (t[0], t[-1]), eom.initial_state(case), method="DOP853",
                    t_eval=t, rtol=RTOL, atol=ATOL, args=(eom.Params.of(case),))
    if not sol.success:
        raise RuntimeError(f"baseline failed for {case.name}: {sol.message}")
    return sol.y, sol.nfev


def barred_diff(case: Case, t, y_fast, y_ref) -> float:
    """max |fast - baseline| over the barred state, relative to each variable's amplitude."""
    _, a = to_barred(case, t, y_fast)
    _, b = to_barred(case, t, y_ref)
    return float(np.max(np.abs(a - b) / np.max(np.abs(b), axis=1, keepdims=True)))


# -- sections ------------------------------------------------------------------------------
def machine() -> dict:
    model = "unknown"
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        for line in cpuinfo.read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    env = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS",
           "NUMBA_CACHE_DIR")
    return {
        "cpu_model": model, "cpu_count": os.cpu_count(),
        "cpu_affinity": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "platform": platform.platform(), "python": platform.python_version(),
        "numpy": np.__version__, "scipy": scipy.__version__, "numba": numba.__version__,
        "pandas": pd.__version__, "numba_threads": numba.get_num_threads(),
        "env": {k: os.environ.get(k) for k in env},
        "load_average_start": list(os.getloadavg()),
    }


JIT_PROBE = """
import json, time
t0 = time.perf_counter()
import numpy as np
from dualspin.kbm import VARIANTS
from dualspin.kbm.kernel import compiled_loop
from dualspin.kbm.screen import screen
from dualspin.model.batch import solve_batch
from dualspin.model.parameters import load_case
from dualspin.model.scaling import barred, barred_initial
out = {"import_s": time.perf_counter() - t0}
t = time.perf_counter()
solve_batch(np.array([[600.0, 1000.0, 200.0, 523.0, 26.5, 21.2, 21.2, 0.0, 0.0]]),
            np.array([[0.1, 0.0, 0.15, 50.0, 0.1, 0.0]]), np.array([0.0, 1.0]))
out["first_call_s"] = time.perf_counter() - t
t = time.perf_counter()
for v in VARIANTS:
    compiled_loop(v)
out["kbm_map_loops_s"] = time.perf_counter() - t
case = load_case("config/cases/paper_eq63.yaml")
t = time.perf_counter()
screen(barred(case).__dict__, barred_initial(case), "improved")
out["screen_loop_s"] = time.perf_counter() - t
print(json.dumps(out))
"""


def jit(cold: bool) -> dict:
    """Compile and load times of the numba kernels in fresh interpreters: with an empty cache
    directory (the JIT compile), then with that cache (loading from disk); ``cold=False``
    only the latter, with the project's own cache (``__pycache__`` beside the sources).
    ``first_call_s`` is the batch integrator's first call, ``kbm_map_loops_s`` the map loops
    of the three variants, ``screen_loop_s`` the screening loop of ``improved``."""
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache) if cold else dict(os.environ)
        for label in ("compile", "cached") if cold else ("cached",):
            res = subprocess.run([sys.executable, "-c", JIT_PROBE], env=env, check=True,
                                 capture_output=True, text=True, cwd=ROOT)
            out[label] = json.loads(res.stdout)
    return out


def trajectories(quick: bool, cfg: dict) -> tuple[dict, dict, dict]:
    """baseline, fast_path and profile sections (tau in [0, 1000], dtau 0.1)."""
    base = load_case(ROOT / cfg["case"])
    tau = time_grid(1000.0, 0.1, key="tau_end")
    t = tau / omega_z_prime(base)
    n_batch, n_ref = (40, 2) if quick else (200, 5)
    reps = 1 if quick else 3
    sweep, spec = cfg["sweep"], cfg["numerical_map"]
    rnd = random_cases(base, n_batch, spec["shape_model"], sweep["mass"], sweep["density"],
                       seed=8)
    T = t_from_tau(rnd, tau)
    P, Y = params_from_cases(rnd), y0_from_cases(rnd)

    # baseline: the paper case, then the first n_ref random cases
    (y_ref, nfev_ref), base_t = timed(lambda: baseline_y(base, t), reps)
    refs = []
    rnd_wall = rnd_cpu = 0.0
    for i in range(n_ref):
        (y, nfev), ti = timed(lambda i=i: baseline_y(rnd[i], T[i]))
        refs.append((y, nfev))
        rnd_wall += ti["best_s"]
        rnd_cpu += ti["cpu_s"]
    baseline = {
        "what": "solve_ivp(eom.rhs, method='DOP853', rtol=1e-10, atol=1e-12), paper case, "
                "tau in [0, 1000], 10001 samples (dualspin.model.integrate.integrate_state)",
        "trajectories_per_s": 1.0 / base_t["best_s"], "timing": base_t, "nfev": nfev_ref,
        "s_per_rhs_call": base_t["best_s"] / nfev_ref,
        "random_cases": {"n": n_ref, "trajectories_per_s": n_ref / rnd_wall,
                         "cpu_s_per_trajectory": rnd_cpu / n_ref,
                         "nfev": [r[1] for r in refs]},
    }

    # fast path on the same paper case, one thread
    one = (params_from_cases([base]), y0_from_cases([base]))
    solve_batch(*one, t[:2])  # load the compiled kernel (see the jit section)
    res_one, fast_one_t = timed(lambda: solve_batch(*one, t, RTOL, ATOL, threads=1), 5)
    # a batch of random cases: one thread, then all threads
    res1, batch1_t = timed(lambda: solve_batch(P, Y, T, RTOL, ATOL, threads=1), reps)
    resN, batchN_t = timed(lambda: solve_batch(P, Y, T, RTOL, ATOL), reps)
    diffs_si = [float(np.max(np.abs(res_one.y[0] - y_ref)))]
    diffs_bar = [barred_diff(base, t, res_one.y[0], y_ref)]
    nfev_equal = [bool(res_one.nfev[0] == nfev_ref)]
    for i, (y, nfev) in enumerate(refs):
        diffs_si.append(float(np.max(np.abs(resN.y[i] - y))))
        diffs_bar.append(barred_diff(rnd[i], T[i], resN.y[i], y))
        nfev_equal.append(bool(resN.nfev[i] == nfev))
    per_traj_base = rnd_wall / n_ref
    fast = {
        "what": "dualspin.model.batch.solve_batch: Numba DOP853 (scipy's tableau, error norm, step "
                "control and dense output), prange over trajectories, same rtol/atol",
        "trajectories_per_s": n_batch / batchN_t["best_s"],
        "speedup_vs_baseline": per_traj_base / (batchN_t["best_s"] / n_batch),
        "speedup_note": "baseline s/trajectory (random cases) / fast-path s/trajectory (batch "
                        "of the same random distribution, all threads)",
        "max_abs_diff_vs_baseline": max(diffs_si),
        "max_rel_diff_barred_vs_baseline": max(diffs_bar),
        "diff_note": "SI units, max over state components and samples of the paper case and "
                     f"{n_ref} random cases; 'rel' is per barred variable over its amplitude",
        "nfev_equal_to_baseline": nfev_equal,
        "threads": numba.get_num_threads(),
        "batch": {"n": n_batch, "all_threads": batchN_t, "one_thread": batch1_t,
                  "trajectories_per_s_one_thread": n_batch / batch1_t["best_s"],
                  "all_ok": bool(np.all(resN.ok)),
                  "nfev_mean": float(np.mean(resN.nfev))},
        "paper_case_one_thread": {
            "timing": fast_one_t, "trajectories_per_s": 1.0 / fast_one_t["best_s"],
            "speedup_vs_baseline": base_t["best_s"] / fast_one_t["best_s"],
            "nfev": int(res_one.nfev[0])},
        "speedup_per_core": per_traj_base / (batch1_t["best_s"] / n_batch),
    }

    # profile: where the fast path's time goes, and a measured alternative
    _, no_dense = timed(lambda: solve_batch(*one, t[[0, -1]], RTOL, ATOL, threads=1), 5)
    rhs_jit = numba.njit(eom.rhs_core)
    p = tuple(eom.Params.of(base))

    def fun(_t, y):
        out = np.empty(6)
        rhs_jit(y, *p, out)
        return out

    fun(0.0, eom.initial_state(base))
    _, alt_t = timed(lambda: solve_ivp(fun, (t[0], t[-1]), eom.initial_state(base),
                                       method="DOP853", t_eval=t, rtol=RTOL, atol=ATOL))
    profile = {
        "fast_s_per_rhs_call": fast_one_t["best_s"] / int(res_one.nfev[0]),
        "fast_s_per_step": fast_one_t["best_s"] / int(res_one.n_steps[0]),
        "dense_output_share": 1.0 - no_dense["best_s"] / fast_one_t["best_s"],
        "note": "per call/step figures include the stepping arithmetic; dense_output_share is "
                "the time saved with t_eval = [t0, t_end] (no dense output: 12 instead of 15 "
                "calls per step)",
        "alternative_solve_ivp_with_numba_rhs": {
            "trajectories_per_s": 1.0 / alt_t["best_s"],
            "speedup_vs_baseline": base_t["best_s"] / alt_t["best_s"],
            "note": "scipy's Python stepping loop bounds it: the rhs is no longer the cost"},
    }
    return baseline, fast, profile


def map_cases(base: Case, n: int, spec: dict, sweep: dict):
    """Cases of an n x n numerical map (config numerical_map ranges) and the realisable mask."""
    k1 = np.linspace(spec["k1"]["min"], spec["k1"]["max"], n)
    k2 = np.linspace(spec["k2"]["min"], spec["k2"]["max"], n)
    K1, K2 = (a.ravel() for a in np.meshgrid(k1, k2, indexing="ij"))
    ok = realisable_k(K1, K2)
    ix, iy, iz = tip_inertia(K1[ok], K2[ok], sweep["mass"], sweep["density"],
                             spec["shape_model"])
    return [base.with_tip(float(a), float(b), float(c))
            for a, b, c in zip(ix, iy, iz, strict=True)], ok


def numerical_map(sizes, pipeline_sizes, cfg: dict, chunk: int = 1024) -> dict:
    """Full-equation map: integrate in chunks, reduce each trajectory to its wx_bar amplitude.

    Also times the pipeline's own ``dualspin.analysis.sweep.numerical_map_chunk`` (one chunk holding
    the whole map: integration at the config's rtol/atol plus the KBM comparison).
    """
    base = load_case(ROOT / cfg["case"])
    spec, sweep = cfg["numerical_map"], cfg["sweep"]
    tau = time_grid(spec["tau_end"], spec["dtau"], key="tau_end")
    t = tau / omega_z_prime(base)  # only the tip changes: omega_z' is the base case's
    rows = []
    for n in sizes:
        cases, ok = map_cases(base, n, spec, sweep)
        P, Y = params_from_cases(cases), y0_from_cases(cases)

        def run(P=P, Y=Y):
            amp = np.empty(len(P))
            failed = 0
            for s in range(0, len(P), chunk):
                res = solve_batch(P[s:s + chunk], Y[s:s + chunk], t, RTOL, ATOL)
                failed += int(np.sum(~res.ok))
                _, yb = to_barred(base, t, np.moveaxis(res.y, 1, 0))
                amp[s:s + chunk] = np.max(np.abs(yb[0]), axis=1)
            return amp, failed

        c0, w0 = time.process_time(), time.perf_counter()
        (amp, failed), peak = peak_traced(run)
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
        rows.append({
            "n": n, "points": n * n, "integrated": len(cases), "failed": failed,
            "wall_s": wall, "cpu_s": cpu, "points_per_s": len(cases) / wall,
            "peak_traced_MiB": peak,
            "unchunked_y_MiB": len(cases) * 6 * len(tau) * 8 / MiB,
            "max_rss_MiB_process": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        })
    rate = rows[-1]["points_per_s"]
    measured = {r["n"] for r in rows}
    pipeline = []
    rtol, atol = cfg["integrator"]["rtol"], cfg["integrator"]["atol"]
    for n in pipeline_sizes:
        grid_spec = dict(spec, k1=dict(spec["k1"], n=n), k2=dict(spec["k2"], n=n))

        def chunk_of(g=grid_spec):
            return numerical_map_chunk(base, sweep, g, rtol, atol, 1, 1)

        _, tm = timed(chunk_of)
        _, peak = peak_traced(chunk_of)
        pipeline.append({"n": n, "points": n * n, "timing": tm,
                         "points_per_s": n * n / tm["best_s"], "peak_traced_MiB": peak,
                         "peak_traced_KiB_per_point": peak * 1024 / (n * n)})
    extrapolated = [{"n": n, "points": n * n, "wall_s": n * n / rate}
                    for n in (21, 51, 101, 201) if n not in measured]
    return {
        "what": f"full equations, tau in [0, {spec['tau_end']}], dtau {spec['dtau']} "
                f"({len(tau)} samples), k1, k2 in [{spec['k1']['min']}, {spec['k1']['max']}], "
                f"shape model {spec['shape_model']}, rtol {RTOL}, atol {ATOL}, chunks of "
                f"{chunk}, all threads",
        "sizes": rows, "extrapolated_from_largest": extrapolated,
        "pipeline_numerical_map_chunk": pipeline,
        "largest_n_in_10_min": int(np.floor(np.sqrt(600.0 * rate))),
        "pipeline_largest_n_in_10_min": (
            int(np.floor(np.sqrt(600.0 * pipeline[-1]["points_per_s"]))) if pipeline else None),
        "memory_note": "peak traced memory is that of one chunk (chunk x 6 x samples x 8 B plus "
                       "the reduction), independent of the grid size; integrating a whole map "
                       "in one call needs unchunked_y_MiB for y alone; the pipeline's "
                       "numerical_map_chunk holds its whole chunk (peak_traced_KiB_per_point)",
        "map101_seconds": next((r["wall_s"] for r in rows if r["n"] == 101),
                               101 * 101 / rate),
    }


def kbm_section(sizes, eval_n: int, variant: str | None) -> dict:
    """Closed-form map throughput."""
    cfg = config()
    base = load_case(ROOT / cfg["case"])
    sweep = cfg["sweep"]
    model = cfg["figures"]["shape_model"]
    variant = variant or cfg["figures"]["variant"]
    ini = vars(barred_initial(base))

    def inputs(n):
        k = np.linspace(sweep["k1"]["min"], sweep["k1"]["max"], n)
        K1, K2 = np.meshgrid(k, k, indexing="ij")
        grid = ShapeGrid.build(K1, K2, sweep["mass"], sweep["density"], model)
        bar = barred_arrays(base, grid.Ix, grid.Iy, grid.Iz)
        return {key: np.where(grid.realisable, v, 1.0) for key, v in bar.items()}

    def coeffs_rms(bar, compiled):
        return kbm.map_rms(bar, ini, variant, compiled=compiled)

    from dualspin.kbm import kernel

    paths = {"numpy": False, **({"fused": True} if kernel.numba is not None else {})}
    rows = []
    for n in sizes:
        bar = inputs(n)
        row = {"n": n, "points": n * n}
        for name, compiled in paths.items():
            coeffs_rms(bar, compiled)  # warm-up (and the one-off compile of the fused loop)
            _, tm = timed(lambda bar=bar, c=compiled: coeffs_rms(bar, c), 7)
            _, peak = peak_traced(lambda bar=bar, c=compiled: coeffs_rms(bar, c))
            row[name] = {"points_per_s": n * n / tm["best_s"], "timing": tm,
                         "peak_traced_MiB": peak}
        row["points_per_s"] = row[list(paths)[-1]]["points_per_s"]
        rows.append(row)
    # the solution at 1000 tau values per point, on an eval_n^2 grid in chunks of 2000 points
    bar = inputs(eval_n)
    tau = np.linspace(0.0, 200.0, 1000)
    flat = {k: v.ravel() for k, v in bar.items()}
    npts = flat["Ix"].size

    def evaluate():
        for s in range(0, npts, 2000):
            kbm.solve({k: v[s:s + 2000] for k, v in flat.items()}, ini, variant).evaluate(tau)

    def evaluate_one_chunk():
        kbm.solve({k: v[:2000] for k, v in flat.items()}, ini, variant).evaluate(tau)

    _, ev_t = timed(evaluate)
    _, ev_peak = peak_traced(evaluate_one_chunk)  # the peak is that of one chunk
    top = rows[-1]
    loop = kbm_loop_compile(inputs(21), ini, variant) if kernel.numba is not None else None
    return {
        "what": f"kbm.map_rms(bar, init, {variant!r}) (coefficients + RMS, what the KBM map "
                f"computes) over an n x n (k1, k2) grid, shape model {model}, one core: the "
                "numpy path (solve(...).rms(), whole-array operations) and the fused numba "
                "loop (the same generated expressions per point) in the same run; "
                "points_per_s is that of the path the map uses (fused when numba is there)",
        "points_per_s": top["points_per_s"], "grid_n": top["n"], "sizes": rows,
        "numpy_points_per_s": top["numpy"]["points_per_s"],
        "fused_points_per_s": top["fused"]["points_per_s"] if "fused" in top else None,
        "fused_loop": loop,
        "evaluate": {"grid_n": eval_n, "tau_values": len(tau),
                     "points_per_s": npts / ev_t["best_s"],
                     "samples_per_s": npts * len(tau) / ev_t["best_s"], "timing": ev_t,
                     "peak_traced_MiB": ev_peak, "chunk_points": 2000},
    }


def kbm_loop_compile(bar, ini, variant: str) -> dict:
    """Compile time of the fused loop without the disk cache (the map's argument types:
    parameter arrays, scalar initial state) and the widest vector of doubles in its LLVM IR
    (1: scalar code; 4: AVX2)."""
    from dualspin.kbm import kernel

    loop = numba.njit(error_model="numpy", nogil=True)(
        kernel.loop_for(kbm.VARIANTS.index(variant)))
    t0 = time.perf_counter()
    kernel.run_loop(loop, bar, ini, variant, kbm.MAX_FIRST_ORDER)
    compile_s = time.perf_counter() - t0
    ir = loop.inspect_llvm(loop.signatures[0])
    widths = [int(w) for w in re.findall(r"<(\d+) x double>", ir)]
    return {"variant": variant, "compile_s": compile_s,
            "simd_doubles": max(widths, default=1)}


PEER_LADDERS = {  # coarse to fine: solve_ivp / batch rtol (atol = rtol/100), Basilisk settings
    "solve_ivp": (1e-8, 1e-9, 1e-10, 1e-11, 1e-12),
    "batch": (1e-8, 1e-9, 1e-10, 1e-11, 1e-12),
    "basilisk_RKF78": (1e-9, 1e-10, 1e-11, 1e-12, 1e-13),
    "basilisk_RK4": (0.005, 0.0025, 0.00125, 0.000625, 0.0003125, 0.00015625),
}


def peer_section(cfg: dict, quick: bool) -> dict:
    """Basilisk, solve_ivp and the batch path on one trajectory at one accuracy (see above)."""
    from dualspin.analysis import peer

    if not peer.available():
        return {"skipped": "Basilisk not installed (pip install 'dualspin[peer]')"}
    case = load_case(ROOT / cfg["case"])
    t_end = 10.0 if quick else cfg["peer"]["t_end"]
    sample, target = cfg["peer"]["sample"], cfg["peer"]["target"]
    t = time_grid(t_end, sample)
    y0 = eom.initial_state(case)
    p = eom.Params.of(case)
    ref = solve_ivp(eom.rhs, (0.0, t_end), y0, method="DOP853", t_eval=t, rtol=1e-13,
                    atol=1e-15, args=(p,)).y
    rates = peer.RATE_INDEX

    def scipy_run(rtol):
        return solve_ivp(eom.rhs, (0.0, t_end), y0, method="DOP853", t_eval=t, rtol=rtol,
                         atol=rtol / 100, args=(p,)).y

    def batch_run(rtol):
        return solve_batch(params_from_cases([case]), y0_from_cases([case]), t, rtol=rtol,
                           atol=rtol / 100, threads=1).y[0]

    def basilisk_run(method):
        return lambda s: peer.run(case, t_end, sample, method, s).states.T

    runners = {"solve_ivp": scipy_run, "batch": batch_run,
               "basilisk_RKF78": basilisk_run("RKF78"), "basilisk_RK4": basilisk_run("RK4")}
    batch_run(1e-8)  # compile outside the timing
    out = {"case": case.name, "t_end_s": t_end, "sample_s": sample, "target_rad_s": target,
           "codes": {}}
    for name, runner in runners.items():
        ladder = PEER_LADDERS[name][:4] if quick and name == "basilisk_RK4" else PEER_LADDERS[name]
        tried = []
        for setting in ladder:
            y, tm = timed(lambda s=setting, run=runner: run(s))
            err = float(np.abs(y[rates] - ref[rates]).max())
            tried.append({"setting": setting, "wall_s": tm["best_s"], "cpu_s": tm["cpu_s"],
                          "max_rate_error": err})
            if err <= target:
                break
        met = tried[-1]["max_rate_error"] <= target
        out["codes"][name] = {"ladder": tried, "reached_target": met,
                              "setting": tried[-1]["setting"] if met else None,
                              "wall_s": tried[-1]["wall_s"] if met else None}
    walls = {k: v["wall_s"] for k, v in out["codes"].items()}
    out["ratios"] = {
        f"{b}_over_{f}": (walls[b] / walls[f] if walls[b] and walls[f] else None)
        for b in ("basilisk_RKF78", "basilisk_RK4") for f in ("solve_ivp", "batch")
    }
    return out


def slow_flow_section(cfg: dict, quick: bool) -> dict:
    from dataclasses import replace

    from dualspin.analysis import slowflow
    from dualspin.model.batch import until_from_cases

    m = cfg["maneuver"]
    torque = min(m["spin_up"]["torques"])
    delta_h = m["spin_up"]["delta_h"] / (10.0 if quick else 1.0)
    base = load_case(ROOT / cfg["case"])
    case = slowflow.mode_state(replace(base, rotor_torque=torque, torque_until=delta_h / torque),
                               np.radians(m["theta_deg"]))
    t = np.array([0.0, case.torque_until])
    p = eom.Params.of(case)
    args = (params_from_cases([case]), y0_from_cases([case]), t, RTOL, ATOL)
    solve_batch(*args, until=until_from_cases([case]), threads=1)  # load the kernel
    res, fast_t = timed(lambda: solve_batch(*args, until=until_from_cases([case]), threads=1), 3)
    (y_base, nfev), base_t = timed(lambda: baseline_y(case, t))
    slow, slow_t = timed(lambda: slowflow.slow_flow(case, t), 20)
    e_fast = float(slowflow.nutation_energy(res.y[0][:, -1], p))
    e_base = float(slowflow.nutation_energy(y_base[:, -1], p))
    e_slow = float(slow.nutation_energy.iloc[-1])
    return {
        "what": f"spin-up at {torque} N m adding {delta_h} N m s to the rotor "
                f"({case.torque_until:.0f} s), final nutation energy",
        "full_fast_path": fast_t, "full_baseline": base_t, "averaged": slow_t,
        "steps_full": int(res.n_steps[0]), "nfev_baseline": int(nfev),
        "speedup_vs_fast_path": fast_t["best_s"] / slow_t["best_s"],
        "speedup_vs_baseline": base_t["best_s"] / slow_t["best_s"],
        "nutation_energy": {"fast_path": e_fast, "baseline": e_base, "averaged": e_slow},
        "averaged_relative_error": abs(e_slow / e_fast - 1.0),
    }


def snakemake_section() -> dict:
    """Latest run's wall time (.snakemake/log) and the slowest rules (the rules' benchmark:
    TSVs under logs/benchmarks/)."""
    out: dict = {}
    logs = sorted((ROOT / ".snakemake" / "log").glob("*.snakemake.log"),
                  key=lambda p: p.stat().st_mtime)
    if logs:
        stamps = []
        for line in logs[-1].read_text(errors="replace").splitlines():
            if line.startswith("[") and line.endswith("]"):
                try:
                    stamps.append(time.mktime(time.strptime(line[1:-1], "%a %b %d %H:%M:%S %Y")))
                except ValueError:
                    continue
        out["log"] = str(logs[-1].relative_to(ROOT))
        out["wall_s"] = stamps[-1] - stamps[0] if len(stamps) > 1 else None
    else:
        out["wall_s"] = None
        out["note"] = "no .snakemake/log yet: run `python3 bootstrap.py reproduce` first"
    frames = []
    bench = ROOT / "logs" / "benchmarks"
    for tsv in sorted(bench.glob("**/*.tsv")):
        rel = tsv.relative_to(bench)
        df = pd.read_csv(tsv, sep="\t")
        df["rule"] = rel.parts[0] if len(rel.parts) > 1 else rel.stem
        frames.append(df)
    if not frames:
        out["rules"] = []
        return out
    df = pd.concat(frames, ignore_index=True)
    agg = df.groupby("rule").agg(jobs=("s", "size"), total_s=("s", "sum"), max_s=("s", "max"),
                                 max_rss_MiB=("max_rss", "max"), cpu_s=("cpu_time", "sum"))
    agg = agg.sort_values("total_s", ascending=False)
    out["jobs"] = int(len(df))
    out["sum_job_s"] = float(df["s"].sum())
    out["rules"] = [{"rule": r, **{k: float(v) for k, v in row.items()}}
                    for r, row in agg.iterrows()]
    out["slowest"] = [r["rule"] for r in out["rules"][:5]]
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="results/bench/bench.json")
    ap.add_argument("--quick", action="store_true", help="smoke run (~30 s): small sizes")
    ap.add_argument("--kbm-variant", default=None, help="KBM variant (default: figures.variant)")
    ap.add_argument("--only", choices=("jit", "kbm", "snakemake", "robust"), default=None,
                    help="re-measure one section and update it in an existing --out file")
    args = ap.parse_args(argv)
    cfg = config()
    t_start = time.perf_counter()
    out = Path(args.out)
    out = out if out.is_absolute() else ROOT / out
    kbm_args = ((21, 51) if args.quick else (21, 51, 101, 201), 51 if args.quick else 201,
                args.kbm_variant)
    if args.only:
        bench = json.loads(out.read_text(encoding="utf-8"))
        bench[args.only] = (kbm_section(*kbm_args) if args.only == "kbm" else
                            robust_design.section(args.quick) if args.only == "robust" else
                            jit(cold=True) if args.only == "jit" else
                            snakemake_section())
        bench[args.only]["machine"] = {**machine(), "load_average_end": list(os.getloadavg())}
    else:
        bench = {"machine": machine(), "quick": args.quick}
        bench["jit"] = jit(cold=not args.quick)
        bench["baseline"], bench["fast_path"], bench["profile"] = trajectories(args.quick, cfg)
        bench["numerical_map"] = numerical_map((21, 51) if args.quick else (21, 51, 101, 201),
                                               (21,) if args.quick else (21, 51), cfg)
        bench["kbm"] = kbm_section(*kbm_args)
        bench["peer"] = peer_section(cfg, args.quick)
        bench["slow_flow"] = slow_flow_section(cfg, args.quick)
        bench["robust"] = robust_design.section(args.quick)
        bench["snakemake"] = snakemake_section()
    kbm_rate = bench["kbm"]["points_per_s"]
    bench["goals"] = {
        "kbm_points_per_s": {"target": GOALS["kbm_points_per_s"], "measured": kbm_rate,
                             "met": kbm_rate >= GOALS["kbm_points_per_s"]},
        "speedup_vs_baseline": {
            "target": GOALS["speedup_vs_baseline"],
            "measured": bench["fast_path"]["speedup_vs_baseline"],
            "met": bench["fast_path"]["speedup_vs_baseline"] >= GOALS["speedup_vs_baseline"]},
        "map101_seconds": {
            "target": GOALS["map101_seconds"],
            "measured": bench["numerical_map"]["map101_seconds"],
            "met": bench["numerical_map"]["map101_seconds"] <= GOALS["map101_seconds"]},
    }
    if not args.only:
        bench["machine"]["load_average_end"] = list(os.getloadavg())
        bench["machine"]["max_rss_MiB"] = (
            resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
        bench["total_s"] = time.perf_counter() - t_start
    write_json(bench, out)
    g = bench["goals"]
    print(f"wrote {args.out} in {time.perf_counter() - t_start:.0f} s: "
          f"speedup {g['speedup_vs_baseline']['measured']:.0f}x, "
          f"101^2 map {g['map101_seconds']['measured']:.0f} s, KBM {kbm_rate} points/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
