#!/usr/bin/env python
"""Write config/validation.yaml: the frozen case list of the validation campaign (run once; documentation).

    python workflow/scripts/make_validation_cases.py [--out config/validation.yaml]

The YAML it writes is the frozen truth of the campaign: every case explicit (seed, plant, mission,
handed sounding, flown wind, effects, model errors, unmodelled). This script only documents how it
was drawn, from the fixed master seed ``MASTER_SEED``; rerunning it rewrites the same file
(byte-identical for the same inputs: the list of ``resources/flown_winds/`` profiles and the
constants below). Nothing is tuned on the campaign: the tuning set is tests/integration/test_blind.py.

Case mix, per plant (``lumped``, ``distributed``):

* each of the 6 listed causes at ``N_SIZES`` sizes, spread log-uniformly (stratified: one draw in
  each of ``N_SIZES`` equal log-intervals) from about half the blind tests' lower ``RANGES`` bound to
  their upper bound (``SIZES``; for a factor the size is ``factor - 1``; damping: see ``SIZES``);
* ``none`` (distributed: half of them with model errors);
* pairs of causes (``PAIRS``);
* unmodelled effects (distributed only: the lumped world cannot express them), a thrust oscillation
  near the first mode and an INS misalignment;
* aeroelastic_wind also hidden as a flown-wind profile's own meso-scale wind (``FLOWN_PAIRS``), when
  ``resources/flown_winds/`` holds profiles;
* model errors only on distributed cases (the lumped world raises a ConfigError for the
  keys it cannot express), on half of the distributed cause and pair cases.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[2]
MASTER_SEED = 20261216  # assumption: the date the campaign was frozen; any fixed integer would do

# Seeds already used in development or tuning (must not reappear in the campaign):
# the blind tests' default base 20120213 + 97 i (i < 8 cases, 100 for margin) and the bases
# 777, 31415, 1-5 (POSTFLIGHT_BLIND_SEED in development), the RANGES measurement seeds 7 and 2012,
# the demo scenarios' seeds (config/scenarios/*.yaml: 2012, 2013) and seed 20120601 (docs/verdict.md).
BLIND_BASES = (20120213, 777, 31415, 1, 2, 3, 4, 5)
RESERVED_EXTRA = (7, 2012, 2013, 20120601)


def reserved_seeds() -> set[int]:
    """Seeds the campaign may not use (blind-test and development seeds)."""
    out = {b + 97 * i for b in BLIND_BASES for i in range(100)}
    return out | set(RESERVED_EXTRA)


# cause -> (parameter, low, high, scale): the truth sizes. Blind RANGES (test_blind.py) and the
# campaign range, from about half the lower bound's size to the upper bound:
#   aeroelastic_wind meso_rms 1.4-2.4 m/s     -> 0.7-2.4 m/s            (log-uniform in the value)
#   delay extra_s 0.04-0.09 s                 -> 0.02-0.09 s            (log-uniform in the value)
#   modal_shape ins_slope_factor 1.8-3.5      -> 1.4-3.5 (size f-1 0.4-2.5, log-uniform in f-1)
#   modal_frequency factor 1.2-1.4            -> 1.1-1.4 (size f-1 0.1-0.4, log-uniform in f-1)
#   backlash width_deg 0.06-0.3 deg           -> 0.03-0.3 deg           (log-uniform in the value)
#   modal_damping zeta: no blind RANGES entry (the blind case sets zeta 0); the size is the loss of
#     damping against the public 0.8 % structural damping (mission scatter 0.5-1.2 %):
#     zeta = 0.008 * (1 - s), s log-uniform in 0.25-1.0 (zeta 0.006 down to 0).
SIZES = {
    "aeroelastic_wind": ("meso_rms", 0.7, 2.4, "value"),
    "delay": ("extra_s", 0.02, 0.09, "value"),
    "modal_shape": ("ins_slope_factor", 0.4, 2.5, "factor"),
    "modal_frequency": ("factor", 0.1, 0.4, "factor"),
    "modal_damping": ("zeta", 0.25, 1.0, "damping_loss"),
    "backlash": ("width_deg", 0.03, 0.3, "value"),
}
ZETA_REF = 0.008  # public: 0.8 % first-mode structural damping (config/missions/VV01.yaml modal_damping source)
N_SIZES = 5
PAIRS = [("aeroelastic_wind", "backlash"), ("aeroelastic_wind", "modal_frequency"), ("delay", "backlash"),
         ("aeroelastic_wind", "delay")]
N_PAIR = {"lumped": 3, "distributed": 2}  # per pair
N_NONE = {"lumped": 8, "distributed": 6}
N_THRUST_OSC, N_MISALIGN = 5, 3  # distributed only
MISSIONS = {"config/missions/VV01.yaml": 0.75, "config/missions/VV02.yaml": 0.25}
HANDED = ["resources/soundings/20110522_OUN_12Z.txt", "resources/soundings/jan20_sounding.txt"]
# Flown-wind profiles (resources/flown_winds/) carry their own meso-scale wind: flying one *is* the
# aeroelastic_wind cause (resources/flown_winds/README.md, "Scoring"). So they are used only as a second way of
# hiding that cause: per plant, 3 single aeroelastic_wind cases (one per profile meso RMS 0.8, 1.3, 1.8 m/s) and
# 3 pairs with it, the analysts handed the profile's base sounding. They are drawn after every other case from
# their own stream ([MASTER_SEED, 1]), so the other cases do not depend on whether the profiles exist.
FLOWN_PAIRS = ["backlash", "modal_frequency", "delay"]
FLOWN_BASE = {"oun20110522": "resources/soundings/20110522_OUN_12Z.txt",
              "oun20130120": "resources/soundings/jan20_sounding.txt"}
# model errors (the scenario keys): ranges drawn uniformly; excitation_scale and meso_slope are the project's
# stated ranges (docs/validation.md), the others assumptions of plausible pre-flight model errors (a few per cent, tens of per cent)
MODEL_ERRORS = {"excitation_scale": (0.3, 3.0, "log"), "meso_slope": (-3.4, -2.6, "lin"),
                "cnaphi_scale": (0.8, 1.25, "log"), "estimator_gain": (0.98, 1.02, "lin"),
                "frequency_drift": (0.95, 1.05, "lin")}
# thrust oscillation: public first-mode frequency ~4 Hz (the paper); frequencies 3.5-4.8 Hz around it,
# amplitude log-uniform 2-20 kN (assumption: of the order of 0.1-1 % of the P80's ~2.3 MN thrust)
THRUST_OSC = {"frequency_hz": (3.5, 4.8), "amplitude_n": (2.0e3, 2.0e4)}
MISALIGN_DEG = (0.2, 2.0)  # assumption: INS mounting misalignment about roll, log-uniform
CI_SUBSET_KINDS = ["aeroelastic_wind", "backlash", "delay", "modal_frequency", "none", "aeroelastic_wind+backlash"]


def _round(x, n=4):
    return float(np.round(float(x), n))


def _size_value(cause, s):
    par, lo, hi, scale = SIZES[cause]
    if scale == "factor":
        return _round(1.0 + s)
    if scale == "damping_loss":
        return _round(ZETA_REF * (1.0 - s), 5)
    return _round(s)


def _stratified(rng, lo, hi, n):
    """n log-uniform draws, one in each of n equal log-intervals of [lo, hi], shuffled."""
    edges = np.linspace(np.log(lo), np.log(hi), n + 1)
    v = np.exp(rng.uniform(edges[:-1], edges[1:]))
    return v[rng.permutation(n)]


def _model_errors(rng):
    out = {}
    for k, (lo, hi, kind) in MODEL_ERRORS.items():
        v = np.exp(rng.uniform(np.log(lo), np.log(hi))) if kind == "log" else rng.uniform(lo, hi)
        out[k] = _round(v)
    return out


def build(flown_winds: list[str], master: int = MASTER_SEED, reserved_extra=()) -> dict:
    """The campaign's case list (deterministic in ``master`` and ``flown_winds``)."""
    rng = np.random.default_rng(master)
    reserved = reserved_seeds() | set(reserved_extra)
    used: set[int] = set()

    def seed():
        while True:
            s = int(rng.integers(10**6, 2**31 - 1))
            if s not in reserved and s not in used:
                used.add(s)
                return s

    cases = []
    for plant in ("lumped", "distributed"):
        specs = []  # (kind, effects, unmodelled, wants_model_errors)
        for cause, (par, lo, hi, _) in SIZES.items():
            for i, s in enumerate(_stratified(rng, lo, hi, N_SIZES)):
                specs.append((cause, {cause: {par: _size_value(cause, s)}}, None, i % 2 == 1))
        for a, b in PAIRS:
            for i in range(N_PAIR[plant]):
                eff = {}
                for c in (a, b):
                    par, lo, hi, _ = SIZES[c]
                    # pairs: sizes in the upper half of the log range (each alone should show)
                    s = np.exp(rng.uniform(0.5 * (np.log(lo) + np.log(hi)), np.log(hi)))
                    eff[c] = {par: _size_value(c, s)}
                specs.append((f"{a}+{b}", eff, None, i % 2 == 0))
        for i in range(N_NONE[plant]):
            specs.append(("none", {}, None, i % 2 == 1))
        if plant == "distributed":
            for _ in range(N_THRUST_OSC):
                un = {"thrust_oscillation": {
                    "frequency_hz": _round(rng.uniform(*THRUST_OSC["frequency_hz"]), 3),
                    "amplitude_n": _round(np.exp(rng.uniform(*np.log(THRUST_OSC["amplitude_n"]))), 0)}}
                specs.append(("thrust_oscillation", {}, un, False))
            for _ in range(N_MISALIGN):
                un = {"ins_misalignment": {"deg": _round(np.exp(rng.uniform(*np.log(MISALIGN_DEG))), 3)}}
                specs.append(("ins_misalignment", {}, un, False))
        for kind, eff, un, wants_me in specs:
            missions, p = list(MISSIONS), list(MISSIONS.values())
            case = {"id": f"{plant[0]}{len([c for c in cases if c['plant'] == plant]) + 1:03d}",
                    "kind": kind, "plant": plant, "seed": seed(),
                    "mission": missions[int(rng.choice(len(missions), p=p))],
                    "sounding": HANDED[int(rng.integers(len(HANDED)))],
                    "effects": eff}
            rng.uniform()  # stream position kept (a draft drew a flown-wind flag here; the frozen seeds follow it)
            me = _model_errors(rng)  # drawn for every case, kept where wanted: one case's draw never shifts another's
            if plant == "distributed" and wants_me:
                case["model_errors"] = me
            if un:
                case["unmodelled"] = un
            cases.append(case)
    cases += _flown_cases(flown_winds, cases, used, reserved, master)
    ids = [c["id"] for c in cases]
    ci = []
    for kind in CI_SUBSET_KINDS:  # the median-size lumped case of each kind (the CI run checks the machinery;
        # the strongest sizes can make the truth diverge, measured: delay 0.067 s, frequency x1.40)
        cand = sorted((c for c in cases if c["plant"] == "lumped" and c["kind"] == kind and "flown_wind" not in c),
                      key=_strength)
        ci.append(cand[len(cand) // 2]["id"])
    assert len(set(ids)) == len(ids)
    # "half": every second case in file order, for a campaign run at half the cost (declared before any run of
    # the inference it measures; the case order is the draw order above, so both plants and every kind are in it)
    return {"cases": cases, "subsets": {"ci": ci, "half": ids[::2]}}


def _flown_cases(flown_winds, cases, used, reserved, master=MASTER_SEED):
    """aeroelastic_wind hidden as a flown-wind profile's meso-scale wind (alone and paired), per plant."""
    if not flown_winds:
        return []
    import xarray as xr

    rng = np.random.default_rng([master, 1])
    meso = {}
    for f in flown_winds:
        with xr.open_dataset(ROOT / f) as d:
            meso[f] = _round(float(d.attrs["meso_rms_m_s"]))
    out = []
    for k, plant in enumerate(("lumped", "distributed")):
        n = len([c for c in cases if c["plant"] == plant])
        profiles = flown_winds[3 * k:3 * k + 3] + flown_winds[3 * (1 - k):3 * (1 - k) + 3]
        for j, fw in enumerate(profiles[:6]):
            while True:
                seed = int(rng.integers(10**6, 2**31 - 1))
                if seed not in reserved and seed not in used:
                    used.add(seed)
                    break
            eff = {}
            if j >= 3:
                c = FLOWN_PAIRS[j - 3]
                par, lo, hi, _ = SIZES[c]
                eff[c] = {par: _size_value(c, np.exp(rng.uniform(0.5 * (np.log(lo) + np.log(hi)), np.log(hi))))}
            base = next(v for p, v in FLOWN_BASE.items() if Path(fw).name.startswith(p))
            missions, p = list(MISSIONS), list(MISSIONS.values())
            n += 1
            out.append({"id": f"{plant[0]}{n:03d}", "kind": "+".join(["aeroelastic_wind"] + sorted(eff)),
                        "plant": plant, "seed": seed, "mission": missions[int(rng.choice(len(missions), p=p))],
                        "sounding": base, "effects": eff, "flown_wind": fw, "flown_wind_meso_rms": meso[fw]})
    return out


def _strength(case):
    """Position of a case's sizes in their log ranges (0 weakest, 1 strongest; mean over its causes)."""
    out = []
    for c, d in {**case["effects"], **({"aeroelastic_wind": {"meso_rms": case["flown_wind_meso_rms"]}}
                                       if "flown_wind_meso_rms" in case else {})}.items():
        par, lo, hi, scale = SIZES[c]
        v = d[par]
        s = v - 1.0 if scale == "factor" else (1.0 - v / ZETA_REF if scale == "damping_loss" else v)
        out.append((np.log(max(s, 1e-9)) - np.log(lo)) / (np.log(hi) - np.log(lo)))
    return float(np.mean(out)) if out else 0.0


HEADER = """\
# The frozen validation campaign (docs/validation.md): `snakemake -j2 validation`.
# GENERATED ONCE by workflow/scripts/make_validation_cases.py (master seed {master}); that script
# documents how the cases were drawn, this file is the frozen truth. Do not edit the cases, do not use
# them (or their seeds) in any test or tuning: the tuning set is tests/integration/test_blind.py.
# Validated against workflow/schemas/validation.schema.yaml.
"""

SETTINGS = {
    # The analysis of every case: the blind tests' reduced configuration (test_blind.py FAST: bounds, 5
    # verdict members) with grids of 5 instead of 6 and hypothesis ensembles of 4 instead of 5 (the
    # workflow's own config/config.yaml uses 4), for the 2-core budget below.
    # Budget (measured on the CI subset, docs/validation.md): one job per core, NUMBA_NUM_THREADS=1,
    # CPU time per lumped case: synth ~4 s, reference synth ~5 s, analysis 43-57 s with ensembles of 5
    # (~20 % less with 4), score ~3 s: ~55 s x 102 cases / 2 cores = ~47 min, leaving ~13 min for the
    # distributed plant's synths (not measured yet: it had not landed when this file was frozen).
    "analysis": {
        "config": "config/config.yaml",
        "members": 5,
        "hypotheses": {h: {"bounds": b, "grid": 5, "ensemble": 4} for h, b in {
            "delay": [0.0, 0.10], "modal_shape": [1.0, 5.0], "modal_frequency": [0.75, 1.5],
            "modal_damping": [0.0, 0.008], "backlash": [0.0, 0.6], "aeroelastic_wind": [0.0, 4.0]}.items()},
    },
    # scenario constants shared by every case
    "nuisance": 1.0,
}


TUNING_SEED = 4711  # assumption: any fixed integer other than MASTER_SEED
TUNING_EVERY = 5  # the tuning set keeps every 5th case of its own draw (about 23 cases: ~17 min on 2 cores)
TUNING_HEADER = """\
# The TUNING campaign: drawn by workflow/scripts/make_validation_cases.py --tuning (master seed {master}, every
# {every}th case of the same mix), with seeds disjoint from the frozen campaign's (config/validation.yaml).
# The verdict's inference is developed and tuned on these cases and on the blind tests, never on the frozen
# campaign. Run it like the frozen one with this file in place of config/validation.yaml.
"""


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=None)
    p.add_argument("--tuning", action="store_true",
                   help="write the tuning campaign (config/tuning.yaml) instead of the frozen one")
    a = p.parse_args(argv)
    if a.tuning:
        return _tuning(a.out or str(ROOT / "config" / "tuning.yaml"))
    a.out = a.out or str(ROOT / "config" / "validation.yaml")
    fw = sorted(str(f.relative_to(ROOT)) for f in (ROOT / "resources" / "flown_winds").glob("*")
                if f.is_file() and f.suffix in (".txt", ".nc", ".esc", ".dat") and f.name.lower() != "readme.md")
    camp = build(fw)
    sizes = {c: {"parameter": par, "low": lo, "high": hi, "scale": sc} for c, (par, lo, hi, sc) in SIZES.items()}
    doc = {"master_seed": MASTER_SEED, **SETTINGS, "sizes": sizes, "zeta_ref": ZETA_REF, **camp}
    text = HEADER.format(master=MASTER_SEED) + yaml.safe_dump(doc, sort_keys=False, width=120,
                                                               default_flow_style=None)
    Path(a.out).write_text(text)
    print(f"{a.out}: {len(camp['cases'])} cases, flown winds: {len(fw)}")
    return 0


def _tuning(out: str) -> int:
    """Write the tuning campaign: the same mix from another master seed, every TUNING_EVERY-th case."""
    fw = sorted(str(f.relative_to(ROOT)) for f in (ROOT / "resources" / "flown_winds").glob("*")
                if f.is_file() and f.suffix in (".txt", ".nc", ".esc", ".dat") and f.name.lower() != "readme.md")
    frozen = {c["seed"] for c in build(fw)["cases"]}
    camp = build(fw, TUNING_SEED, frozen)
    cases = [dict(c, id="t" + c["id"]) for c in camp["cases"][::TUNING_EVERY]]
    assert not {c["seed"] for c in cases} & frozen
    sizes = {c: {"parameter": par, "low": lo, "high": hi, "scale": sc} for c, (par, lo, hi, sc) in SIZES.items()}
    doc = {"master_seed": TUNING_SEED, **SETTINGS, "sizes": sizes, "zeta_ref": ZETA_REF, "cases": cases,
           "subsets": {"ci": [cases[0]["id"]]}}
    text = TUNING_HEADER.format(master=TUNING_SEED, every=TUNING_EVERY) + yaml.safe_dump(
        doc, sort_keys=False, width=120, default_flow_style=None)
    Path(out).write_text(text)
    print(f"{out}: {len(cases)} tuning cases")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
