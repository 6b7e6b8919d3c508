"""Result records of the diagnosis: one hypothesis's fit and judgement, and the verdict, with their JSON form.

``results/{mission}/hypotheses/{name}.json`` is :meth:`HypothesisResult.to_json` and
``results/{mission}/verdict.json`` is :meth:`Verdict.to_json` (written with sorted keys by
:func:`postflight.provenance.write_json`).  Readers (the verdict, the report) go through
``from_json``, which names the file and the key when one is missing or unknown.
"""

from __future__ import annotations

import json
from dataclasses import MISSING, dataclass, field, fields
from pathlib import Path

from ..errors import ConfigError

__all__ = ["HypothesisResult", "Verdict", "OUTCOMES", "verdict_outcome", "read_hypothesis", "read_verdict"]


def _check_keys(cls, d, source) -> None:
    """One-line error naming the file and the key when ``d`` does not have exactly ``cls``'s fields."""
    where = source or cls.__name__
    if not isinstance(d, dict):
        raise ConfigError(f"{where}: expected a JSON object, found {type(d).__name__}")
    names = [f.name for f in fields(cls)]
    required = [f.name for f in fields(cls) if f.default is MISSING and f.default_factory is MISSING]
    missing = [k for k in required if k not in d]
    if missing:
        raise ConfigError(f"{where}: missing key {missing[0]!r} (expected the keys of {cls.__name__}: "
                          f"{', '.join(names)})")
    unknown = sorted(set(d) - set(names))
    if unknown:
        raise ConfigError(f"{where}: unknown key {unknown[0]!r} (expected the keys of {cls.__name__}: "
                          f"{', '.join(names)})")


@dataclass
class HypothesisResult:
    """Fit, simulation and judgement of one hypothesis (:func:`postflight.diagnosis.hypotheses.fit_hypothesis`).

    Parameters
    ----------
    hypothesis : str
        Catalogue name (:data:`postflight.diagnosis.catalogue.HYPOTHESES`).
    description : str
        Plain-words name of the parameter.
    parameter, unit : str
        Parameter name and its UDUNITS unit.
    model_base : str
        ``"updated"`` or ``"fem"``: the model the hypothesis was simulated on.
    estimate : float, parameter unit
        Fitted value.
    interval : list of float, parameter unit
        Values whose misfit is within the flight uncertainty.
    bounds : list of float, parameter unit
        Search bounds (config ``hypotheses.{name}.bounds``).
    inside_foreseen_scatter : bool
    foreseen_scatter : str
        The foreseen range in words.
    reproduces_discrepancy : bool
    reproduced_observables, discrepant_observables : list of str
        Primary observables (``a4``, ``rigid``).
    physically_credible : bool
    threshold_interval : list of float or None
        Grid interval of a threshold response that reproduces the discrepancy.
    misfit_log : dict
        ``{observable: model minus flight}`` (log) at the estimate.
    per_observable_fit : dict
        ``{observable: parameter value}`` where each observable alone is reproduced.
    agreements, contradictions, notes : list of str
        Sentences.
    status : str
        ``"candidate"``, ``"retained"`` or ``"discarded"``.
    simulations, ensemble : int
        Simulations run, members per parameter value.
    misfit_score : float
        Capped chi-square over every judged feature (:func:`postflight.diagnosis.hypotheses.compare`).
    features : dict
        ``{feature: [mean, std, n]}`` of the fitted model (comparison space).
    evidence : dict
        ``{feature: {...}}``: the numbers behind each judgement.
    grid : dict
        ``values`` simulated and the ensemble-mean log level of each primary observable there.
    """

    hypothesis: str
    description: str
    parameter: str
    unit: str
    model_base: str
    estimate: float
    interval: list
    bounds: list
    inside_foreseen_scatter: bool
    foreseen_scatter: str
    reproduces_discrepancy: bool
    reproduced_observables: list
    physically_credible: bool
    threshold_interval: list | None
    discrepant_observables: list
    misfit_log: dict
    per_observable_fit: dict
    agreements: list
    contradictions: list
    notes: list
    status: str
    simulations: int
    ensemble: int
    misfit_score: float
    features: dict
    evidence: dict
    grid: dict

    def to_json(self) -> dict:
        """The JSON object (a plain dict; ``write_json`` sorts the keys)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_json(cls, d: dict, source=None) -> "HypothesisResult":
        """Build from a JSON object.

        Parameters
        ----------
        d : dict
            The parsed JSON object (as :meth:`to_json` writes it).
        source : path-like or str, optional
            The file ``d`` was read from, named in errors.

        Returns
        -------
        HypothesisResult

        Raises
        ------
        ConfigError
            A key missing or not expected, naming ``source`` and the key.
        """
        _check_keys(cls, d, source)
        return cls(**d)

    def summary(self) -> dict:
        """The entry of this hypothesis in ``verdict.json`` (``Verdict.hypotheses``)."""
        return {k: getattr(self, k) for k in _VERDICT_ENTRY}


#: Fields of a hypothesis result the verdict repeats (with its final status and notes).
_VERDICT_ENTRY = ("status", "parameter", "unit", "estimate", "interval", "inside_foreseen_scatter", "foreseen_scatter",
                  "reproduces_discrepancy", "contradictions", "agreements", "notes", "simulations", "misfit_score")


@dataclass
class Verdict:
    """The verdict of one mission (:func:`postflight.diagnosis.verdict.run_verdict`).

    Parameters
    ----------
    mission : str
    discrepancy : dict
        ``explained``, ``band_hz``, ``flight_peak_deg_s``, ``nominal_peak_deg_s``, ``ratio`` and
        ``observables`` (the discrepancy of each primary observable).
    hypotheses : dict
        ``{name: entry}``, each entry the fields :meth:`HypothesisResult.summary` lists, with the
        verdict's final status.
    joint : list of dict
        Pairs of hypotheses simulated jointly.
    cause : list of str
        Retained hypotheses (empty: nothing to explain, or unexplained).
    extended_model : dict
        ``{"hypotheses": {name: {parameter: value}}}``.
    gain : dict
        Nominal vs extended model (:func:`~postflight.diagnosis.verdict.gain` and
        :func:`~postflight.diagnosis.verdict.observable_gain`).
    evidence_matrix : dict
        ``{hypothesis: {feature: evidence}}``.
    summary : str
        One sentence.
    outcome : str
        ``nothing_to_explain`` (the nominal reconstruction reproduces the flight), ``explained``
        (a listed cause, or a pair, is retained) or ``unexplained`` (a discrepancy that no listed
        cause explains); :func:`verdict_outcome`.
    posterior : dict
        ``{model: probability}`` over ``nothing`` and every listed cause (and the pairs evaluated)
        (:mod:`postflight.diagnosis.inference`).
    interval : dict
        ``{hypothesis: {"80": [lo, hi], "95": [lo, hi], "median": m}}``: credible intervals of each
        hypothesis parameter (its unit) under its own model.
    ppc : dict
        Posterior-predictive check of the best model: ``joint`` tail probability, ``features``
        ``{feature: two-sided tail probability}``, ``failing`` features, ``model``.
    inference : dict
        The whole inference record (method, features used, evidences, notes).
    """

    mission: str
    discrepancy: dict
    hypotheses: dict
    joint: list
    cause: list
    extended_model: dict
    gain: dict
    evidence_matrix: dict
    summary: str = ""
    outcome: str = ""
    posterior: dict = field(default_factory=dict)
    interval: dict = field(default_factory=dict)
    ppc: dict = field(default_factory=dict)
    inference: dict = field(default_factory=dict)

    def __post_init__(self):
        if not self.outcome:
            self.outcome = verdict_outcome(bool(self.discrepancy["explained"]), self.cause)
        if self.outcome not in OUTCOMES:
            raise ConfigError(f"verdict outcome {self.outcome!r}: expected one of {', '.join(OUTCOMES)}")

    @property
    def explained(self) -> bool:
        """Nothing to explain: the nominal reconstruction reproduces the flight."""
        return bool(self.discrepancy["explained"])

    def to_json(self) -> dict:
        """The JSON object (a plain dict; ``write_json`` sorts the keys)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_json(cls, d: dict, source=None) -> "Verdict":
        """Build from a JSON object.

        Parameters
        ----------
        d : dict
            The parsed JSON object (as :meth:`to_json` writes it).
        source : path-like or str, optional
            The file ``d`` was read from, named in errors.

        Returns
        -------
        Verdict

        Raises
        ------
        ConfigError
            A key missing or not expected, naming ``source`` and the key.
        """
        _check_keys(cls, d, source)
        where = source or cls.__name__
        for h, entry in d["hypotheses"].items():
            missing = [k for k in _VERDICT_ENTRY if k not in entry]
            if missing:
                raise ConfigError(f"{where}: hypotheses.{h}: missing key {missing[0]!r}")
        return cls(**d)




OUTCOMES = ("nothing_to_explain", "explained", "unexplained")


def verdict_outcome(explained: bool, cause) -> str:
    """The verdict's outcome from its two decisions.

    Parameters
    ----------
    explained : bool
        The nominal reconstruction reproduces the flight (no discrepancy).
    cause : list of str
        Retained hypotheses.

    Returns
    -------
    str
        One of :data:`OUTCOMES`.
    """
    if explained:
        return "nothing_to_explain"
    return "explained" if cause else "unexplained"


def _read(cls, path):
    path = Path(path)
    try:
        d = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as e:
        raise ConfigError(f"{path}: cannot read JSON ({e})") from e
    return cls.from_json(d, source=path)


def read_hypothesis(path) -> HypothesisResult:
    """Read ``hypotheses/{name}.json``.

    Parameters
    ----------
    path : path-like
        The JSON file.

    Returns
    -------
    HypothesisResult
    """
    return _read(HypothesisResult, path)


def read_verdict(path) -> Verdict:
    """Read ``verdict.json``.

    Parameters
    ----------
    path : path-like
        The JSON file.

    Returns
    -------
    Verdict
    """
    return _read(Verdict, path)

