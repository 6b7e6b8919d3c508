"""Verdict gain measures on hand-made ensemble summaries (the full verdict runs in tests/test_blind.py)."""

from types import SimpleNamespace

import numpy as np
import pytest

from postflight.features import FEATURES
from postflight.reconstruct import FLOORS
from postflight.verdict import observable_gain

CTX = SimpleNamespace(config={"verdict": {"contradiction_sigma": 3.0}})


def _summary(values, std=0.0):
    return {k: (values.get(k, 0.0), std, 8) for k in FEATURES}


def test_observable_gain_reports_each_primary_observable_and_the_score():
    """A rigid-band cause: the 4 Hz level is unchanged, the rigid level moves onto the flight."""
    flight = {k: 0.0 for k in FEATURES}
    flight["rigid_tvc_tail"] = np.log(4.0)
    nominal = _summary({})
    extended = _summary({"rigid_tvc_tail": np.log(4.0) + 0.05})
    g = observable_gain(CTX, flight, nominal, extended)
    assert g["observables"]["a4"] == {"feature": "a4_est", "nominal_log_misfit": 0.0, "extended_log_misfit": 0.0}
    rig = g["observables"]["rigid"]
    assert rig["nominal_log_misfit"] == pytest.approx(-np.log(4.0))
    assert rig["extended_log_misfit"] == pytest.approx(0.05)
    # capped chi-square: the nominal leaves the rigid level at z = log 4 / floor (capped at 25)
    z = np.log(4.0) / FLOORS["rigid_tvc_tail"]
    assert g["misfit_score_nominal"] == pytest.approx(min(z * z, 25.0))
    assert g["misfit_score_extended"] == pytest.approx((0.05 / FLOORS["rigid_tvc_tail"]) ** 2)


def test_observable_gain_skips_features_missing_on_either_side():
    flight = {k: 0.0 for k in FEATURES}
    nominal = _summary({})
    extended = _summary({"tvc_ins_phase": 90.0})
    extended["f1_ratio"] = (np.nan, 0.0, 0)  # not identified on the extended run
    g = observable_gain(CTX, flight, nominal, extended)
    assert g["misfit_score_nominal"] == 0.0
    assert g["misfit_score_extended"] == pytest.approx(25.0)  # the phase, capped; f1_ratio not counted
