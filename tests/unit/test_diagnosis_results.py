"""HypothesisResult and Verdict: JSON round trips and one-line errors on a wrong file."""

import json

import pytest

from postflight.diagnosis.results import HypothesisResult, Verdict, read_hypothesis, read_verdict
from postflight.errors import ConfigError
from postflight.provenance import write_json

from test_diagnosis_rules import _result  # tests/unit is on sys.path (rootdir-less test modules)


def _verdict(results):
    return Verdict(mission="VV01", discrepancy={"explained": False, "band_hz": [3.9, 5.1], "observables": {}},
                   hypotheses={h: r.summary() for h, r in results.items()}, joint=[], cause=["delay"],
                   extended_model={"hypotheses": {"delay": {"extra_s": 0.5}}}, gain={"nominal": 1.0},
                   evidence_matrix={h: {} for h in results}, summary="cause: delay")


def test_hypothesis_result_round_trip_through_a_file(tmp_path):
    r = _result("delay")
    r.contradictions, r.misfit_score = ["c"], 2.5
    p = write_json(r.to_json(), tmp_path / "delay.json")
    back = read_hypothesis(p)
    assert back == r
    # writing it again gives the same bytes
    assert write_json(back.to_json(), tmp_path / "again.json").read_bytes() == p.read_bytes()


def test_verdict_round_trip_through_a_file(tmp_path):
    results = {h: _result(h) for h in ("delay", "backlash")}
    v = _verdict(results)
    p = write_json(v.to_json(), tmp_path / "verdict.json")
    back = read_verdict(p)
    assert back == v
    assert back.cause == ["delay"] and not back.explained
    assert write_json(back.to_json(), tmp_path / "again.json").read_bytes() == p.read_bytes()


@pytest.mark.parametrize("edit, message", [
    (lambda d: d.pop("estimate"), "missing key 'estimate'"),
    (lambda d: d.update(estimat=1.0), "unknown key 'estimat'"),
])
def test_hypothesis_result_wrong_keys_name_file_and_key(tmp_path, edit, message):
    d = _result("delay").to_json()
    edit(d)
    p = tmp_path / "delay.json"
    p.write_text(json.dumps(d))
    with pytest.raises(ConfigError, match=f"{p}: {message}"):
        read_hypothesis(p)


def test_verdict_entry_missing_key_names_the_hypothesis(tmp_path):
    d = _verdict({"delay": _result("delay")}).to_json()
    del d["hypotheses"]["delay"]["misfit_score"]
    with pytest.raises(ConfigError, match=r"verdict\.json: hypotheses\.delay: missing key 'misfit_score'"):
        Verdict.from_json(d, source=tmp_path / "verdict.json")


def test_unreadable_json_is_one_line(tmp_path):
    p = tmp_path / "delay.json"
    p.write_text("{not json")
    with pytest.raises(ConfigError, match="delay.json: cannot read JSON"):
        read_hypothesis(p)
    assert HypothesisResult.from_json(_result("delay").to_json()) == _result("delay")


def test_verdict_outcome_names_the_three_results():
    from postflight.diagnosis.results import verdict_outcome

    assert verdict_outcome(True, []) == "nothing_to_explain"
    assert verdict_outcome(False, ["backlash"]) == "explained"
    assert verdict_outcome(False, []) == "unexplained"
