"""Rerun recordings: one ``.rrd`` per case, solutions overlaid as in Figs 5-8.

Timelines. Rerun timelines are integer sequences, durations or timestamps; there is no
plain float timeline. Every series is logged on two duration timelines:

* ``tau``: the nondimensional time of Eq 14, stored as a duration with 1 s <-> 1 unit of
  tau (the viewer labels it in seconds: read "12.5s" as tau = 12.5);
* ``t``: the physical time in seconds (t = tau / omega_z').

Durations are stored in integer nanoseconds, so times read back to 1e-9 (tau units or s).

Entities (the numerical solution is the reference; overlays are barred solutions on the
same tau grid, named e.g. kbm_derived, kbm_printed, kbm_improved, unperturbed):

* ``/omega_bar/{x,y,z}/<solution>``, ``/alpha_bar/<solution>``: barred states (Eqs 27-30),
  ``<solution>`` = ``numerical`` or an overlay name;
* ``/error/omega_bar/{x,y,z}/<overlay>``, ``/error/alpha_bar/<overlay>``: overlay minus
  numerical (or the caller's own error tables);
* ``/state/{omega_x,omega_y,omega_z,omega_s,alpha,alpha_dot}``: SI states;
* ``/invariants/{H_norm,energy}`` and ``/invariants/relative_drift/{H_norm,energy}``
  (:math:`(v - v_0) / |v_0|`);
* ``/pointing/nutation_deg`` (always; from the rates, :mod:`dualspin.analysis.pointing`),
  ``/pointing/pointing_deg`` (if the table has it), ``/pointing/footprint``: the platform
  z axis around H in an azimuthal-equidistant map, degrees (3-D recordings only);
* ``/world/...``: the 3-D spacecraft (platform, spinning rotor, beam along +y, tip
  twisting by alpha, body axes), the constant inertial H arrow and the trace of the platform
  z axis tip (the nutation cone; at the paper's 0.3 degrees it is small: zoom in, or use
  the footprint view).
* properties: ``case`` (SI inputs, gamma, omega_z'), ``barred`` (Eq 14 values and initial
  state), ``software`` (dualspin and rerun-sdk versions), plus the caller's.

Modules: :mod:`.blueprint` (viewer layout, how to open a file), :mod:`.tables` (input
checks), :mod:`.series` (time series, colours, properties), :mod:`.scene` (3-D
spacecraft), :mod:`.live` (live sinks), :mod:`.writer` (writing), :mod:`.reader` (reading
back), :mod:`.viewer` (opening the viewer), :mod:`.maneuver` (maneuver recordings). Opening a
recording: :data:`~dualspin.output.recording.blueprint.OPEN_INSTRUCTIONS`.
"""

from dualspin.errors import missing_extra

try:
    import rerun  # noqa: F401  (every recording module needs the rerun extra)
except ModuleNotFoundError as exc:
    raise missing_extra(exc, "rerun") from None

from dualspin.output.recording.blueprint import OPEN_INSTRUCTIONS, default_blueprint
from dualspin.output.recording.live import Live
from dualspin.output.recording.reader import read_properties, read_scalar_series
from dualspin.output.recording.viewer import view
from dualspin.output.recording.writer import RecordingWriter, record_run, write_recording

__all__ = [
    "OPEN_INSTRUCTIONS",
    "Live",
    "RecordingWriter",
    "default_blueprint",
    "read_properties",
    "read_scalar_series",
    "record_run",
    "view",
    "write_recording",
]
