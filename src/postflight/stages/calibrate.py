"""The verdict's settings measured on a campaign without simulating again; the model-error variances estimated.

``python -m postflight.stages.calibrate CASE_DIR ... --campaign config/tuning.yaml [--fit] [--model-error FILE]``

Every case directory holds an earlier analysis (``analysis/``: ``reconstruction.nc``,
``hypotheses/*``, ``verdict.nc`` with the inference's inputs) and its score (``score.json``,
which names the true model and the true parameter values). Two uses:

* ``--fit``: the model-error standard deviation of each likelihood feature, by maximum likelihood
  over the cases whose truth is the nothing model or one listed cause: the flight's features are
  Gaussian about the true model's ensemble mean at the true parameter value (the effective one:
  the scenario's effect times the scatter draw), with the likelihood's own covariance plus
  ``diag(d**2)``; ``d`` is what the ensembles do not hold (the analysis model's form error against
  the flight: an independent plant, model errors). Cases with an unmodelled effect are left out
  (the model error must not learn to absorb a missing cause), and so are pairs (their grid does not
  span the truth in general).
* rescoring: the inference is run again on every case with the settings given and scored as the
  campaign's scorer does, printing the fraction right per plant, the Brier score and the 80 %
  coverage. The pairs are those the verdict simulated: a setting that changes which single causes
  rank first would simulate other pairs in a real run, so a rescore is a measurement of the
  inference on those simulations, to be confirmed by running the verdict again
  (``validation analyse --verdict-only``).

This is a tuning tool: it reads truths, so it runs on the tuning campaign (``config/tuning.yaml``)
only, and what it fits is frozen in ``config/config.yaml`` before any frozen case is run again.
"""

from __future__ import annotations

import json
import logging
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["CaseInputs", "collect", "fit_model_error", "rescore"]

log = logging.getLogger(__name__)

MODEL_ERROR_MIN = 1e-3  # least model-error SD of the fit (comparison units): the optimiser works on its log


@dataclass
class CaseInputs:
    """Everything the inference of one analysed case needs, and its score.

    Parameters
    ----------
    case : str
        Case id (the case directory's name).
    ensembles : dict
        Per model, the :class:`~postflight.diagnosis.inference.Ensemble` read back from ``verdict.nc``.
    flight : dict
        The flight's features in comparison space (log of levels).
    reference : Ensemble or None
        The independent reference ensemble (nothing model, its own seeds).
    r_id : float or None
        Identified first-mode frequency ratio (1 = pre-flight model), None when not identified.
    bounds : dict
        Per hypothesis, the (low, high) of its parameter grid.
    mission_spec : dict
        The mission file's contents (foreseen scatter, priors).
    verdict : dict
        The case's ``verdict.json`` as the analysis wrote it.
    score : dict
        The case's ``score.json`` (truth-side; read only by the calibration, never by the analysis).
    """

    case: str
    ensembles: dict
    flight: dict
    reference: object
    r_id: float | None
    bounds: dict
    mission_spec: dict
    verdict: dict
    score: dict


def collect(case_dirs) -> list[CaseInputs]:
    """Read every case's inference inputs and score (:class:`CaseInputs`).

    Parameters
    ----------
    case_dirs : iterable of path
        ``results/validation/cases/{case}`` directories.

    Returns
    -------
    list of CaseInputs
    """
    from ..diagnosis.inference import hypothesis_files, load_ensembles, read_inference_inputs
    from ..diagnosis.results import read_hypothesis
    from ..errors import ConfigError
    from ..vehicle.mission import load_mission

    out, missions = [], {}
    for d in map(Path, case_dirs):
        a = d / "analysis"
        need = [d / "score.json", a / "verdict.nc", a / "verdict.json", a / "reconstruction.nc"]
        missing = [str(f) for f in need if not f.is_file()]
        if missing:
            raise ConfigError(f"{d}: not an analysed and scored case: missing {', '.join(missing)} "
                              "(run the campaign first: snakemake validation --config validation_campaign=...)")
        score = json.loads((d / "score.json").read_text())
        flight, reference, pairs, r_id = read_inference_inputs(a / "verdict.nc")
        jsons = sorted((a / "hypotheses").glob("*.json"))
        ens = load_ensembles(a / "reconstruction.nc", hypothesis_files(jsons), r_id is not None)
        ens.update(pairs)
        bounds = {r.hypothesis: tuple(r.bounds) for r in map(read_hypothesis, jsons)}
        mission = score["mission"]
        if mission not in missions:
            missions[mission] = load_mission(Path("config/missions") / f"{mission}.yaml").spec
        out.append(CaseInputs(d.name, ens, flight, reference, r_id, bounds, missions[mission],
                              json.loads((a / "verdict.json").read_text()), score))
    return out


def _truth_theta(score: dict, model: str):
    """The true parameter value(s) of ``model`` (effective where the scorer gives one)."""
    def one(h):
        v = score.get(f"truth_effective_{h}")
        return float(score[f"truth_{h}"] if v is None else v)

    if model == "nothing":
        return 0.0
    if "+" in model:
        return tuple(one(h) for h in model.split("+"))
    return one(model)


def _residuals(cases: list[CaseInputs]):
    """Per fit case: the flight minus the true model's mean and the likelihood's covariance (no model error)."""
    from ..diagnosis.inference import predictive

    out = []
    for c in cases:
        tm = c.score.get("true_model") or ""
        if not tm or "+" in tm:
            continue
        theta = _truth_theta(c.score, tm)
        r, cov, idx = predictive(c.ensembles, tm, theta, c.flight, reference=c.reference)
        out.append((c.case, r, cov, idx))
    return out


def fit_model_error(cases: list[CaseInputs]) -> tuple[dict, dict]:
    """Maximum-likelihood model-error SD per feature over the cases whose truth is a single listed model.

    Parameters
    ----------
    cases : list of CaseInputs

    Returns
    -------
    model_error : dict
        ``{feature: SD}`` (comparison units), rounded to 3 digits.
    report : dict
        Cases used, log likelihood without and with the model error, the features' standardised
        residual RMS without and with it.
    """
    from scipy import optimize

    from ..diagnosis.inference import LIKELIHOOD_FEATURES

    res = _residuals(cases)
    p = len(LIKELIHOOD_FEATURES)

    def nll(logd):
        d2 = np.exp(2 * logd)
        tot = 0.0
        for _, r, cov, idx in res:
            c = cov + np.diag(d2[idx])
            sign, logdet = np.linalg.slogdet(c)
            tot += 0.5 * (logdet + r @ np.linalg.solve(c, r) + len(idx) * math.log(2 * math.pi))
        return tot

    x0 = np.full(p, math.log(0.05))
    fit = optimize.minimize(nll, x0, method="L-BFGS-B", bounds=[(math.log(MODEL_ERROR_MIN), math.log(20.0))] * p)
    d = np.exp(fit.x)

    def zrms(d2):
        z = {k: [] for k in LIKELIHOOD_FEATURES}
        for _, r, cov, idx in res:
            s = np.sqrt(np.diag(cov) + d2[idx])
            for j, i in enumerate(idx):
                z[LIKELIHOOD_FEATURES[i]].append(r[j] / s[j])
        return {k: float(np.sqrt(np.mean(np.square(v)))) if v else None for k, v in z.items()}

    me = {k: float(f"{v:.3g}") for k, v in zip(LIKELIHOOD_FEATURES, d) if v > 2 * MODEL_ERROR_MIN}
    report = {"cases": [c for c, *_ in res], "log_likelihood": {"without": -nll(np.full(p, -50.0)),
                                                                "with": -float(fit.fun)},
              "standardised_rms": {"without": zrms(np.zeros(p)), "with": zrms(d**2)},
              "converged": bool(fit.success)}
    return me, report


def rescore(cases: list[CaseInputs], campaign: dict, model_error: dict | None,
            pair_prior: float | None = None) -> tuple[list[dict], dict]:
    """Run the inference again on every case with ``model_error`` and score it as the campaign does.

    Parameters
    ----------
    cases : list of CaseInputs
    campaign : dict
        :func:`postflight.worlds.validation.load_campaign`'s result (the cases' truths).
    model_error : dict or None
        Config ``verdict.model_error``.
    pair_prior : float or None
        Config ``verdict.pair_prior``.

    Returns
    -------
    rows : list of dict
        One score row per case.
    summary : dict
        Correct per plant and all, the calibration (:func:`postflight.worlds.validation.calibration`), the
        mean log posterior of the true model and the largest change of a posterior probability against
        the cases' ``verdict.json`` (0 when the settings are the verdict's own: the rerun reproduces it).
    """
    from ..diagnosis.inference import infer
    from ..worlds.validation import calibration, score_case

    byid = {c["id"]: c for c in campaign["cases"]}
    rows, change = [], 0.0
    for c in cases:
        inf = infer(c.ensembles, c.flight, mission_spec=c.mission_spec, bounds=c.bounds, r_id=c.r_id,
                    reference=c.reference, model_error=model_error, pair_prior=pair_prior)
        cause = [] if inf.outcome != "explained" else inf.best.split("+")
        v = {**c.verdict, "outcome": inf.outcome, "cause": cause,
             "posterior": {k: m.probability for k, m in inf.models.items()},
             "interval": {k: ({**m.intervals, "median": m.median} if "+" not in k else
                              {h: {**m.intervals[h], "median": m.median[h]} for h in m.median})
                          for k, m in inf.models.items() if m.median is not None}}
        old = c.verdict.get("posterior") or {}
        change = max([change] + [abs(v["posterior"].get(k, 0.0) - old.get(k, 0.0)) for k in set(old) | set(v["posterior"])])
        levels = {"a4_deg_s": c.score["a4_ratio"], "rigid_deg": c.score["rigid_ratio"], "draws": {}}
        ref = {"a4_deg_s": 1.0, "rigid_deg": 1.0}
        row = score_case(campaign, byid[c.case], v, levels, ref)
        for k in row:  # the effective truths need the truth file's draws: kept from the score
            if k.startswith("truth_effective_"):
                row[k] = c.score.get(k)
        rows.append(row)
    pt = [r["p_true"] for r in rows if r.get("p_true") is not None]
    summary = {"correct": {}, "calibration": calibration(rows),
               "max_posterior_change": float(change),
               "log_score_true": float(np.mean(np.log(np.maximum(pt, 1e-6)))) if pt else math.nan}
    for plant in sorted({r["plant"] for r in rows}) + ["all"]:
        sel = [r for r in rows if plant in ("all", r["plant"])]
        summary["correct"][plant] = [sum(bool(r["correct"]) for r in sel), len(sel)]
    return rows, summary


def _main(argv=None) -> int:
    import argparse

    import yaml

    from ..errors import PostflightError
    from ..worlds.validation import load_campaign

    p = argparse.ArgumentParser(prog="python -m postflight.stages.calibrate", description=__doc__.split("\n")[0])
    p.add_argument("cases", nargs="+", help="case directories (results/validation/cases/{case})")
    p.add_argument("--campaign", required=True, help="the cases' campaign file (config/tuning.yaml)")
    p.add_argument("--fit", action="store_true", help="fit the model-error SDs and rescore with them")
    p.add_argument("--model-error", help="YAML file {feature: SD} to rescore with (default: none)")
    p.add_argument("--pair-prior", type=float, nargs="*", default=[],
                   help="pair prior weights to rescore with, each in turn (verdict.pair_prior)")
    args = p.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    try:
        camp = load_campaign(args.campaign)
        _refuse_frozen(args.campaign, camp)
        cases = collect(args.cases)
        me = yaml.safe_load(Path(args.model_error).read_text()) if args.model_error else None
        _, base = rescore(cases, camp, me)
        print(json.dumps({"model_error": me, **_brief(base)}, indent=1))
        if args.fit:
            me, rep = fit_model_error(cases)
            print(json.dumps({"fit": rep}, indent=1))
            _, after = rescore(cases, camp, me)
            print(json.dumps({"model_error": me, **_brief(after)}, indent=1))
            print(yaml.safe_dump({"model_error": me}, sort_keys=False))
        for w in args.pair_prior:
            _, r = rescore(cases, camp, me, w)
            print(json.dumps({"pair_prior": w, "model_error": me, **_brief(r)}, indent=1))
    except PostflightError as e:
        print(f"calibrate: error: {e}", file=sys.stderr)
        return 2
    return 0


FROZEN_CAMPAIGN = "config/validation.yaml"


def _refuse_frozen(path: str, camp: dict) -> None:
    """Nothing is tuned on the frozen campaign: refuse its file, or any file with its master seed."""
    from ..errors import ConfigError
    from ..worlds.validation import load_campaign

    frozen = Path(FROZEN_CAMPAIGN)
    if not frozen.exists():
        return
    if Path(path).resolve() == frozen.resolve() or camp.get("master_seed") == load_campaign(frozen)["master_seed"]:
        raise ConfigError(f"{path}: the frozen validation campaign ({FROZEN_CAMPAIGN}, master seed "
                          f"{camp.get('master_seed')}) is never tuned on; calibrate on config/tuning.yaml")


def _brief(summary: dict) -> dict:
    cal = summary["calibration"]
    return {"log_score_true": summary["log_score_true"], "correct": summary["correct"], "brier": cal.get("brier"), "brier_uniform": cal.get("brier_uniform"),
            "coverage80": cal.get("coverage80"), "max_posterior_change": summary["max_posterior_change"],
            "reliability (mean p, frequency, n)": [(round(b["mean_p"], 3), round(b["frequency"], 3), b["n"])
                                                   for b in cal.get("reliability", []) if b["n"]]}


if __name__ == "__main__":
    sys.exit(_main())
