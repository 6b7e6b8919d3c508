"""Level-1 NetCDF: write from decoded telemetry, read back exactly, schema errors."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr
from numpy.testing import assert_array_equal

from postflight.flightdata import level1

from postflight.flightdata import telemetry as tm
from postflight.errors import Level1Error

from test_telemetry import as_array, flight, small_meta

META = small_meta()


@pytest.fixture(scope="module")
def decoded(tmp_path_factory):
    d = tmp_path_factory.mktemp("raw")
    ch = flight(META, 2.0, seed=4)
    tm.write_telemetry(d, META, ch, faults={"drop": 0.05, "bitflip": 0.05}, rng=np.random.default_rng(4))
    groups, q = tm.decode_directory(d)
    return ch, groups, q


def write(groups, q, path, **kw):
    return level1.write_level1(groups, q, path, **kw)


def test_write_read_round_trip(tmp_path, decoded):
    ch, groups, q = decoded
    path = write(groups, q, tmp_path / "level1.nc", quality_path=tmp_path / "decode_quality.json")
    lv = level1.read_level1(path)
    assert set(lv) == {"gnc", "lins", "acc"}
    for name in ("gnc", "lins"):
        assert_array_equal(as_array(lv[name], META, name), as_array(groups[name], META, name))
        assert_array_equal(lv[name]["time"].values, groups[name]["time"].values)
    acc = lv["acc"]
    assert acc["acc_pitch"].dims == ("time", "station")
    assert_array_equal(acc["station"].values, [3.0, 22.0])
    assert acc["station"].attrs["units"] == "m"
    for k in (1, 2):
        assert_array_equal(acc["acc_pitch"].values[:, k - 1], groups["acc"][f"acc_pitch_{k}"].values)
        assert_array_equal(acc["acc_yaw"].values[:, k - 1], groups["acc"][f"acc_yaw_{k}"].values)
    for g in lv.values():
        for v in g.variables.values():
            assert "units" in v.attrs and "long_name" in v.attrs
    assert lv["lins"]["rate_pitch"].attrs["units"] == "degree/s"
    assert level1.read_quality(path) == json.loads(json.dumps(q))
    assert json.loads((tmp_path / "decode_quality.json").read_text()) == json.loads(json.dumps(q))
    with xr.open_dataset(path) as root:
        assert root.attrs["Conventions"] == "CF-1.10"
        assert root.attrs["liftoff_utc"] == "2012-02-13T10:00:00Z"
    # lost frames are NaN in level-1 too
    assert np.isnan(as_array(lv["lins"], META, "lins")).any()


def _good(decoded):
    _, groups, _ = decoded
    return {k: v.copy(deep=True) for k, v in level1.to_level1(groups).items()}


def _write_raw(groups, path):
    xr.Dataset().to_netcdf(path, mode="w")
    for g, ds in groups.items():
        ds.to_netcdf(path, mode="a", group=g)


@pytest.mark.parametrize("mutate, message", [
    (lambda g: g.pop("acc"), "missing group 'acc'"),
    (lambda g: g.__setitem__("gnc", g["gnc"].drop_vars("tvc_yaw_cmd")), "group gnc: missing variable 'tvc_yaw_cmd'"),
    (lambda g: g["lins"]["rate_roll"].attrs.pop("units"), "group lins: variable rate_roll has no 'units'"),
    (lambda g: g["lins"]["rate_roll"].attrs.__setitem__("units", "rad/s"), "rate_roll has units 'rad/s', expected 'degree/s'"),
    (lambda g: g.__setitem__("lins", g["lins"].assign_coords(time=g["lins"]["time"].values[::-1].copy()).pipe(
        lambda d: d.assign_coords(time=d["time"].assign_attrs(units="s")))), "group lins: time is not strictly increasing at index 1"),
    (lambda g: g["acc"]["station"].attrs.__setitem__("units", "mm"), "coordinate station has units 'mm'"),
])
def test_schema_errors_on_read(tmp_path, decoded, mutate, message):
    groups = _good(decoded)
    mutate(groups)
    path = tmp_path / "bad.nc"
    _write_raw(groups, path)
    with pytest.raises(Level1Error, match=rf"bad\.nc: .*{message.replace('(', '.').replace(')', '.')}"):
        level1.read_level1(path)


def test_write_refuses_invalid(tmp_path, decoded):
    groups = _good(decoded)
    groups["gnc"] = groups["gnc"].drop_vars("nav_velocity")
    with pytest.raises(Level1Error, match="missing variable 'nav_velocity'"):
        write(groups, {}, tmp_path / "x.nc")


def test_read_errors(tmp_path):
    with pytest.raises(Level1Error, match="file not found"):
        level1.read_level1(tmp_path / "none.nc")
    (tmp_path / "text.nc").write_text("not netcdf")
    with pytest.raises(Level1Error, match="not a readable NetCDF-4 file"):
        level1.read_level1(tmp_path / "text.nc")


def test_lins_is_optional_and_its_absence_is_recorded(tmp_path, decoded):
    """A flight without LINS validates, reads back without the group, and says so twice (attribute, quality)."""
    groups = _good(decoded)
    lins = groups.pop("lins")
    assert level1.validate_level1(groups) is groups
    assert level1.absent_groups(groups) == ("lins",)
    path = write(groups, {"source": "test"}, tmp_path / "nolins.nc", quality_path=tmp_path / "q.json")
    lv = level1.read_level1(path)
    assert set(lv) == {"gnc", "acc"}
    assert level1.absent_groups(lv) == ("lins",)
    with xr.open_dataset(path) as root:
        assert root.attrs["absent_groups"] == "lins"
        assert root.attrs["groups"] == "gnc acc"
    assert level1.read_quality(path) == {"source": "test", "absent_groups": ["lins"]}
    assert json.loads((tmp_path / "q.json").read_text())["absent_groups"] == ["lins"]
    # a LINS group that is there is still checked
    bad = {**groups, "lins": lins.drop_vars("rate_yaw")}
    with pytest.raises(Level1Error, match="group lins: missing variable 'rate_yaw'"):
        level1.validate_level1(bad)
    # gnc and acc stay required
    with pytest.raises(Level1Error, match="missing group 'gnc' .required groups gnc, acc; optional lins"):
        level1.validate_level1({"acc": groups["acc"]})
    # a file with every group records nothing absent (the attributes of LINS flights are unchanged)
    full = write(_good(decoded), {}, tmp_path / "full.nc")
    with xr.open_dataset(full) as root:
        assert "absent_groups" not in root.attrs and root.attrs["groups"] == "gnc lins acc"
    assert "absent_groups" not in level1.read_quality(full)
