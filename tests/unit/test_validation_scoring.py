"""The validation campaign's scorer (postflight.worlds.validation) and its frozen case list (config/validation.yaml)."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose
from scipy.optimize import brentq
from scipy.stats import norm

from postflight.errors import ConfigError
from postflight.worlds import validation as V
from postflight.worlds.synth import EFFECTS

ROOT = Path(__file__).resolve().parents[2]
CAMPAIGN = ROOT / "config" / "validation.yaml"
SCRIPT = ROOT / "workflow" / "scripts" / "make_validation_cases.py"


def _script():
    spec = importlib.util.spec_from_file_location("make_validation_cases", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


# ----------------------------------------------------------------------------- Wilson interval
@pytest.mark.parametrize("k, n, lo, hi", [
    # Newcombe (1998), Stat. Med. 17:857-872, Table I, method 3 (Wilson score, no continuity correction)
    (81, 263, 0.2553, 0.3662),
    (15, 148, 0.0624, 0.1605),
    (0, 20, 0.0, 0.1611),
    (1, 29, 0.0061, 0.1718),
])
def test_wilson_published(k, n, lo, hi):
    assert_allclose(V.wilson_interval(k, n), (lo, hi), atol=1e-4)


@pytest.mark.parametrize("k, n", [(3, 7), (50, 100), (99, 100), (6, 6)])
def test_wilson_inverts_the_score_test(k, n):
    """Independent derivation: the bounds are the p where the score statistic |p_hat - p| / sqrt(p(1-p)/n) is z."""
    z = norm.ppf(0.975)
    ph = k / n
    f = lambda p: abs(ph - p) / math.sqrt(p * (1 - p) / n) - z  # noqa: E731
    lo = 0.0 if k == 0 else brentq(f, 1e-12, min(ph, 1 - 1e-12), xtol=1e-14)
    hi = 1.0 if k == n else brentq(f, max(ph, 1e-12), 1 - 1e-12, xtol=1e-14)
    assert_allclose(V.wilson_interval(k, n), (lo, hi), atol=1e-9)


def test_wilson_rejects_bad_counts():
    with pytest.raises(ValueError, match="k=5, n=3"):
        V.wilson_interval(5, 3)
    assert all(math.isnan(x) for x in V.wilson_interval(0, 0))


# ----------------------------------------------------------------------------- the frozen case list
@pytest.fixture(scope="module")
def campaign():
    return V.load_campaign(CAMPAIGN)


def test_causes_table_is_the_synthetic_worlds(campaign):
    assert V.CAUSES == EFFECTS


def test_seeds_never_blind_or_development(campaign):
    reserved = {b + 97 * i for b in (20120213, 777, 31415, 1, 2, 3, 4, 5) for i in range(100)} | {7, 2012, 2013, 20120601}
    seeds = [c["seed"] for c in campaign["cases"]]
    assert not set(seeds) & reserved
    assert len(set(seeds)) == len(seeds)
    # the demo scenarios' seeds too
    for p in (ROOT / "config" / "scenarios").glob("*.yaml"):
        assert yaml.safe_load(p.read_text())["seed"] not in seeds


def test_case_mix(campaign):
    cases = campaign["cases"]
    assert len(cases) >= 100
    plants = [c["plant"] for c in cases]
    assert abs(plants.count("lumped") - plants.count("distributed")) <= 10
    for plant in ("lumped", "distributed"):
        mine = [c for c in cases if c["plant"] == plant]
        for cause, par in EFFECTS.items():
            vals = [c["effects"][cause][par] for c in mine if list(c["effects"]) == [cause]]
            assert len(vals) >= 4, (plant, cause)
            s = campaign["sizes"][cause]
            pos = sorted(V._size_position(campaign, {"effects": {cause: {par: v}}}) for v in vals)
            assert pos[0] < 0.3 and pos[-1] > 0.7, (plant, cause, pos)  # barely detectable to strong
            assert s["low"] < s["high"]
        assert sum(1 for c in mine if c["kind"] == "none") >= 4
        assert sum(1 for c in mine if len(c["effects"]) == 2) >= 4
    dist = [c for c in cases if c["plant"] == "distributed"]
    assert {k for c in dist for k in c.get("unmodelled", {})} == set(V.UNMODELLED)
    # model errors and unmodelled effects only where the plant expresses them
    assert not any(c.get("model_errors") or c.get("unmodelled") for c in cases if c["plant"] == "lumped")
    assert len(campaign["subsets"]["ci"]) == 6


def test_frozen_file_is_the_scripts_output(tmp_path):
    """The committed YAML is what the documented script writes (nothing edited by hand)."""
    out = tmp_path / "v.yaml"
    _script().main(["--out", str(out)])
    assert out.read_text() == CAMPAIGN.read_text()


def test_campaign_errors_name_the_key(tmp_path):
    camp = yaml.safe_load(CAMPAIGN.read_text())
    bad = json.loads(json.dumps(camp))
    bad["cases"][3]["sounding"] = "resources/soundings/nope.txt"
    p = tmp_path / "config" / "v.yaml"
    p.parent.mkdir()
    p.write_text(yaml.safe_dump(bad))
    with pytest.raises(ConfigError, match=r"cases\[3\]\.sounding: resources/soundings/nope.txt not found"):
        V.load_campaign(p)
    bad = json.loads(json.dumps(camp))
    bad["cases"][1]["id"] = bad["cases"][0]["id"]
    p.write_text(yaml.safe_dump(bad))
    with pytest.raises(ConfigError, match=r"cases\[1\]\.id: duplicate"):
        V.load_campaign(p)
    bad = json.loads(json.dumps(camp))
    bad["cases"][0]["kind"] = "delay"
    p.write_text(yaml.safe_dump(bad))
    with pytest.raises(ConfigError, match=r"cases\[0\]\.kind: 'delay' does not name the hidden causes"):
        V.load_campaign(p)
    bad = json.loads(json.dumps(camp))
    bad["cases"][0]["effects"] = {"wobble": {"x": 1}}
    p.write_text(yaml.safe_dump(bad))
    with pytest.raises(ConfigError, match="unknown cause 'wobble'"):
        V.load_campaign(p)
    with pytest.raises(ConfigError, match="'nope' is not a subset.*expected one of: ci"):
        V.select_cases(V.load_campaign(CAMPAIGN), "nope")


def test_reference_scenario_removes_the_effects_only(campaign):
    case = next(c for c in campaign["cases"] if c.get("unmodelled") and c.get("plant") == "distributed")
    case = {**case, "model_errors": {"excitation_scale": 2.0}}
    sc, ref = V.case_scenario(campaign, case), V.case_scenario(campaign, case, reference=True)
    assert sc["plant"] == "distributed" and "unmodelled" in sc
    assert ref["effects"] == {} and "unmodelled" not in ref
    assert ref["model_errors"] == sc["model_errors"] and ref["seed"] == sc["seed"]
    lumped = next(c for c in campaign["cases"] if c["plant"] == "lumped" and c["effects"])
    assert "plant" not in V.case_scenario(campaign, lumped)  # default plant: a scenario any schema version reads


# ----------------------------------------------------------------------------- scoring
def _verdict(cause, explained=False, outcome=None, hyps=None):
    v = {"discrepancy": {"explained": explained}, "cause": cause, "summary": "s", "hypotheses": hyps or {}}
    if outcome:
        v["outcome"] = outcome
    return v


def test_outcome_derivation():
    assert V.verdict_outcome(_verdict([], explained=True)) == "nothing_to_explain"
    assert V.verdict_outcome(_verdict(["delay"])) == "explained"
    assert V.verdict_outcome(_verdict([])) == "unexplained"
    assert V.verdict_outcome(_verdict([], explained=True, outcome="unexplained")) == "unexplained"  # issue 14 field first


@pytest.mark.parametrize("effects, unmodelled, cause, ok", [
    ({"delay": {"extra_s": 0.05}}, None, ["delay"], True),
    ({"delay": {"extra_s": 0.05}}, None, ["delay", "backlash"], False),
    ({"delay": {"extra_s": 0.05}}, None, [], False),
    ({"modal_damping": {"zeta": 0.0}}, None, [], True),
    ({"modal_damping": {"zeta": 0.0}}, None, ["modal_damping"], True),
    ({"modal_damping": {"zeta": 0.0}}, None, ["delay"], False),
    ({"backlash": {"width_deg": 0.2}, "aeroelastic_wind": {"meso_rms": 2.0}}, None, ["aeroelastic_wind", "backlash"], True),
    ({"backlash": {"width_deg": 0.2}, "aeroelastic_wind": {"meso_rms": 2.0}}, None, ["backlash"], False),
    ({}, None, [], True),
    ({}, None, ["aeroelastic_wind"], False),
    ({}, {"ins_misalignment": {"deg": 1.0}}, [], True),
    ({}, {"ins_misalignment": {"deg": 1.0}}, ["modal_shape"], False),
])
def test_is_correct(effects, unmodelled, cause, ok):
    kind = "+".join(sorted(effects)) or "+".join(unmodelled or {}) or "none"
    assert V.is_correct({"kind": kind, "effects": effects, "unmodelled": unmodelled}, cause) is ok


def test_flown_profile_is_the_wind_cause(campaign):
    """A flown profile's meso-scale wind is aeroelastic_wind (resources/flown_winds/README.md): its truth, size, reference."""
    case = {"id": "l950", "kind": "aeroelastic_wind+backlash", "plant": "lumped", "seed": 12,
            "mission": "config/missions/VV01.yaml", "mission_path": "config/missions/VV01.yaml",
            "sounding": "resources/soundings/jan20_sounding.txt", "sounding_path": "resources/soundings/jan20_sounding.txt",
            "effects": {"backlash": {"width_deg": 0.0948}}, "flown_wind": "f.nc", "flown_wind_path": "f.nc",
            "flown_wind_meso_rms": 1.2961}
    assert V.is_correct(case, ["aeroelastic_wind", "backlash"]) and not V.is_correct(case, ["backlash"])
    assert V.case_scenario(campaign, case)["flown_wind"] == {"sounding": "f.nc"}
    assert "flown_wind" not in V.case_scenario(campaign, case, reference=True)
    lev = {"a4_deg_s": 0.4, "rigid_deg": 0.2, "draws": {"meso_rms_m_s": 0.0, "flown_wind_meso_rms_m_s": 1.3}}
    row = V.score_case(campaign, case, _verdict(["backlash"]), lev, {"a4_deg_s": 0.1, "rigid_deg": 0.1})
    assert row["truth_aeroelastic_wind"] == 1.2961 and row["truth_effective_aeroelastic_wind"] == 1.3
    assert not row["correct"] and row["detectability"] == 4.0
    # 1.2961 m/s is the geometric middle of 0.7-2.4 m/s, 0.0948 deg that of 0.03-0.3 deg
    assert_allclose(row["size_position"], 0.5, atol=2e-3)


_PAIR = {"id": "l951", "kind": "aeroelastic_wind+delay", "plant": "lumped", "seed": 13,
         "mission": "config/missions/VV01.yaml", "mission_path": "config/missions/VV01.yaml",
         "sounding": "resources/soundings/jan20_sounding.txt", "sounding_path": "resources/soundings/jan20_sounding.txt",
         "effects": {"aeroelastic_wind": {"meso_rms": 1.8}, "delay": {"extra_s": 0.07}}}


def test_without_one_cause_keeps_the_other(campaign):
    assert V.masking_members(_PAIR) == ["aeroelastic_wind", "delay"]
    sc = V.case_scenario(campaign, _PAIR, without="delay")
    assert sc["effects"] == {"aeroelastic_wind": {"meso_rms": 1.8}} and sc["seed"] == 13
    assert V.case_scenario(campaign, _PAIR, without="aeroelastic_wind")["effects"] == {"delay": {"extra_s": 0.07}}
    with pytest.raises(ConfigError, match="backlash: not a cause the case hides"):
        V.case_scenario(campaign, _PAIR, without="backlash")
    single = {**_PAIR, "kind": "delay", "effects": {"delay": {"extra_s": 0.07}}}
    assert V.masking_members(single) == []


def test_a_divergent_cause_masks_the_other_and_the_shown_score_says_so(campaign):
    """Truth levels: both causes 0.5 deg/s; without the wind still 0.49 (the divergent delay masks it), without the
    delay 0.02: only the delay shows. Naming the delay alone is right on the shown score, wrong on the strict one;
    naming a cause that is not hidden is wrong on both."""
    lev = {"a4_deg_s": 0.5, "rigid_deg": 0.3, "draws": {}}
    ref = {"a4_deg_s": 0.01, "rigid_deg": 0.01, "draws": {}}
    without = {"aeroelastic_wind": {"a4_deg_s": 0.49, "rigid_deg": 0.29}, "delay": {"a4_deg_s": 0.02, "rigid_deg": 0.01}}
    assert V.shown_causes(_PAIR, lev, ref, without) == ["delay"]
    assert V.shown_causes(_PAIR, lev, ref, None) is None
    row = V.score_case(campaign, _PAIR, _verdict(["delay"]), lev, ref, without)
    assert row["shown"] == '["delay"]' and row["correct_shown"] is True and row["correct"] is False
    assert V.score_case(campaign, _PAIR, _verdict(["aeroelastic_wind", "delay"]), lev, ref, without)["correct_shown"]
    assert not V.score_case(campaign, _PAIR, _verdict(["aeroelastic_wind"]), lev, ref, without)["correct_shown"]
    assert not V.score_case(campaign, _PAIR, _verdict(["delay", "backlash"]), lev, ref, without)["correct_shown"]
    assert V.score_case(campaign, _PAIR, _verdict(["delay"]), lev, ref)["correct_shown"] is None
    # both show when each moves a level by 1.5 or more
    both = {"aeroelastic_wind": {"a4_deg_s": 0.3, "rigid_deg": 0.3}, "delay": {"a4_deg_s": 0.02, "rigid_deg": 0.01}}
    assert V.shown_causes(_PAIR, lev, ref, both) == ["aeroelastic_wind", "delay"]
    assert not V.score_case(campaign, _PAIR, _verdict(["delay"]), lev, ref, both)["correct_shown"]


@pytest.mark.parametrize("ratio, cause, ok", [
    (1.2, [], True), (1.2, ["delay"], True), (1.2, ["backlash"], False),  # not shown: named or not, nothing else
    (2.0, [], False), (2.0, ["delay"], True), (1 / 2.0, ["delay"], True), (1 / 2.0, [], False),
])
def test_a_single_cause_shows_by_its_reference_ratio(campaign, ratio, cause, ok):
    single = {**_PAIR, "kind": "delay", "effects": {"delay": {"extra_s": 0.07}}}
    lev = {"a4_deg_s": 0.1 * ratio, "rigid_deg": 0.1, "draws": {}}
    row = V.score_case(campaign, single, _verdict(cause), lev, {"a4_deg_s": 0.1, "rigid_deg": 0.1})
    assert row["correct_shown"] is ok


def test_score_row(campaign):
    case = {"id": "l900", "kind": "backlash", "plant": "lumped", "seed": 11, "mission": "config/missions/VV01.yaml",
            "sounding": "resources/soundings/jan20_sounding.txt", "effects": {"backlash": {"width_deg": 0.0948}}}
    hyps = {"backlash": {"estimate": 0.1, "interval": [0.05, 0.2], "status": "retained", "misfit_score": 1.0,
                         "reproduces_discrepancy": True, "contradictions": []},
            "delay": {"estimate": 0.03, "interval": [0.0, 0.05], "status": "discarded"}}
    lev = {"a4_deg_s": 0.2, "rigid_deg": 0.3, "draws": {"backlash_deg": 0.0948, "freq": [1.1, 1, 1]}}
    ref = {"a4_deg_s": 0.1, "rigid_deg": 0.1, "draws": {}}
    row = V.score_case(campaign, case, _verdict(["backlash"], hyps=hyps), lev, ref)
    assert row["correct"] and row["outcome"] == "explained" and row["predicted"] == "backlash"
    assert_allclose([row["a4_ratio"], row["rigid_ratio"], row["detectability"]], [2.0, 3.0, 3.0])
    assert row["detectability_bin"] == "2-5"
    assert V._bin(75.0, V.DETECTABILITY_BINS) == ">= 60 (divergent)" and V._bin(None, V.DETECTABILITY_BINS) == "n/a"
    # 0.0948 deg is the geometric middle of 0.03-0.3 deg: size position 0.5
    assert_allclose(row["size_position"], 0.5, atol=1e-3)
    assert (row["estimate_backlash"], row["low_backlash"], row["high_backlash"]) == (0.1, 0.05, 0.2)
    assert row["truth_effective_backlash"] == 0.0948
    assert row["estimate_delay"] is None  # neither true nor named


def test_summary_and_outputs(tmp_path, campaign):
    rows = []
    rng = np.random.default_rng(0)
    for i, c in enumerate(campaign["cases"][:30]):
        true = sorted(c["effects"])
        cause = true if i % 3 else []
        hyps = {k: {"estimate": 1.0, "interval": [0.5, 1.5], "status": "retained"} for k in true}
        lev = {"a4_deg_s": float(rng.uniform(0.1, 2)), "rigid_deg": 0.2, "draws": {}}
        rows.append(V.score_case(campaign, c, _verdict(cause, hyps=hyps), lev, {"a4_deg_s": 0.1, "rigid_deg": 0.1}))
    s = V.summarise(rows)
    assert s["overall"]["n"] == 30 and s["overall"]["correct"] == sum(r["correct"] for r in rows)
    assert sum(sum(v.values()) for v in s["confusion"].values()) == 30
    assert len(s["misses"]) == 30 - s["overall"]["correct"]
    assert s["shown"]["all"]["n"] + s["shown"]["all"]["unknown"] == 30  # pairs without their synths: unknown
    csv_path = V.write_cases_csv(rows, tmp_path / "cases.csv")
    lines = csv_path.read_text().splitlines()
    assert len(lines) == 31 and lines[0].startswith("case,plant,mission,seed")
    page = V.write_report(rows, tmp_path / "report.html").read_text()
    assert page.count("data:image/png;base64,") == 3  # estimates, detectability, reliability
    assert "http://" not in page and "https://" not in page and "<script" not in page
    for r in s["misses"]:
        assert f"<td>{r['case']}</td>" in page


def test_calibration_of_posteriors_and_interval_coverage():
    """Brier score, reliability bins and 80 % coverage from hand-made posteriors (worlds.validation.calibration)."""
    from postflight.worlds.validation import _calibration_fields, calibration

    def row(kind, post, interval=None, effects=None, plant="lumped", unmodelled=None):
        case = {"kind": kind, "effects": effects or {}, "unmodelled": unmodelled}
        true = sorted(k for k in kind.split("+") if k in ("delay", "backlash", "modal_damping"))
        hidden = {c: d[next(iter(d))] for c, d in (effects or {}).items()}
        r = _calibration_fields(case, {"posterior": post, "interval": interval or {}}, true, hidden)
        r.update(plant=plant, expected="no listed cause" if not true else kind, cause="[]")
        return r

    rows = [row("delay", {"nothing": 0.1, "delay": 0.9}, {"delay": {"80": [0.04, 0.06]}},
                {"delay": {"extra_s": 0.05}}),
            row("backlash", {"nothing": 0.5, "backlash": 0.5}, {"backlash": {"80": [0.1, 0.2]}},
                {"backlash": {"width_deg": 0.3}}),
            row("none", {"nothing": 1.0, "delay": 0.0}),
            row("modal_damping", {"nothing": 0.6, "modal_damping": 0.3, "delay": 0.1}, effects={"modal_damping": {"zeta": 0.0}}),
            row("thrust_oscillation", {"nothing": 1.0}, unmodelled={"thrust_oscillation": {}})]
    assert rows[0]["p_true"] == 0.9 and rows[0]["covered80_delay"] is True
    assert rows[1]["covered80_backlash"] is False
    assert rows[3]["p_true"] == pytest.approx(0.9)  # damping and nothing merged
    assert rows[4]["p_true"] is None  # not a listed model
    c = calibration(rows)
    assert c["n_cases"] == 4
    # case Brier: 2 * 0.1^2, 2 * 0.5^2, 0, 2 * 0.1^2 (merged damping: 0.9 / 0.1)
    assert c["brier"] == pytest.approx((0.02 + 0.5 + 0.0 + 0.02) / 4)
    assert c["coverage80"]["n"] == 2 and c["coverage80"]["covered"] == 1
    assert sum(b["n"] for b in c["reliability"]) == 2 + 2 + 2 + 2
