"""Frozen-time stability analysis of the TVC loop: margins, Nichols data, closed-loop modes, backlash limit cycles.

At each analysis time the linear loop (broken at the actuator input, 25 Hz sampling
included) is built by :func:`postflight.control.open_loop`; margins come from python-control's
``stability_margins(..., returnall=True)`` and are classified by frequency band into the
margins a TVC engineer reads on a Nichols chart: low-frequency (aerodynamic) gain margin,
rigid phase margin and delay margin, high-frequency rigid gain margin, first-mode phase
margin (phase-stabilised) and upper-mode gain margins (gain-stabilised, aliasing included).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import control as ct
import numpy as np

from .dynamics import INDEX

__all__ = ["Margins", "classify_margins", "mode_pole", "backlash_limit_cycles", "nichols_data"]

log = logging.getLogger(__name__)


@dataclass
class Margins:
    """Classified margins of one frozen loop (NaN where the item does not exist)."""

    gm_low_db: float  # how far the gain may DROP before aerodynamic divergence, dB
    pm_rigid_deg: float
    wc_rigid: float  # rad/s
    delay_margin_s: float
    gm_high_db: float
    pm_mode1_deg: float  # phase distance of the first-mode loop from the critical point, deg
    gm_mode1_db: float  # -20 log10 max|L| around mode 1 (NaN when |L| exceeds 1 there)
    gm_mode2_db: float
    gm_mode3_db: float


def _freq_resp(L, w):
    return np.asarray(L.frequency_response(w).complex).ravel()


def classify_margins(L, w_modes) -> Margins:
    """Classify the margins of discrete loop ``L`` given the mode frequencies ``w_modes`` (rad/s).

    Uses ``control.stability_margins(L, returnall=True)`` for every crossing and sorts them
    by frequency band: rigid band below 0.6 w1, first-mode band 0.6-1.5 w1.
    """
    import warnings

    # python-control's polynomial crossing search is ill-conditioned on these high-order
    # sampled loops; its FRD method on a dense grid up to Nyquist is robust and exact enough.
    wny = np.pi / L.dt
    wgrid = np.unique(np.concatenate([np.geomspace(1e-3, 0.999 * wny, 6000),
                                      np.linspace(0.5 * w_modes[0], min(1.6 * w_modes[0], 0.999 * wny), 2000)]))
    frd = ct.frd(_freq_resp(L, wgrid), wgrid)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gm, pm, sm, wpc, wgc, wms = ct.stability_margins(frd, returnall=True)
    gm, pm, wpc, wgc = map(lambda a: np.atleast_1d(np.asarray(a, float)), (gm, pm, wpc, wgc))
    o = np.argsort(wgc)
    pm, wgc = pm[o], wgc[o]
    o = np.argsort(wpc)
    gm, wpc = gm[o], wpc[o]
    w1 = float(w_modes[0])
    rigid = (wgc > 0.05) & (wgc < 0.6 * w1)
    if rigid.any():
        wc = float(wgc[rigid][-1])
        pmr = float(pm[rigid][-1])
    else:
        wc, pmr = np.nan, np.nan
    dm = np.deg2rad(pmr) / wc if np.isfinite(wc) and pmr > 0 else np.nan
    low = (wpc < (wc if np.isfinite(wc) else 0.6 * w1)) & (gm < 1)
    gml = float(-20 * np.log10(gm[low].max())) if low.any() else np.nan
    high = (wpc > (wc if np.isfinite(wc) else 0.0)) & (wpc < 0.6 * w1) & (gm > 1)
    gmh = float(20 * np.log10(gm[high].min())) if high.any() else np.nan
    # first mode: phase distance of the loop from -180 deg where |L| peaks near w1
    w = np.linspace(0.6 * w1, min(1.5 * w1, 0.999 * wny), 400)
    Lw = _freq_resp(L, w)
    band = (wgc >= 0.6 * w1) & (wgc <= 1.5 * w1)
    if band.any():
        pm1 = float(np.min(np.abs(pm[band])))  # phase-stabilised: the loop crosses 0 dB around the mode
    else:
        k = int(np.argmax(np.abs(Lw)))
        pm1 = 180.0 - abs(float(np.degrees(np.angle(Lw[k]))))
    gm1 = float(-20 * np.log10(np.abs(Lw).max()))
    gms = []
    for wk in w_modes[1:3]:
        wa = float(wk) % (2 * wny)
        wa = 2 * wny - wa if wa > wny else wa  # aliased frequency seen by the sampled loop
        ww = np.linspace(max(0.8 * wa, 0.05), min(1.2 * wa, 0.999 * wny), 300)
        gms.append(float(-20 * np.log10(np.abs(_freq_resp(L, ww)).max())))
    return Margins(gml, pmr, wc, dm, gmh, float(pm1), gm1, gms[0], gms[1])


def mode_pole(L, row):
    """Closed-loop first-mode pole: frequency (Hz), damping (1) and loop-added damping (1).

    The pole nearest (in the s-plane) to the open-loop structural pole of mode 1.
    """
    from .control import closed_loop_modes

    f, z, s = closed_loop_modes(L)
    w1, z1 = row[INDEX["w1"]], row[INDEX["zeta1"]]
    s1 = complex(-z1 * w1, w1 * np.sqrt(1 - z1**2))
    i = int(np.argmin(np.abs(s - s1)))
    return float(f[i]), float(z[i]), float(z[i] - z1)


def nichols_data(L, w):
    """Open-loop gain (dB) and phase (deg, unwrapped) of ``L`` on ``w`` (rad/s)."""
    Lw = _freq_resp(L, w)
    return 20 * np.log10(np.abs(Lw)), np.degrees(np.unwrap(np.angle(Lw)))


def backlash_limit_cycles(L, width, *, amplitudes=None, omega=None):
    """Predicted backlash limit cycles of the loop ``L`` (describing function).

    The backlash (total width ``width``, rad) sits at the actuator output; the rest of the
    loop is ``L``.  Returns a list of (frequency Hz, amplitude rad) intersections of the
    Nyquist locus of L with -1/N(A), from python-control's describing_function_response.
    """
    if width <= 0:
        return [], None
    F = ct.friction_backlash_nonlinearity(width / 2.0)
    if amplitudes is None:
        amplitudes = np.geomspace(width / 2 * 1.001, width * 200, 400)
    if omega is None:
        omega = np.geomspace(0.05, 0.999 * np.pi / L.dt, 2000)
    resp = ct.describing_function_response(L, F, amplitudes, omega, refine=True)
    cycles = [(float(w) / (2 * np.pi), float(a)) for a, w in resp.intersections]
    return cycles, resp
