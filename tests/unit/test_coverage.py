"""Time coverage of decoded channels and the warning against the mission's analysis windows."""

import json
import logging

import numpy as np
import pytest
from numpy.testing import assert_allclose

from helpers.recordings import DURATION, cut_at, drop_frame, write_recording
from postflight.flightdata.coverage import GAP_TOLERANCE_S, channel_coverage, check_windows
from postflight.flightdata.level1 import read_quality
from postflight.stages.decode import analysis_windows, stage_ingest
from postflight.config import load_yaml

WINDOWS = {"diagnosis.feature_window": (15.0, 100.0), "diagnosis.late_window": (75.0, 114.0)}


# ----------------------------------------------------------------------------- kernel
def test_channel_coverage_gaps_analytic():
    t = np.arange(1000) * 0.01  # 0 .. 9.99 s at 100 Hz
    present = np.ones(t.size, bool)
    present[300:350] = False  # 0.5 s hole, 3.00-3.50 s
    present[600:602] = False  # 2 samples: counted, not listed
    c = channel_coverage(t, present, sample_rate=100.0)
    assert c["first_time_s"] == 0.0 and c["last_time_s"] == pytest.approx(9.99)
    assert c["gap_count"] == 2 and c["gap_total_s"] == pytest.approx(0.52)
    assert c["gaps"] == [{"start_s": 3.0, "end_s": 3.5, "duration_s": 0.5}]
    per, warn = check_windows({"x": c}, {"w": (1.0, 12.0)}, source="rec")
    r = per["x"]["w"]
    assert r["uncovered_end_s"] == pytest.approx(2.0) and r["missing_s"] == pytest.approx(0.52)
    assert r["covered_fraction"] == pytest.approx(1 - 2.52 / 11.0)
    assert r["longest_gap_s"] == pytest.approx(0.5)
    assert r["flags"] == ["ends at 10.0 s, window to 12 s", "1 gap > 0.25 s, longest 3.00-3.50 s"]
    assert len(warn) == 1 and warn[0].startswith("rec: channel x: data from 0.00 s to 9.99 s; w (1 to 12 s)")
    # a window the data cover, with only the 2-sample hole inside: no flag
    per, warn = check_windows({"x": c}, {"w": (4.0, 9.0)}, source="rec")
    assert per["x"]["w"]["flags"] == [] and warn == []
    with pytest.raises(ValueError, match="tolerance_s"):
        check_windows({"x": c}, {"w": (4.0, 9.0)}, source="rec", tolerance_s=-1)


def test_many_short_gaps_and_no_data_flagged():
    t = np.arange(10000) * 0.01  # 100 s
    present = np.ones(t.size, bool)
    present[::50] = False  # one sample in 50: 2 % missing, each hole 0.01 s
    c = channel_coverage(t, present, sample_rate=100.0)
    per, warn = check_windows({"x": c}, {"w": (10.0, 90.0)}, source="rec")
    assert per["x"]["w"]["flags"] == ["2.0 % of the window missing in 160 short gaps"]
    empty = channel_coverage(np.zeros(0), np.zeros(0, bool), sample_rate=100.0)
    per, warn = check_windows({"y": empty}, {"w": (10.0, 90.0)}, source="rec")
    assert per["y"]["w"]["flags"] == ["no data"] and "channel y: no data at all" in warn[0]


def test_mission_windows_are_the_time_windows(vv01_mission_path):
    windows, duration = analysis_windows(load_yaml(vv01_mission_path))
    assert windows == WINDOWS  # elastic_band (Hz) and band_reference_time (one time) are not windows
    assert duration == 116.0


# ----------------------------------------------------------------------------- the decode stage
def ingest(tmp_path, raw, mission):
    out = tmp_path / "out"
    q = stage_ingest(mission, out / "level1.nc", out / "decode_quality.json", out / "sounding.dat", telemetry_dir=raw)
    on_disk = json.loads((out / "decode_quality.json").read_text())
    assert on_disk == json.loads(json.dumps(q))
    assert read_quality(out / "level1.nc") == on_disk  # mirrored in level1.nc
    return q


def test_intact_recording_no_warning(tmp_path, vv01_mission_path, caplog):
    write_recording(tmp_path / "raw")
    with caplog.at_level(logging.WARNING):
        q = ingest(tmp_path, tmp_path / "raw", vv01_mission_path)
    assert q["coverage_warnings"] == [] and not [r for r in caplog.records if "coverage" in r.name]
    cov = q["coverage"]
    assert cov["nominal_span_s"] == [0.0, DURATION] and "trajectory.end_time" in cov["nominal_span_from"]
    last = {c: d["last_time_s"] for c, d in cov["channels"].items()}
    assert_allclose([last["gnc"], last["lins"], last["acc"]], [115.96, 115.9975, 115.99])
    for d in cov["channels"].values():
        assert d["first_time_s"] == 0.0 and d["gap_count"] == 0
        assert d["windows"]["diagnosis.feature_window"]["covered_fraction"] == 1.0
        assert d["nominal_covered_fraction"] == pytest.approx(1.0)


def test_single_lost_frame_no_warning(tmp_path, vv01_mission_path, caplog):
    path = write_recording(tmp_path / "raw")
    drop_frame(path, 2, 50.0)  # one LINS frame, 0.1 s
    drop_frame(path, 1, 60.0)  # one GNC frame, 0.2 s
    with caplog.at_level(logging.WARNING):
        q = ingest(tmp_path, tmp_path / "raw", vv01_mission_path)
    assert q["coverage_warnings"] == [] and not [r for r in caplog.records if "coverage" in r.name]
    ch = q["coverage"]["channels"]
    assert q["channels"]["lins"]["lost_frames"] == 1 and q["channels"]["gnc"]["lost_frames"] == 1
    assert ch["lins"]["gaps"] == [{"start_s": 50.0, "end_s": 50.1, "duration_s": 0.1,
                                   "file_before": "telemetry_000.pftm", "file_after": "telemetry_000.pftm"}]
    assert ch["gnc"]["gaps"][0]["duration_s"] == pytest.approx(0.2) and 0.2 < GAP_TOLERANCE_S
    assert ch["lins"]["windows"]["diagnosis.feature_window"]["covered_fraction"] == pytest.approx(1 - 0.1 / 85)


def test_truncated_recording_warns(tmp_path, vv01_mission_path, caplog):
    path = write_recording(tmp_path / "raw")
    cut_at(path, 83.0)  # the data end before 83 s; the cut frame is one CRC failure
    with caplog.at_level(logging.WARNING):
        q = ingest(tmp_path, tmp_path / "raw", vv01_mission_path)
    assert q["stream"]["crc_failures"] == 1
    ch = q["coverage"]["channels"]
    assert_allclose([ch["gnc"]["last_time_s"], ch["lins"]["last_time_s"], ch["acc"]["last_time_s"]],
                    [82.96, 82.9975, 82.99])
    for c in ("gnc", "lins", "acc"):
        fw = ch[c]["windows"]["diagnosis.feature_window"]
        assert fw["covered_fraction"] == pytest.approx(68.0 / 85.0)
        assert fw["uncovered_end_s"] == pytest.approx(17.0)
        assert fw["flags"] == ["ends at 83.0 s, window to 100 s"]
        assert ch[c]["windows"]["diagnosis.late_window"]["covered_fraction"] == pytest.approx(8.0 / 39.0)
    assert len(q["coverage_warnings"]) == 6  # 3 channels x 2 windows
    w = [m for m in q["coverage_warnings"] if "channel lins" in m and "feature_window" in m]
    assert w == [f"{tmp_path / 'raw'}: channel lins: data from 0.00 s to 83.00 s, last frame in telemetry_000.pftm; "
                 "diagnosis.feature_window (15 to 100 s): ends at 83.0 s, window to 100 s "
                 "(80.0 % of the window covered)"]
    logged = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert w[0] in logged
    # the data that are there are kept as they are
    assert q["channels"]["lins"]["samples"] == 83 * 400 and q["channels"]["lins"]["lost_frames"] == 0
