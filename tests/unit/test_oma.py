"""``postflight oma``: the modal identification on any multichannel record, outside any mission.

Peer case: pyOMA2's example (5-DOF shear frame under white noise, regenerated from its published
parameters in tests/data/pyoma2_example.py; pyOMA2 itself is not installable here, so the check is
against the exact modal frequencies of the same system, which pyOMA2's SSI-cov estimates too).
"""

import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from postflight import cli
from postflight.errors import ConfigError
from postflight.stages.oma import read_record

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "data"))
from pyoma2_example import example_data  # noqa: E402


@pytest.fixture(scope="module")
def peer():
    return example_data()


def _run(args):
    assert cli.main(["oma", *map(str, args)]) == 0


def test_a_csv_record_with_gaps_gives_the_peer_frequencies_within_one_percent(peer, tmp_path, capsys):
    y, _, (fn, _, _) = peer
    y = y.copy()
    y[5000:5300] = np.nan               # a 3 s gap on every channel
    y[20000:20050, 2] = np.nan          # a 0.5 s gap on one channel
    t = np.arange(y.shape[0]) * 0.01
    path = tmp_path / "record.csv"
    header = "time," + ",".join(f"a{i}" for i in range(5))
    np.savetxt(path, np.column_stack([t, y]), delimiter=",", header=header, comments="", fmt="%.9g")
    out = tmp_path / "modes.nc"
    _run([path, "--methods", "ssi", "--band", 0.3, 20, "--lag", 1.2, "--out", out, "--figure", tmp_path / "s.png"])
    assert "1550 missing samples (gaps)" in capsys.readouterr().out
    with xr.open_dataset(out) as d:
        f = d.frequency.sel(algorithm="ssi").values
        assert d.attrs["missing_samples"] == 1550 and d.attrs["fs_hz"] == pytest.approx(100.0)
        assert list(d.channel.values) == [f"a{i}" for i in range(5)]
        assert d.frequency.attrs["units"] == "Hz" and "git_commit" in d.attrs
    np.testing.assert_allclose(f, fn, rtol=0.01)
    assert (tmp_path / "s.png").stat().st_size > 10_000


def test_npy_and_netcdf_records_and_the_complex_exponential_methods(peer, tmp_path):
    y, _, (fn, _, _) = peer
    np.save(tmp_path / "r.npy", y)
    out = tmp_path / "m.nc"
    _run([tmp_path / "r.npy", "--fs", 100, "--methods", "ssi,lsce", "--band", 0.3, 20, "--lag", 1.2, "--out", out])
    with xr.open_dataset(out) as d:
        for alg in ("ssi", "lsce"):
            np.testing.assert_allclose(d.frequency.sel(algorithm=alg).values[:5], fn, rtol=0.01)
        assert d.attrs["ce_lag_step"] == 4        # lags at 25 Hz, about 4 x the 6 Hz top mode
        assert np.all(d.au_cov_frequency.sel(algorithm="ssi").values < 0.01)
    ds = xr.Dataset({f"ch{i}": ("t", y[:, i], {"units": "m s-2"}) for i in range(3)},
                    coords={"t": ("t", np.arange(y.shape[0]) * 0.01, {"units": "s"})})
    ds.to_netcdf(tmp_path / "r.nc")
    yy, fs, names = read_record(tmp_path / "r.nc", channels=["ch0", "ch2"])
    assert fs == pytest.approx(100.0) and names == ["ch0", "ch2"] and yy.shape == (y.shape[0], 2)


def test_a_gap_free_record_is_identified_as_before(peer):
    # the gap-aware correlations reduce to the usual estimator when nothing is missing
    from postflight.analysis import modal

    y = peer[0][:3000]
    a = modal.output_correlations(y, 50)
    yg = y.copy()
    yg[1000, 0] = np.nan
    b = modal.output_correlations(yg, 50, gaps=True)
    assert np.max(np.abs(a - b)) < 0.02 * np.max(np.abs(a))
    with pytest.raises(ValueError, match="contains NaN or inf"):
        modal.output_correlations(yg, 50)


def test_bad_records_get_clear_errors(tmp_path):
    p = tmp_path / "r.csv"
    p.write_text("time,a,b\n0,1,2\n0.01,1,2\n0.03,1,2\n" + "".join(f"{0.03 + 0.01 * k:.2f},1,2\n" for k in range(1, 200)))
    with pytest.raises(ConfigError, match="the time base is not uniform"):
        read_record(p)
    with pytest.raises(ConfigError, match=r"no channel 'c' \(channels: a, b\)"):
        read_record(p, fs=100.0, channels=["c"])
    with pytest.raises(ConfigError, match="unknown record format '.txt'"):
        (tmp_path / "r.txt").write_text("1")
        read_record(tmp_path / "r.txt", fs=1.0)
    np.save(tmp_path / "n.npy", np.zeros((500, 2)))
    with pytest.raises(ConfigError, match="no time column or coordinate: give --fs"):
        read_record(tmp_path / "n.npy")
    assert cli.main(["oma", str(tmp_path / "n.npy"), "--out", str(tmp_path / "o.nc")]) == 2


def test_csv_cells_and_settings_that_cannot_be_used_are_named(tmp_path):
    p = tmp_path / "r.csv"
    lines = [f"{0.01 * k:.2f},{np.sin(k):.6f},{np.cos(k):.6f}" for k in range(400)]
    body = "\n".join(lines) + "\n"
    bad = list(lines)
    bad[10] = "0.10,1.2.3,0.5"
    p.write_text("time [s],a [m/s2],b [m/s2]\n" + "\n".join(bad) + "\n")
    with pytest.raises(ConfigError, match=r"line 12, column a: '1.2.3' is not a number"):
        read_record(p)
    p.write_text("\ufefftime [s],a [m/s2],b [m/s2]\n" + body)           # a BOM, units in brackets
    y, fs, names = read_record(p)
    assert names == ["a", "b"] and fs == pytest.approx(100.0) and y.shape == (400, 2)
    np.save(tmp_path / "s.npy", np.random.default_rng(0).standard_normal((2000, 2)))
    assert cli.main(["oma", str(tmp_path / "s.npy"), "--fs", "100", "--lag", "20", "--out",
                     str(tmp_path / "o.nc")]) == 2
