"""A flight without LINS is analysed with what it has: the LINS features are unavailable, not a failure.

The VV01 demo flight (the session's ``vv01_level1``, synthesised and decoded once) is given to a
level-1 mission with its ``lins`` group dropped, and the analysis chain runs on it in Python as the
workflow's rules do (:func:`postflight.stages.pipeline.run_analysis`: ingest, trajectory, modes,
reconstruction, every hypothesis, verdict; tiny grids and ensembles), then the spectra stage and the
report. The same flight with LINS must give the same value for every feature that does not need
LINS, and the simulated ensembles keep computing every feature.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr

from helpers.flights import ROOT

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")

# tiny settings: 3 grid values x 2 members per hypothesis, 2 members, 4 reference members (about 30 s)
TINY = {"hypotheses": {h: {"bounds": b, "grid": 3, "ensemble": 2} for h, b in {
    "delay": [0.0, 0.10], "modal_shape": [1.0, 5.0], "modal_frequency": [0.75, 1.5], "modal_damping": [0.0, 0.008],
    "backlash": [0.0, 0.6], "aeroelastic_wind": [0.0, 4.0]}.items()}, "verdict": {"reference_members": 4}}
MEMBERS = 2
UNAVAILABLE = {"a4_lins": "unavailable (no LINS)", "ins_lins_ratio": "unavailable (no LINS)"}


def _mission_without_lins(tmp, vv01_level1):
    """A VV01 level-1 mission whose file is the demo flight without its ``lins`` group."""
    from postflight.flightdata.level1 import read_level1, read_quality, write_level1

    groups = read_level1(vv01_level1["level1"])
    del groups["lins"]
    given = write_level1(groups, read_quality(vv01_level1["level1"]), tmp / "given_level1.nc",
                         source="tests: the VV01 demo flight with its lins group dropped")
    text = (ROOT / "config/missions/VV01.yaml").read_text().replace("../../resources", str(ROOT / "resources"))
    text = text.replace("scenario: ../scenarios/VV01.yaml", f"level1: {given}\nsounding: {vv01_level1['sounding']}")
    mission = tmp / "VV01.yaml"
    mission.write_text(text)
    return mission


@pytest.fixture(scope="module")
def no_lins(vv01_level1, tmp_path_factory):
    """The analysis chain, the spectra stage and the report on the flight without LINS."""
    import yaml

    from postflight import cli
    from postflight.reporting.report_content import build
    from postflight.stages.pipeline import run_analysis
    from postflight.stages.spectra import stage_spectra

    tmp = tmp_path_factory.mktemp("no_lins")
    mission = _mission_without_lins(tmp, vv01_level1)
    w = tmp / "VV01"
    verdict = run_analysis(mission, None, w, config_path=ROOT / "config/config.yaml", overrides=TINY, members=MEMBERS)
    cfg = yaml.safe_load((w / "config.yaml").read_text())
    spectra = stage_spectra(mission, w / "level1.nc", w / "spectra.nc", modes_path=w / "modes.nc",
                            figure_dir=w / "figures", config=cfg)
    assert cli.main(["modes", str(mission), "--level1", str(w / "level1.nc"), "--config", str(w / "config.yaml"),
                     "--out", str(tmp / "modes_stage.nc"), "--figure-dir", str(w / "figures")]) == 0  # acc only
    assert cli.main(["reconstruct-wind", str(mission), "--level1", str(w / "level1.nc"), "--trajectory",
                     str(w / "trajectory.nc"), "--sounding", str(w / "sounding.dat"),
                     "--out", str(w / "wind_reconstruction.nc")]) == 0  # gnc only
    report = build(mission, w, w / "report.html", config_path=w / "config.yaml")
    return {"mission": mission, "dir": w, "verdict": verdict, "spectra": spectra, "report": report}


def test_ingest_validates_and_records_the_absent_group(no_lins):
    from postflight.flightdata.level1 import read_level1

    w = no_lins["dir"]
    assert set(read_level1(w / "level1.nc")) == {"gnc", "acc"}
    q = json.loads((w / "decode_quality.json").read_text())
    assert q["absent_groups"] == ["lins"]


def test_the_lins_features_are_unavailable_and_named_so(no_lins):
    w = no_lins["dir"]
    disc = json.loads((w / "discrepancy.json").read_text())
    assert disc["unavailable"] == UNAVAILABLE
    with xr.open_dataset(w / "reconstruction.nc") as r:
        assert json.loads(r.attrs["unavailable_features"]) == UNAVAILABLE
    for k in UNAVAILABLE:
        assert math.isnan(disc["flight"][k])
        assert math.isfinite(disc["nominal"][k][0]) and disc["nominal"][k][2] == MEMBERS  # the ensembles compute it
    v = json.loads((w / "verdict.json").read_text())
    assert v["outcome"] in ("nothing_to_explain", "explained", "unexplained")
    inf = v["inference"]
    assert inf["unavailable"] == UNAVAILABLE
    assert not set(UNAVAILABLE) & set(inf["features"])
    assert not set(UNAVAILABLE) & set(v["ppc"]["features"]) and v["ppc"]["dof"] == len(inf["features"])
    assert any("a4_lins unavailable (no LINS)" in n and "runs over the" in n for n in inf["notes"])
    assert all(math.isfinite(p) for p in v["posterior"].values())
    assert abs(sum(v["posterior"].values()) - 1.0) < 1e-9


def test_spectra_figures_and_report_drop_the_lins_parts(no_lins):
    sp, w = no_lins["spectra"], no_lins["dir"]
    assert not {"psd_lins", "band_lins", "ratio"} & set(sp)
    assert not any(k.startswith("lins_") for k in sp["spectrogram"].data_vars)
    assert all(ds.attrs["absent_groups"] == "lins" for ds in sp.values())
    assert set(sp["bursts"]["sensor"].values) <= {"ins"}
    for fig in ("band_4hz", "spectrogram", "tvc_check", "modes", "stabilisation"):
        assert (w / "figures" / f"{fig}.png").stat().st_size > 10_000, fig
    html = no_lins["report"].read_text()
    assert "Traceback" not in html
    assert "INS/LINS first-mode amplitude ratio: unavailable (no LINS" in html
    assert "wind_reconstruction.nc not found" not in html and "modes.png not found" not in html
    assert html.count("unavailable (no LINS)") >= 4  # the feature table (2), the notes, the verdict section


def test_the_same_flight_with_lins_gives_the_same_other_features(no_lins, vv01_level1, tmp_path):
    """Every feature that does not need LINS is the same number with and without it; the ensembles are the same."""
    from postflight.diagnosis.catalogue import FEATURES
    from postflight.diagnosis.reconstruct import AnalysisContext, reconstruct

    w = no_lins["dir"]
    args = (str(w / "trajectory.nc"), str(w / "sounding.dat"), str(w / "modes.nc"), str(w / "config.yaml"))
    with_lins = AnalysisContext(str(no_lins["mission"]), str(vv01_level1["level1"]), *args)
    without = AnalysisContext(str(no_lins["mission"]), str(w / "level1.nc"), *args)
    assert with_lins.unavailable == {} and without.unavailable == UNAVAILABLE
    a, b = with_lins.flight_summary(), without.flight_summary()
    for k, spec in FEATURES.items():
        if spec.needs:
            assert math.isfinite(a[k]) and math.isnan(b[k]), k
        else:
            assert b[k] == a[k], (k, a[k], b[k])  # bit for bit
    np.testing.assert_array_equal(with_lins.flight["envelope_est"], without.flight["envelope_est"])
    s = reconstruct(with_lins, tmp_path / "reconstruction.nc", tmp_path / "discrepancy.json", n_members=MEMBERS)
    assert "unavailable" not in s
    disc = json.loads((w / "discrepancy.json").read_text())
    assert json.loads(json.dumps(s["nominal"])) == disc["nominal"]
    assert s["discrepancy"] == disc["discrepancy"]
