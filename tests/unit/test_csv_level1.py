"""``postflight level1 from-csv``: one CSV per channel group to level-1 NetCDF, every problem named."""

import numpy as np
import pytest

from postflight import cli
from postflight.errors import Level1Error
from postflight.flightdata.csv_level1 import read_csv_directory
from postflight.flightdata.level1 import SCHEMA, read_level1

STATIONS = [3.0, 7.5, 12.8, 17.5]


def _write(d, *, drop=None, unit=None, bad_cell=False, gap=True):
    rng = np.random.default_rng(3)
    truth = {}
    for g, fs in (("gnc", 25.0), ("lins", 100.0), ("acc", 100.0)):
        t = np.arange(0.0, 20.0, 1.0 / fs)
        if g == "acc":
            cols = [f"acc_{p}@{s:g}" for p in ("pitch", "yaw") for s in STATIONS]
            units = ["m/s2"] * len(cols)
        else:
            cols = list(SCHEMA[g])
            units = [SCHEMA[g][c][1] for c in cols]
        x = rng.standard_normal((t.size, len(cols)))
        truth[g] = (t, cols, x)
        header = ["time [s]"] + [f"{c} [{unit[1] if unit and c == unit[0] else u}]" for c, u in zip(cols, units)]
        keep = [j for j, c in enumerate(cols) if c != drop]
        lines = [",".join([header[0]] + [header[j + 1] for j in keep])]
        for i in range(t.size):
            cells = [f"{t[i]:.6f}"] + [f"{x[i, j]:.9g}" for j in keep]
            if gap and g == "lins" and 500 <= i < 510:
                cells[1:] = [""] * (len(cells) - 1)
            if bad_cell and g == "gnc" and i == 7:
                cells[2] = "1.2.3"
            lines.append(",".join(cells))
        (d / f"{g}.csv").write_text("\n".join(lines) + "\n")
    return truth


def test_csv_groups_become_level1_with_gaps_kept_and_counted(tmp_path):
    truth = _write(tmp_path)
    out = tmp_path / "level1.nc"
    assert cli.main(["level1", "from-csv", str(tmp_path), "--out", str(out)]) == 0
    lv = read_level1(out)
    for g, (t, cols, x) in truth.items():
        np.testing.assert_allclose(lv[g]["time"].values, t, atol=1e-6)
        if g == "acc":
            np.testing.assert_array_equal(lv[g]["station"].values, STATIONS)
            np.testing.assert_allclose(lv[g]["acc_yaw"].values, x[:, 4:], rtol=1e-8)
        else:
            for j, c in enumerate(cols):
                v = lv[g][c].values
                if g == "lins":
                    assert np.all(np.isnan(v[500:510]))        # the gap is kept as NaN, not filled
                    v, ref = np.delete(v, range(500, 510)), np.delete(x[:, j], range(500, 510))
                else:
                    ref = x[:, j]
                np.testing.assert_allclose(v, ref, rtol=1e-8)
    _, q = read_csv_directory(tmp_path)
    assert q["channels"]["lins"] == {"samples": 2000, "missing_samples": 30}
    assert q["channels"]["gnc"]["missing_samples"] == 0


@pytest.mark.parametrize("kwargs, message", [
    ({"drop": "tvc_pitch_cmd"}, r"gnc.csv: missing column 'tvc_pitch_cmd \[degree\]' \(level-1 group gnc"),
    ({"unit": ("nav_velocity", "km/h")}, r"gnc.csv: column nav_velocity has unit 'km/h', expected 'm/s'"),
    ({"bad_cell": True}, r"gnc.csv: line 9, column ins_q1: '1.2.3' is not a number"),
])
def test_each_bad_input_is_named(tmp_path, kwargs, message):
    _write(tmp_path, **kwargs)
    with pytest.raises(Level1Error, match=message):
        read_csv_directory(tmp_path)
    assert cli.main(["level1", "from-csv", str(tmp_path), "--out", str(tmp_path / "x.nc")]) == 2


def test_a_missing_group_file_is_named(tmp_path):
    _write(tmp_path)
    (tmp_path / "acc.csv").unlink()
    with pytest.raises(Level1Error, match="missing acc.csv"):
        read_csv_directory(tmp_path)


def test_a_flight_without_lins_csv_converts_without_the_group(tmp_path):
    _write(tmp_path)
    (tmp_path / "lins.csv").unlink()
    out = tmp_path / "level1.nc"
    assert cli.main(["level1", "from-csv", str(tmp_path), "--out", str(out)]) == 0
    lv = read_level1(out)
    assert set(lv) == {"gnc", "acc"}
    _, q = read_csv_directory(tmp_path)
    assert set(q["channels"]) == {"gnc", "acc"}
