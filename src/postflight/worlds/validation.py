"""The frozen validation campaign's scorer: case scenarios, truth detectability, scores, statistics and the HTML page.

The campaign (``config/validation.yaml``, docs/validation.md) lists every case explicitly.  For
each case the workflow synthesises the truth (:func:`case_scenario`), the same flight with the
hidden effects removed (``reference=True``, for the detectability ratios of :func:`truth_levels`),
runs the analysis on the telemetry alone, then :func:`score_case` compares the verdict with the
case's truth.  :func:`write_cases_csv` and :func:`write_report` aggregate the scores.

This module reads truths and scenarios: it is the scorer, never imported by the analysis
(``postflight.worlds`` is forbidden to every analysing package by the import contracts).
"""

from __future__ import annotations

import base64
import csv
import html
import io
import json
import logging
import math
from pathlib import Path

import numpy as np
import scipy.signal as sg
import scipy.stats as st
import xarray as xr

from ..config import load_yaml, validate
from ..errors import ConfigError

__all__ = ["CAUSES", "OUTCOMES", "load_campaign", "select_cases", "case_scenario", "truth_levels",
           "verdict_outcome", "is_correct", "is_correct_shown", "shown_causes", "masking_members", "score_case", "wilson_interval", "summarise", "write_cases_csv",
           "write_report", "read_rows"]

log = logging.getLogger(__name__)

#: The listed causes and their parameter (the scenario key under ``effects.{cause}``); the same
#: table as :data:`postflight.worlds.synth.EFFECTS` (tests/unit/test_validation_scoring.py checks it).
CAUSES = {"aeroelastic_wind": "meso_rms", "delay": "extra_s", "modal_shape": "ins_slope_factor",
          "modal_frequency": "factor", "modal_damping": "zeta", "backlash": "width_deg"}
#: Verdict outcomes (verdict.json's ``outcome`` field, read first when present; derived for older files).
OUTCOMES = ("nothing_to_explain", "explained", "unexplained")
#: Unmodelled effects (scenario key ``unmodelled.{name}``): the expected verdict names no listed cause.
UNMODELLED = ("thrust_oscillation", "ins_misalignment")
# The truth's effective value of each cause's parameter, from the truth file's ``draws`` attribute
# (scatter draw plus hidden effect): (key, index or None).
_EFFECTIVE = {"aeroelastic_wind": ("meso_rms_m_s", None), "delay": ("extra_delay_s", None),
              "modal_shape": ("slope_ins", 0), "modal_frequency": ("freq", 0), "modal_damping": ("zeta", 0),
              "backlash": ("backlash_deg", None)}
# Detectability bins of the truth's level ratio (effect on / effect off): the blind tests keep a draw at
# 2-60 (test_blind._visible: >= 2 shows clearly, > 60 is a saturated divergence); the other edges are
# assumptions, round values chosen before any case ran.
DETECTABILITY_BINS = ((0.0, 1.5, "< 1.5 (barely)"), (1.5, 2.0, "1.5-2"), (2.0, 5.0, "2-5"), (5.0, 20.0, "5-20"),
                      (20.0, 60.0, "20-60"), (60.0, math.inf, ">= 60 (divergent)"))
#: A hidden cause "shows" when removing it alone changes the truth's 4 Hz level or rigid-band nozzle level
#: by this factor either way: the upper edge of the detectability bin "< 1.5 (barely)", set before any case
#: ran. It measures what the flight's two primary observables show, nothing else: a cause that shows only
#: in the identified frequency or the INS/LINS ratio counts as not shown.
SHOWN_RATIO = 1.5
SIZE_BINS = ((0.0, 1 / 3, "lower third"), (1 / 3, 2 / 3, "middle third"), (2 / 3, 1.0 + 1e-9, "upper third"))
Z95 = float(st.norm.ppf(0.975))  # 1.959964: two-sided 95 % normal quantile


# ------------------------------------------------------------------------------------------ campaign file
def _resolve(rel: str, base: Path) -> Path:
    """A campaign path: relative to the working directory, else to the repository holding the campaign file."""
    p = Path(rel)
    if p.is_absolute() or p.exists():
        return p
    return base / p


def load_campaign(path) -> dict:
    """Read and validate the campaign file; case identifiers unique, every file it names present.

    Parameters
    ----------
    path : path-like
        ``config/validation.yaml`` (schema ``workflow/schemas/validation.schema.yaml``). Paths in it
        are relative to the working directory (the repository root), else to the folder above the
        campaign file's folder.

    Returns
    -------
    dict
        The validated campaign; each case gains ``mission_path``, ``sounding_path`` and, with a flown
        wind, ``flown_wind_path`` (``pathlib.Path``).

    Raises
    ------
    ConfigError
        Schema violation, duplicate case id, a subset naming an unknown case, or a missing file (the
        key ``cases[i].field`` is named).
    """
    path = Path(path)
    camp = validate(load_yaml(path), "validation", path)
    base = path.resolve().parent.parent
    seen = set()
    for i, c in enumerate(camp["cases"]):
        if c["id"] in seen:
            raise ConfigError(f"{path}: key cases[{i}].id: duplicate case id {c['id']!r}")
        seen.add(c["id"])
        unknown = sorted(set(c["effects"]) - set(CAUSES))
        if unknown:
            raise ConfigError(f"{path}: key cases[{i}].effects: unknown cause {unknown[0]!r} "
                              f"(expected one of {', '.join(CAUSES)})")
        hidden = set(c["effects"]) | ({"aeroelastic_wind"} if c.get("flown_wind_meso_rms", 0) > 0 else set())
        if set(_true_causes(c)) != hidden:
            raise ConfigError(f"{path}: key cases[{i}].kind: {c['kind']!r} does not name the hidden causes "
                              f"{sorted(hidden)} (effects, and aeroelastic_wind for a flown profile's meso-scale wind)")
        for key, out in (("mission", "mission_path"), ("sounding", "sounding_path"), ("flown_wind", "flown_wind_path")):
            if key in c:
                p = _resolve(c[key], base)
                if not p.is_file():
                    raise ConfigError(f"{path}: key cases[{i}].{key}: {c[key]} not found (expected a file)")
                c[out] = p
    for name, ids in camp.get("subsets", {}).items():
        missing = [k for k in ids if k not in seen]
        if missing:
            raise ConfigError(f"{path}: key subsets.{name}: unknown case id {missing[0]!r}")
    return camp


def select_cases(campaign: dict, subset=None) -> list[dict]:
    """The cases of the campaign, or of one named subset.

    Parameters
    ----------
    campaign : dict
        :func:`load_campaign`'s result.
    subset : str, optional
        A key of ``subsets`` (e.g. ``"ci"``); None or ``""``: every case.

    Returns
    -------
    list of dict
        The cases, in the file's order.

    Raises
    ------
    ConfigError
        ``subset`` is not a key of ``subsets``.
    """
    if not subset:
        return list(campaign["cases"])
    subsets = campaign.get("subsets", {})
    if subset not in subsets:
        raise ConfigError(f"validation_subset: {subset!r} is not a subset of the campaign "
                          f"(expected one of: {', '.join(sorted(subsets)) or 'none defined'})")
    ids = set(subsets[subset])
    return [c for c in campaign["cases"] if c["id"] in ids]


def case_scenario(campaign: dict, case: dict, *, reference=False, without: str | None = None) -> dict:
    """The scenario file content of one case (``postflight synth`` reads it).

    Parameters
    ----------
    campaign : dict
        :func:`load_campaign`'s result (``nuisance``).
    case : dict
        One entry of ``campaign["cases"]``.
    reference : bool
        True: the same flight with the hidden effects and the unmodelled effects removed (same seed,
        plant, handed sounding and model errors; a flown profile with meso-scale wind replaced by the
        handed sounding and the synthetic low-frequency difference), the reference of the detectability ratios.
    without : str, optional
        A cause the case hides (:func:`masking_members`): the same flight with that cause alone removed
        (a flown profile's meso-scale wind as for ``reference``), everything else kept; the reference of
        whether that cause shows beside the others (:func:`shown_causes`).

    Returns
    -------
    dict
        Scenario keys (workflow/schemas/scenario.schema.yaml). ``plant`` is written only when it is not
        ``lumped`` (the default), so lumped cases run on a scenario schema that predates the key.
    """
    if without is not None and without not in _hidden_values(case):
        raise ConfigError(f"case {case['id']}: --without {without}: not a cause the case hides "
                          f"(expected one of: {', '.join(sorted(_hidden_values(case))) or 'none'})")
    effects = {} if reference else {k: v for k, v in json.loads(json.dumps(case["effects"])).items() if k != without}
    sc = {"mission": str(case["mission_path"]), "seed": int(case["seed"]), "sounding": str(case["sounding_path"]),
          "nuisance": float(campaign["nuisance"]), "effects": effects}
    if case.get("plant", "lumped") != "lumped":
        sc["plant"] = case["plant"]
    meso_off = reference or without == "aeroelastic_wind"
    if "flown_wind_path" in case and not (meso_off and case.get("flown_wind_meso_rms", 0) > 0):
        sc["flown_wind"] = {"sounding": str(case["flown_wind_path"])}
    if case.get("model_errors"):
        sc["model_errors"] = dict(case["model_errors"])
    if case.get("unmodelled") and not reference:
        sc["unmodelled"] = json.loads(json.dumps(case["unmodelled"]))
    return sc


# ------------------------------------------------------------------------------------------ truth levels
def _envelope(x, fs, lo, hi):
    sos = sg.butter(4, [lo, hi], "bandpass", fs=fs, output="sos")
    return np.abs(sg.hilbert(sg.sosfiltfilt(sos, x)))


def truth_levels(path) -> dict:
    """The truth's 4 Hz level and rigid-band nozzle level (tests/integration/test_blind.py ``_truth_levels``).

    Parameters
    ----------
    path : path-like
        Truth NetCDF (``time``, ``time_gnc``, ``rate_est(time_gnc, plane)``, ``deflection(time, plane)``).

    Returns
    -------
    dict
        ``a4_deg_s``: 98th percentile over 15-100 s of the 3-6.5 Hz envelope of the on-board estimated
        rate, the larger plane (deg/s); ``rigid_deg``: RMS over 75-114 s of the 0.1-0.8 Hz nozzle
        deflection, the larger plane (deg); ``draws``: the truth's drawn values (its ``draws`` attribute).
    """
    with xr.open_dataset(path) as t:
        tt = t.time.values
        fs = 1.0 / np.median(np.diff(tt))
        tail = (tt > 75) & (tt < 114)
        tg = t.time_gnc.values
        wg = (tg > 15) & (tg < 100)
        fg = 1.0 / np.median(np.diff(tg))
        a4 = max(np.percentile(_envelope(np.rad2deg(t.rate_est.isel(plane=p).values), fg, 3.0, 6.5)[wg], 98)
                 for p in (0, 1))
        sos = sg.butter(2, [0.1, 0.8], "bandpass", fs=fs, output="sos")
        rg = max(np.sqrt(np.mean(sg.sosfiltfilt(sos, np.rad2deg(t.deflection.isel(plane=p).values))[tail] ** 2))
                 for p in (0, 1))
        draws = json.loads(t.attrs.get("draws", "{}"))
    return {"a4_deg_s": float(a4), "rigid_deg": float(rg), "draws": draws}


# ------------------------------------------------------------------------------------------ scoring
def verdict_outcome(verdict: dict) -> str:
    """Outcome of a verdict: its ``outcome`` field if present, else derived.

    Parameters
    ----------
    verdict : dict
        Parsed ``verdict.json``.

    Returns
    -------
    str
        ``"nothing_to_explain"`` (``discrepancy.explained``), ``"explained"`` (a cause named) or
        ``"unexplained"`` (a discrepancy and no cause).
    """
    if verdict.get("outcome"):
        return str(verdict["outcome"])
    if verdict["discrepancy"].get("explained"):
        return "nothing_to_explain"
    return "explained" if verdict.get("cause") else "unexplained"


def _true_causes(case: dict) -> list[str]:
    """The listed causes a case hides: the ones its ``kind`` names (a flown profile's meso-scale wind is
    ``aeroelastic_wind`` without an ``effects`` entry)."""
    return sorted(k for k in case["kind"].split("+") if k in CAUSES)


def is_correct(case: dict, cause: list) -> bool:
    """Is the verdict's cause the case's expected outcome?

    A listed cause or pair: the named causes equal it (as a set). Zero or reduced damping
    (``modal_damping`` alone): the named causes are a subset of ``{modal_damping}`` (nothing named
    counts as right, as tests/integration/test_blind.py ``_check`` judges its zero-damping case: with the
    loop-added damping of the bending filter, a lightly damped mode can stay within the flight
    uncertainty of the nominal model). ``none`` and unmodelled effects: no listed cause.

    Parameters
    ----------
    case : dict
        One campaign case (its ``kind`` names the hidden causes).
    cause : list of str
        The verdict's ``cause``.

    Returns
    -------
    bool
    """
    true = _true_causes(case)
    if true == ["modal_damping"]:
        return set(cause) <= {"modal_damping"}
    return set(cause) == set(true) and len(cause) == len(set(cause))


def masking_members(case: dict) -> list[str]:
    """The hidden causes of a case with two or more (a flown profile's meso-scale wind counts).

    Each needs a synth without it alone to tell whether it shows beside the others (:func:`shown_causes`).

    Parameters
    ----------
    case : dict
        One campaign case.

    Returns
    -------
    list of str
        Sorted causes; [] for a single cause, whose reference (all effects off) already tells.
    """
    hidden = sorted(c for c in _hidden_values(case) if c in _true_causes(case))
    return hidden if len(hidden) >= 2 else []


def shown_causes(case: dict, levels: dict, reference: dict, without: dict | None = None) -> list[str] | None:
    """The hidden causes that show on the flight's primary observables (:data:`SHOWN_RATIO`).

    A single cause shows when the truth's 4 Hz level or rigid-band nozzle level differs from the
    reference's (all effects off) by :data:`SHOWN_RATIO` or more either way; each cause of a pair when the
    truth differs so from the same flight without that cause alone (a divergent delay masks a wind: the
    flight with both and with the delay alone are the same flight).

    Parameters
    ----------
    case : dict
        The case.
    levels, reference : dict
        :func:`truth_levels` of the truth and of the reference.
    without : dict, optional
        ``{cause: truth_levels}`` of the flight without each cause of :func:`masking_members`.

    Returns
    -------
    list of str or None
        Sorted causes that show; None when a pair's reference without one of its causes is missing.
    """
    def differs(a, b):
        out = False
        for k in ("a4_deg_s", "rigid_deg"):
            if a[k] > 0 and b[k] > 0:
                out |= abs(math.log(a[k] / b[k])) >= math.log(SHOWN_RATIO)
            elif a[k] != b[k]:
                out = True
        return out

    true = _true_causes(case)
    members = masking_members(case)
    if not members:
        return [c for c in true if differs(levels, reference)]
    if without is None or any(c not in without for c in members):
        return None
    return sorted(c for c in members if differs(levels, without[c]))


def is_correct_shown(case: dict, cause: list, shown: list | None) -> bool | None:
    """Is the verdict right about the causes the flight *shows* (:func:`shown_causes`)?

    The named causes must include every cause that shows and be among the hidden ones: a cause that does
    not show may be named or not, no cause that is not hidden may be. A case without a listed cause and
    a reduced damping are judged as by :func:`is_correct`. This sits beside :func:`is_correct` (the
    strict score, which needs every hidden cause named), never in its place.

    Parameters
    ----------
    case : dict
        The case.
    cause : list of str
        The verdict's ``cause``.
    shown : list of str or None
        :func:`shown_causes` (None: not known).

    Returns
    -------
    bool or None
        None when ``shown`` is not known.
    """
    true = _true_causes(case)
    if not true or true == ["modal_damping"]:
        return is_correct(case, cause)
    if shown is None:
        return None
    named = set(cause)
    return len(cause) == len(named) and set(shown) <= named <= set(true)


def _size_position(campaign: dict, case: dict):
    """Mean position of the case's effect sizes in their campaign log ranges (0 lower bound, 1 upper), or None."""
    sizes = campaign.get("sizes", {})
    out = []
    for c, d in _hidden_values(case).items():
        if c not in sizes:
            continue
        s = sizes[c]
        v = float(d)
        x = v - 1.0 if s["scale"] == "factor" else (1.0 - v / campaign["zeta_ref"] if s["scale"] == "damping_loss" else v)
        out.append((math.log(max(x, 1e-12)) - math.log(s["low"])) / (math.log(s["high"]) - math.log(s["low"])))
    return float(np.clip(np.mean(out), 0.0, 1.0)) if out else None


def _hidden_values(case: dict) -> dict:
    """``{cause: scenario value}`` of the causes a case hides (a flown profile: its meso RMS, m/s)."""
    out = {c: case["effects"][c][CAUSES[c]] for c in case["effects"]}
    if case.get("flown_wind_meso_rms", 0) > 0 and "aeroelastic_wind" not in out:
        out["aeroelastic_wind"] = case["flown_wind_meso_rms"]
    return out


def _bin(value, bins):
    if value is None or not np.isfinite(value):
        return "n/a"
    for lo, hi, name in bins:
        if lo <= value < hi:
            return name
    return "n/a"


def _effective(draws: dict, cause: str):
    key, idx = _EFFECTIVE[cause]
    v = draws.get(key)
    if cause == "aeroelastic_wind" and not v:
        v = draws.get("flown_wind_meso_rms_m_s", v)  # the flown profile's meso-scale wind (worlds.synth)
    if v is None:
        return None
    try:
        return float(v[idx]) if idx is not None else float(v)
    except (TypeError, IndexError, ValueError):
        return None


def score_case(campaign: dict, case: dict, verdict: dict, levels: dict, reference: dict,
               without: dict | None = None) -> dict:
    """One row of ``cases.csv``: the case's truth, the verdict's outcome, causes and estimates, the score.

    Parameters
    ----------
    campaign : dict
        :func:`load_campaign`'s result (size ranges).
    case : dict
        The case.
    verdict : dict
        Its parsed ``verdict.json``.
    levels, reference : dict
        :func:`truth_levels` of the truth and of the reference (effects removed; the truth itself for
        a case without effects).
    without : dict, optional
        ``{cause: truth_levels}`` of the same flight without each cause of :func:`masking_members`
        (cases with two or more causes; without it their ``shown`` and ``correct_shown`` are empty).

    Returns
    -------
    dict
        Flat row (JSON-serialisable): identification, truth, detectability ratios (1), outcome, cause,
        ``correct``, ``shown`` and ``correct_shown`` (:func:`is_correct_shown`), per-cause truth, effective truth, estimate and interval (parameter units), evidence.
    """
    cause = list(verdict.get("cause") or [])
    outcome = verdict_outcome(verdict)
    true = _true_causes(case)
    un = sorted(case.get("unmodelled") or {})
    a4r = levels["a4_deg_s"] / reference["a4_deg_s"] if reference["a4_deg_s"] > 0 else math.inf
    rgr = levels["rigid_deg"] / reference["rigid_deg"] if reference["rigid_deg"] > 0 else math.inf
    if not true and not un:
        det = None
    elif true == ["backlash"]:
        det = rgr
    elif "backlash" in true:
        det = max(a4r, rgr)
    else:
        det = a4r
    pos = _size_position(campaign, case)
    row = {
        "case": case["id"], "plant": case.get("plant", "lumped"), "mission": Path(case["mission"]).stem,
        "seed": int(case["seed"]), "sounding": Path(case["sounding"]).name,
        "flown_wind": Path(case["flown_wind"]).name if case.get("flown_wind") else "",
        "kind": case["kind"], "effects": json.dumps(case["effects"], sort_keys=True),
        "model_errors": json.dumps(case.get("model_errors") or {}, sort_keys=True),
        "unmodelled": json.dumps(case.get("unmodelled") or {}, sort_keys=True),
        "expected": "no listed cause" if not true else ("subset of modal_damping" if true == ["modal_damping"]
                                                        else "+".join(true)),
        "a4_ratio": float(a4r), "rigid_ratio": float(rgr),
        "detectability": None if det is None else float(det), "detectability_bin": _bin(det, DETECTABILITY_BINS),
        "size_position": pos, "size_bin": _bin(pos, SIZE_BINS),
        "outcome": outcome, "cause": json.dumps(cause), "predicted": "+".join(sorted(cause)) if cause else outcome,
        "correct": bool(is_correct(case, cause)), "summary": verdict.get("summary", ""),
    }
    shown = shown_causes(case, levels, reference, without)
    row["shown"] = None if shown is None else json.dumps(shown)
    row["correct_shown"] = is_correct_shown(case, cause, shown)
    hyps = verdict.get("hypotheses", {})
    evidence = {}
    hidden = _hidden_values(case)
    for c in CAUSES:
        row[f"truth_{c}"] = float(hidden[c]) if c in hidden else None
        row[f"truth_effective_{c}"] = _effective(levels.get("draws", {}), c) if c in hidden else None
        h = hyps.get(c) if (c in true or c in cause) else None
        est = h.get("estimate") if h else None
        iv = (h.get("interval") or [None, None]) if h else [None, None]
        row[f"estimate_{c}"] = None if est is None else float(est)
        row[f"low_{c}"] = None if iv[0] is None else float(iv[0])
        row[f"high_{c}"] = None if iv[-1] is None else float(iv[-1])
        if h:
            evidence[c] = {"status": h.get("status"), "reproduces_discrepancy": h.get("reproduces_discrepancy"),
                           "misfit_score": h.get("misfit_score"), "contradictions": h.get("contradictions", [])}
    row["evidence"] = json.dumps(evidence, sort_keys=True)
    row.update(_calibration_fields(case, verdict, true, hidden))
    return row


def _true_model(case: dict, true: list) -> str | None:
    """The verdict model key the case's truth is (``nothing``, a cause, ``a+b``); None: not a listed model."""
    if case.get("unmodelled"):
        return None
    return "+".join(sorted(true)) if true else "nothing"


def _calibration_fields(case: dict, verdict: dict, true: list, hidden: dict) -> dict:
    """Posterior of the true model and coverage of the true values by the 80 % credible intervals.

    Reads ``verdict.json``'s ``posterior`` and ``interval`` (empty cells for a verdict without them).
    A reduced damping counts ``modal_damping`` and ``nothing`` together (naming either is right).
    """
    post = verdict.get("posterior") or {}
    intervals = verdict.get("interval") or {}
    tm = _true_model(case, true)
    out = {"posterior": json.dumps(post, sort_keys=True), "true_model": tm or ""}
    if not post or tm is None:
        out["p_true"] = None
    elif tm == "modal_damping":
        out["p_true"] = float(post.get("modal_damping", 0.0) + post.get("nothing", 0.0))
    else:
        out["p_true"] = float(post.get(tm, 0.0))
    for c in CAUSES:
        out[f"post_low80_{c}"] = out[f"post_high80_{c}"] = out[f"covered80_{c}"] = None
        if c not in hidden or c not in true or not intervals:
            continue
        iv = intervals.get(tm, {}).get(c) if tm and "+" in tm else intervals.get(c)
        if not iv or "80" not in iv:
            continue
        lo, hi = (float(x) for x in iv["80"])
        out[f"post_low80_{c}"], out[f"post_high80_{c}"] = lo, hi
        out[f"covered80_{c}"] = bool(lo <= float(hidden[c]) <= hi)
    return out


RELIABILITY_BINS = np.linspace(0.0, 1.0, 6)  # five probability bins of width 0.2


def calibration(rows: list[dict]) -> dict:
    """Brier score, reliability table and 80 % interval coverage of the campaign's posteriors.

    Every case whose truth is a listed model (``nothing``, a cause, a pair) contributes one
    (probability, outcome) pair per model of its posterior (outcome 1 for the true model; a
    reduced damping: ``modal_damping`` and ``nothing`` merged). The Brier score is the mean over
    cases of the sum of squared errors over the models; ``brier_uniform`` is that of a posterior
    spread evenly over the same models (the no-skill reference). Reliability: per probability bin,
    the mean probability and the observed frequency with its Wilson 95 % interval. Coverage: the
    fraction of true causes' values inside their 80 % credible interval, with its Wilson interval.

    Parameters
    ----------
    rows : list of dict
        :func:`score_case` rows.

    Returns
    -------
    dict
        ``n_cases``, ``brier``, ``brier_uniform``, ``reliability`` (list of ``{low, high, n, mean_p,
        frequency, wlow, whigh}``), ``coverage80`` (``{n, covered, rate, low, high}``).
    """
    pairs, brier, brier_u = [], [], []
    for r in rows:
        post = json.loads(r.get("posterior") or "{}")
        tm = r.get("true_model")
        if not post or not tm:
            continue
        if tm == "modal_damping":
            post = dict(post)
            post["modal_damping"] = post.get("modal_damping", 0.0) + post.pop("nothing", 0.0)
        keys = sorted(set(post) | {tm})
        e = [(float(post.get(k, 0.0)), 1.0 if k == tm else 0.0) for k in keys]
        pairs += e
        brier.append(sum((p - o) ** 2 for p, o in e))
        brier_u.append(sum((1.0 / len(keys) - o) ** 2 for _, o in e))
    rel = []
    if pairs:
        p = np.array([a for a, _ in pairs])
        o = np.array([b for _, b in pairs])
        for lo, hi in zip(RELIABILITY_BINS[:-1], RELIABILITY_BINS[1:]):
            sel = (p >= lo) & ((p < hi) if hi < 1 else (p <= hi))
            n = int(sel.sum())
            k = int(o[sel].sum())
            f = _proportion(k, n)
            rel.append({"low": float(lo), "high": float(hi), "n": n, "mean_p": float(p[sel].mean()) if n else math.nan,
                        "frequency": f["rate"], "wlow": f["low"], "whigh": f["high"]})
    cov = [r[f"covered80_{c}"] for r in rows for c in CAUSES if r.get(f"covered80_{c}") is not None]
    k = int(sum(bool(x) for x in cov))
    return {"n_cases": len(brier), "brier": float(np.mean(brier)) if brier else math.nan,
            "brier_uniform": float(np.mean(brier_u)) if brier_u else math.nan, "reliability": rel,
            "coverage80": {"covered": k, **_proportion(k, len(cov))}}


# ------------------------------------------------------------------------------------------ statistics
def wilson_interval(k: int, n: int, *, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (Wilson 1927; Newcombe 1998, method 3).

    Parameters
    ----------
    k : int
        Successes.
    n : int
        Trials (0 gives ``(nan, nan)``).
    z : float
        Normal quantile (1.96 for 95 %).

    Returns
    -------
    (float, float)
        Lower and upper bound, 1.
    """
    if n < 0 or k < 0 or k > n:
        raise ValueError(f"wilson_interval: expected 0 <= k <= n, got k={k}, n={n}")
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    den = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z / den * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return (max(0.0, centre - half), min(1.0, centre + half))


def _proportion(k: int, n: int) -> dict:
    """``{n, rate, low, high}``: the proportion k/n with its Wilson 95 % interval (NaN for n = 0)."""
    lo, hi = wilson_interval(k, n)
    return {"n": n, "rate": k / n if n else math.nan, "low": lo, "high": hi}


def _rate(rows) -> dict:
    k = sum(1 for r in rows if r["correct"])
    return {"correct": k, **_proportion(k, len(rows))}


def _rate_shown(rows) -> dict:
    """Like :func:`_rate` for ``correct_shown``, over the rows where it is known (``unknown``: the others)."""
    known = [r for r in rows if r.get("correct_shown") is not None]
    k = sum(1 for r in known if r["correct_shown"])
    return {"correct": k, "unknown": len(rows) - len(known), **_proportion(k, len(known))}


def summarise(rows: list[dict]) -> dict:
    """Proportions correct with Wilson 95 % intervals: overall, per plant, kind, detectability and size bin, and the confusion matrix.

    Parameters
    ----------
    rows : list of dict
        :func:`score_case` rows.

    Returns
    -------
    dict
        ``overall``, ``plant``, ``kind``, ``detectability``, ``size``, ``plant_detectability``
        (``{group: {n, correct, rate, low, high}}``), ``shown`` (the same for ``correct_shown``, overall
        and per plant, with ``unknown``), ``confusion`` (``{kind: {predicted: count}}``) and
        ``misses`` (the rows not correct).
    """
    def by(key):
        groups = {}
        for r in rows:
            groups.setdefault(key(r), []).append(r)
        return {g: _rate(v) for g, v in sorted(groups.items())}

    conf = {}
    for r in rows:
        conf.setdefault(r["kind"], {}).setdefault(r["predicted"], 0)
        conf[r["kind"]][r["predicted"]] += 1
    shown = {"all": _rate_shown(rows), **{p: _rate_shown([r for r in rows if r["plant"] == p])
                                          for p in sorted({r["plant"] for r in rows})}}
    return {"overall": _rate(rows), "plant": by(lambda r: r["plant"]), "kind": by(lambda r: r["kind"]), "shown": shown,
            "calibration": {"all": calibration(rows),
                            **{p: calibration([r for r in rows if r["plant"] == p])
                               for p in sorted({r["plant"] for r in rows})}},
            "listed_on_no_cause": _listed_on_no_cause(rows),
            "detectability": by(lambda r: r["detectability_bin"]), "size": by(lambda r: r["size_bin"]),
            "plant_detectability": by(lambda r: f"{r['plant']}, {r['detectability_bin']}"),
            "confusion": conf, "misses": [r for r in rows if not r["correct"]]}


def _listed_on_no_cause(rows: list[dict]) -> dict:
    """Per plant: how many nothing/unmodelled cases got a listed cause (Wilson 95 % interval)."""
    out = {}
    for p in sorted({r["plant"] for r in rows}):
        sel = [r for r in rows if r["plant"] == p and r["expected"] == "no listed cause"]
        k = sum(1 for r in sel if json.loads(r["cause"] or "[]"))
        out[p] = {"listed": k, **_proportion(k, len(sel))}
    return out


def _reliability_figure(cal: dict) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.0, 4.6))
    ax.plot([0, 1], [0, 1], "k:", lw=1, label="perfect calibration")
    for name, c in cal.items():
        rel = [b for b in c["reliability"] if b["n"] > 0]
        if not rel:
            continue
        x = [b["mean_p"] for b in rel]
        y = [b["frequency"] for b in rel]
        # Wilson bounds at a frequency of 0 or 1 equal it up to rounding: clip the bars at zero length
        err = [[max(b["frequency"] - b["wlow"], 0.0) for b in rel], [max(b["whigh"] - b["frequency"], 0.0) for b in rel]]
        ax.errorbar(x, y, yerr=err, fmt="o-", capsize=3, label=f"{name} (Brier {c['brier']:.3f}, "
                                                              f"uniform {c['brier_uniform']:.3f})")
    ax.set_xlabel("posterior probability of a model (bin mean)")
    ax.set_ylabel("frequency the model is the truth")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return _png(fig)


def _calibration_html(s: dict) -> str:
    cal = s["calibration"]
    rows = ""
    for name, c in cal.items():
        cv = c["coverage80"]
        rows += (f"<tr><td>{html.escape(name)}</td><td>{c['n_cases']}</td><td>{_fmt(c['brier'])}</td>"
                 f"<td>{_fmt(c['brier_uniform'])}</td><td>{cv['covered']}/{cv['n']} = "
                 f"{_fmt(100 * cv['rate'] if cv['n'] else math.nan, 2)} % [{_fmt(100 * cv['low'], 2)}, "
                 f"{_fmt(100 * cv['high'], 2)}]</td></tr>")
    rel = ""
    for b in cal["all"]["reliability"]:
        rel += (f"<tr><td>{b['low']:.1f}-{b['high']:.1f}</td><td>{b['n']}</td><td>{_fmt(b['mean_p'])}</td>"
                f"<td>{_fmt(b['frequency'])}</td><td>[{_fmt(b['wlow'])}, {_fmt(b['whigh'])}]</td></tr>")
    lnc = "".join(f"<li><b>{html.escape(p)}</b>: {d['listed']}/{d['n']} nothing/unmodelled cases got a listed cause"
                  f" ({_fmt(100 * d['rate'] if d['n'] else math.nan, 2)} %, Wilson [{_fmt(100 * d['low'], 2)}, "
                  f"{_fmt(100 * d['high'], 2)}] %)</li>" for p, d in s["listed_on_no_cause"].items())
    return f"""<h2>Calibration of the posterior probabilities</h2>
<p>Every case whose truth is a listed model (nothing, a cause, a pair; not the unmodelled effects) gives one
(probability, truth) pair per model of its posterior (verdict.json, posterior). Brier score: mean over cases of the
squared errors summed over the models (lower is better; "uniform": the posterior spread evenly over the same
models). Coverage: true values inside their 80 % credible interval (verdict.json, interval; calibrated: 70-90 %).</p>
<table><tr><th>plant</th><th>cases</th><th>Brier</th><th>Brier, uniform</th><th>80 % interval coverage</th></tr>
{rows}</table>
<img src="{_reliability_figure(cal)}" alt="reliability diagram">
<table><tr><th>probability bin</th><th>n</th><th>mean probability</th><th>frequency</th><th>Wilson 95 %</th></tr>
{rel}</table><ul>{lnc}</ul>
"""


# ------------------------------------------------------------------------------------------ outputs
def _columns():
    head = ["case", "plant", "mission", "seed", "sounding", "flown_wind", "kind", "effects", "model_errors",
            "unmodelled", "expected", "outcome", "cause", "predicted", "correct", "shown", "correct_shown", "a4_ratio",
            "rigid_ratio", "detectability", "detectability_bin", "size_position", "size_bin"]
    per = [f"{p}_{c}" for c in CAUSES for p in ("truth", "truth_effective", "estimate", "low", "high",
                                                "post_low80", "post_high80", "covered80")]
    return head + per + ["true_model", "p_true", "posterior", "summary", "evidence"]


def write_cases_csv(rows: list[dict], path) -> Path:
    """Write ``cases.csv`` (one row a case, the columns of :func:`score_case`; empty cell: no value).

    Parameters
    ----------
    rows : list of dict
        :func:`score_case` rows.
    path : path-like
        CSV file to write.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    cols = _columns()
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r.get(k) is None else (repr(r[k]) if isinstance(r[k], float) else r[k]))
                        for k in cols})
    return path


def read_rows(paths) -> list[dict]:
    """Read per-case score files (JSON rows, :func:`score_case`).

    Parameters
    ----------
    paths : iterable of path-like
        ``score.json`` files.

    Returns
    -------
    list of dict
    """
    out = []
    for p in paths:
        try:
            out.append(json.loads(Path(p).read_text()))
        except (OSError, json.JSONDecodeError) as e:
            raise ConfigError(f"{p}: cannot read the case score ({e})") from e
    return out


def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    import matplotlib.pyplot as plt

    plt.close(fig)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def _parameter_figure(rows):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(13, 7.5))
    colours = {"lumped": "tab:blue", "distributed": "tab:orange"}
    for ax, c in zip(axes.flat, CAUSES):
        shown = False
        for r in rows:
            t = r.get(f"truth_effective_{c}")
            t = r.get(f"truth_{c}") if t is None else t
            e = r.get(f"estimate_{c}")
            if t is None or e is None:
                continue
            lo, hi = r.get(f"low_{c}"), r.get(f"high_{c}")
            yerr = None if lo is None or hi is None else [[max(e - lo, 0)], [max(hi - e, 0)]]
            col = colours.get(r["plant"], "k")
            ax.errorbar([t], [e], yerr=yerr, fmt="o", color=col, mfc=col if r["correct"] else "white",
                        ms=5, capsize=2, lw=0.8)
            shown = True
        if shown:
            lim = [min(ax.get_xlim()[0], ax.get_ylim()[0]), max(ax.get_xlim()[1], ax.get_ylim()[1])]
            ax.plot(lim, lim, "k--", lw=0.7)
        else:
            ax.text(0.5, 0.5, "no case with this cause", ha="center", va="center", transform=ax.transAxes)
            ax.set_xticks([])
            ax.set_yticks([])
        ax.set_title(f"{c} ({CAUSES[c]})", fontsize=9)
        ax.set_xlabel("truth (effective, from the truth's draws)", fontsize=8)
        ax.set_ylabel("estimate and interval", fontsize=8)
    handles = [plt.Line2D([], [], marker="o", ls="", color=v, label=k) for k, v in colours.items()]
    handles.append(plt.Line2D([], [], marker="o", ls="", color="k", mfc="white", label="verdict wrong"))
    fig.subplots_adjust(hspace=0.45, wspace=0.3)
    fig.legend(handles=handles, loc="upper center", ncol=3, fontsize=8)
    return _png(fig)


def _detectability_figure(rows):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 3.2))
    kinds = sorted({r["kind"] for r in rows if r["detectability"] is not None})
    for i, k in enumerate(kinds):
        for r in rows:
            if r["kind"] == k and r["detectability"] is not None:
                ax.plot(r["detectability"], i, "o", color="tab:green" if r["correct"] else "tab:red",
                        mfc="none" if r["plant"] == "distributed" else None, ms=6)
    ax.set_yticks(range(len(kinds)), kinds, fontsize=8)
    ax.set_xscale("log")
    ax.axvline(2.0, color="k", lw=0.7, ls="--")
    ax.axvline(60.0, color="k", lw=0.7, ls=":")
    ax.set_xlabel("detectability: truth level / same flight without the effect (1); blind tests keep 2 (dashed) "
                  "to 60 (dotted)", fontsize=8)
    ax.set_title("green right, red wrong; filled lumped, open distributed", fontsize=9)
    return _png(fig)


def _fmt_rate(d):
    if not d["n"]:
        return "-"
    return f"{d['correct']}/{d['n']} = {100 * d['rate']:.0f} % [{100 * d['low']:.0f}, {100 * d['high']:.0f}]"


def _table(title, groups, first):
    body = "".join(f"<tr><td>{html.escape(str(g))}</td><td>{d['n']}</td><td>{_fmt_rate(d)}</td></tr>"
                   for g, d in groups.items())
    return (f"<h3>{html.escape(title)}</h3><table><tr><th>{html.escape(first)}</th><th>cases</th>"
            f"<th>correct, Wilson 95 %</th></tr>{body}</table>")


def _fmt(v, nd=3):
    if v is None or v == "":
        return ""
    if isinstance(v, float):
        return f"{v:.{nd}g}"
    return html.escape(str(v))


def write_report(rows: list[dict], path, *, title="postflight validation campaign", settings=None,
                 failed=()) -> Path:
    """Write the self-contained HTML page of the campaign (inline PNG figures, no network).

    Parameters
    ----------
    rows : list of dict
        :func:`score_case` rows.
    path : path-like
        HTML file to write.
    title : str
        Page title.
    settings : dict, optional
        The campaign's analysis settings, shown on the page.
    failed : sequence of str
        Case ids scored as missing (listed; the workflow itself stops on a failed job).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    s = summarise(rows)
    head = "".join(f"<li><b>{html.escape(p)}</b>: {_fmt_rate(d)}</li>" for p, d in s["plant"].items())
    cols = sorted({r["predicted"] for r in rows}, key=lambda c: (c not in OUTCOMES, c))
    conf = "<tr><th>truth \\ verdict</th>" + "".join(f"<th>{html.escape(c)}</th>" for c in cols) + "<th>correct</th></tr>"
    for k in sorted(s["confusion"]):
        d = s["kind"][k]
        conf += f"<tr><td>{html.escape(k)}</td>" + "".join(
            f"<td>{s['confusion'][k].get(c, '') or ''}</td>" for c in cols) + f"<td>{_fmt_rate(d)}</td></tr>"
    miss_cols = ["case", "plant", "mission", "kind", "effects", "model_errors", "unmodelled", "sounding",
                 "flown_wind", "detectability", "a4_ratio", "rigid_ratio", "outcome", "predicted", "summary", "evidence"]
    misses = "<tr>" + "".join(f"<th>{c}</th>" for c in miss_cols) + "</tr>" + "".join(
        "<tr>" + "".join(f"<td>{_fmt(r.get(c))}</td>" for c in miss_cols) + "</tr>" for r in s["misses"])
    allc = ["case", "plant", "kind", "effects", "detectability", "outcome", "predicted", "correct", "shown",
            "correct_shown"]
    every = "<tr>" + "".join(f"<th>{c}</th>" for c in allc) + "</tr>" + "".join(
        "<tr>" + "".join(f"<td>{_fmt(r.get(c))}</td>" for c in allc) + "</tr>" for r in rows)
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body{{font-family:sans-serif;max-width:1200px;margin:2em auto;line-height:1.35}}
table{{border-collapse:collapse;margin:0.5em 0 1.5em}}td,th{{border:1px solid #bbb;padding:2px 6px;font-size:0.85em;
vertical-align:top}}th{{background:#eee}}td{{max-width:28em;overflow-wrap:anywhere}}</style></head><body>
<h1>{html.escape(title)}</h1>
<p>{s['overall']['n']} cases; a case is right when the verdict's outcome is its expected one (docs/validation.md):
a listed cause or pair named exactly (zero or reduced damping: nothing or <code>modal_damping</code>), none named for
<code>none</code> and the unmodelled effects. Proportions with Wilson 95 % intervals.</p>
<div id="summary" style="border:2px solid #0b5394;background:#eef4fb;padding:.2em 1em;margin:1em 0">
<h2>Headline</h2><ul><li><b>all</b>: {_fmt_rate(s['overall'])}</li>{head}</ul>
<p>Scored on the causes the flight shows (beside the strict score above, never in its place): a hidden cause
shows when removing it alone changes the truth's 4 Hz level or rigid-band nozzle level by a factor
{SHOWN_RATIO} or more (a divergent delay masks a wind beside it); the verdict must name every cause that shows and
no cause that is not hidden.</p>
<ul>{"".join(f"<li><b>{html.escape(p)}</b>: {_fmt_rate(d)}" + (f" ({d['unknown']} cases not known: a synth without one of their causes is missing)" if d["unknown"] else "") + "</li>" for p, d in s["shown"].items())}</ul>
</div>
{"<p><b>Cases without a score:</b> " + html.escape(", ".join(failed)) + "</p>" if failed else ""}
<h2>Confusion matrix</h2><p>Rows: the truth's kind; columns: the verdict's outcome, or the named cause(s) when it
names one.</p><table>{conf}</table>
{_calibration_html(s)}
<h2>Breakdown</h2>
{_table("per plant", s["plant"], "plant")}
{_table("per effect kind", s["kind"], "kind")}
{_table("per detectability (truth level ratio, effect on / off; backlash: rigid-band nozzle ratio)", s["detectability"], "ratio")}
{_table("per size (position of the effect size in its campaign log range)", s["size"], "size")}
{_table("per plant and detectability", s["plant_detectability"], "plant, ratio")}
<h2>Parameter estimates against truth</h2><p>Each true or named cause's fitted parameter and interval (verdict.json)
against the truth's effective value (scatter draw and hidden effect); filled: verdict right.</p>
<img src="{_parameter_figure(rows)}" alt="estimates against truth">
<h2>Right and wrong against detectability</h2><img src="{_detectability_figure(rows)}" alt="detectability">
<h2>Misses ({len(s['misses'])})</h2><table>{misses}</table>
<h2>Every case</h2><table>{every}</table>
<h2>Analysis settings</h2><pre>{html.escape(json.dumps(settings or {}, indent=1, sort_keys=True))}</pre>
</body></html>
"""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(page)
    return path
