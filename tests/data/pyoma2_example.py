"""Re-implementation of pyOMA2's shipped example data (5-DOF shear frame under white noise).

pyOMA2 is not installable in this environment, so the test case is regenerated here
from the published parameters of ``pyoma2.functions.gen.example_data()``
(repository dagghe/pyOMA2, file src/pyoma2/functions/gen.py, commit
24e86c5adba812846157164d3686c3ddca5a03d0): 5 DOF, m = 25.91 kg per floor,
k = 10000 N/m per storey (the chain is grounded at the last DOF), classical modal
damping 2 % on every mode, one independent white-noise force per DOF plus 10 %
process noise, acceleration outputs (with the force feed-through), zero-order-hold
discretisation at dt = 0.01 s, N = 30001 samples, 10 % measurement noise (of each
channel's std), ``numpy.random.RandomState(12345)`` drawn in the same order
(clean input, process noise, measurement noise). Only these parameters are taken
from pyOMA2; the code below is written from the physics.
"""

from __future__ import annotations

import numpy as np
from scipy import linalg, signal

DOF = 5
MASS = 25.91  # kg
STIFFNESS = 10000.0  # N/m
DT = 0.01  # s
N_SAMPLES = 30001
NOISE = 0.1
DAMPING = 0.02
SEED = 12345


def example_data():
    """Return ``(y, u, (fn, xi, phi))`` like ``pyoma2.functions.gen.example_data()``.

    Returns
    -------
    y : ndarray, shape (30001, 5), m/s2
        Noisy floor accelerations.
    u : ndarray, shape (30001, 5), N
        Applied forces (white noise + process noise).
    fn : ndarray, Hz
        Exact natural frequencies.
    xi : float, 1
        Damping ratio of every mode.
    phi : ndarray, shape (5, 5)
        Mass-normalised mode shapes (columns).
    """
    m = np.eye(DOF) * MASS
    k = np.zeros((DOF, DOF))
    for i in range(DOF - 1):  # storey springs between DOF i and i+1
        k[i:i + 2, i:i + 2] += STIFFNESS * np.array([[1.0, -1.0], [-1.0, 1.0]])
    k[-1, -1] += STIFFNESS  # ground spring on the last DOF
    lam, phi = linalg.eigh(k, m)
    w = np.sqrt(lam)
    fn = w / (2 * np.pi)
    phi = phi / np.sqrt(np.diag(phi.T @ m @ phi))[None, :]
    c = m @ phi @ np.diag(2 * DAMPING * w) @ phi.T @ m
    minv = np.linalg.inv(m)
    zero, eye = np.zeros((DOF, DOF)), np.eye(DOF)
    a = np.block([[zero, eye], [-minv @ k, -minv @ c]])
    b = np.vstack([zero, minv])
    cc = np.hstack([-minv @ k, -minv @ c])
    d = minv
    sysd = signal.StateSpace(a, b, cc, d).to_discrete(DT)
    t = np.arange(N_SAMPLES) * DT
    rng = np.random.RandomState(SEED)
    u = rng.randn(N_SAMPLES, DOF) + NOISE * rng.randn(N_SAMPLES, DOF)
    _, y, _ = signal.dlsim(sysd, u, t)
    y = y + rng.randn(*y.shape) * (NOISE * np.std(y, axis=0))
    return y, u, (fn, DAMPING, phi)
