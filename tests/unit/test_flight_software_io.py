"""The flight software as data or as a plugin: exported, read back, the same law bit for bit."""

from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from postflight import cli
from postflight.errors import MissionError
from postflight.vehicle import flight_software_io as fio
from postflight.vehicle.flight_software import flight_software
from postflight.vehicle.mission import load_mission

ROOT = Path(__file__).resolve().parents[2]
MISSION = ROOT / "config" / "missions" / "VV01.yaml"


def _mission_with(tmp_path, entry) -> Path:
    spec = yaml.safe_load(MISSION.read_text())
    for key, rel in spec["vehicle"]["files"].items():
        spec["vehicle"]["files"][key] = str((MISSION.parent / rel).resolve())
    spec["telemetry"] = {k: str((MISSION.parent / v).resolve()) for k, v in spec["telemetry"].items()}
    spec["control"]["flight_software"] = entry
    p = tmp_path / "VV01.yaml"
    p.write_text(yaml.safe_dump(spec, sort_keys=False))
    return p


def _same(a, b):
    for f in ("dt", "rate_cutoff", "aa_cutoff", "avionics_delay"):
        assert getattr(a, f) == getattr(b, f), f
    for f in ("schedule_v", "kp", "kd", "kz", "ki"):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f
    assert a.bending == b.bending


def test_exported_and_read_back_the_law_and_its_stability_are_identical(tmp_path):
    from postflight.analysis.stability import stability_analysis
    from postflight.vehicle.atmosphere import Atmosphere
    from postflight.vehicle.trajectory import compute_trajectory

    fsw = tmp_path / "fsw.nc"
    assert cli.main(["export-flight-software", str(MISSION), "--out", str(fsw)]) == 0
    designed = flight_software(load_mission(MISSION))
    given_mission = load_mission(_mission_with(tmp_path, {"file": str(fsw)}))
    given = flight_software(given_mission)
    _same(designed, given)
    m = load_mission(MISSION)
    traj = compute_trajectory(m, Atmosphere("tropical"))
    times = [30.0, 70.0]
    a = stability_analysis(m, traj, times, nichols_frequency=np.linspace(0.05, 12.0, 200))
    b = stability_analysis(given_mission, traj, times, nichols_frequency=np.linspace(0.05, 12.0, 200))
    xr.testing.assert_identical(a, b)


def test_a_bad_flight_software_file_is_named(tmp_path):
    fsw = tmp_path / "fsw.nc"
    fio.write_flight_software(flight_software(load_mission(MISSION)), fsw)
    with xr.open_dataset(fsw) as d:
        d = d.load()
    d["kd"].attrs["units"] = "ms"
    d.to_netcdf(tmp_path / "bad.nc")
    with pytest.raises(MissionError, match=r"bad.nc: variable kd has units 'ms', expected 's'"):
        fio.read_flight_software(tmp_path / "bad.nc")
    d["kd"].attrs["units"] = "s"
    d = d.drop_vars("kz")
    d.to_netcdf(tmp_path / "bad2.nc")
    with pytest.raises(MissionError, match=r"bad2.nc: no variable 'kz'"):
        fio.read_flight_software(tmp_path / "bad2.nc")
    with pytest.raises(MissionError, match="control.flight_software.file: file not found"):
        flight_software(load_mission(_mission_with(tmp_path, {"file": "nowhere.nc"})))


def test_a_plugin_gives_the_law(tmp_path, monkeypatch):
    from importlib import metadata

    designed = flight_software(load_mission(MISSION))

    class _EP:
        name = "testlv"

        @staticmethod
        def load():
            return lambda mission: designed

    def eps(group=None):
        return [_EP()] if group == fio.ENTRY_POINT_GROUP else []

    monkeypatch.setattr(metadata, "entry_points", eps)
    m = load_mission(_mission_with(tmp_path, {"plugin": "testlv"}))
    assert flight_software(m) is designed
    with pytest.raises(MissionError, match=r"no entry point 'other' in group postflight.flight_software \(installed: "
                                           r"testlv\)"):
        flight_software(load_mission(_mission_with(tmp_path, {"plugin": "other"})))


def test_a_law_that_disagrees_with_the_mission_is_refused_and_parameters_are_read_by_label(tmp_path):
    fsw = tmp_path / "fsw.nc"
    law = flight_software(load_mission(MISSION))
    fio.write_flight_software(law, fsw)
    with xr.open_dataset(fsw) as d:
        d = d.load()
    d.isel(bending_parameter=slice(None, None, -1)).to_netcdf(tmp_path / "reversed.nc")  # same law, other order
    assert fio.read_flight_software(tmp_path / "reversed.nc").bending == law.bending
    d["sample_period"] = d["sample_period"] * 2
    d.to_netcdf(tmp_path / "slow.nc")
    with pytest.raises(MissionError, match=r"the law's sample period \(s\) is 0.08, the mission's "
                                           r"control.sample_rate gives 0.04"):
        flight_software(load_mission(_mission_with(tmp_path, {"file": str(tmp_path / "slow.nc")})))
