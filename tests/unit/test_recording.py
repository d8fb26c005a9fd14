"""Rerun recordings: content read back with RrdReader, never by bytes."""

import time
from pathlib import Path

import numpy as np
import pyarrow.compute as pc
import pytest
from rerun.chunk import RrdReader

from dualspin import DualspinError, ParameterError, load_case
from dualspin.analysis.pointing import add_pointing_columns, rigid_nutation_angle
from dualspin.model.integrate import STATE_COLUMNS, simulate_tau
from dualspin.model.scaling import barred
from dualspin.output import recording as rec
from dualspin.output.recording import viewer, writer

CASES = Path(__file__).resolve().parents[2] / "config" / "cases"
BARRED = ["wx_bar", "wy_bar", "wz_bar", "alpha_bar"]
PATHS = ["omega_bar/x", "omega_bar/y", "omega_bar/z", "alpha_bar"]
PROPS = {"integrator": {"method": "DOP853", "rtol": 1e-10, "atol": 1e-12},
         "code": {"version": "0.1.0", "digest": "0123abcd"}}


@pytest.fixture(scope="module")
def case():
    return load_case(CASES / "paper_eq63.yaml")


def fake_overlays(traj):
    tau = traj["tau"].to_numpy()
    base = traj[["tau", *BARRED]].copy()
    kbm = base.copy()
    for k, c in enumerate(BARRED):
        kbm[c] = base[c] + 1e-3 * (k + 1) * np.sin(tau)
    unperturbed = base.assign(wz_bar=base["wz_bar"].iloc[0], alpha_bar=0.1 * np.cos(0.3 * tau))
    return {"kbm_derived": kbm, "unperturbed": unperturbed}


@pytest.fixture(scope="module")
def short(case, tmp_path_factory):
    traj = add_pointing_columns(simulate_tau(case, 200.0, 0.5, attitude=True), case)
    overlays = fake_overlays(traj)
    path = tmp_path_factory.mktemp("rrd") / "short.rrd"
    rec.write_recording(path, case, traj, overlays=overlays, properties=PROPS)
    return path, traj, overlays


def series(path, entity, timeline="tau"):
    return rec.read_scalar_series(path, entity, timeline)


def test_entity_paths(short):
    path, _, overlays = short
    paths = set(RrdReader(path).stream().collect().schema().entity_paths())
    expected = {"/invariants/H_norm", "/invariants/energy", "/invariants/relative_drift/H_norm",
                "/invariants/relative_drift/energy", "/pointing/nutation_deg",
                "/pointing/pointing_deg", "/world/spacecraft", "/world/spacecraft/rotor",
                "/world/spacecraft/tip/twist", "/world/spin_axis_tip", "/pointing/footprint/now"}
    expected |= {f"/state/{s}" for s in STATE_COLUMNS}
    for p in PATHS:
        expected |= {f"/{p}/numerical"} | {f"/{p}/{n}" for n in overlays}
        expected |= {f"/error/{p}/{n}" for n in overlays}
    assert expected <= paths


def test_values_and_row_counts(short):
    path, traj, overlays = short
    n = len(traj)
    tau, t = traj["tau"].to_numpy(), traj["t"].to_numpy()
    for p, c in zip(PATHS, BARRED, strict=True):
        times, v = series(path, f"{p}/numerical")
        assert len(v) == n
        np.testing.assert_allclose(times, tau, atol=1e-9, rtol=0)  # integer-ns durations
        np.testing.assert_allclose(v, traj[c], atol=1e-12, rtol=0)
        for name, df in overlays.items():
            np.testing.assert_allclose(series(path, f"{p}/{name}")[1], df[c], atol=1e-12, rtol=0)
            np.testing.assert_allclose(series(path, f"error/{p}/{name}")[1], df[c] - traj[c],
                                       atol=1e-12, rtol=0)
    for s in STATE_COLUMNS:
        times, v = series(path, f"state/{s}", timeline="t")
        np.testing.assert_allclose(times, t, atol=1e-9, rtol=0)
        np.testing.assert_allclose(v, traj[s], atol=1e-12, rtol=0)
    for col in ("H_norm", "energy"):
        np.testing.assert_allclose(series(path, f"invariants/{col}")[1], traj[col], rtol=1e-15)
        drift = series(path, f"invariants/relative_drift/{col}")[1]
        v = traj[col].to_numpy()
        np.testing.assert_allclose(drift, (v - v[0]) / v[0], atol=1e-15, rtol=0)
        assert np.max(np.abs(drift)) < 1e-8
    for col in ("nutation_deg", "pointing_deg"):
        v = series(path, f"pointing/{col}")[1]
        assert len(v) == n
        np.testing.assert_allclose(v, traj[col], atol=1e-12, rtol=0)


def test_three_d_content(short, case):
    path, traj, _ = short
    n = len(traj)

    def column(entity, name):
        chunks = RrdReader(path).stream().filter(content=entity, is_static=False).to_chunks()
        rb = chunks[0].to_record_batch()
        return np.array(pc.list_flatten(rb.column(name)).to_pylist())

    q = column("/world/spacecraft", "Transform3D:quaternion")
    np.testing.assert_allclose(q, traj[["q_x", "q_y", "q_z", "q_w"]], atol=1e-7)  # float32
    twist = column("/world/spacecraft/tip/twist", "Transform3D:quaternion")
    np.testing.assert_allclose(twist[:, 1], np.sin(traj["alpha"] / 2), atol=1e-7)
    rotor = column("/world/spacecraft/rotor", "Transform3D:quaternion")
    assert len(rotor) == n
    # rotor angle = integral of omega_s dt; omega_s is constant to O(eps omega_z)
    phi = traj["omega_s"].mean() * traj["t"].to_numpy()
    np.testing.assert_allclose(rotor[:, 2], np.sin(phi / 2), atol=2e-3)
    # the spin-axis footprint sits at the nutation angle from H
    fp = column("/pointing/footprint/now", "Points2D:positions")
    np.testing.assert_allclose(np.hypot(fp[:, 0], fp[:, 1]), traj["nutation_deg"], atol=1e-6)
    assert abs(np.mean(traj["nutation_deg"]) - np.degrees(rigid_nutation_angle(case))) < 0.05


def test_properties(short, case):
    props = rec.read_properties(short[0])
    c = props["case"]
    for k in ("A", "C", "I_r", "K_y", "L", "Ix", "Iy", "Iz", "epsilon", "omega_s0", "alpha0",
              "alpha_dot0"):
        assert c[k] == getattr(case, k)
    assert c["omega0"] == list(case.omega0) and c["name"] == "paper_eq63"
    b = barred(case)
    assert c["gamma"] == b.gamma and c["omega_z_prime"] == b.omega_z_prime
    assert props["barred"]["gamma"] == pytest.approx(0.297121, abs=1e-6)
    assert props["barred"]["wx0"] == pytest.approx(0.598205, abs=1e-6)
    assert props["integrator"] == PROPS["integrator"]
    assert props["code"] == PROPS["code"]
    assert props["software"]["rerun_sdk"] == "0.41.0"


def test_blueprint_and_recording_ids(short):
    reader = RrdReader(short[0])
    (recording,) = reader.recordings()
    (bp,) = reader.blueprints()
    assert recording.application_id == bp.application_id == "dualspin"
    assert recording.recording_id.startswith("paper_eq63-")


def test_deterministic_and_atomic(short, case, tmp_path):
    path, traj, overlays = short
    again = rec.write_recording(tmp_path / "again.rrd", case, traj, overlays=overlays,
                                properties=PROPS)
    summary = RrdReader(path).stream().collect().summary()
    assert RrdReader(again).stream().collect().summary() == summary
    assert RrdReader(again).recordings()[0].recording_id == RrdReader(path).recordings()[0] \
        .recording_id
    assert sorted(p.name for p in tmp_path.iterdir()) == ["again.rrd"]  # no temp files left


def test_interrupted_write_leaves_no_file(short, case, tmp_path, monkeypatch):
    _, traj, _ = short
    target = tmp_path / "x.rrd"
    target.write_text("previous")

    def boom(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(writer, "log_segment", boom)
    with pytest.raises(KeyboardInterrupt):
        rec.write_recording(target, case, traj)
    assert target.read_text() == "previous"
    assert [p.name for p in tmp_path.iterdir()] == ["x.rrd"]


def test_without_3d_and_without_pointing_columns(short, case, tmp_path):
    _, traj, _ = short
    plain = traj.drop(columns=["q_x", "q_y", "q_z", "q_w", "nutation_deg", "pointing_deg"])
    path = rec.write_recording(tmp_path / "plain.rrd", case, plain, with_3d=False)
    paths = set(RrdReader(path).stream().collect().schema().entity_paths())
    assert not any(p.startswith(("/world", "/error", "/pointing/footprint")) for p in paths)
    np.testing.assert_allclose(series(path, "pointing/nutation_deg")[1], traj["nutation_deg"],
                               atol=1e-12, rtol=0)


def test_bad_inputs(short, case, tmp_path):
    _, traj, overlays = short
    out = tmp_path / "bad.rrd"
    with pytest.raises(ParameterError, match="q_x"):
        rec.write_recording(out, case, traj.drop(columns="q_x"))
    shifted = {"kbm_derived": overlays["kbm_derived"].assign(tau=lambda d: d.tau + 0.25)}
    with pytest.raises(ParameterError, match="overlays.kbm_derived.tau"):
        rec.write_recording(out, case, traj, overlays=shifted)
    with pytest.raises(ParameterError, match="overlays.kbm_derived"):
        rec.write_recording(out, case, traj, overlays={"kbm_derived": overlays["kbm_derived"]
                                                        .drop(columns="alpha_bar")})
    with pytest.raises(ParameterError, match="overlays.Bad Name"):
        rec.write_recording(out, case, traj, overlays={"Bad Name": overlays["kbm_derived"]})
    with pytest.raises(ParameterError, match="properties.code.digest"):
        rec.write_recording(out, case, traj, properties={"code": {"digest": None}})
    with pytest.raises(ParameterError, match="traj.omega_x"):
        rec.write_recording(out, case, traj.assign(omega_x=np.nan))
    assert not out.exists()
    with pytest.raises(DualspinError, match="no scalar series"):
        rec.read_scalar_series(short[0], "/omega_bar/w/numerical")


def test_view_without_display(short, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(viewer.sys, "platform", "linux")
    with pytest.raises(DualspinError, match="--web-viewer"):
        rec.view(short[0])
    with pytest.raises(ParameterError, match="no such recording"):
        rec.view(short[0].with_name("missing.rrd"))


def test_long_recording_size_and_time(case, tmp_path):
    traj = add_pointing_columns(simulate_tau(case, 2000.0, 0.5, attitude=True), case)
    base = traj[["tau", *BARRED]]
    overlays = {name: base + 1e-3 * k for k, name in enumerate(
        ("kbm_derived", "kbm_printed", "kbm_improved", "unperturbed"))}
    for df in overlays.values():
        df["tau"] = traj["tau"]
    t0 = time.perf_counter()
    path = rec.write_recording(tmp_path / "long.rrd", case, traj, overlays=overlays,
                               properties=PROPS)
    elapsed = time.perf_counter() - t0
    size = path.stat().st_size
    print(f"\n2000-tau recording: {len(traj)} samples, 4 overlays, 3-D: "
          f"{size / 2**20:.2f} MiB written in {elapsed:.3f} s")
    assert size < 10 * 2**20
    np.testing.assert_allclose(series(path, "omega_bar/x/kbm_improved")[1],
                               traj["wx_bar"] + 2e-3, atol=1e-12, rtol=0)
