"""Writing a recording: segment by segment (streamed to live sinks) or from whole tables."""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Self

import numpy as np
import pandas as pd
import rerun as rr

from dualspin.analysis import pointing
from dualspin.errors import DualspinError, ParameterError
from dualspin.io import atomic_path
from dualspin.model.integrate import (
    COLUMNS,
    QUAT_COLUMNS,
)
from dualspin.model.parameters import Case
from dualspin.output.recording.blueprint import default_blueprint
from dualspin.output.recording.live import FLUSH_TIMEOUT, Live
from dualspin.output.recording.scene import log_traces
from dualspin.output.recording.series import (
    BARRED_ENTITIES,
    log_header,
    log_segment,
)
from dualspin.output.recording.series import recording_id as case_recording_id
from dualspin.output.recording.tables import (
    NAME,
    check_properties,
    check_solutions,
    check_table,
)


class RecordingWriter:
    """A recording written (and streamed, see :class:`Live`) segment by segment.

    ``send(traj, overlays, errors)`` logs one segment (tables as for
    :func:`write_recording`, rows after the previous segment's); ``close()`` adds the
    whole-run traces, closes every sink and renames the file into place. Used as a context
    manager it closes on success and removes the partial file on error.

    Parameters
    ----------
    path : str or pathlib.Path or None
        The ``.rrd`` file; None: live destinations only, no file.
    case : Case
        The recorded case (its inputs become the ``case`` and ``barred`` properties).
    overlays : sequence of str, optional
        Names of the barred solutions overlaid on the numerical one.
    errors : sequence of str, optional
        Names of the error series (default: the overlays).
    with_3d : bool, optional
        Log the 3-D spacecraft (needs the quaternion columns).
    with_pointing_error : bool, optional
        Lay out a panel for the pointing error.
    properties : dict, optional
        Further recording properties: name -> mapping of strings/numbers.
    live : Live, optional
        Also stream to a viewer or server.
    application_id : str, optional
        Rerun's application id.
    recording_id : str, optional
        Rerun's recording id (default: a digest of the inputs, for deterministic content).
    """

    def __init__(self, path, case: Case, overlays=(), errors=None, *, with_3d: bool = True,
                 with_pointing_error: bool = False, properties=None, live: Live | None = None,
                 application_id: str = "dualspin", recording_id: str | None = None):
        if not isinstance(application_id, str) or not application_id:
            raise ParameterError("application_id", "must be a non-empty string")
        self.path = None if path is None else Path(path)
        self.case, self.with_3d = case, with_3d
        self.overlays = list(overlays)
        self.errors = list(self.overlays if errors is None else errors)
        for name in (*self.overlays, *self.errors):
            if not isinstance(name, str) or not NAME.match(name) or name == "numerical":
                raise ParameterError(f"overlays.{name}", "solution names are lower-case "
                                     "identifiers other than 'numerical' (e.g. kbm_derived)")
        properties = check_properties(properties)
        self.live = live or Live()
        self.state: dict = {}
        self._file = contextlib.ExitStack()
        self.tmp = None if path is None else self._file.enter_context(atomic_path(self.path))
        blueprint = default_blueprint(bool(self.errors), with_3d, with_pointing_error)
        self.rec = rr.RecordingStream(application_id,
                                      recording_id=recording_id or f"{case.name}-live",
                                      send_properties=False)
        try:
            if self.live.active:
                files = [] if self.tmp is None else [rr.FileSink(self.tmp)]
                self.rec.set_sinks(*files, *self.live.sinks(),
                                   default_blueprint=blueprint)
            elif self.tmp is not None:
                self.rec.save(self.tmp, default_blueprint=blueprint)
            else:
                raise ParameterError("path", "give a file, a live destination or both")
            log_header(self.rec, case, self.overlays, self.errors, properties, with_3d,
                    with_pointing_error)
        except BaseException:
            self.abort()
            raise

    def send(self, traj: pd.DataFrame, overlays=None, errors=None) -> None:
        overlays = overlays or {}
        if errors is None:
            errors = {name: pd.DataFrame({"tau": traj["tau"], **{
                c: df[c].to_numpy(dtype=float) - traj[c].to_numpy(dtype=float)
                for _, c, _ in BARRED_ENTITIES}}) for name, df in overlays.items()}
        for key, got, want in (("overlays", overlays, self.overlays),
                               ("errors", errors, self.errors)):
            if sorted(got) != sorted(want):
                raise ParameterError(key, f"this recording has {want}, got {sorted(got)}")
        log_segment(self.rec, self.case, traj, overlays, errors, self.state, self.with_3d)
        if self.live.active:
            self._flush()  # send the segment now

    def _flush(self) -> None:
        try:
            self.rec.flush(timeout_sec=FLUSH_TIMEOUT)
        except RuntimeError as exc:  # a viewer gone away: the Rust side's own message
            raise DualspinError(f"live recording: {' '.join(str(exc).split())[:200]}"
                                ) from None

    def close(self) -> Path:
        try:
            log_traces(self.rec, self.state)
            self._flush()
            self.live.wait()
        except BaseException:
            self.abort()
            raise
        self.rec.disconnect()  # closes the file sink and writes the footer
        self._file.close()  # renames the file into place
        return self.path

    def abort(self) -> None:
        """Close the sinks and remove the partial file."""
        try:
            self.rec.disconnect()
        finally:
            error = DualspinError("recording aborted")
            self._file.__exit__(DualspinError, error, None)

    def __enter__(self) -> Self:
        return self

    def __exit__(self, kind, exc, tb) -> None:
        if kind is None:
            self.close()
        else:
            self.abort()


def write_recording(path, case: Case, traj: pd.DataFrame, overlays=None, errors=None,
                    properties=None, with_3d: bool = True,
                    application_id: str = "dualspin", live: Live | None = None,
                    segment: int | None = None) -> Path:
    """Write one ``.rrd`` for a case (entities and timelines: see the module docstring).

    Content is deterministic (same inputs -> same ``ChunkStore.summary()``, recording id a
    digest of the inputs). The file is written through :func:`dualspin.io.atomic_path`, so
    an interrupted run never leaves a partial ``.rrd``.

    Parameters
    ----------
    path : str or pathlib.Path
        The ``.rrd`` file to write.
    case : Case
        The recorded case.
    traj : pandas.DataFrame
        Table of :func:`dualspin.simulate` with ``attitude=True`` (the quaternion columns are
        needed only for ``with_3d``; ``nutation_deg``/``pointing_deg`` are logged if
        present, the nutation is computed otherwise).
    overlays : dict, optional
        Solution name -> DataFrame with columns tau, wx_bar, wy_bar, wz_bar, alpha_bar
        (barred, Eq 14) on the trajectory's τ grid.
    errors : dict, optional
        The same form, logged under ``/error``; default overlay - numerical.
    properties : dict, optional
        Name -> mapping of strings/numbers/number lists (integrator settings, code version,
        ...), stored as recording properties beside ``case`` and ``barred``.
    with_3d : bool, optional
        Log the 3-D spacecraft.
    application_id : str, optional
        Rerun's application id.
    live : Live, optional
        Also stream to a viewer.
    segment : int, optional
        Rows sent at a time (default: all at once).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    check_table(traj, COLUMNS + (QUAT_COLUMNS if with_3d else ()), "traj")
    tau = traj["tau"].to_numpy(dtype=float)
    if len(tau) < 2 or not np.all(np.diff(tau) > 0):
        raise ParameterError("traj.tau", "must be increasing with at least 2 samples")
    overlays = check_solutions(overlays, traj, "overlays")
    if errors is None:
        errors = {name: pd.DataFrame({"tau": tau, **{
            c: df[c].to_numpy(dtype=float) - traj[c].to_numpy(dtype=float)
            for _, c, _ in BARRED_ENTITIES}}) for name, df in overlays.items()}
    errors = check_solutions(errors, traj, "errors")
    step = len(traj) if segment is None else segment
    if isinstance(step, bool) or not isinstance(step, int) or step < 1:
        raise ParameterError("segment", f"must be an integer >= 1, got {segment!r}")
    with RecordingWriter(path, case, list(overlays), list(errors), with_3d=with_3d,
                         with_pointing_error="pointing_deg" in traj.columns,
                         properties=properties, live=live, application_id=application_id,
                         recording_id=case_recording_id(case, traj, overlays)) as w:
        for i in range(0, len(traj), step):
            rows = slice(i, i + step)
            w.send(traj.iloc[rows], {k: v.iloc[rows] for k, v in overlays.items()},
                   {k: v.iloc[rows] for k, v in errors.items()})
    return Path(path)


def record_run(path, case: Case, t, integrator, *, variants=(), segment: int = 200,
               live: Live | None = None, properties=None, boresight=(1.0, 0.0, 0.0),
               recording_id: str | None = None, deadline: float | None = None) -> pd.DataFrame:
    """Integrate a case and record it segment by segment, as each segment is done.

    Parameters
    ----------
    path : str or pathlib.Path or None
        The ``.rrd`` file (None: live destinations only).
    case : Case
        The case to integrate.
    t : array_like
        Sample times [s].
    integrator : Integrator
        ``solve_ivp`` settings (:class:`dualspin.model.integrate.Integrator`).
    variants : sequence of str, optional
        KBM variants overlaid (``kbm_<variant>``), with the unperturbed solution (Eqs 22-25).
    segment : int, optional
        Samples per segment; the adaptive step restarts at segment boundaries.
    live : Live, optional
        Stream each segment to a viewer or server as it is done.
    properties : dict, optional
        Further recording properties.
    boresight : sequence of float, optional
        Body-frame boresight of the ``pointing_deg`` column.
    recording_id : str, optional
        Rerun's recording id.
    deadline : float, optional
        A ``time.monotonic()`` value [s] past which the integration stops
        (:func:`dualspin.model.integrate.integrate_state`).

    Returns
    -------
    pandas.DataFrame
        The whole trajectory table (:func:`dualspin.simulate`'s columns with the attitude
        quaternion, ``nutation_deg`` and ``pointing_deg`` [deg]).

    Examples
    --------
    >>> import tempfile, pathlib, numpy as np
    >>> from dualspin import load_case
    >>> from dualspin.model.integrate import Integrator
    >>> from dualspin.output.recording import record_run, read_scalar_series, read_properties
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "paper.rrd"
    >>> case = load_case("config/cases/paper_eq63.yaml")
    >>> traj = record_run(path, case, np.linspace(0.0, 2.0, 21), Integrator(),
    ...                   variants=("derived",))
    >>> tau, wx = read_scalar_series(path, "/omega_bar/x/kbm_derived")
    >>> len(tau), np.round(wx[:3], 4)
    (21, array([ 0.5982, -0.118 , -0.6218]))
    >>> round(read_properties(path)["case"]["gamma"], 4)
    0.2971
    """
    from dualspin import kbm
    from dualspin.model.integrate import simulate_segments

    sols = {f"kbm_{v}": kbm.solve_case(case, v) for v in variants}
    names = [*sols, "unperturbed"] if sols else []
    props = {"integrator": vars(integrator), **(properties or {})}
    parts = []
    with RecordingWriter(path, case, names, properties=props, live=live,
                         with_pointing_error=True,
                         recording_id=recording_id or case_recording_id(
                             case, pd.DataFrame({"t": np.asarray(t, float)}), {})) as w:
        for seg in simulate_segments(case, t, integrator, segment, deadline):
            seg = pointing.add_pointing_columns(seg, case, boresight=boresight)
            tau = seg["tau"].to_numpy()
            over = {}
            for name, sol in sols.items():
                over[name] = pd.DataFrame({"tau": tau, **{
                    c: np.asarray(v) for c, v in sol.evaluate(tau).items()}})
            if sols:
                un = next(iter(sols.values())).unperturbed(tau)
                over["unperturbed"] = pd.DataFrame({"tau": tau, **{
                    c: np.asarray(v) for c, v in un.items()}})
            w.send(seg, over)
            parts.append(seg)
    return pd.concat(parts, ignore_index=True)
