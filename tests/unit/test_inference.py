"""The verdict's inference (postflight.diagnosis.inference) checked by simulation on a world whose truth is known.

The toy world follows the inference's own assumptions (Gaussian features, ensembles with common
random numbers, flights with the catalogue's floors as extra error), so the posterior probabilities
must be calibrated and the credible intervals must cover the truth at their level: a failure here is
a defect of the inference machinery, not of the flight model.
"""

import numpy as np
import pytest

from postflight.diagnosis import inference as inf
from postflight.diagnosis.catalogue import FEATURES

FEATS = inf.LIKELIHOOD_FEATURES
P = len(FEATS)
J_A4, J_RIGID, J_CENTROID = FEATS.index("a4_est"), FEATS.index("rigid_tvc_tail"), FEATS.index("a4_centroid")
FLOORS = np.array([FEATURES[k].floor for k in FEATS])
SIGMA = np.where(np.array([FEATURES[k].log for k in FEATS]), 0.3, 3.0)  # member scatter per feature
SPEC = {"scatter": {"delay": {"value": 0.005}, "backlash": {"value": [0.0, 0.02]},
                    "modal_frequency": {"value": 0.10}}}
BOUNDS = {"delay": (0.0, 0.1), "backlash": (0.0, 0.6)}
GRID = {h: np.linspace(*BOUNDS[h], 7) for h in BOUNDS}


def _mean(model, theta):
    """True feature means: delay raises the 4 Hz level and moves its centroid late, backlash the rigid level."""
    m = np.zeros(P)
    if model == "delay":
        x = max(theta - 0.005, 0.0) / 0.095
        m[J_A4] += 2.0 * x
        m[J_CENTROID] += 10.0 * x
    elif model == "backlash":
        x = max(theta - 0.02, 0.0) / 0.58
        m[J_RIGID] += 2.0 * x
        m[J_A4] += 0.5 * x
    return m


def _world(rng, n=4, n_ref=40):
    """Ensembles of the three models (members share their noise across models and values: common random
    numbers, as the analysis's do) and an independent reference ensemble of the nothing model."""
    corr = 0.3 * np.ones((P, P)) + 0.7 * np.eye(P)
    corr[J_A4, FEATS.index("a4_lins")] = corr[FEATS.index("a4_lins"), J_A4] = 0.9
    noise = rng.multivariate_normal(np.zeros(P), corr, size=n, method="cholesky") * SIGMA
    ens = {"nothing": inf.Ensemble("nothing", np.zeros(1), (_mean("nothing", 0) + noise)[None])}
    for h, g in GRID.items():
        ens[h] = inf.Ensemble(h, g, np.stack([_mean(h, v) + noise for v in g]))
    ref = inf.Ensemble("reference", np.zeros(1), rng.multivariate_normal(np.zeros(P), corr, size=n_ref, method="cholesky")[None] * SIGMA)
    return ens, corr, ref


def _flight(rng, model, theta, corr):
    """A flight: the true mean, one member's scatter, the floors' error and the excitation level's shift."""
    e = rng.multivariate_normal(np.zeros(P), corr, method="cholesky") * SIGMA + rng.standard_normal(P) * FLOORS
    e += np.isin(FEATS, inf.EXCITATION_FEATURES) * rng.normal(0.0, inf.EXCITATION_LOG_SD)
    return dict(zip(FEATS, _mean(model, theta) + e))


def _draw(rng):
    model = ("nothing", "delay", "backlash")[rng.integers(3)]
    theta = 0.0
    if model != "nothing":
        (lo, hi), = inf.fault_region(SPEC, model, *BOUNDS[model])
        theta = rng.uniform(lo, hi)
    return model, theta


def test_fault_regions_are_the_simulated_range_outside_the_foreseen_scatter():
    assert inf.fault_region(SPEC, "delay", 0.0, 0.1) == [(0.005, 0.1)]
    assert inf.fault_region(SPEC, "backlash", 0.0, 0.6) == [(0.02, 0.6)]
    spec = {"scatter": {"modal_slope": {"value": 0.25}, "modal_damping": {"value": [0.005, 0.012]}}}
    assert inf.fault_region(spec, "modal_shape", 1.0, 5.0) == [(1.25, 5.0)]
    assert inf.fault_region(spec, "modal_damping", 0.0, 0.008) == [(0.0, 0.005)]
    assert inf.fault_region(spec, "aeroelastic_wind", 0.0, 4.0) == [(0.0, 4.0)]
    assert inf.fault_region(spec, "modal_shape", 0.9, 1.2) == []


def test_posterior_probabilities_are_calibrated_and_intervals_cover_the_truth():
    rng = np.random.default_rng(20261216)
    n_flights = 240
    probs, truth, covered = [], [], []
    for _ in range(n_flights):
        ens, corr, ref = _world(rng)
        model, theta = _draw(rng)
        r = inf.infer(ens, _flight(rng, model, theta, corr), mission_spec=SPEC, bounds=BOUNDS, reference=ref)
        probs.append([r.models[k].probability for k in ("nothing", "delay", "backlash")])
        truth.append(("nothing", "delay", "backlash").index(model))
        if model != "nothing":
            lo, hi = r.models[model].intervals["80"]
            covered.append(lo <= theta <= hi)
    probs = np.array(probs)
    onehot = np.eye(3)[truth]
    # calibration in the large: the mean probability of each model is its frequency (3 standard errors)
    for k in range(3):
        se = np.sqrt(onehot[:, k].mean() * (1 - onehot[:, k].mean()) / n_flights)
        assert abs(probs[:, k].mean() - onehot[:, k].mean()) < 3 * se + 0.02, k
    # reliability: in each probability decile with enough cases, the frequency is inside its 99 % binomial band
    p, o = probs.ravel(), onehot.ravel()
    for lo in np.arange(0.0, 1.0, 0.2):
        sel = (p >= lo) & (p < lo + 0.2)
        if sel.sum() >= 20:
            band = 2.58 * np.sqrt(p[sel].mean() * (1 - p[sel].mean()) / sel.sum()) + 0.03
            assert abs(o[sel].mean() - p[sel].mean()) < band, (lo, o[sel].mean(), p[sel].mean(), sel.sum())
    # a proper score better than the prior's
    brier = np.mean(np.sum((probs - onehot) ** 2, axis=1))
    assert brier < np.mean(np.sum((1 / 3 - onehot) ** 2, axis=1)) * 0.7
    # 80 % credible intervals: coverage in the 99 % binomial band around 0.8
    c = np.mean(covered)
    assert abs(c - 0.8) < 2.58 * np.sqrt(0.16 / len(covered)) + 0.02, c


def test_a_flight_outside_every_model_is_unexplained_and_names_the_feature():
    rng = np.random.default_rng(5)
    ens, corr, ref = _world(rng)
    flight = _flight(rng, "nothing", 0.0, corr)
    flight["tvc_ins_phase"] += 80.0  # degree: no listed model moves the TVC/INS phase
    r = inf.infer(ens, flight, mission_spec=SPEC, bounds=BOUNDS, reference=ref)
    assert r.outcome == "unexplained"
    assert "tvc_ins_phase" in r.ppc["failing"]
    assert r.ppc["joint"] < inf.PPC_ALPHA


def test_a_nominal_flight_has_nothing_to_explain_and_a_strong_fault_is_named():
    rng = np.random.default_rng(11)
    ens, corr, ref = _world(rng)
    r = inf.infer(ens, _flight(rng, "nothing", 0.0, corr), mission_spec=SPEC, bounds=BOUNDS, reference=ref)
    assert r.outcome == "nothing_to_explain" and r.best == "nothing"
    r = inf.infer(ens, _flight(rng, "backlash", 0.5, corr), mission_spec=SPEC, bounds=BOUNDS, reference=ref)
    assert r.outcome == "explained" and r.best == "backlash"
    assert r.models["backlash"].probability > 0.9
    lo, hi = r.models["backlash"].intervals["95"]
    assert lo < 0.5 < hi
    # out of sample (each feature scored by the model fitted to the others): the cause beats the nominal
    # model and the flexible null (a free excitation scale), which cannot raise the rigid-band level
    oos = r.out_of_sample
    assert oos["extended_model"] == "backlash"
    assert oos["gain_vs_nominal"] > 0 and oos["gain_vs_flexible_null"] > 0
    assert oos["per_feature"]["rigid_tvc_tail"]["extended"] > oos["per_feature"]["rigid_tvc_tail"]["flexible_null"]


def test_a_louder_excitation_alone_is_the_flexible_null_not_a_cause():
    """Four times the model's excitation, nothing else: the 4 Hz levels rise together and the shape stays.

    Over 16 worlds (one draw each): a listed cause on at most 2 (a 2-sigma shift of the excitation prior is
    absorbed by its nuisance), and the flexible null (a free excitation scale) scores better out of sample
    than the nominal model on average. One draw alone decides neither: the gain's spread between draws
    (0.27) is larger than its mean (0.18, measured on these 16)."""
    named, gain = 0, []
    for seed in range(100, 116):
        rng = np.random.default_rng(seed)
        ens, corr, ref = _world(rng)
        flight = _flight(rng, "nothing", 0.0, corr)
        for k in inf.EXCITATION_FEATURES:
            flight[k] += np.log(4.0)
        r = inf.infer(ens, flight, mission_spec=SPEC, bounds=BOUNDS, reference=ref)
        named += r.outcome == "explained"
        gain.append(r.out_of_sample["flexible_null"] - r.out_of_sample["nominal"])
    assert named <= 2
    assert np.mean(gain) > 0


def test_identified_frequency_outside_the_scatter_favours_the_frequency_hypothesis():
    """The identification term alone: a ratio of 1.25 is far outside +-10 %, so the models that keep the
    frequency inside its scatter pay for it and the frequency hypothesis does not."""
    rid = 1.25
    th = np.array([0.8, 1.25])
    f = inf._freq_term("modal_frequency", th, rid, 0.10)
    g = inf._freq_term("nothing", th, rid, 0.10)
    assert f[1] > g[0] + 10
    assert np.isclose(inf._freq_term("nothing", th, 1.0, 0.10)[0], np.log(1 / 0.2), atol=1e-3)


def test_diverged_members_are_held_at_the_cap_and_missing_stays_missing():
    x = np.zeros((1, 2, P))
    x[0, 0, J_A4] = 40.0
    x[0, 1, J_A4] = np.nan
    x[0, 0, J_CENTROID] = 70.0  # a time in s, not a log level: no cap
    y = inf.clean_members(x)
    assert y[0, 0, J_A4] == inf.DIVERGED_LOG and np.isnan(y[0, 1, J_A4]) and y[0, 0, J_CENTROID] == 70.0


@pytest.mark.parametrize("a, b", [("delay", "backlash")])
def test_pair_nests_its_singles_and_names_both_causes_of_a_two_cause_flight(a, b):
    rng = np.random.default_rng(3)
    ens, corr, ref = _world(rng)
    noise = ens["nothing"].members[0] - _mean("nothing", 0)
    # a flight with both: delay 0.07 s and backlash 0.45 deg (their means add)
    flight = {k: v + _mean("backlash", 0.45)[i] for i, (k, v) in enumerate(_flight(rng, "delay", 0.07, corr).items())}
    ax = (np.linspace(0.005, 0.1, 3), np.linspace(0.02, 0.6, 3))
    theta = np.array([[va, vb] for va in ax[0] for vb in ax[1]])
    mem = np.stack([_mean(a, va) + _mean(b, vb) + noise for va, vb in theta])
    ens[f"{a}+{b}"] = inf.Ensemble(f"{a}+{b}", theta, mem, axes=ax)
    r2 = inf.infer(ens, flight, mission_spec=SPEC, bounds=BOUNDS, reference=ref)
    assert r2.best == f"{a}+{b}" and r2.outcome == "explained"
    assert r2.models[f"{a}+{b}"].probability > 0.5
    iv = r2.models[f"{a}+{b}"].intervals
    assert iv[a]["95"][0] < 0.07 < iv[a]["95"][1] and iv[b]["95"][0] < 0.45 < iv[b]["95"][1]


def test_inference_inputs_round_trip_through_verdict_nc(tmp_path):
    """verdict.nc keeps what the verdict simulated for the inference: the inference reruns alone, to the bit."""
    rng = np.random.default_rng(5)
    ens, corr, ref = _world(rng)
    ax = (np.array([0.005, 0.05, 0.1]), np.array([0.02, 0.3, 0.6]))
    theta = np.array([[a, b] for a in ax[0] for b in ax[1]])
    pair = np.stack([_mean("delay", a) + _mean("backlash", b) + ens["nothing"].members[0] for a, b in theta])
    ens["backlash+delay"] = inf.Ensemble("backlash+delay", theta, pair, axes=ax)
    flight = _flight(rng, "delay", 0.06, corr)
    path = tmp_path / "verdict.nc"
    inf.inference_inputs_dataset(flight, ref, ens, 1.03).to_netcdf(path)
    fl2, ref2, pairs2, r_id = inf.read_inference_inputs(path)
    assert r_id == 1.03 and list(pairs2) == ["backlash+delay"]
    np.testing.assert_array_equal(pairs2["backlash+delay"].axes[0], ax[0])
    np.testing.assert_array_equal(pairs2["backlash+delay"].axes[1], ax[1])
    kw = dict(mission_spec=SPEC, bounds=BOUNDS, r_id=1.03)
    a = inf.infer(ens, flight, reference=ref, **kw)
    b = inf.infer({**{k: v for k, v in ens.items() if "+" not in k}, **pairs2}, fl2, reference=ref2, **kw)
    assert {k: m.probability for k, m in a.models.items()} == {k: m.probability for k, m in b.models.items()}


def test_model_error_widens_the_posterior_and_names_unknown_features():
    """A model-error variance flattens an overconfident posterior; a feature the likelihood lacks is a config error."""
    from postflight.errors import ConfigError

    rng = np.random.default_rng(11)
    ens, corr, ref = _world(rng)
    flight = _flight(rng, "delay", 0.07, corr)
    kw = dict(mission_spec=SPEC, bounds=BOUNDS, r_id=1.0, reference=ref)
    sharp = inf.infer(ens, flight, **kw)
    wide = inf.infer(ens, flight, model_error={k: 1.0 if FEATURES[k].log else 10.0 for k in FEATS}, **kw)
    w = lambda m: np.subtract(*m.intervals["80"][::-1])  # noqa: E731
    assert w(wide.models["delay"]) > w(sharp.models["delay"])
    assert wide.ppc["joint"] > sharp.ppc["joint"]
    with pytest.raises(ConfigError, match="verdict.model_error: unknown feature.*f1_ratio"):
        inf.infer(ens, flight, model_error={"f1_ratio": 0.1}, **kw)


def test_model_error_fit_recovers_a_hidden_form_error_and_restores_calibration():
    """Flights carry an error the ensembles do not hold (on the estimated rate's 4 Hz level alone, SD 0.6 in
    log: an estimator the model gets wrong): the tuning fit (postflight.stages.calibrate.fit_model_error)
    finds its size, and with it the true model's log score improves on fresh flights and the top
    probabilities are no longer overconfident (they are without it)."""
    from postflight.stages.calibrate import CaseInputs, fit_model_error

    rng = np.random.default_rng(4711)
    hidden_sd = 0.6

    def cases(n):
        out = []
        for i in range(n):
            ens, corr, ref = _world(rng)
            model, theta = _draw(rng)
            fl = _flight(rng, model, theta, corr)
            fl["a4_est"] += rng.normal(0.0, hidden_sd)
            score = {"true_model": model, **{f"truth_{h}": (theta if h == model else None) for h in BOUNDS}}
            out.append(CaseInputs(f"c{i}", ens, fl, ref, None, BOUNDS, SPEC, {}, score))
        return out

    me, rep = fit_model_error(cases(120))
    assert rep["converged"] and len(rep["cases"]) == 120
    assert 0.75 * hidden_sd < me["a4_est"] < 1.3 * hidden_sd, me
    assert max(v for k, v in me.items() if k != "a4_est") < 0.5 * hidden_sd, me
    fresh = cases(150)
    res = {}
    for label, err in (("without", None), ("with", me)):
        pt, top = [], []
        for c in fresh:
            r = inf.infer(c.ensembles, c.flight, mission_spec=SPEC, bounds=BOUNDS, reference=c.reference,
                          model_error=err)
            pt.append(r.models[c.score["true_model"]].probability)
            top += [(m.probability, k == c.score["true_model"]) for k, m in r.models.items() if m.probability >= 0.8]
        p, o = np.array(top, float).T
        band = 2.58 * np.sqrt(p.mean() * (1 - p.mean()) / len(p))  # 99 % binomial band of the observed frequency
        res[label] = (np.mean(np.log(np.maximum(pt, 1e-6))), p.mean() - o.mean(), band)
    assert res["with"][0] > res["without"][0] + 0.05, res
    assert res["without"][1] > res["without"][2], res  # overconfident without the model error ...
    assert abs(res["with"][1]) < res["with"][2], res  # ... and inside the band with it


def test_a_flight_without_lins_is_judged_on_the_features_it_has():
    """NaN flight features are missing, not a failure: the likelihood, the check and the out-of-sample
    score run over the others; marked unavailable, they are named so and their value cannot matter."""
    rng = np.random.default_rng(23)
    ens, corr, ref = _world(rng)
    flight = _flight(rng, "delay", 0.06, corr)
    lins = [k for k in FEATS if FEATURES[k].needs == ("lins",)]
    assert lins == ["a4_lins", "ins_lins_ratio"]
    unavailable = {k: "unavailable (no LINS)" for k in lins}
    no_lins = {**flight, **{k: np.nan for k in lins}}
    r_nan = inf.infer(ens, no_lins, mission_spec=SPEC, bounds=BOUNDS, reference=ref, unavailable=unavailable)
    # a value in an unavailable feature (here absurd) is not used
    r_bad = inf.infer(ens, {**flight, "a4_lins": 50.0, "ins_lins_ratio": -50.0}, mission_spec=SPEC, bounds=BOUNDS,
                      reference=ref, unavailable=unavailable)
    # the same flight with those features absent from every model: the same numbers
    keep = [j for j, k in enumerate(FEATS) if k not in lins]
    r_all = inf.infer(ens, no_lins, mission_spec=SPEC, bounds=BOUNDS, reference=ref)
    for r in (r_bad, r_all):
        assert r.features == r_nan.features
        for k in r_nan.models:
            assert r.models[k].log_evidence == r_nan.models[k].log_evidence
        assert r.ppc["joint"] == r_nan.ppc["joint"]
    assert r_nan.features == [FEATS[j] for j in keep]
    assert r_nan.ppc["dof"] == len(keep) and not set(lins) & set(r_nan.ppc["features"])
    assert not set(lins) & set(r_nan.out_of_sample["per_feature"])
    j = r_nan.to_json()
    assert j["unavailable"] == unavailable
    assert any("a4_lins unavailable (no LINS)" in n and f"runs over the {len(keep)} features available" in n
               for n in j["notes"])
    assert "unavailable" not in r_all.to_json()  # NaN without a reason: the generic note only
    assert any("left out of the likelihood" in n and "a4_lins" in n for n in r_all.notes)
    # with LINS the flight is judged on every feature, and the delay is still named without it
    r_full = inf.infer(ens, flight, mission_spec=SPEC, bounds=BOUNDS, reference=ref)
    assert len(r_full.features) == len(keep) + 2
    assert r_full.best == r_nan.best == "delay"
