"""Score a first-mode generalised-force reconstruction against a synthetic flight's truth (docs/modal-force.md).

Tests and measurements only: analysis code never reads a truth.  The truth's generalised force
of the first mode, wind part, is formed from the truth's modal coordinates (``truth.nc``
``modal_coordinate``, 100 Hz) with the truth's own structure (the scenario's draws in the
``draws`` attribute: frequency and damping multipliers, CNa, shapes) and nozzle deflection
(``deflection``)::

    F_true = q1'' + 2 zeta w q1' + w^2 q1 + sum_j (aeK1j q_j + aeC1j q_j') - tvc_gf beta

(derivatives by five-point central differences), i.e. ``pdyn Sref CNaPhi_1 alpha`` plus any
buffet force.  It is band-passed with the reconstruction's tracked band-pass around its
first-mode track and its envelope taken the same way (sliding RMS), then sampled at the
reconstruction's times.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
import xarray as xr

from postflight.analysis.modal_force import PLANES, log_correlation, sliding_rms
from postflight.analysis.spectral import tracked_bandpass_envelope
from postflight.vehicle.dynamics import COL, MODE, N_MODES, Modifiers, coefficient_table

__all__ = ["ForceScore", "truth_force", "score_modal_force"]


def _d1(x, dt):
    d = np.gradient(x, dt, axis=0)
    d[2:-2] = (-x[4:] + 8 * x[3:-1] - 8 * x[1:-3] + x[:-4]) / (12 * dt)
    return d


def _d2(x, dt):
    d = np.gradient(np.gradient(x, dt, axis=0), dt, axis=0)
    d[2:-2] = (-x[4:] + 16 * x[3:-1] - 30 * x[2:-2] + 16 * x[1:-3] - x[:-4]) / (12 * dt**2)
    return d


def truth_modifiers(truth) -> Modifiers:
    """The :class:`Modifiers` of the truth's draws (``draws`` attribute of ``truth.nc``)."""
    d = json.loads(truth.attrs["draws"])
    return Modifiers(thrust=d["thrust"], mass=d["mass"], cna=d["cna"], xcp_shift=d["xcp_shift"], freq=tuple(d["freq"]),
                     zeta=tuple(d["zeta"]), slope_ins=tuple(d["slope_ins"]), shape=tuple(d["shape"]),
                     aeroelastic=bool(d.get("aeroelastic", True)), cnaphi_scale=d.get("cnaphi_scale", 1.0),
                     freq_ramp=tuple(d["freq_ramp"]) if d.get("freq_ramp") else None)


def truth_force(truth, mission, trajectory):
    """Time (s) and the first-mode wind generalised force (n, 2) of the truth, m kg1/2 s-2."""
    t = truth.time.values.astype(float)
    dt = float(np.median(np.diff(t)))
    q = truth.modal_coordinate.values  # (n, plane, mode)
    beta = truth.deflection.values  # (n, plane), rad
    c = coefficient_table(mission, trajectory, t, None, truth_modifiers(truth))
    b = COL.w1
    w, z = c[:, b + MODE.w], c[:, b + MODE.zeta]
    qd, qdd = _d1(q, dt), _d2(q, dt)
    F = qdd[:, :, 0] + (2 * z * w)[:, None] * qd[:, :, 0] + (w**2)[:, None] * q[:, :, 0]
    for j in range(N_MODES):
        F += c[:, COL.aeK11 + j][:, None] * q[:, :, j] + c[:, COL.aeC11 + j][:, None] * qd[:, :, j]
    F -= c[:, b + MODE.tvc_gf][:, None] * beta
    return t, F


@dataclass
class ForceScore:
    """Per-plane scores over the window (pitch, yaw)."""

    r_truth: np.ndarray  # correlation of log envelopes, reconstruction vs truth
    r_truth_linear: np.ndarray  # the same, linear envelopes
    r_excitation: np.ndarray  # reconstruction: log envelope vs log(pdyn/V CNaPhi_1)
    r_truth_excitation: np.ndarray  # truth: the same
    ratio_median: np.ndarray  # median envelope ratio reconstruction / truth
    nis_fraction: np.ndarray
    nis_mean: np.ndarray
    n: int

    def lines(self) -> list[str]:
        """One line per plane, for logs and commit messages."""
        return [f"{p}: r(log env F, truth) {self.r_truth[i]:.3f} (linear {self.r_truth_linear[i]:.3f}), "
                f"env ratio rec/truth median {self.ratio_median[i]:.2f}; r(log env F, log pdyn/V CNaPhi) "
                f"{self.r_excitation[i]:.3f} (truth {self.r_truth_excitation[i]:.3f}); NIS inside 95 % band "
                f"{100 * self.nis_fraction[i]:.0f} % (mean {self.nis_mean[i]:.2f})"
                for i, p in enumerate(PLANES)]


def score_modal_force(rec, truth_path, mission, trajectory, *, window=None) -> ForceScore:
    """Score ``rec`` (:class:`postflight.analysis.modal_force.ModalForce`) against a truth.

    Parameters
    ----------
    rec : ModalForce
    truth_path : path-like
        ``truth.nc`` of the synthetic flight.
    mission : Mission
    trajectory : xarray.Dataset
        The fitted trajectory (the coefficients of the truth's force).
    window : (float, float), s, optional
        Scoring window; None: ``rec.feature_window``.

    Returns
    -------
    ForceScore
    """
    window = rec.feature_window if window is None else window
    with xr.open_dataset(truth_path) as tr:
        tr = tr.load()
    t, F = truth_force(tr, mission, trajectory)
    fs = 1.0 / float(np.median(np.diff(t)))
    bw = rec.tuning["bandwidth_hz"]
    fc = np.interp(t, rec.time, rec.frequency)
    fb = np.column_stack([tracked_bandpass_envelope(t, F[:, i], fs, fc, bw)[0] for i in range(2)])
    env_t = sliding_rms(fb, fs, rec.tuning["envelope_s"])
    env_t = np.column_stack([np.interp(rec.time, t, env_t[:, i]) for i in range(2)])
    m = (rec.time >= window[0]) & (rec.time <= window[1])
    exc = np.abs(rec.excitation)
    r = np.array([log_correlation(rec.envelope[:, i], env_t[:, i], m) for i in range(2)])
    rl = np.array([np.corrcoef(rec.envelope[m, i], env_t[m, i])[0, 1] for i in range(2)])
    rx = np.array([log_correlation(rec.envelope[:, i], exc, m) for i in range(2)])
    rtx = np.array([log_correlation(env_t[:, i], exc, m) for i in range(2)])
    ratio = np.array([np.nanmedian(rec.envelope[m, i] / env_t[m, i]) for i in range(2)])
    nis_mean = np.nanmean(rec.nis, axis=0)
    return ForceScore(r, rl, rx, rtx, ratio, np.asarray(rec.nis_fraction), nis_mean, int(m.sum()))
