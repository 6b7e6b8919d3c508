"""The validation campaign as a workflow target: job lists, errors before any job, a failed synth, the CI subset end to end.

The CI subset (``--config validation_subset=ci``: 6 lumped cases of config/validation.yaml) runs the real
chain: synth, reference synth, analysis of the telemetry alone, score, cases.csv and report.html. It
checks the machinery, not the verdicts' accuracy (the campaign is never used to judge or tune in tests);
each row is checked against the verdict.json it was scored from.
"""

from __future__ import annotations

import csv
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from postflight.worlds import validation as V

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(sys.executable).parent
SNAKEMAKE = BIN / "snakemake"

pytestmark = pytest.mark.skipif(not SNAKEMAKE.exists(), reason="snakemake not installed next to python")


def _copy(dst: Path) -> Path:
    dst.mkdir(parents=True)
    for name in ("Snakefile", "workflow", "config", "resources"):
        src = ROOT / name
        (shutil.copytree if src.is_dir() else shutil.copy2)(src, dst / name)
    shutil.copytree(ROOT / "src" / "postflight", dst / "src" / "postflight",
                    ignore=shutil.ignore_patterns("__pycache__"))
    return dst


def _env(wf: Path) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(wf / "src")
    env["PATH"] = os.pathsep.join([str(BIN), env.get("PATH", "")])
    return env


def _smk(wf, *args, timeout=300):
    return subprocess.run([str(SNAKEMAKE), *args], cwd=wf, capture_output=True, text=True, env=_env(wf),
                          timeout=timeout)


def _jobs(out: str) -> dict:
    m = re.search(r"job\s+count\n[-\s]+\n(.*?)\ntotal", out, re.S)
    return {ln.split()[0]: int(ln.split()[1]) for ln in m.group(1).splitlines()} if m else {}


@pytest.fixture()
def wf(tmp_path):
    return _copy(tmp_path / "wf")


def test_full_campaign_job_list(wf):
    """One synth, one analysis and one score per case; a reference synth per case with an effect; one synth
    without each cause of a case with two (does it show beside the other?); the tuning file the same way."""
    cases = yaml.safe_load((wf / "config/validation.yaml").read_text())["cases"]
    r = _smk(wf, "-n", "validation")
    assert r.returncode == 0, r.stderr
    jobs = _jobs(r.stdout)
    n = len(cases)
    with_effect = sum(1 for c in cases if c["kind"] != "none")
    camp = V.load_campaign(wf / "config/validation.yaml")
    members = sum(len(V.masking_members(c)) for c in camp["cases"])
    assert jobs == {"synthesize_validation_case": n, "synthesize_validation_reference": with_effect,
                    "synthesize_validation_without": members,
                    "analyse_validation_case": n, "score_validation_case": n, "validation_report": 1,
                    "validation_code": 1, "validation": 1}
    assert n >= 100 and members >= 40
    r = _smk(wf, "-n", "validation", "--config", "validation_campaign=config/tuning.yaml")
    assert r.returncode == 0, r.stderr
    assert _jobs(r.stdout)["analyse_validation_case"] == len(yaml.safe_load((wf / "config/tuning.yaml").read_text())["cases"])
    assert "results/tuning/report.html" in r.stdout
    r = _smk(wf, "-n", "validation", "--config", "validation_subset=ci")
    assert _jobs(r.stdout)["analyse_validation_case"] == 6
    assert "results/validation/subset-ci/report.html" in r.stdout


def test_bad_campaign_stops_before_any_job(wf):
    p = wf / "config/validation.yaml"
    good = p.read_text()
    p.write_text(good.replace("resources/soundings/jan20_sounding.txt", "resources/soundings/missing.txt", 1))
    r = _smk(wf, "-n", "validation")
    assert r.returncode != 0
    assert re.search(r"postflight workflow: error: config/validation.yaml: key cases\[\d+\]\.sounding: "
                     r"resources/soundings/missing.txt not found", r.stderr), r.stderr
    p.write_text(good)
    r = _smk(wf, "-n", "validation", "--config", "validation_subset=nope")
    assert r.returncode != 0 and "'nope' is not a subset of the campaign" in r.stderr


def test_failed_synth_is_a_failed_job_with_a_clear_error(wf):
    """A case whose scenario the synthetic world rejects fails its job (Snakemake stops), the log names the key."""
    p = wf / "config/validation.yaml"
    camp = yaml.safe_load(p.read_text())
    case = next(c for c in camp["cases"] if c["kind"] == "delay" and c["plant"] == "lumped")
    case["effects"]["delay"]["extra_s"] = -0.05
    camp["subsets"]["broken"] = [case["id"]]
    p.write_text(yaml.safe_dump(camp, sort_keys=False))
    r = _smk(wf, "-j1", "validation", "--config", "validation_subset=broken")
    assert r.returncode != 0
    log = (wf / f"logs/validation/{case['id']}/synthesize_validation_case.log").read_text()
    assert re.search(r"postflight validation( synth)?: error: .*effects.delay.extra_s", log), log
    assert "Traceback" not in log
    assert not (wf / "results/validation/subset-broken/cases.csv").exists()


def test_ci_subset_end_to_end(wf):
    r = _smk(wf, "-j2", "validation", "--config", "validation_subset=ci", timeout=3000)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    camp = yaml.safe_load((wf / "config/validation.yaml").read_text())
    ids = camp["subsets"]["ci"]
    out = wf / "results/validation/subset-ci"
    with (out / "cases.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert sorted(r["case"] for r in rows) == sorted(ids)
    for row in rows:
        v = json.loads((wf / f"results/validation/cases/{row['case']}/analysis/verdict.json").read_text())
        assert json.loads(row["cause"]) == v["cause"]
        expected_outcome = ("nothing_to_explain" if v["discrepancy"]["explained"]
                            else "explained" if v["cause"] else "unexplained")
        assert row["outcome"] == v.get("outcome", expected_outcome)
        case = next(c for c in camp["cases"] if c["id"] == row["case"])
        true = sorted(k for k in case["kind"].split("+") if k in V.CAUSES)
        right = set(v["cause"]) <= {"modal_damping"} if true == ["modal_damping"] else set(v["cause"]) == set(true)
        assert (row["correct"] == "True") == right
        if true:
            assert float(row["detectability"]) > 0
        for c in set(true) | set(v["cause"]):
            est = v["hypotheses"][c]["estimate"]
            assert float(row[f"estimate_{c}"]) == pytest.approx(est)
    page = (out / "report.html").read_text()
    assert page.count("data:image/png;base64,") == 3 and "Confusion matrix" in page and "Wilson" in page
    assert "http://" not in page and "https://" not in page
    for b in ("synthesize_validation_case", "analyse_validation_case"):
        assert (wf / f"benchmarks/validation/{ids[0]}/{b}.tsv").is_file()
