"""Output-only modal identification: SSI-COV, NExT + LSCE / poly-reference CE, stabilisation, sliding windows."""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
import xarray as xr
from scipy import linalg, signal

__all__ = [
    "Poles",
    "PoleSet",
    "Modes",
    "Stabilisation",
    "IdentifyOptions",
    "mac",
    "output_correlations",
    "ssi_cov",
    "stabilisation",
    "next_correlations",
    "lsce",
    "prce",
    "ce_sweep",
    "window_times",
    "au_uncertainty",
    "track_frequency",
    "identify_sliding",
    "identify_modes",
]

logger = logging.getLogger(__name__)


# ----------------------------------------------------------------------------- containers
@dataclass
class Poles:
    """Poles of one model order (positive-frequency member of each conjugate pair).

    Attributes
    ----------
    order : int
        Model order (state dimension for SSI, AR order for the CE methods).
    frequency : ndarray, Hz
        Undamped natural frequencies ``|lambda| / 2 pi``.
    damping : ndarray, 1
        Damping ratios ``-Re(lambda) / |lambda|``.
    shape : ndarray, complex, shape (n_poles, n_channels)
        Mode shapes, unit norm, rotated to their best real approximation.
    """

    order: int
    frequency: np.ndarray
    damping: np.ndarray
    shape: np.ndarray


@dataclass
class PoleSet:
    """Poles of one method over several model orders (input of :func:`stabilisation`).

    Attributes
    ----------
    poles : list of Poles
        One entry per model order, in the order computed.
    method : str
        Identification method that produced them (``"ssi-cov"``, ...), shown in plots.
    fs : float, Hz
        Sampling frequency of the data identified (NaN if not given).
    """

    poles: list[Poles]
    method: str = ""
    fs: float = float("nan")

    @property
    def orders(self) -> list[int]:
        """Model orders, in the order computed."""
        return [p.order for p in self.poles]


@dataclass
class Modes:
    """Physical modes selected from a stabilisation diagram, sorted by frequency.

    Attributes
    ----------
    frequency, frequency_std : ndarray, Hz
        Median and standard deviation over the stable poles of the cluster
        (the spread across model orders).
    damping, damping_std : ndarray, 1
        Same for the damping ratio.
    shape : ndarray, complex, shape (n_modes, n_channels)
        Mean of the cluster's phase-aligned shapes, unit norm.
    n_poles : ndarray, int
        Stable poles in the cluster.
    """

    frequency: np.ndarray
    damping: np.ndarray
    shape: np.ndarray
    frequency_std: np.ndarray
    damping_std: np.ndarray
    n_poles: np.ndarray

    def __len__(self) -> int:
        return int(self.frequency.size)


@dataclass
class Stabilisation:
    """Stabilisation diagram and the modes selected from it.

    Attributes
    ----------
    poleset : PoleSet
        The poles classified.
    labels : list of ndarray of int
        Per order, per pole: -1 rejected (non-physical or out of band), 0 new,
        1 stable frequency, 2 stable frequency and damping, 3 stable frequency and
        shape, 4 stable in all three.
    modes : Modes
        Clusters of fully stable poles with at least ``min_stable`` members.
    settings : dict
        The stabilisation tolerances used (``df``, ``dz``, ``dmac``, ``min_stable``,
        ``freq_band`` in Hz, ``max_damping``, ``cluster_df``), as passed to :func:`stabilisation`.
    """

    poleset: PoleSet
    labels: list[np.ndarray]
    modes: Modes
    settings: dict = field(default_factory=dict)

    def plot(self, ax=None):
        """Draw the stabilisation diagram (frequency vs model order) on ``ax``.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; default the current axes.

        Returns
        -------
        matplotlib.axes.Axes
        """
        import matplotlib.pyplot as plt

        ax = ax or plt.gca()
        styles = {0: ("o", "0.75", "new"), 1: ("x", "tab:orange", "stable f"),
                  2: ("d", "tab:blue", "stable f, zeta"), 3: ("s", "tab:purple", "stable f, shape"),
                  4: ("*", "tab:green", "stable")}
        for code, (mk, col, lab) in styles.items():
            ff, oo = [], []
            for p, lb in zip(self.poleset.poles, self.labels):
                ff.extend(p.frequency[lb == code])
                oo.extend([p.order] * int(np.sum(lb == code)))
            if ff:
                ax.plot(ff, oo, mk, color=col, ms=4, ls="none", label=lab)
        for f in self.modes.frequency:
            ax.axvline(f, color="k", lw=0.8, ls="--")
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("model order")
        ax.set_title(f"stabilisation diagram ({self.poleset.method})")
        ax.legend(fontsize="small", loc="best")
        return ax


# ----------------------------------------------------------------------------- basics
def mac(phi_a, phi_b):
    """Modal assurance criterion ``|a^H b|^2 / ((a^H a)(b^H b))``.

    Parameters
    ----------
    phi_a, phi_b : array_like, shape (n_channels,) or (n_channels, n_modes)
        Mode shapes (real or complex; any scaling).

    Returns
    -------
    float or ndarray, 1
        Scalar for two vectors, else the ``(n_modes_a, n_modes_b)`` matrix.
    """
    a = np.asarray(phi_a)
    b = np.asarray(phi_b)
    vec = a.ndim == 1 and b.ndim == 1
    a = a.reshape(a.shape[0], -1)
    b = b.reshape(b.shape[0], -1)
    if a.shape[0] != b.shape[0]:
        raise ValueError(f"mode shapes must have the same number of channels, got {a.shape[0]} and {b.shape[0]}")
    num = np.abs(a.conj().T @ b) ** 2
    den = np.real(np.sum(a.conj() * a, axis=0))[:, None] * np.real(np.sum(b.conj() * b, axis=0))[None, :]
    with np.errstate(invalid="ignore", divide="ignore"):
        m = num / den
    return float(m[0, 0]) if vec else m


def _normalise_shapes(phi: np.ndarray) -> np.ndarray:
    """Rows of ``phi`` rotated to their best real approximation, unit norm, largest entry positive."""
    phi = np.atleast_2d(phi).astype(complex)
    theta = 0.5 * np.angle(np.sum(phi ** 2, axis=1))
    phi = phi * np.exp(-1j * theta)[:, None]
    k = np.argmax(np.abs(phi.real), axis=1)
    sgn = np.sign(phi.real[np.arange(phi.shape[0]), k])
    sgn[sgn == 0] = 1
    phi = phi * sgn[:, None]
    nrm = np.linalg.norm(phi, axis=1)
    nrm[nrm == 0] = 1
    return phi / nrm[:, None]


def _poles_from_z(z: np.ndarray, shapes: np.ndarray, fs: float, order: int) -> Poles:
    """Discrete poles ``z`` (and shapes as rows) to a :class:`Poles` of the positive-frequency members."""
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = np.log(z.astype(complex)) * fs
    keep = np.isfinite(lam) & (lam.imag > 0)
    lam = lam[keep]
    w = np.abs(lam)
    idx = np.argsort(w)
    lam = lam[idx]
    w = w[idx]
    sh = _normalise_shapes(shapes[keep][idx]) if lam.size else np.zeros((0, shapes.shape[1]), complex)
    return Poles(int(order), w / (2 * np.pi), -lam.real / w, sh)


def _check_y(y, name="y", *, gaps=False) -> np.ndarray:
    y = np.asarray(y, dtype=float)
    if y.ndim == 1:
        y = y[:, None]
    if y.ndim != 2:
        raise ValueError(f"{name} must be (n_samples, n_channels), got shape {y.shape}")
    if np.any(np.isinf(y)) or (not gaps and not np.all(np.isfinite(y))):
        raise ValueError(f"{name} contains NaN or inf; identify on gap-free windows (or pass gaps=True for NaN gaps)")
    if gaps and np.any(np.all(~np.isfinite(y), axis=0)):
        raise ValueError(f"{name}: a channel has no finite sample")
    return y


def output_correlations(y, max_lag, refs=None, *, gaps=False):
    """Unbiased output correlation matrices ``R_k = E[y(t+k) y_ref(t)^T]``, ``k = 0..max_lag``.

    Parameters
    ----------
    y : array_like, shape (n_samples, n_channels)
        Outputs ``[u]`` (the mean is removed first).
    max_lag : int
        Largest lag, samples.
    refs : sequence of int, optional
        Reference channels (columns of ``R_k``); ``None`` uses all channels.
    gaps : bool
        Allow NaN samples (gaps): each lag product is averaged over the pairs of samples that
        are both present, ``R_k = sum m_i(t+k) m_j(t) y_i(t+k) y_j(t) / sum m_i(t+k) m_j(t)``
        with ``m`` the presence mask (the mean is that of the present samples). Without gaps it
        is the estimator above, to rounding.

    Returns
    -------
    ndarray, shape (max_lag + 1, n_channels, n_refs), [u]^2
    """
    y = _check_y(y, gaps=gaps)
    n, l = y.shape
    max_lag = int(max_lag)
    if not 0 < max_lag < n:
        raise ValueError(f"max_lag must be in (0, {n}) samples, got {max_lag}")
    refs = list(range(l)) if refs is None else [int(r) for r in refs]
    nfft = int(2 ** np.ceil(np.log2(n + max_lag + 1)))
    present = np.isfinite(y)
    if present.all():
        y = y - y.mean(axis=0)
        fy = np.fft.rfft(y, nfft, axis=0)
        cross = fy[:, :, None] * np.conj(fy[:, None, refs])
        r = np.fft.irfft(cross, nfft, axis=0)[: max_lag + 1]
        return r / (n - np.arange(max_lag + 1))[:, None, None]
    m = present.astype(float)
    y = np.where(present, y - np.nanmean(y, axis=0), 0.0)
    fy, fm = np.fft.rfft(y, nfft, axis=0), np.fft.rfft(m, nfft, axis=0)
    num = np.fft.irfft(fy[:, :, None] * np.conj(fy[:, None, refs]), nfft, axis=0)[: max_lag + 1]
    cnt = np.rint(np.fft.irfft(fm[:, :, None] * np.conj(fm[:, None, refs]), nfft, axis=0)[: max_lag + 1])
    if np.any(cnt < 1):
        raise ValueError(f"the gaps leave no pair of samples at some lag <= {max_lag}: shorten the lags or fill the gaps")
    return num / cnt


# ----------------------------------------------------------------------------- SSI-COV
def ssi_cov(y, fs, *, block_rows, orders, gaps=False):
    """Covariance-driven stochastic subspace identification.

    The block Toeplitz matrix of output correlations
    ``T[a, b] = R_{i + a - b}`` (``a, b = 0..i-1``, ``i = block_rows``) is
    factorised by one SVD; for each model order ``n`` the observability matrix
    ``O = U_n S_n^{1/2}`` gives ``C`` (first block row) and ``A`` by least squares on
    its shift structure. Discrete poles ``mu`` map to ``lambda = fs ln(mu)``,
    shapes are ``C psi``.

    Parameters
    ----------
    y : array_like, shape (n_samples, n_channels)
        Output time histories ``[u]``, no NaN.
    fs : float, Hz
        Sampling rate.
    block_rows : int
        Block rows ``i``; the correlations used reach lag ``2 i - 1`` samples and the
        largest order is ``n_channels * i``. A lag span ``i / fs`` of about one period
        of the lowest mode of interest is enough.
    orders : sequence of int
        Model orders (state dimensions); even values give pairs of poles.
    gaps : bool
        Allow NaN gaps in ``y`` (correlations over the present pairs, :func:`output_correlations`).

    Returns
    -------
    PoleSet
        ``method = "ssi"``, one :class:`Poles` per order.
    """
    fs = float(fs)
    y = _check_y(y, gaps=gaps)
    n, l = y.shape
    i = int(block_rows)
    orders = [int(o) for o in orders]
    if i < 1 or 2 * i >= n:
        raise ValueError(f"block_rows must be >= 1 and 2*block_rows < n_samples={n}, got {i}")
    if not orders or min(orders) < 1 or max(orders) > l * (i - 1):
        raise ValueError(f"orders must lie in [1, n_channels*(block_rows-1) = {l * (i - 1)}], got {orders}")
    r = output_correlations(y, 2 * i, gaps=gaps)
    # T[a, b] = R[i + a - b]: block rows a = 0..i-1, block columns b = 0..i-1
    idx = i + np.arange(i)[:, None] - np.arange(i)[None, :]
    t = r[idx].transpose(0, 2, 1, 3).reshape(l * i, l * i)
    u, s, _ = linalg.svd(t, full_matrices=False, check_finite=False)
    out = []
    for o in orders:
        obs = u[:, :o] * np.sqrt(s[:o])
        a = linalg.lstsq(obs[:-l], obs[l:], check_finite=False, lapack_driver="gelsy")[0]
        c = obs[:l]
        mu, psi = linalg.eig(a, check_finite=False)
        out.append(_poles_from_z(mu, (c @ psi).T, fs, o))
    return PoleSet(out, method="ssi", fs=fs)


# ----------------------------------------------------------------------------- stabilisation
def stabilisation(result, *, df=0.01, dz=0.05, dmac=0.02, min_stable=None, freq_band=None,
                  max_damping=0.2, cluster_df=None):
    """Classify poles across model orders and select the stable physical modes.

    A pole of order ``n_k`` is compared with the nearest-frequency pole of the
    previous order ``n_{k-1}``: stable in frequency if ``|df|/f < df``, in damping if
    ``|dzeta|/zeta < dz``, in shape if ``1 - MAC < dmac``. Poles with damping outside
    ``(0, max_damping)`` or frequency outside ``freq_band`` are rejected. Fully
    stable poles are clustered across orders by single linkage in frequency
    (relative gap ``cluster_df``); a cluster with at least ``min_stable`` poles is a
    mode, reported by the median frequency and damping of its poles and their
    spread (standard deviation).

    Parameters
    ----------
    result : PoleSet
        Poles over increasing orders (:func:`ssi_cov`, :func:`ce_sweep`).
    df : float, 1
        Relative frequency tolerance between consecutive orders.
    dz : float, 1
        Relative damping tolerance.
    dmac : float, 1
        Tolerance on ``1 - MAC``.
    min_stable : int, optional
        Fewest stable poles for a mode; ``None`` is ``ceil(0.3 n_orders)`` bounded to
        ``[2, max(2, n_orders - 1)]`` (the first order can never be stable).
    freq_band : (float, float), Hz, optional
        Band of interest; ``None`` keeps ``(0, inf)``.
    max_damping : float, 1
        Largest physical damping ratio.
    cluster_df : float, 1, optional
        Relative frequency gap splitting clusters; ``None`` is ``df``.

    Returns
    -------
    Stabilisation
    """
    if not isinstance(result, PoleSet):
        raise TypeError(f"result must be a PoleSet, got {type(result).__name__}")
    for name, v in (("df", df), ("dz", dz), ("dmac", dmac), ("max_damping", max_damping)):
        if not v > 0:
            raise ValueError(f"{name} must be > 0, got {v!r}")
    poles = result.poles
    n_orders = len(poles)
    if min_stable is None:
        min_stable = int(min(max(2, np.ceil(0.3 * n_orders)), max(2, n_orders - 1)))
    lo, hi = (0.0, np.inf) if freq_band is None else (float(freq_band[0]), float(freq_band[1]))
    cluster_df = df if cluster_df is None else cluster_df
    labels = []
    prev = None
    for p in poles:
        lab = np.zeros(p.frequency.size, int)
        phys = (p.damping > 0) & (p.damping < max_damping) & (p.frequency > lo) & (p.frequency < hi)
        lab[~phys] = -1
        if prev is not None and prev.frequency.size and p.frequency.size:
            j = np.searchsorted(prev.frequency, p.frequency)
            j0 = np.clip(j - 1, 0, prev.frequency.size - 1)
            j1 = np.clip(j, 0, prev.frequency.size - 1)
            pick = np.where(np.abs(prev.frequency[j0] - p.frequency) <= np.abs(prev.frequency[j1] - p.frequency), j0, j1)
            rf = np.abs(prev.frequency[pick] - p.frequency) / p.frequency
            with np.errstate(divide="ignore", invalid="ignore"):
                rz = np.abs(prev.damping[pick] - p.damping) / np.abs(p.damping)
            num = np.abs(np.sum(np.conj(prev.shape[pick]) * p.shape, axis=1)) ** 2
            rm = 1 - num  # shapes are unit norm
            sf, sz, sm = rf < df, rz < dz, rm < dmac
            code = np.where(sf, 1, 0)
            code = np.where(sf & sz, 2, code)
            code = np.where(sf & sm, 3, code)
            code = np.where(sf & sz & sm, 4, code)
            lab = np.where(phys, code, -1)
        labels.append(lab)
        prev = p
    # cluster the fully stable poles
    f_all, z_all, s_all = [], [], []
    for p, lab in zip(poles, labels):
        k = lab == 4
        f_all.append(p.frequency[k])
        z_all.append(p.damping[k])
        s_all.append(p.shape[k])
    nch = poles[0].shape.shape[1] if poles and poles[0].shape.ndim == 2 else 0
    f_all = np.concatenate(f_all) if f_all else np.zeros(0)
    z_all = np.concatenate(z_all) if z_all else np.zeros(0)
    s_all = np.concatenate(s_all) if s_all else np.zeros((0, nch), complex)
    order = np.argsort(f_all)
    f_all, z_all, s_all = f_all[order], z_all[order], s_all[order]
    mf, mz, ms, mfs, mzs, mn = [], [], [], [], [], []
    if f_all.size:
        cuts = np.flatnonzero(np.diff(f_all) / f_all[1:] > cluster_df) + 1
        for grp in np.split(np.arange(f_all.size), cuts):
            if grp.size < min_stable:
                continue
            fm = float(np.median(f_all[grp]))
            ref = s_all[grp[np.argmin(np.abs(f_all[grp] - fm))]]
            sh = s_all[grp]
            ph = np.sum(np.conj(sh) * ref[None, :], axis=1)
            sh = sh * np.exp(1j * np.angle(ph))[:, None]
            mf.append(fm)
            mz.append(float(np.median(z_all[grp])))
            ms.append(_normalise_shapes(sh.mean(axis=0))[0])
            mfs.append(float(np.std(f_all[grp], ddof=1)) if grp.size > 1 else np.nan)
            mzs.append(float(np.std(z_all[grp], ddof=1)) if grp.size > 1 else np.nan)
            mn.append(int(grp.size))
    modes = Modes(np.array(mf), np.array(mz),
                  np.array(ms).reshape(len(mf), nch), np.array(mfs), np.array(mzs), np.array(mn, int))
    settings = dict(df=df, dz=dz, dmac=dmac, min_stable=min_stable, freq_band=(lo, hi),
                    max_damping=max_damping, cluster_df=cluster_df)
    return Stabilisation(result, labels, modes, settings)


# ----------------------------------------------------------------------------- NExT + CE
def next_correlations(y, fs, ref_channels, max_lag, *, gaps=False):
    """Natural Excitation Technique: output correlation functions as free decays.

    Under broadband excitation the correlation ``R_jr(tau) = E[y_j(t + tau) y_r(t)]``
    for ``tau > 0`` is a sum of damped sinusoids with the structure's poles.

    Parameters
    ----------
    y : array_like, shape (n_samples, n_channels)
        Outputs ``[u]``, no NaN.
    fs : float, Hz
        Sampling rate.
    ref_channels : int or sequence of int
        Reference channel(s).
    max_lag : float, s
        Longest lag.
    gaps : bool
        Allow NaN gaps in ``y`` (see :func:`output_correlations`).

    Returns
    -------
    ndarray, shape (n_lags, n_channels, n_refs), [u]^2
        Correlations at lags ``k / fs``, ``k = 0..round(max_lag fs)`` (lag 0 first).
    """
    refs = [int(ref_channels)] if np.ndim(ref_channels) == 0 else [int(r) for r in ref_channels]
    y = _check_y(y, gaps=gaps)
    for r in refs:
        if not 0 <= r < y.shape[1]:
            raise ValueError(f"ref_channels entry {r} outside [0, {y.shape[1]})")
    return output_correlations(y, int(round(max_lag * float(fs))), refs, gaps=gaps)


def _complex_exponential(h: np.ndarray, fs: float, order: int, lag_step: int = 1) -> Poles:
    """Matrix-coefficient (poly-reference) complex exponential fit of ``h`` (lags from 1).

    The recurrence links lags ``k, k + s, ..., k + p s`` (``s = lag_step``) and uses
    every starting lag ``k`` as an equation; the poles are then those of the
    ``s``-step map, ``lambda = ln(z) fs / s``.
    """
    k_lags, l, r = h.shape
    p = int(order)
    s = int(lag_step)
    span = p * s
    if p < 1 or s < 1 or k_lags - span < 1 or l * (k_lags - span) < p * r:
        raise ValueError(f"order {p} x lag_step {s} too large for {k_lags} lags x {l} channels x {r} references")
    scale = np.max(np.abs(h)) or 1.0
    hh = (h / scale).transpose(1, 0, 2)  # (l, K, r)
    nrow = k_lags - span
    x = np.concatenate([hh[:, j * s:j * s + nrow, :] for j in range(p)], axis=2).reshape(-1, p * r)
    yv = hh[:, span:span + nrow, :].reshape(-1, r)
    w = linalg.lstsq(x, -yv, check_finite=False, lapack_driver="gelsy")[0]  # (p r, r)
    comp = np.zeros((p * r, p * r))
    if p > 1:
        comp[: (p - 1) * r, r:] = np.eye((p - 1) * r)
    comp[(p - 1) * r:, :] = -np.concatenate([w[j * r:(j + 1) * r].T for j in range(p)], axis=1)
    z, v = linalg.eig(comp, check_finite=False)
    part = v[:r]  # participation vectors L (r, n_poles)
    ok = np.isfinite(z) & (np.abs(z) < 1) & (np.abs(z) > 0)
    z, part = z[ok], part[:, ok]
    if z.size == 0:
        return Poles(p, np.zeros(0), np.zeros(0), np.zeros((0, l), complex))
    # continuous poles, then residues on every lag: h[k, o, i] = sum_m psi[o, m] zeta_m^k L[i, m]
    zeta = np.exp(np.log(z.astype(complex)) / s)
    zk = zeta[None, :] ** np.arange(k_lags)[:, None]  # (K, M)
    d = (zk[:, None, :] * part[None, :, :]).reshape(k_lags * r, -1)
    target = hh.transpose(1, 2, 0).reshape(k_lags * r, l)
    psi = linalg.lstsq(d, target.astype(complex), check_finite=False, lapack_driver="gelsy")[0]  # (M, l)
    return _poles_from_z(zeta, psi, fs, p)


def lsce(corr, fs, order, *, reference=0, lag_step=1):
    """Least-Squares Complex Exponential on single-reference correlation functions.

    All channels' correlations with one reference share the poles: an AR recurrence
    ``h(k + p) = -sum_j a_j h(k + j)`` is fitted by least squares on every channel
    at once, its roots are the discrete poles, and the shapes are the residues fitted
    by least squares on the correlation functions. Lag 0 is left out (it carries the
    white measurement noise and any acceleration feed-through).

    Parameters
    ----------
    corr : array_like, shape (n_lags, n_channels[, n_refs])
        Correlations from :func:`next_correlations` (lag 0 first).
    fs : float, Hz
        Sampling rate of the correlation lags.
    order : int
        AR order ``p`` (number of poles, ``p / 2`` modes at most).
    reference : int
        Which reference column of ``corr`` to use.
    lag_step : int
        Lag stride ``s`` of the recurrence (all starting lags are still used). The
        fit is best conditioned with ``fs / s`` about 3-5 times the highest
        frequency of interest; frequencies must stay below ``fs / (2 s)``.

    Returns
    -------
    Poles
    """
    c = np.asarray(corr, float)
    if c.ndim == 2:
        c = c[:, :, None]
    if c.ndim != 3 or not 0 <= reference < c.shape[2]:
        raise ValueError(f"corr must be (n_lags, n_channels[, n_refs]) with reference < n_refs, got {c.shape}, {reference}")
    return _complex_exponential(c[1:, :, [reference]], float(fs), order, lag_step)


def prce(corr, fs, order, *, lag_step=1):
    """Poly-reference complex exponential (matrix-coefficient LSCE) on correlation functions.

    The correlation rows ``h_o(k)`` (one entry per reference) obey the matrix
    recurrence ``h_o(k + p) = -sum_j h_o(k + j) W_j`` with ``r x r`` coefficients
    ``W_j``, fitted by least squares over every channel and lag; the block
    companion matrix gives ``p r`` poles with their participation vectors, and the
    shapes are fitted by least squares on all correlation functions. Multiple
    references separate close or repeated modes that a single reference cannot.

    Parameters
    ----------
    corr : array_like, shape (n_lags, n_channels, n_refs)
        Correlations from :func:`next_correlations` (lag 0 first, left out).
    fs : float, Hz
        Sampling rate of the lags.
    order : int
        Matrix AR order ``p`` (``p * n_refs`` poles).
    lag_step : int
        Lag stride of the recurrence (see :func:`lsce`).

    Returns
    -------
    Poles
    """
    c = np.asarray(corr, float)
    if c.ndim != 3:
        raise ValueError(f"corr must be (n_lags, n_channels, n_refs), got shape {c.shape}")
    return _complex_exponential(c[1:], float(fs), order, lag_step)


def ce_sweep(corr, fs, orders, *, method="lsce", lag_step=1):
    """Run :func:`lsce` or :func:`prce` over several orders (input of :func:`stabilisation`).

    Parameters
    ----------
    corr : array_like
        Correlations (see :func:`next_correlations`).
    fs : float, Hz
        Lag sampling rate.
    orders : sequence of int
        AR orders.
    method : {"lsce", "prce"}
        Complex-exponential variant.
    lag_step : int
        Lag stride of the recurrence (see :func:`lsce`).

    Returns
    -------
    PoleSet
    """
    if method == "lsce":
        fn = lsce
    elif method == "prce":
        fn = prce
    else:
        raise ValueError(f"method must be 'lsce' or 'prce', got {method!r}")
    return PoleSet([fn(corr, fs, int(o), lag_step=lag_step) for o in orders], method=method, fs=float(fs))


# ----------------------------------------------------------------------------- sliding windows
@dataclass(frozen=True)
class IdentifyOptions:
    """Settings of :func:`identify_sliding` (unknown keys raise ``TypeError``).

    Attributes
    ----------
    window_s : float, s
        Window length (see docs/modal-identification.md for the default).
    overlap : float, 1
        Overlap fraction of consecutive windows.
    freq_band : (float, float), Hz
        Band of the modes of interest (poles outside are rejected).
    n_modes : int
        FEM modes matched (1..n_modes).
    decimate_to : float, Hz
        Target rate after integer decimation (FIR, zero phase); 0 disables.
    block_rows : int or None
        SSI block rows; ``None`` is ``ceil(fs_id / f_lo)`` (one period of the
        lowest band frequency), at least 10, unless ``lag_periods`` is given.
    lag_periods : float or None
        With FEM frequencies given and ``block_rows = None``: block rows
        ``ceil(lag_periods * fs_id / f_min)``, at least 10, with ``f_min`` the lowest FEM
        frequency of the matched modes over the windows, so that the lags span
        ``lag_periods`` periods of the lowest mode of interest rather than of the band
        edge (the shorter lag span and a low model order are the most efficient SSI
        settings on a single mode, docs/modal-identification.md, "Tracking acceptance").
        ``None`` keeps the band-edge rule.
    ssi_orders : sequence of int or None
        SSI orders; ``None`` is 2..min(40, n_ch * (block_rows - 1)) step 2.
    ce_orders : sequence of int or None
        AR orders for LSCE (PRCE uses ``ceil(order / n_refs)``); ``None`` is
        8..40 step 4.
    max_lag_s : float, s, or None
        NExT lag span; ``None`` is ``4 / f_lo``.
    n_refs : int
        PRCE references (largest-RMS channels).
    df, dz, dmac, max_damping : float, 1
        Stabilisation tolerances (see :func:`stabilisation`).
    tol_frequency : float, 1
        Largest relative distance to the FEM frequency for a match.
    min_mac : float, 1
        Smallest MAC with the FEM shape for a match (when shapes are given).
    tol_frequency_far : float, 1, or None
        A pole beyond ``tol_frequency`` and within this distance still matches when its MAC with the
        FEM shape is at least ``min_mac_far`` (a first mode shifted far from the FEM by a frequency
        fault); ``None``: no far matches.
    min_mac_far : float, 1
        Smallest MAC of a far match. Far from the FEM frequency the shape is the only evidence that a
        pole is the mode: closed-loop poles of the controller, forced through the nozzle, project on
        the first mode with MAC 0.76-0.89 (a zero-damping blind flight, VV01), shifted first modes
        at 0.92-1.00 (tuning cases at 1.42 x the FEM).
    """

    window_s: float = 20.0
    overlap: float = 0.5
    freq_band: tuple = (2.0, 30.0)
    n_modes: int = 3
    decimate_to: float = 100.0
    block_rows: int | None = None
    lag_periods: float | None = None
    ssi_orders: tuple | None = None
    ce_orders: tuple | None = None
    max_lag_s: float | None = None
    n_refs: int = 3
    df: float = 0.01
    dz: float = 0.05
    dmac: float = 0.02
    max_damping: float = 0.2
    tol_frequency: float = 0.25
    min_mac: float = 0.3
    tol_frequency_far: float | None = None
    min_mac_far: float = 0.9


def window_times(t, window_s, overlap):
    """Start indices and centre times of the sliding windows used by :func:`identify_sliding`.

    Parameters
    ----------
    t : array_like, s
        Uniform sample times.
    window_s : float, s
        Window length.
    overlap : float, 1
        Overlap fraction in ``[0, 1)``.

    Returns
    -------
    starts : ndarray of int
        First sample of each window.
    nwin : int
        Samples per window.
    centres : ndarray, s
        Window centre times.
    """
    t = np.asarray(t, float)
    if not 0 <= overlap < 1:
        raise ValueError(f"overlap must be in [0, 1), got {overlap!r}")
    dt = float(np.median(np.diff(t)))
    nwin = int(round(window_s / dt))
    if nwin < 8 or nwin > t.size:
        raise ValueError(f"window_s={window_s} s gives {nwin} samples; record has {t.size}")
    step = max(1, int(round(nwin * (1 - overlap))))
    starts = np.arange(0, t.size - nwin + 1, step)
    return starts, nwin, t[starts] + 0.5 * (nwin - 1) * dt


def _fem_arrays(fem, centres, n_modes, n_ch, what):
    """FEM prediction on the window centres: frequency (n_win, n_modes) or shape (n_win, n_ch, n_modes)."""
    if fem is None:
        return None
    nw = centres.size
    if callable(fem):
        arr = np.stack([np.asarray(fem(float(tc)), float) for tc in centres])
    else:
        arr = np.asarray(fem, float)
        if arr.ndim == (1 if what == "frequency" else 2):
            arr = np.broadcast_to(arr, (nw,) + arr.shape)
    want_inner = (n_ch,) if what == "shape" else ()
    if arr.ndim != 2 + len(want_inner) or arr.shape[0] != nw or arr.shape[1:-1] != want_inner \
            or arr.shape[-1] < n_modes:
        raise ValueError(f"fem_{what} must be {'(n_modes,)' if what == 'frequency' else '(n_channels, n_modes)'}, "
                         f"that on the {nw} window times, or a callable of time; got shape {arr.shape}")
    return arr[..., :n_modes]


def _match(modes: Modes, f_fem, phi_fem, n_modes, tol, min_mac, tol_far=None, min_mac_far=0.9):
    """Indices into ``modes`` matched to FEM modes 1..n_modes (-1: none) and their MAC.

    Within ``tol`` of the FEM frequency a pole needs MAC >= ``min_mac``; beyond, up to ``tol_far``,
    MAC >= ``min_mac_far`` (and only with shapes given). The score ``MAC - |df|/(tol f)`` is the same
    for both, so a near candidate is preferred to a far one of equal shape."""
    idx = np.full(n_modes, -1)
    macs = np.full(n_modes, np.nan)
    if len(modes) == 0:
        return idx, macs
    used = set()
    if f_fem is None:
        for k, j in enumerate(range(min(n_modes, len(modes)))):
            idx[k] = j
        return idx, macs
    for k in range(n_modes):
        best, best_score = -1, -np.inf
        for j in range(len(modes)):
            if j in used:
                continue
            rel = abs(modes.frequency[j] - f_fem[k]) / f_fem[k]
            far = rel > tol
            if far and (tol_far is None or rel > tol_far or phi_fem is None):
                continue
            m = mac(modes.shape[j], phi_fem[:, k]) if phi_fem is not None else np.nan
            if phi_fem is not None and not m >= (min_mac_far if far else min_mac):
                continue
            score = (m if phi_fem is not None else 0.0) - rel / tol
            if score > best_score:
                best, best_score = j, score
        if best >= 0:
            used.add(best)
            idx[k] = best
            if phi_fem is not None:
                macs[k] = mac(modes.shape[best], phi_fem[:, k])
    return idx, macs


def _real_shape(phi: np.ndarray, phi_ref) -> np.ndarray:
    """Real part of a normalised complex shape, signed to agree with ``phi_ref``."""
    r = _normalise_shapes(phi)[0].real
    r = r / (np.linalg.norm(r) or 1.0)
    if phi_ref is not None and np.dot(r, phi_ref) < 0:
        r = -r
    return r


def au_uncertainty(frequency, damping, duration):
    """Au's uncertainty law: the smallest c.o.v. of a modal frequency and damping from one ambient record.

    To leading order in small damping, for a well-separated mode, high modal signal-to-noise
    ratio and a fitting band wide against the half-power band (Au 2014, *Uncertainty law in
    ambient modal identification - Part I: Theory*, Mech. Syst. Signal Process. 48, 15-33):
    ``cov_f = sqrt(zeta / (2 pi f T))`` and ``cov_zeta = sqrt(1 / (2 pi zeta f T))``, with
    ``f T`` the number of periods in the record. These are Cramer-Rao-type bounds: a
    per-window estimator can only do worse (ours is 1.2-1.7 times it, docs/modal-identification.md).

    Parameters
    ----------
    frequency : array_like, Hz
        Natural frequency of the mode.
    damping : array_like, 1
        Its damping ratio (> 0).
    duration : array_like, s
        Record (window) length.

    Returns
    -------
    cov_frequency : ndarray, 1
        Coefficient of variation of the identified frequency.
    cov_damping : ndarray, 1
        Coefficient of variation of the identified damping ratio.

    Examples
    --------
    >>> cf, cz = au_uncertainty(4.0, 0.02, 60.0)
    >>> round(100 * float(cf), 3), round(100 * float(cz), 1)
    (0.364, 18.2)
    """
    f, z, T = (np.asarray(a, float) for a in (frequency, damping, duration))
    nc = f * T
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.sqrt(z / (2 * np.pi * nc)), np.sqrt(1.0 / (2 * np.pi * z * nc))


def track_frequency(time, frequency, span_s, *, iterations=2, reference=None):
    """Smooth track of a slowly drifting frequency through per-window estimates.

    Robust local-linear regression (LOWESS): at each window time a straight line is
    fitted to the estimates within ``+- span_s / 2`` with tricube weights, and
    ``iterations`` bisquare re-weightings discount outliers (a wrong pick in one
    window). The track pools about ``span_s / window_s`` windows; where the tracked
    quantity ``g`` has curvature ``g''`` the local line is biased by about
    ``0.018 g'' span_s^2`` (tricube second moment 35/243, half-width ``span_s / 2``).

    With a ``reference`` (the FEM prediction) the ratio ``frequency / reference`` is
    tracked and multiplied back. The reference carries the shape of the drift, so
    the bias comes from the curvature of the ratio, not of the frequency (which
    bends sharply at burn-out), and ``span_s`` can be chosen from how fast the
    ratio may change.

    At the first and last windows the kernel is one-sided and the line is an
    extrapolation: for independent estimates 5 s apart and an 80 s span its noise
    gain is 5.4 times the interior one. Widening the kernel there (Cleveland's
    nearest-neighbour span) cuts that by 40 % but adds curvature bias; on the
    drifting-mode test it lowered the worst seed, not the typical error, so the
    width stays fixed (docs/modal-identification.md, "Tracking").

    Parameters
    ----------
    time : array_like, s
        Window centres.
    frequency : array_like, Hz
        Per-window estimates (NaN ignored).
    span_s : float, s
        Full width of the local fit.
    iterations : int
        Robustness iterations.
    reference : array_like or callable, Hz, optional
        Predicted frequency on ``time`` (same shape), or ``f(time) -> array`` of
        that shape; finite and positive. ``None`` tracks ``frequency`` itself.

    Returns
    -------
    ndarray, Hz
        Tracked frequency at ``time``; NaN where fewer than 3 estimates are in span.
    """
    tt = np.asarray(time, float)
    ff = np.asarray(frequency, float)
    if ff.shape != tt.shape:
        raise ValueError(f"frequency has shape {ff.shape} but time has {tt.shape}")
    if not span_s > 0:
        raise ValueError(f"span_s must be > 0 s, got {span_s!r}")
    if reference is None:
        ref = np.ones(tt.shape)
    else:
        ref = np.asarray(reference(tt) if callable(reference) else reference, float)
        if ref.shape != tt.shape:
            raise ValueError(f"reference must give one frequency per time, shape {tt.shape}; got {ref.shape}")
        if not np.all(np.isfinite(ref) & (ref > 0)):
            raise ValueError("reference must be finite and > 0 Hz at every time")
    out = np.full(tt.shape, np.nan)
    ok = np.isfinite(ff)
    if ok.sum() < 3:
        return out
    to, go = tt[ok], ff[ok] / ref[ok]
    h = 0.5 * float(span_s)
    rob = np.ones(to.size)
    for _ in range(iterations):
        res = go - _local_linear(to, go, rob, to, h)
        mad = np.nanmedian(np.abs(res))
        u = res / (6 * mad) if mad > 0 else np.zeros_like(res)
        rob = np.where(np.abs(u) < 1, (1 - u ** 2) ** 2, 0.0)  # a NaN residual gets weight 0
    return _local_linear(to, go, rob, tt, h) * ref


def _local_linear(t_obs, g_obs, weights, t_eval, half_width):
    """Tricube-weighted local-linear fit of ``g_obs(t_obs)`` at ``t_eval`` (kernel half-width ``half_width``).

    ``weights`` multiply the kernel (robustness); NaN where fewer than 3 points weigh.
    """
    d = np.abs(t_obs[None, :] - t_eval[:, None]) / half_width
    w = np.where(d < 1, (1 - d ** 3) ** 3, 0.0) * weights[None, :]
    with np.errstate(invalid="ignore", divide="ignore"):
        sw = np.sum(w, axis=1)
        tm = np.sum(w * t_obs, axis=1) / sw
        gm = np.sum(w * g_obs, axis=1) / sw
        dt = t_obs[None, :] - tm[:, None]
        var = np.sum(w * dt ** 2, axis=1)
        slope = np.where(var > 0, np.sum(w * dt * (g_obs[None, :] - gm[:, None]), axis=1) / var, 0.0)
    out = gm + slope * (t_eval - tm)
    out[np.count_nonzero(w, axis=1) < 3] = np.nan
    return out


def identify_sliding(t, y, fs, *, fem_frequency=None, fem_shape=None, methods=("ssi", "lsce", "prce"),
                     stations=None, return_stabilisation=False, **options):
    """Identify modes 1..n in sliding windows with several output-only methods.

    Each window is decimated (integer factor, zero-phase FIR) to about
    ``decimate_to``, detrended, and identified by SSI-COV, NExT + LSCE and NExT +
    PRCE, each followed by :func:`stabilisation`; the stable modes are matched to
    the FEM modes by frequency (within ``tol_frequency``) and MAC (at least
    ``min_mac``). Windows with a missing sample give NaN.

    The combined estimate is the median over methods; its uncertainty combines the
    spread across model orders and across methods,
    ``std^2 = mean_m(std_orders,m^2) + var_m(f_m)`` (population variance over the
    methods that found the mode). NaN where no method identified the mode.

    Parameters
    ----------
    t : array_like, s
        Uniform sample times.
    y : array_like, shape (n_samples, n_channels)
        Accelerations (one plane) ``[u]``.
    fs : float, Hz
        Sampling rate.
    fem_frequency : array_like or callable, Hz, optional
        FEM frequencies: ``(n_modes,)`` constant, ``(n_windows, n_modes)`` on the
        window centres (:func:`window_times`), or ``f(t) -> (n_modes,)``.
    fem_shape : array_like or callable, optional
        FEM shapes at the channels: ``(n_channels, n_modes)``, ``(n_windows,
        n_channels, n_modes)`` or ``phi(t) -> (n_channels, n_modes)``.
    methods : sequence of {"ssi", "lsce", "prce"}
        Methods to run.
    stations : array_like, m, optional
        Station of each channel (coordinate ``station``); default ``0..n-1``.
    return_stabilisation : bool
        Also return ``{method: Stabilisation}`` of the middle window (for the figure).
    **options
        :class:`IdentifyOptions` fields; an unknown key raises ``ValueError``.

    Returns
    -------
    xarray.Dataset
        Dims ``window``, ``mode`` (1..n), ``station``, ``method``. Variables
        ``frequency`` (Hz), ``damping`` (1), ``shape`` (1, real, unit norm),
        ``mac`` (1), ``frequency_std`` (Hz), ``damping_std`` (1), ``fem_frequency``
        (Hz), ``frequency_ratio`` (1), and ``*_method`` versions per method;
        coordinate ``time`` (window centre, s).
    """
    try:
        opt = IdentifyOptions(**options)
    except TypeError as e:
        raise ValueError(f"identify_sliding: unknown option in {sorted(options)} ({e})") from e
    for m in methods:
        if m not in ("ssi", "lsce", "prce"):
            raise ValueError(f"methods entries must be 'ssi', 'lsce' or 'prce', got {m!r}")
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    if y.ndim == 1:
        y = y[:, None]
    if y.shape[0] != t.size:
        raise ValueError(f"y has {y.shape[0]} samples but t has {t.size}")
    fs = float(fs)
    nch = y.shape[1]
    nm = int(opt.n_modes)
    starts, nwin, centres = window_times(t, opt.window_s, opt.overlap)
    nw = centres.size
    ffem = _fem_arrays(fem_frequency, centres, nm, nch, "frequency")
    pfem = _fem_arrays(fem_shape, centres, nm, nch, "shape")
    q = max(1, int(fs // opt.decimate_to)) if opt.decimate_to else 1
    fs_id = fs / q
    f_lo, f_hi = opt.freq_band
    if f_hi >= 0.5 * fs_id * 0.8:
        raise ValueError(f"freq_band upper edge {f_hi} Hz too close to the Nyquist frequency "
                         f"{fs_id / 2:.1f} Hz after decimation by {q}; raise decimate_to")
    if opt.block_rows:
        block_rows = int(opt.block_rows)
    elif opt.lag_periods is not None and ffem is not None:
        if not opt.lag_periods > 0:
            raise ValueError(f"lag_periods must be > 0, got {opt.lag_periods!r}")
        block_rows = max(10, int(np.ceil(opt.lag_periods * fs_id / float(np.min(ffem)))))
    else:
        block_rows = max(10, int(np.ceil(fs_id / f_lo)))
    ssi_orders = opt.ssi_orders or tuple(range(2, min(40, nch * (block_rows - 1)) + 1, 2))
    ce_orders = opt.ce_orders or tuple(range(8, 41, 4))
    max_lag_s = opt.max_lag_s or 4.0 / f_lo
    n_refs = min(opt.n_refs, nch)
    sos_hp = signal.butter(4, 0.5 * f_lo, btype="highpass", fs=fs_id, output="sos")
    nmeth = len(methods)
    shape_nan = (nw, nm, nmeth)
    res = {k: np.full(shape_nan, np.nan) for k in ("f", "z", "fs", "zs", "mac")}
    res_shape = np.full((nw, nm, nmeth, nch), np.nan)
    stab_keep = {}
    for w, s0 in enumerate(starts):
        seg = y[s0:s0 + nwin]
        if not np.all(np.isfinite(seg)):
            logger.info("window %d (t=%.1f s) has missing samples; skipped", w, centres[w])
            continue
        if q > 1:
            seg = signal.decimate(seg, q, ftype="fir", axis=0, zero_phase=True)
        seg = signal.sosfiltfilt(sos_hp, signal.detrend(seg, axis=0), axis=0)
        f_k = None if ffem is None else ffem[w]
        p_k = None if pfem is None else pfem[w]
        rms = np.std(seg, axis=0)
        refs = list(np.argsort(rms)[::-1][:n_refs])
        corr = None
        for mi, meth in enumerate(methods):
            try:
                if meth == "ssi":
                    ps = ssi_cov(seg, fs_id, block_rows=block_rows, orders=ssi_orders)
                else:
                    if corr is None:
                        corr = next_correlations(seg, fs_id, refs, max_lag_s)
                    if meth == "lsce":
                        ps = ce_sweep(corr[:, :, :1], fs_id, ce_orders, method="lsce")
                    else:
                        pr = sorted({max(2, int(np.ceil(o / n_refs))) for o in ce_orders})
                        ps = ce_sweep(corr, fs_id, pr, method="prce")
            except (ValueError, np.linalg.LinAlgError) as e:
                logger.warning("window %d method %s failed: %s", w, meth, e)
                continue
            st = stabilisation(ps, df=opt.df, dz=opt.dz, dmac=opt.dmac, freq_band=opt.freq_band,
                               max_damping=opt.max_damping)
            if w == nw // 2:
                stab_keep[meth] = st
            idx, macs = _match(st.modes, f_k, p_k, nm, opt.tol_frequency, opt.min_mac, opt.tol_frequency_far,
                               opt.min_mac_far)
            for k in range(nm):
                j = idx[k]
                if j < 0:
                    continue
                res["f"][w, k, mi] = st.modes.frequency[j]
                res["z"][w, k, mi] = st.modes.damping[j]
                res["fs"][w, k, mi] = st.modes.frequency_std[j]
                res["zs"][w, k, mi] = st.modes.damping_std[j]
                res["mac"][w, k, mi] = macs[k]
                res_shape[w, k, mi] = _real_shape(st.modes.shape[j], None if p_k is None else p_k[:, k])
    # combine methods
    with np.errstate(invalid="ignore"), _quiet_nan():
        f = np.nanmedian(res["f"], axis=2)
        z = np.nanmedian(res["z"], axis=2)
        f_std = np.sqrt(np.nanmean(res["fs"] ** 2, axis=2) + np.nanvar(res["f"], axis=2))
        z_std = np.sqrt(np.nanmean(res["zs"] ** 2, axis=2) + np.nanvar(res["z"], axis=2))
    shape = np.full((nw, nm, nch), np.nan)
    macc = np.full((nw, nm), np.nan)
    for w in range(nw):
        for k in range(nm):
            ok = np.flatnonzero(np.isfinite(res["f"][w, k]))
            if ok.size == 0:
                continue
            ref = res_shape[w, k, ok[0]]
            acc = np.zeros(nch)
            for mi in ok:
                v = res_shape[w, k, mi]
                acc += v if np.dot(v, ref) >= 0 else -v
            shape[w, k] = acc / (np.linalg.norm(acc) or 1.0)
            if pfem is not None:
                macc[w, k] = mac(shape[w, k], pfem[w][:, k])
    mode = np.arange(1, nm + 1)
    st_coord = np.arange(nch, dtype=float) if stations is None else np.asarray(stations, float)
    dt = float(np.median(np.diff(t)))
    coords = {
        "time": ("window", centres, {"units": "s", "long_name": "window centre time"}),
        "window_start": ("window", t[starts], {"units": "s", "long_name": "window start time"}),
        "window_end": ("window", t[starts] + (nwin - 1) * dt, {"units": "s", "long_name": "window end time"}),
        "mode": ("mode", mode, {"units": "1", "long_name": "FEM mode number"}),
        "station": ("station", st_coord, {"units": "m" if stations is not None else "1",
                                          "long_name": "sensor station"}),
        "method": ("method", list(methods), {"units": "1", "long_name": "identification method"}),
    }
    ds = xr.Dataset(coords=coords)
    ds["frequency"] = (("window", "mode"), f, {"units": "Hz", "long_name": "identified natural frequency"})
    ds["damping"] = (("window", "mode"), z, {"units": "1", "long_name": "identified damping ratio"})
    ds["shape"] = (("window", "mode", "station"), shape,
                   {"units": "1", "long_name": "identified mode shape (real part, unit norm)"})
    ds["mac"] = (("window", "mode"), macc, {"units": "1", "long_name": "MAC against the FEM shape"})
    ds["frequency_std"] = (("window", "mode"), f_std,
                           {"units": "Hz", "long_name": "frequency uncertainty (orders and methods)"})
    ds["damping_std"] = (("window", "mode"), z_std,
                         {"units": "1", "long_name": "damping uncertainty (orders and methods)"})
    for key, name, unit in (("f", "frequency", "Hz"), ("z", "damping", "1"), ("fs", "frequency_std", "Hz"),
                            ("zs", "damping_std", "1"), ("mac", "mac", "1")):
        ds[f"{name}_method"] = (("window", "mode", "method"), res[key],
                                {"units": unit, "long_name": f"{name.replace('_', ' ')} per method"})
    ds["shape_method"] = (("window", "mode", "method", "station"), res_shape,
                          {"units": "1", "long_name": "mode shape per method"})
    if ffem is not None:
        ds["fem_frequency"] = (("window", "mode"), ffem, {"units": "Hz", "long_name": "FEM frequency"})
        ds["frequency_ratio"] = (("window", "mode"), f / ffem,
                                 {"units": "1", "long_name": "identified / FEM frequency"})
    ds.attrs.update(window_s=float(opt.window_s), overlap=float(opt.overlap), fs_identification=fs_id,
                    decimation=int(q), block_rows=int(block_rows),
                    uncertainty="std^2 = mean over methods of the spread across model orders^2 "
                                "+ variance across methods")
    if return_stabilisation:
        return ds, stab_keep
    return ds


class _quiet_nan:
    """Silence numpy's all-NaN slice warnings inside a block."""

    def __enter__(self):
        import warnings

        self._w = warnings.catch_warnings()
        self._w.__enter__()
        warnings.simplefilter("ignore", RuntimeWarning)
        return self

    def __exit__(self, *exc):
        return self._w.__exit__(*exc)


def identify_modes(level1_path, mission_path, output_path, *, config=None, **options):
    """Stage ``identify_modes``: sliding-window identification of modes 1-3 per plane.

    Reads the ``acc`` group of the level-1 file (``acc_pitch``, ``acc_yaw`` on
    ``(time, station)``, m/s2), takes the FEM frequencies and shapes at the
    accelerometer stations from the mission model, runs :func:`identify_sliding` for
    each plane and writes ``modes.nc`` (dims ``plane``, ``window``, ``mode``,
    ``station``, ``method``) through :func:`postflight.provenance.write_dataset`.

    Parameters
    ----------
    level1_path, mission_path, output_path : path-like
        Level-1 NetCDF, mission YAML, output NetCDF.
    config : dict, optional
        Configuration recorded in the provenance hash.
    **options
        :class:`IdentifyOptions` fields.

    Returns
    -------
    pathlib.Path
        The written file.
    """
    from ..errors import Level1Error
    from ..vehicle.mission import load_mission
    from ..provenance import write_dataset

    mission = load_mission(mission_path)
    try:
        acc = xr.open_dataset(level1_path, group="acc")
    except OSError as e:
        raise Level1Error(f"{level1_path}: cannot open group 'acc' ({e})") from e
    with acc:
        planes = []
        for plane in ("pitch", "yaw"):
            key = f"acc_{plane}"
            if key not in acc:
                raise Level1Error(f"{level1_path}: group 'acc' has no variable {key!r} (docs/conventions.md)")
            da = acc[key].transpose("time", "station")
            t = da["time"].values.astype(float)
            x = da["station"].values.astype(float)
            fs = 1.0 / float(np.median(np.diff(t)))
            ds = identify_sliding(t, da.values, fs, fem_frequency=mission.modal_frequency,
                                  fem_shape=lambda tc, x=x: mission.mode_shape(tc, x), stations=x, **options)
            planes.append(ds.expand_dims(plane=[plane]))
    out = xr.concat(planes, dim="plane")
    out["plane"].attrs.update(units="1", long_name="control plane")
    return write_dataset(out, output_path, title="In-flight modal identification",
                         source="postflight.analysis.modal.identify_modes", config=config,
                         inputs=[level1_path, mission_path])
