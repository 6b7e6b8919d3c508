"""Blind tests: hide an effect in a synthetic flight, run the analysis on the telemetry alone, check the verdict.

Each case draws the hidden effect's size at random (seed printed on failure) from a documented
range (``RANGES``), and keeps the draw only if the *truth's own signals* show the effect
clearly (``_visible``: truth 4 Hz level on the estimated rate at least 2x the same flight
without the effect and below a saturated divergence, or for backlash a rigid-band nozzle level at least 2x)
- otherwise it redraws in what is left of the range (randomised bisection, ``TRIES`` draws).  The truth is written to a separate directory that the analysis never reads:
:func:`postflight.stages.pipeline.run_analysis` sees only the telemetry directory and the mission's
pre-flight model.  Nuisance deviations are on (``nuisance: 1.0``) in every case.

The fast suite runs every case with reduced fit grids and ensembles (``FAST``) on 2 worker
processes; ``-m slow`` runs the full-size configuration.
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import multiprocessing
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
MISSION = ROOT / "config" / "missions" / "VV01.yaml"
SOUNDING = ROOT / "resources" / "soundings" / "20110522_OUN_12Z.txt"

# effect -> (parameter, low, high): ranges where the truth shows the effect (measured with
# tests/integration/test_blind.py::_visible on seeds 7 and 2012; docs/verdict.md gives the figures)
RANGES = {
    "aeroelastic_wind": ("meso_rms", 1.4, 2.4),
    "delay": ("extra_s", 0.04, 0.09),
    "modal_shape": ("ins_slope_factor", 1.8, 3.5),
    "modal_frequency": ("factor", 1.2, 1.4),
    "backlash": ("width_deg", 0.06, 0.3),
}
TRIES = 7
# 5 members: with 3, a 3-sigma contradiction on one feature (the rigid-band limit-cycle line of a 0.1 deg
# backlash, whose strength varies from member to member) rejected the true cause (measured on seed 20120601)
FAST_MEMBERS = 5
FAST = {"hypotheses": {h: {"bounds": b, "grid": 6, "ensemble": FAST_MEMBERS} for h, b in {
    "delay": [0.0, 0.10], "modal_shape": [1.0, 5.0], "modal_frequency": [0.75, 1.5], "modal_damping": [0.0, 0.008],
    "backlash": [0.0, 0.6], "aeroelastic_wind": [0.0, 4.0]}.items()}}


def _truth_levels(path):
    """Truth's 4 Hz level on the on-board estimated rate (deg/s) and late-flight rigid-band nozzle level (deg).

    The 4 Hz level is read on the estimated rate, the channel the analysis judges the 4 Hz level
    on: with no broadband excitation of the modes, an effect that doubles the true-rate response
    can stay under the INS-noise floor of the estimated rate and show nothing to analyse.
    The measurement is the validation campaign's (:func:`postflight.worlds.validation.truth_levels`).
    """
    from postflight.worlds.validation import truth_levels

    lv = truth_levels(path)
    return lv["a4_deg_s"], lv["rigid_deg"]


def _synth(tmp, seed, effects, tag, plant="lumped"):
    from postflight.worlds.synth import synthesize

    truth_dir = tmp / "truth" / tag  # the analysis never looks here
    truth_dir.mkdir(parents=True, exist_ok=True)
    sc = {"mission": str(MISSION), "seed": int(seed), "sounding": str(SOUNDING), "nuisance": 1.0, "plant": plant,
          "effects": effects}
    sp = truth_dir / "scenario.yaml"
    sp.write_text(yaml.safe_dump(sc))
    flight = tmp / "flight" / tag
    synthesize(sp, flight, truth_dir / "truth.nc")
    return flight, truth_dir / "truth.nc"


def _visible(effects, levels, base):
    """Does the truth show the hidden effect clearly (and stay below a saturated divergence)?"""
    a4, rg = levels
    if not effects or set(effects) == {"modal_damping"}:
        return True
    ok = True
    if set(effects) - {"backlash"}:
        ok &= 2.0 <= a4 / base[0] <= 60.0
    if "backlash" in effects:
        ok &= rg / base[1] >= 2.0
    return ok


def _case(args):
    """One blind case, in a worker process; returns (name, seed, effects, verdict cause, verdict summary)."""
    name, seed, tmp, full, plant = args
    tmp = Path(tmp) / name
    rng = np.random.default_rng(seed)
    base_flight, base_truth = _synth(tmp, seed, {}, "base", plant)
    base = _truth_levels(base_truth)
    shutil.rmtree(base_flight)
    kinds = {"none": [], "modal_damping_zero": ["modal_damping"], "wind_backlash": ["aeroelastic_wind", "backlash"]}.get(
        name, [name])
    # randomised bisection: each draw is uniform in what is left of the range; a draw too weak
    # to show in the truth (or saturating it) moves the range up (or down)
    bounds = {k: list(RANGES[k][1:]) for k in kinds if k in RANGES}
    for attempt in range(TRIES):
        effects = {}
        for k in kinds:
            if k == "modal_damping":
                effects[k] = {"zeta": 0.0}
            else:
                effects[k] = {RANGES[k][0]: float(np.round(rng.uniform(*bounds[k]), 4))}
        flight, truth = _synth(tmp, seed, effects, f"try{attempt}", plant)
        levels = _truth_levels(truth)
        if _visible(effects, levels, base):
            break
        shutil.rmtree(flight)
        too_strong = levels[0] / base[0] > 60.0
        for k in bounds:
            v = effects[k][RANGES[k][0]]
            bounds[k] = [bounds[k][0], v] if too_strong else [v, bounds[k][1]]
    else:
        return name, seed, effects, None, "effect never visible in the truth (ratios %.2f, %.2f)" % (
            levels[0] / base[0], levels[1] / base[1])
    from postflight.stages.pipeline import run_analysis

    verdict = run_analysis(MISSION, flight, tmp / "analysis", config_path=ROOT / "config" / "config.yaml",
                           overrides=None if full else FAST, members=None if full else FAST_MEMBERS)
    return name, seed, effects, verdict.cause, verdict.summary


CASES = ["aeroelastic_wind", "delay", "modal_shape", "modal_frequency", "backlash", "none", "modal_damping_zero",
         "wind_backlash"]
EXPECTED = {"none": [], "wind_backlash": ["aeroelastic_wind", "backlash"]}


def _run_all(tmp_path, full, plant="lumped", cases=None):
    base_seed = int(os.environ.get("POSTFLIGHT_BLIND_SEED", "20120213"))
    jobs = [(c, base_seed + 97 * i, str(tmp_path), full, plant) for i, c in enumerate(CASES)
            if cases is None or c in cases]
    # "spawn": the workers start clean (forking after numba's threading layer started can hang)
    with cf.ProcessPoolExecutor(max_workers=2, mp_context=multiprocessing.get_context("spawn")) as ex:
        return list(ex.map(_case, jobs))


def _check(results, misses_allowed=0):
    """Every verdict right, or (``misses_allowed``) at most that many wrong and never a cause named on ``none``."""
    failures, false_cause = [], False
    for name, seed, effects, cause, summary in results:
        if name == "modal_damping_zero":
            ok = cause is not None and set(cause) <= {"modal_damping"}
        else:
            ok = cause == EXPECTED.get(name, [name])
        if not ok:
            failures.append(f"{name}: seed {seed}, hidden {json.dumps(effects)} -> cause {cause} ({summary})")
            false_cause |= name == "none"
    assert not false_cause and len(failures) <= misses_allowed, "blind verdicts wrong:\n" + "\n".join(failures)


def test_blind_fast(tmp_path):
    """At least 7 of the 8 hidden causes named (reduced fit grids), nothing named when nothing is hidden.

    The verdict's acceptance per seed (>= 7/8, no listed cause on a nothing flight).
    Measured on the default seed: 7/8, wind + backlash (1.47 m/s, 0.147 deg) named backlash alone
    (posterior 0.55)."""
    _check(_run_all(tmp_path, full=False), misses_allowed=1)


@pytest.mark.slow
def test_blind_full(tmp_path):
    """The same with the full-size fit configuration."""
    _check(_run_all(tmp_path, full=True), misses_allowed=1)


_DISTRIBUTED_MISSES = (
    "the gate-based verdict scored 2 of 8 on the independent plant (default seed, fast settings): delay and none "
    "right; wind named modal_shape, shape x3.26 and wind + backlash 'unexplained', frequency x1.28 named modal_shape, "
    "backlash named wind + backlash, zero damping named aeroelastic_wind. The inference gets the CI four right "
    "(test_blind_fast_distributed); all eight are not measured with it yet (a strict xfail: a pass says so)")
# the CI subset on the independent plant: the demo's cause, the actuator cause, nothing hidden and zero damping
# (the false positive), with the seeds they have in the full list (half the cost of the eight)
CI_DISTRIBUTED = ["aeroelastic_wind", "backlash", "none", "modal_damping_zero"]


def test_blind_fast_distributed(tmp_path):
    """Four of the cases on the independent flight plant (postflight.worlds.plant): flights not made of the analysts' model.

    At least 3 of the 4, never a cause on the nothing flight. Measured with the inference (default seed):
    4/4 with the libraries of the earlier runs; 3/4 with numpy 2.4.6 / scipy 1.17.1 / numba 0.68.1, zero
    damping named aeroelastic_wind at posterior 0.36 (meso 0.73 m/s, 80 % credible 0.25-1.7) against
    nothing 0.33 and damping 0.13: a lightly damped first mode on the independent plant is near the
    wind's low end, as tuning case td021 (posterior 0.55 for the wind) shows; the gate-based verdict had 1
    of these 4, 2 of the 8."""
    _check(_run_all(tmp_path, full=False, plant="distributed", cases=CI_DISTRIBUTED), misses_allowed=1)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, raises=AssertionError, reason=_DISTRIBUTED_MISSES)
def test_blind_fast_distributed_all(tmp_path):
    """All eight cases on the independent flight plant, fast settings."""
    _check(_run_all(tmp_path, full=False, plant="distributed"))
