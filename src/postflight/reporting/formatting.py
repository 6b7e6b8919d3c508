"""How the report states a unit and a feature value: one spelling everywhere (tables, summary, campaign)."""

from __future__ import annotations

import numpy as np

from ..diagnosis.catalogue import FEATURES

__all__ = ["unit_text", "feature_text"]


def unit_text(unit) -> str:
    """The unit as the report writes it (``deg`` for ``degree``; empty for dimensionless).

    Parameters
    ----------
    unit : str or None
        A UDUNITS unit string.
    """
    unit = "" if unit in (None, "1", "") else str(unit)
    return {"degree": "deg", "degree/s": "deg/s"}.get(unit, unit)


def feature_text(feature: str, value) -> str:
    """A comparison-space feature value (the log for log features) in plain units, ``n/a`` when missing.

    Parameters
    ----------
    feature : str
        A key of :data:`postflight.diagnosis.catalogue.FEATURES`.
    value : float or None
        Its value in comparison space.
    """
    if value is None or not np.isfinite(value):
        return "n/a"
    v = float(value)
    spec = FEATURES.get(feature)
    if spec is not None and spec.log:
        v = float(np.exp(v))
        if spec.percent:
            return f"{100 * v:.2f} %"
    return f"{v:.3g} {unit_text(spec.unit if spec else None)}".strip()
