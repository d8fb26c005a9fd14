"""Opening a recording in the Rerun Viewer, or explaining how without a display."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import rerun as rr

from dualspin.errors import DualspinError, ParameterError
from dualspin.output.recording.live import headless

RRD_MAGIC = b"RRF2"  # the first bytes of a recording file written by rerun-sdk 0.41


def view(path, key: str = "path") -> subprocess.Popen:
    """Open a recording in the Rerun Viewer shipped with rerun-sdk (a detached process).

    Parameters
    ----------
    path : str or pathlib.Path
        A ``.rrd`` file.
    key : str, optional
        The name errors give the path (a CLI argument, a config key).

    Returns
    -------
    subprocess.Popen
        The viewer's process.

    Raises
    ------
    ParameterError
        Naming ``key``, unless ``path`` is a recording file.
    DualspinError
        With instructions (web viewer, port forward) when there is no display.
    """
    path = Path(path)
    if not path.is_file():
        raise ParameterError(key, f"no such recording: {path}")
    try:
        with path.open("rb") as f:
            head = f.read(len(RRD_MAGIC))
    except OSError as exc:
        raise ParameterError(key, f"cannot read {path}: {exc.strerror}") from None
    if head != RRD_MAGIC:
        raise ParameterError(key, f"{path} is not a Rerun recording (.rrd)")
    if headless():
        raise DualspinError(
            f"no display (DISPLAY and WAYLAND_DISPLAY are unset), so the native viewer "
            f"cannot open. Open {path} with rerun-sdk {rr.__version__}'s viewer on a machine "
            f"with a display (`rerun {path}`), or serve the web viewer from here "
            f"(`rerun --web-viewer --bind 127.0.0.1 {path}`) and open the printed URL "
            f"through an SSH port forward."
        )
    return subprocess.Popen([sys.executable, "-m", "rerun", str(path)])
