"""Maneuver recordings: decimation bounds and what is read back."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from dualspin import ParameterError
from dualspin.output.recording import read_scalar_series
from dualspin.output.recording.maneuver import decimate, write_maneuver_recording


def test_decimate_keeps_ends_and_bound():
    df = pd.DataFrame({"t": np.arange(1001.0)})
    d = decimate(df, 100)
    assert len(d) <= 100 and d.t.iloc[0] == 0.0 and d.t.iloc[-1] == 1000.0
    assert len(decimate(df, 5000)) == 1001
    with pytest.raises(ParameterError):
        decimate(df, 1)


def test_recording_round_trip(tmp_path):
    t = np.linspace(0.0, 10.0, 501)
    df = pd.DataFrame({"t": t, "e": np.exp(-t), "e_slow": np.exp(-1.01 * t)})
    path = write_maneuver_recording(tmp_path / "m.rrd", "test", {"run_1": df},
                                    {"e": ("energy", "full"), "e_slow": ("energy", "averaged")},
                                    max_points=51)
    ts, v = read_scalar_series(path, "/run_1/energy/averaged", timeline="t")
    assert len(ts) == len(decimate(df, 51)) and ts[-1] == pytest.approx(10.0)
    np.testing.assert_allclose(v, decimate(df, 51).e_slow, rtol=1e-15)  # values as logged
    with pytest.raises(ParameterError, match="lacks columns"):
        write_maneuver_recording(tmp_path / "x.rrd", "x", {"r": df}, {"nope": ("a", "full")})
