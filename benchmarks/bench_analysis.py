"""Benchmark of the per-analysis hot spots that a campaign job repeats, each against its baseline in this process.

Run: ``.venv/bin/python benchmarks/bench_analysis.py`` (writes benchmarks/bench_analysis.json).

What an analysis repeats hundreds of times (one tuning-campaign analysis builds about 260 coefficient
tables and 1600 first-mode envelopes), measured here with the VV01 mission and its trajectory:

- ``coefficient_table`` for 40 cases of different modifiers: every table computing its mode geometry,
  CNaPhi grid and filter rows (the cache cleared before each call, as before the cache existed) against
  the cached parts;
- the first-mode envelope of 40 LINS records (200 Hz, 116 s) on one frequency track: the baseline
  demodulation written the straightforward way (carrier per call, real and imaginary parts filtered
  one after the other, the band signal formed) against ``spectral.tracked_envelope``; the results are
  compared (identical numbers expected);
- the mission file read with ``yaml.safe_load`` (pure Python) against ``config.load_yaml`` (libyaml);
- a fresh interpreter importing the simulator (``postflight.simulation.simulate``) and python-control, as
  every simulating job did, against the simulator alone, which no longer pulls python-control in.

Ratios are baseline time over optimised time (the median of repeats); above 1 is faster.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import xarray as xr
import yaml
from scipy import signal

from postflight.analysis import spectral
from postflight.config import load_yaml
from postflight.vehicle.atmosphere import Atmosphere
from postflight.provenance import write_json
from postflight.vehicle import dynamics
from postflight.vehicle.dynamics import Modifiers, coefficient_table
from postflight.vehicle.flight_software import flight_software
from postflight.vehicle.mission import load_mission
from postflight.vehicle.trajectory import compute_trajectory

ROOT = Path(__file__).resolve().parents[1]
MISSION = ROOT / "config" / "missions" / "VV01.yaml"
N = 40
REPEATS = 3


def _timed(fn):
    out = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return statistics.median(out)


def _baseline_envelope(t, x, fs, fc, bandwidth):
    phase = 2 * np.pi * np.concatenate([[0.0], np.cumsum(0.5 * (fc[1:] + fc[:-1]) * np.diff(t))])
    rot = np.exp(-1j * phase)
    sos = signal.butter(4, 0.5 * bandwidth, "lowpass", fs=fs, output="sos")
    pad = 3 * (2 * len(sos) + 1)
    z = signal.sosfiltfilt(sos, x * rot.real, padlen=pad) + 1j * signal.sosfiltfilt(sos, x * rot.imag, padlen=pad)
    _band = np.real(2 * z * np.exp(1j * phase))
    return 2 * np.abs(z)


def _import_time(module: str) -> float:
    code = f"import time; t = time.perf_counter(); import {module}; print(time.perf_counter() - t)"
    runs = [float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout)
            for _ in range(REPEATS)]
    return statistics.median(runs)


def main() -> int:
    mission = load_mission(MISSION)
    traj = compute_trajectory(mission, Atmosphere(mission.spec["atmosphere"]["model"]))
    ctrl = flight_software(mission)
    times = np.arange(0.0, mission.q("trajectory", "end_time") + 0.2, 0.1)
    rng = np.random.default_rng(1)
    mods = [Modifiers(thrust=1 + 0.01 * rng.standard_normal(), mass=1 + 0.005 * rng.standard_normal(),
                      cna=1 + 0.05 * rng.standard_normal(), freq=(1 + 0.05 * rng.standard_normal(), 1.0, 1.0))
            for _ in range(N)]

    def cold():
        for m in mods:
            dynamics._FIXED_CACHE.clear()
            coefficient_table(mission, traj, times, ctrl, m)

    def warm():
        for m in mods:
            coefficient_table(mission, traj, times, ctrl, m)

    dynamics._FIXED_CACHE.clear()
    same_table = all(np.array_equal(coefficient_table(mission, traj, times, ctrl, m),
                                    (dynamics._FIXED_CACHE.clear(), coefficient_table(mission, traj, times, ctrl, m))[1])
                     for m in mods[:3])
    t_cold, t_warm = _timed(cold), _timed(warm)

    fs = 200.0
    t = np.arange(0.0, 116.0, 1.0 / fs)
    fc = np.asarray(mission.modal_frequency(t))[:, 0]
    xs = [rng.standard_normal(t.size) * 1e-3 for _ in range(N)]
    base_env = [_baseline_envelope(t, x, fs, fc, 1.2) for x in xs]
    new_env = [spectral.tracked_envelope(t, x, fs, fc, 1.2) for x in xs]
    same_env = all(np.array_equal(a, b) for a, b in zip(base_env, new_env))
    t_env_base = _timed(lambda: [_baseline_envelope(t, x, fs, fc, 1.2) for x in xs])
    t_env_new = _timed(lambda: [spectral.tracked_envelope(t, x, fs, fc, 1.2) for x in xs])

    text = MISSION.read_text()
    t_yaml_py = _timed(lambda: [yaml.safe_load(text) for _ in range(10)])
    t_yaml_c = _timed(lambda: [load_yaml(MISSION) for _ in range(10)])
    same_yaml = yaml.safe_load(text) == load_yaml(MISSION)

    t_sim = _import_time("postflight.simulation.simulate")
    t_both = _import_time("postflight.simulation.simulate, control")
    pulls_control = subprocess.run(
        [sys.executable, "-c", "import sys, postflight.simulation.simulate; print('control' in sys.modules)"],
        capture_output=True, text=True, check=True).stdout.strip() == "True"

    res = {
        "coefficient_table_ratio": t_cold / t_warm,
        "coefficient_table_ms": {"baseline": 1e3 * t_cold / N, "cached": 1e3 * t_warm / N},
        "coefficient_table_identical": bool(same_table),
        "envelope_ratio": t_env_base / t_env_new,
        "envelope_ms": {"baseline": 1e3 * t_env_base / N, "tracked_envelope": 1e3 * t_env_new / N},
        "envelope_identical": bool(same_env),
        "yaml_ratio": t_yaml_py / t_yaml_c,
        "yaml_ms": {"safe_load": 1e2 * t_yaml_py, "load_yaml": 1e2 * t_yaml_c},
        "yaml_identical": bool(same_yaml),
        "import_ratio": t_both / t_sim,
        "import_s": {"simulator and python-control (before)": t_both, "simulator (now)": t_sim},
        "simulator_imports_control": pulls_control,
    }
    write_json(res, Path(__file__).with_suffix(".json"))
    for k, v in res.items():
        print(f"{k}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
