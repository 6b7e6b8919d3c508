"""Synthetic output-only data: modes with time-varying frequency under white-noise excitation."""

from __future__ import annotations

import numpy as np
from scipy import linalg


def simulate_modes(t, freq, damping, shapes, *, rng, noise_rel=0.1):
    """Accelerations of independent modes with frequencies ``freq(t)`` excited by white noise.

    Each modal coordinate obeys ``q'' + 2 zeta w(t) q' + w(t)^2 q = e(t)`` with unit
    white force; the transition over each step is the exact zero-order-hold one of
    the frozen system at the step's frequency.

    Parameters
    ----------
    t : ndarray, s
        Uniform sample times.
    freq : ndarray, Hz, shape (n_samples, n_modes)
        Natural frequencies on ``t``.
    damping : array_like, 1, shape (n_modes,)
        Damping ratios.
    shapes : ndarray, shape (n_channels, n_modes)
        Mode shapes at the sensors.
    rng : numpy.random.Generator
        Random source.
    noise_rel : float, 1
        Measurement-noise std relative to each channel's signal std (0.1: 20 dB).

    Returns
    -------
    ndarray, shape (n_samples, n_channels), m/s2
    """
    dt = t[1] - t[0]
    n = t.size
    freq = np.asarray(freq, float).reshape(n, -1)
    nm = freq.shape[1]
    acc_modal = np.empty((n, nm))
    for k in range(nm):
        w = 2 * np.pi * freq[:, k]
        z = float(np.atleast_1d(damping)[k])
        aug = np.zeros((n, 3, 3))
        aug[:, 0, 1] = 1.0
        aug[:, 1, 0] = -w ** 2
        aug[:, 1, 1] = -2 * z * w
        aug[:, 1, 2] = 1.0
        e = linalg.expm(aug * dt)
        phi, gam = e[:, :2, :2], e[:, :2, 2]
        u = rng.standard_normal(n) / np.sqrt(dt)
        q = np.empty(n)
        qd = np.empty(n)
        x0, x1 = 0.0, 0.0
        p00, p01, p10, p11 = phi[:, 0, 0], phi[:, 0, 1], phi[:, 1, 0], phi[:, 1, 1]
        g0, g1 = gam[:, 0] * u, gam[:, 1] * u
        for i in range(n):
            q[i], qd[i] = x0, x1
            x0, x1 = p00[i] * x0 + p01[i] * x1 + g0[i], p10[i] * x0 + p11[i] * x1 + g1[i]
        acc_modal[:, k] = u - 2 * z * w * qd - w ** 2 * q
    y = acc_modal @ np.asarray(shapes, float).T
    return y + noise_rel * y.std(axis=0) * rng.standard_normal(y.shape)
