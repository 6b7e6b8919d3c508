"""Spectra, band-pass views, envelopes, bursts, narrow-band lines and in-band transfer estimates."""

from __future__ import annotations

import functools
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import xarray as xr
from scipy import signal

__all__ = [
    "welch_psd",
    "spectrogram",
    "bandpass",
    "lowpass",
    "tracked_bandpass_envelope",
    "tracked_envelope",
    "demodulation_settling_time",
    "Burst",
    "detect_bursts",
    "band_level_vs_time",
    "LineResult",
    "narrowband_line",
    "TransferResult",
    "transfer_at",
    "envelope_correlation_time",
    "analyse_spectra",
]

logger = logging.getLogger(__name__)


# ----------------------------------------------------------------------------- helpers
def _check_fs(fs) -> float:
    fs = float(fs)
    if not np.isfinite(fs) or fs <= 0:
        raise ValueError(f"fs must be a positive sampling rate in Hz, got {fs!r}")
    return fs


def _default_nperseg(n: int, fs: float, seconds: float = 4.0) -> int:
    """Power of two closest above ``seconds * fs`` samples, capped at ``n``."""
    target = max(8, int(2 ** np.ceil(np.log2(max(seconds * fs, 8)))))
    return int(min(n, target))


def _finite_runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Half-open index ranges ``[i0, i1)`` of the runs where ``mask`` is True."""
    m = np.concatenate([[False], np.asarray(mask, bool), [False]])
    d = np.diff(m.astype(np.int8))
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1)
    return list(zip(starts.tolist(), ends.tolist()))


def _sosfiltfilt_nan(sos: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Zero-phase filter along the last axis, run by run of finite samples; NaN stay NaN.

    ``x`` is 1-D, or 2-D rows filtered together over the runs where every row is finite (one
    call, the same numbers as filtering each row alone when the rows share their gaps). A run too
    short for the filter's edge padding (``3 * (2 * n_sections + 1)`` samples) is returned as NaN.
    """
    out = np.full(x.shape, np.nan, dtype=np.result_type(x.dtype, np.float64))
    padlen = 3 * (2 * len(sos) + 1)
    finite = np.isfinite(x) if x.ndim == 1 else np.isfinite(x).all(axis=0)
    for i0, i1 in _finite_runs(finite):
        if i1 - i0 <= padlen:
            continue
        out[..., i0:i1] = signal.sosfiltfilt(sos, x[..., i0:i1], padlen=padlen, axis=-1)
    return out


def _apply_last_axis(func, x: np.ndarray, axis: int) -> np.ndarray:
    x = np.moveaxis(np.asarray(x), axis, -1)
    flat = x.reshape(-1, x.shape[-1])
    out = np.stack([func(row) for row in flat]) if flat.shape[0] else flat.astype(float)
    return np.moveaxis(out.reshape(x.shape), -1, axis)


def _center_on_t(t: np.ndarray, f_center) -> np.ndarray:
    if callable(f_center):
        fc = np.asarray(f_center(t), dtype=float)
    else:
        fc = np.asarray(f_center, dtype=float)
        if fc.ndim == 0:
            fc = np.full(t.shape, float(fc))
    if fc.shape != t.shape:
        raise ValueError(
            f"f_center must be a scalar, a callable of t or an array on t (shape {t.shape}), "
            f"got shape {fc.shape}"
        )
    if not np.all(np.isfinite(fc)) or np.any(fc <= 0):
        raise ValueError("f_center must be finite and positive (Hz) at every sample")
    return fc


@functools.lru_cache(maxsize=256)
def _butter_design(order: int, wn, btype: str, fs: float) -> np.ndarray:
    sos = signal.butter(order, list(wn) if isinstance(wn, tuple) else wn, btype=btype, fs=fs, output="sos")
    sos.setflags(write=False)  # the cached design itself is never altered
    return sos


def _butter_sos(order: int, wn, btype: str, fs: float) -> np.ndarray:
    """``scipy.signal.butter(..., output="sos")``, memoised: the same few designs are asked for thousands of
    times per analysis (every member, plane and window); a copy, since scipy's filters want a writable array."""
    return _butter_design(order, wn, btype, fs).copy()


#: Carriers of :func:`_heterodyne`, per (time base, centre frequency): every member of an ensemble is
#: demodulated on the flight's first-mode track at the same samples.  Keyed by the arrays' bytes; the
#: oldest entry goes first.
_CARRIERS: dict = {}
_CARRIERS_SIZE = 8


def _carrier(t, fc):
    """Phase ``2 pi int fc dt`` (rad) on ``t`` and ``exp(-i phase)``, memoised (read-only arrays)."""
    key = (t.tobytes(), fc.tobytes())
    hit = _CARRIERS.get(key)
    if hit is None:
        phase = 2 * np.pi * np.concatenate([[0.0], np.cumsum(0.5 * (fc[1:] + fc[:-1]) * np.diff(t))])
        rot = np.exp(-1j * phase)
        phase.setflags(write=False)
        rot.setflags(write=False)
        hit = _CARRIERS[key] = (phase, rot)
        while len(_CARRIERS) > _CARRIERS_SIZE:
            del _CARRIERS[next(iter(_CARRIERS))]
    return hit


def _heterodyne(t, x, fs, fc, bandwidth):
    """Complex demodulation: baseband ``z`` with ``x ~ Re(2 z exp(i phase))``.

    The real and imaginary parts are low-passed together (they share the gaps of ``x``).
    """
    phase, rot = _carrier(t, fc)
    sos = _butter_sos(4, float(0.5 * bandwidth), "lowpass", float(fs))
    z = _sosfiltfilt_nan(sos, np.stack([x * rot.real, x * rot.imag]))
    return z[0] + 1j * z[1], phase


def demodulation_settling_time(fs, bandwidth, tol=0.01):
    """Half-length of the zero-phase low-pass of :func:`tracked_bandpass_envelope`, s.

    The time after which the forward-backward 4th-order Butterworth low-pass at
    ``bandwidth / 2`` has an impulse response below ``tol`` of its peak: how far a gap
    (or any sample) reaches into the band and the envelope. For ``bandwidth = 1.2`` Hz
    and ``tol = 0.01`` it is 2.99 s; a pure 4-5 Hz sine cut by a 0.1 s gap then has band
    and envelope errors below 1 % of its amplitude beyond 2.1-2.8 s of the gap.

    Parameters
    ----------
    fs : float, Hz
        Sampling rate.
    bandwidth : float, Hz
        Full pass-band width, as for :func:`tracked_bandpass_envelope`.
    tol : float, 1
        Fraction of the impulse-response peak, in ``(0, 1)``.

    Returns
    -------
    float, s
    """
    fs = _check_fs(fs)
    if not 0 < bandwidth < fs / 2:
        raise ValueError(f"bandwidth must be in (0, fs/2) Hz, got {bandwidth!r}")
    if not 0 < tol < 1:
        raise ValueError(f"tol must be in (0, 1), got {tol!r}")
    sos = signal.butter(4, 0.5 * bandwidth, btype="lowpass", fs=fs, output="sos")
    half = int(np.ceil(20.0 / bandwidth * fs))  # the response is long gone after 20 / bandwidth s
    x = np.zeros(2 * half + 1)
    x[half] = 1.0
    h = np.abs(signal.sosfiltfilt(sos, x))
    return float((np.flatnonzero(h > tol * h.max()).max() - half) / fs)


# ----------------------------------------------------------------------------- spectra
def welch_psd(x, fs, nperseg=None, axis=-1):
    """One-sided Welch power spectral density, NaN-aware.

    Hann window, 50 % overlap, constant detrend per segment, density scaling; a
    segment that contains a NaN sample is left out of the average (equal to
    :func:`scipy.signal.welch` when there is no NaN).

    Parameters
    ----------
    x : array_like
        Signal, any units ``[u]``.
    fs : float, Hz
        Sampling rate.
    nperseg : int, optional
        Segment length, samples. ``None`` takes the power of two at or above 4 s of
        data (0.25 Hz resolution or finer), capped at the record length.
    axis : int
        Time axis of ``x``.

    Returns
    -------
    f : ndarray, Hz
        Frequencies.
    pxx : ndarray, [u]^2/Hz
        PSD, ``axis`` replaced by frequency; NaN where no segment is complete.
    """
    fs = _check_fs(fs)
    x = np.asarray(x, dtype=float)
    n = x.shape[axis]
    if nperseg is None:
        nperseg = _default_nperseg(n, fs)
    nperseg = int(nperseg)
    if not 2 <= nperseg <= n:
        raise ValueError(f"nperseg must be in [2, {n}] (record length), got {nperseg}")
    if np.all(np.isfinite(x)):
        return signal.welch(x, fs=fs, nperseg=nperseg, axis=axis)
    f, _, sxx = signal.spectrogram(x, fs=fs, window="hann", nperseg=nperseg,
                                   noverlap=nperseg // 2, detrend="constant",
                                   scaling="density", axis=axis, mode="psd")
    # spectrogram puts frequency where axis was and segments last: a segment is good when
    # it is finite at every frequency (the frequency axis is ``axis`` of the output)
    fax = axis % x.ndim
    good = np.isfinite(sxx).all(axis=fax, keepdims=True)
    with np.errstate(invalid="ignore"):
        num = np.where(good, sxx, 0.0).sum(axis=-1)
        den = good.sum(axis=-1)
        pxx = np.where(den > 0, num / np.maximum(den, 1), np.nan)
    return f, pxx


def spectrogram(x, fs, window_s=4.0, overlap=0.75):
    """Short-time PSD of a 1-D signal.

    Parameters
    ----------
    x : array_like
        Signal ``[u]``, 1-D.
    fs : float, Hz
        Sampling rate.
    window_s : float, s
        Segment length (frequency resolution ``1 / window_s``).
    overlap : float, 1
        Fraction of overlap of consecutive segments, in ``[0, 1)``.

    Returns
    -------
    f : ndarray, Hz
    t : ndarray, s
        Segment centres from the first sample.
    sxx : ndarray, [u]^2/Hz
        Shape ``(len(f), len(t))``; NaN in segments containing NaN.
    """
    fs = _check_fs(fs)
    x = np.asarray(x, dtype=float)
    if x.ndim != 1:
        raise ValueError(f"spectrogram expects a 1-D signal, got shape {x.shape}")
    if not 0 <= overlap < 1:
        raise ValueError(f"overlap must be in [0, 1), got {overlap!r}")
    nper = int(round(window_s * fs))
    if not 2 <= nper <= x.size:
        raise ValueError(f"window_s={window_s} s gives {nper} samples; record has {x.size}")
    return signal.spectrogram(x, fs=fs, window="hann", nperseg=nper,
                              noverlap=int(round(overlap * nper)), detrend="constant",
                              scaling="density", mode="psd")


# ----------------------------------------------------------------------------- filters
def bandpass(x, fs, f_lo, f_hi, order=4, axis=-1):
    """Zero-phase Butterworth band-pass (``sosfiltfilt``), NaN-aware.

    Each run of finite samples is filtered on its own; NaN samples stay NaN, and runs
    shorter than the filter's edge padding come back as NaN.

    Parameters
    ----------
    x : array_like
        Signal ``[u]``.
    fs : float, Hz
        Sampling rate.
    f_lo, f_hi : float, Hz
        Pass band edges (-3 dB of each pass, -6 dB after the forward-backward pass).
        ``f_lo = 0`` gives a low-pass.
    order : int
        Butterworth order of each pass.
    axis : int
        Time axis.

    Returns
    -------
    ndarray, [u]
        Filtered signal.
    """
    fs = _check_fs(fs)
    if not (0 <= f_lo < f_hi < fs / 2):
        raise ValueError(f"band must satisfy 0 <= f_lo < f_hi < fs/2 = {fs / 2} Hz, got ({f_lo}, {f_hi})")
    if f_lo == 0:
        sos = _butter_sos(int(order), float(f_hi), "lowpass", float(fs))
    else:
        sos = _butter_sos(int(order), (float(f_lo), float(f_hi)), "bandpass", float(fs))
    return _apply_last_axis(lambda r: _sosfiltfilt_nan(sos, r), np.asarray(x, float), axis)


def lowpass(x, fs, f_cut, order=4, axis=-1):
    """Zero-phase Butterworth low-pass, NaN-aware (see :func:`bandpass`).

    Parameters
    ----------
    x : array_like
        Signal ``[u]``.
    fs : float, Hz
        Sampling rate.
    f_cut : float, Hz
        Cut-off.
    order : int
        Butterworth order of each pass.
    axis : int
        Time axis.

    Returns
    -------
    ndarray, [u]
    """
    return bandpass(x, fs, 0.0, f_cut, order=order, axis=axis)


def tracked_bandpass_envelope(t, x, fs, f_center, bandwidth):
    """Band-pass around a time-varying centre frequency, and its envelope.

    Complex demodulation: ``z = LP[x exp(-i 2 pi int f_c dt)]`` with a zero-phase
    4th-order Butterworth low-pass at ``bandwidth / 2``; the band signal is
    ``Re(2 z exp(i phase))`` and the envelope (amplitude of the band component) is
    ``2 |z|``. NaN gaps are preserved.

    Parameters
    ----------
    t : array_like, s
        Sample times (uniform, ``1 / fs`` apart).
    x : array_like
        Signal ``[u]`` on ``t``.
    fs : float, Hz
        Sampling rate.
    f_center : float, array_like or callable, Hz
        Centre frequency: a constant, an array on ``t`` or ``f_center(t)``.
    bandwidth : float, Hz
        Full pass-band width (the low-pass cut-off is half of it).

    Returns
    -------
    band : ndarray, [u]
        Band-passed signal.
    envelope : ndarray, [u]
        Amplitude of the band component (a sinusoid of amplitude ``A`` gives ``A``).
    """
    z, phase = _demodulate(t, x, fs, f_center, bandwidth)
    band = np.real(2 * z * np.exp(1j * phase))
    return band, 2 * np.abs(z)


def tracked_envelope(t, x, fs, f_center, bandwidth):
    """The envelope of :func:`tracked_bandpass_envelope` alone (the band signal is not formed).

    Parameters
    ----------
    t : array_like, s
        Sample times (uniform, ``1 / fs`` apart).
    x : array_like
        Signal ``[u]`` on ``t``.
    fs : float, Hz
        Sampling rate.
    f_center : float, array_like or callable, Hz
        Centre frequency: a constant, an array on ``t`` or ``f_center(t)``.
    bandwidth : float, Hz
        Full pass-band width (the low-pass cut-off is half of it).

    Returns
    -------
    ndarray, [u]
        Amplitude of the band component.
    """
    z, _ = _demodulate(t, x, fs, f_center, bandwidth)
    return 2 * np.abs(z)


def _demodulate(t, x, fs, f_center, bandwidth):
    fs = _check_fs(fs)
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    if t.shape != x.shape or t.ndim != 1:
        raise ValueError(f"t and x must be 1-D of the same shape, got {t.shape} and {x.shape}")
    if not 0 < bandwidth < fs / 2:
        raise ValueError(f"bandwidth must be in (0, fs/2) Hz, got {bandwidth!r}")
    return _heterodyne(t, x, fs, _center_on_t(t, f_center), bandwidth)


# ----------------------------------------------------------------------------- bursts
class Burst(NamedTuple):
    """One excursion of an envelope above a threshold (times in s, amplitude in the envelope's units).

    Attributes
    ----------
    start, end : float, s
        First and last sample time above the threshold.
    peak_time : float, s
        Time of the envelope maximum within the burst.
    peak_amplitude : float, [u]
        Envelope maximum, in the envelope's units.
    """

    start: float
    end: float
    peak_time: float
    peak_amplitude: float


def detect_bursts(t, envelope, threshold, min_duration=0.0):
    """Intervals where an envelope exceeds a threshold for at least ``min_duration``.

    Parameters
    ----------
    t : array_like, s
        Sample times.
    envelope : array_like, [u]
        Envelope (NaN counts as below threshold).
    threshold : float, [u]
        Detection level.
    min_duration : float, s
        Shortest burst kept.

    Returns
    -------
    list of Burst
        ``(start, end, peak_time, peak_amplitude)``, in time order.
    """
    t = np.asarray(t, float)
    e = np.asarray(envelope, float)
    if t.shape != e.shape:
        raise ValueError(f"t and envelope must have the same shape, got {t.shape} and {e.shape}")
    with np.errstate(invalid="ignore"):
        above = np.nan_to_num(e, nan=-np.inf) > threshold
    out = []
    for i0, i1 in _finite_runs(above):
        start, end = t[i0], t[i1 - 1]
        if end - start < min_duration:
            continue
        k = i0 + int(np.argmax(e[i0:i1]))
        out.append(Burst(float(start), float(end), float(t[k]), float(e[k])))
    return out


# ----------------------------------------------------------------------------- levels and lines
def _window_starts(n: int, nwin: int, nstep: int) -> np.ndarray:
    if nwin > n:
        return np.zeros(0, int)
    return np.arange(0, n - nwin + 1, nstep)


def band_level_vs_time(t, x, fs, band, window_s, step_s=None):
    """RMS of the band-passed signal in sliding windows.

    Parameters
    ----------
    t : array_like, s
        Sample times.
    x : array_like, [u]
        Signal on ``t``.
    fs : float, Hz
        Sampling rate.
    band : (float, float), Hz
        Pass band (zero-phase 4th-order Butterworth, see :func:`bandpass`).
    window_s : float, s
        Window length.
    step_s : float, s, optional
        Step between windows; ``None`` is ``window_s / 2``.

    Returns
    -------
    time : ndarray, s
        Window centres.
    rms : ndarray, [u]
        In-band RMS; NaN where more than half of the window is missing.
    """
    fs = _check_fs(fs)
    t = np.asarray(t, float)
    xb = bandpass(x, fs, band[0], band[1])
    nwin = max(1, int(round(window_s * fs)))
    nstep = max(1, int(round((window_s / 2 if step_s is None else step_s) * fs)))
    starts = _window_starts(t.size, nwin, nstep)
    tc = np.empty(starts.size)
    rms = np.empty(starts.size)
    for j, s in enumerate(starts):
        seg = xb[s:s + nwin]
        tc[j] = 0.5 * (t[s] + t[s + nwin - 1])
        ok = np.isfinite(seg)
        rms[j] = np.sqrt(np.mean(seg[ok] ** 2)) if ok.sum() > nwin / 2 else np.nan
    return tc, rms


class LineResult(NamedTuple):
    """A spectral line: frequency (Hz), sinusoid amplitude ([u]) and line-to-background ratio (1).

    Attributes
    ----------
    frequency : float, Hz
        Line frequency.
    amplitude : float, [u]
        Amplitude of the equivalent sinusoid, in the signal's units.
    ratio : float, 1
        Peak in-band PSD over the median in-band PSD (the background).
    """

    frequency: float
    amplitude: float
    ratio: float


def narrowband_line(t, x, fs, band, window_s=8.0):
    """Detect a spectral line (limit cycle) in a band.

    Welch PSD with segments of ``window_s`` (Hann, resolution ``1/window_s``); the
    line frequency is the in-band PSD maximum refined by a parabola on the log-PSD;
    its amplitude comes from the power in the Hann main lobe (peak +- 2 bins) minus
    the background (median in-band PSD), ``A = sqrt(2 P)``.

    Parameters
    ----------
    t : array_like, s
        Sample times (used for the length check only).
    x : array_like, [u]
        Signal.
    fs : float, Hz
        Sampling rate.
    band : (float, float), Hz
        Search band.
    window_s : float, s
        Welch segment length.

    Returns
    -------
    LineResult
        ``frequency`` (Hz), ``amplitude`` ([u], of a sinusoid ``A sin``), ``ratio``
        = peak PSD / median in-band PSD (1). A white background gives a ratio of a
        few; a clean line gives orders of magnitude.
    """
    fs = _check_fs(fs)
    x = np.asarray(x, float)
    if np.asarray(t).shape != x.shape:
        raise ValueError("t and x must have the same shape")
    nper = int(round(window_s * fs))
    f, p = welch_psd(x, fs, nperseg=min(nper, x.size))
    df = f[1] - f[0]
    sel = np.flatnonzero((f >= band[0]) & (f <= band[1]))
    if sel.size < 5:
        raise ValueError(f"band {band} Hz holds {sel.size} PSD bins at {df:.3g} Hz resolution; need >= 5")
    pb = p[sel]
    k = int(np.nanargmax(pb))
    i = sel[k]
    fpk = f[i]
    if 0 < i < f.size - 1 and np.all(p[i - 1:i + 2] > 0):
        a, b, c = np.log(p[i - 1:i + 2])
        den = a - 2 * b + c
        if den < 0:
            fpk = f[i] + 0.5 * (a - c) / den * df
    bg = float(np.nanmedian(pb))
    lobe = p[max(0, i - 2):i + 3]
    power = max(float(np.sum(lobe - bg) * df), 0.0)
    return LineResult(float(fpk), float(np.sqrt(2 * power)), float(pb[k] / bg) if bg > 0 else np.inf)


# ----------------------------------------------------------------------------- transfer
@dataclass
class TransferResult:
    """In-band transfer estimate of ``x_out`` relative to ``x_in`` in windows.

    Attributes
    ----------
    time : ndarray, s
        Window centres.
    gain : ndarray, [out]/[in]
        ``|H1|``.
    phase : ndarray, rad
        ``arg H1`` (positive: output leads).
    coherence : ndarray, 1
        Magnitude-squared coherence in the band.
    gain_std, phase_std : ndarray, [out]/[in] and rad
        Standard errors of the H1 estimate, ``sqrt(1 - g2) / (sqrt(g2) sqrt(2 nd))``
        (Bendat & Piersol, random error of the gain factor and phase).
    n_averages : ndarray, 1
        Effective number of independent averages ``nd = window_s * bandwidth``.
    """

    time: np.ndarray
    gain: np.ndarray
    phase: np.ndarray
    coherence: np.ndarray
    gain_std: np.ndarray
    phase_std: np.ndarray
    n_averages: np.ndarray

    def plot(self, ax=None):
        """Gain with its +-2 sigma band against time on ``ax``.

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
        ax.plot(self.time, self.gain, "k.-", label="|H1|")
        ax.fill_between(self.time, self.gain - 2 * self.gain_std, self.gain + 2 * self.gain_std,
                        alpha=0.3, label="+-2 sigma")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("gain")
        ax.legend()
        return ax


def transfer_at(t, x_in, x_out, fs, f_center, bandwidth, window_s, step_s=None):
    """Gain and phase of ``x_out`` relative to ``x_in`` around a tracked frequency.

    Both signals are complex-demodulated at the same (tracked) centre frequency and
    low-passed at ``bandwidth / 2`` (as :func:`tracked_bandpass_envelope`); in each
    window ``H1 = sum(z_out conj z_in) / sum |z_in|^2`` and the coherence is
    ``|sum z_out conj z_in|^2 / (sum |z_in|^2 sum |z_out|^2)``. The baseband
    signals decorrelate over ``1 / bandwidth``, so a window holds
    ``nd = window_s * bandwidth`` independent averages.

    Parameters
    ----------
    t : array_like, s
        Sample times.
    x_in, x_out : array_like
        Input ``[in]`` and output ``[out]`` on ``t``.
    fs : float, Hz
        Sampling rate.
    f_center : float, array_like or callable, Hz
        Centre frequency (constant, on ``t`` or callable of ``t``).
    bandwidth : float, Hz
        Analysis bandwidth.
    window_s : float, s
        Window length.
    step_s : float, s, optional
        Window step; ``None`` is ``window_s / 2``.

    Returns
    -------
    TransferResult
    """
    fs = _check_fs(fs)
    t = np.asarray(t, float)
    xi = np.asarray(x_in, float)
    xo = np.asarray(x_out, float)
    if not (t.shape == xi.shape == xo.shape) or t.ndim != 1:
        raise ValueError(f"t, x_in and x_out must be 1-D of one shape, got {t.shape}, {xi.shape}, {xo.shape}")
    fc = _center_on_t(t, f_center)
    zi, _ = _heterodyne(t, xi, fs, fc, bandwidth)
    zo, _ = _heterodyne(t, xo, fs, fc, bandwidth)
    nwin = int(round(window_s * fs))
    nstep = max(1, int(round((window_s / 2 if step_s is None else step_s) * fs)))
    starts = _window_starts(t.size, nwin, nstep)
    nd = max(window_s * bandwidth, 1.0)
    out = {k: np.full(starts.size, np.nan) for k in ("time", "gain", "phase", "coh")}
    for j, s in enumerate(starts):
        a, b = zi[s:s + nwin], zo[s:s + nwin]
        out["time"][j] = 0.5 * (t[s] + t[s + nwin - 1])
        ok = np.isfinite(a) & np.isfinite(b)
        if ok.sum() < nwin / 2:
            continue
        a, b = a[ok], b[ok]
        sab = np.sum(b * np.conj(a))
        saa = np.sum(np.abs(a) ** 2)
        sbb = np.sum(np.abs(b) ** 2)
        if saa <= 0 or sbb <= 0:
            continue
        h = sab / saa
        out["gain"][j] = np.abs(h)
        out["phase"][j] = np.angle(h)
        out["coh"][j] = np.abs(sab) ** 2 / (saa * sbb)
    g2 = np.clip(out["coh"], 1e-12, 1.0)
    eps = np.sqrt(1 - g2) / (np.sqrt(g2) * np.sqrt(2 * nd))
    return TransferResult(out["time"], out["gain"], out["phase"], out["coh"],
                          eps * out["gain"], eps, np.full(starts.size, nd))


def envelope_correlation_time(t, envelope):
    """Lag at which the autocorrelation of the detrended envelope falls to 1/e.

    Parameters
    ----------
    t : array_like, s
        Uniform sample times.
    envelope : array_like, [u]
        Envelope; NaN samples are set to the trend (zero after detrending).

    Returns
    -------
    float, s
        Correlation time, linearly interpolated between lags; NaN if the
        autocorrelation never falls to 1/e within half the record.
    """
    t = np.asarray(t, float)
    e = np.asarray(envelope, float)
    if t.shape != e.shape or t.size < 4:
        raise ValueError("t and envelope must be 1-D of one shape with at least 4 samples")
    ok = np.isfinite(e)
    if ok.sum() < 4:
        return float("nan")
    p = np.polyfit(t[ok], e[ok], 1)
    d = np.where(ok, e - np.polyval(p, t), 0.0)
    n = d.size
    spec = np.fft.rfft(d, 2 * n)
    acf = np.fft.irfft(np.abs(spec) ** 2)[:n]
    if acf[0] <= 0:
        return float("nan")
    acf = acf / acf[0]
    dt = float(np.median(np.diff(t)))
    below = np.flatnonzero(acf[: n // 2] < np.exp(-1))
    if below.size == 0:
        return float("nan")
    k = int(below[0])
    a0, a1 = acf[k - 1], acf[k]
    frac = (a0 - np.exp(-1)) / (a0 - a1)
    return float((k - 1 + frac) * dt)


def analyse_spectra(level1_path, output_path, *, f_center=4.0, bandwidth=1.0, config=None,
                    inputs_extra=()):
    """Stage ``analyse_spectra`` (first part): spectra and tracked band envelopes.

    For each of the ``gnc`` and ``lins`` groups of the level-1 file, writes the
    Welch PSD of every variable (group ``psd_<group>``, dims ``frequency``) and the
    tracked band-pass envelope of the pitch and yaw rates around ``f_center``
    (group ``band_<group>``, on the group's time). Values keep the level-1 units
    (degree/s etc.); PSDs are in ``units^2/Hz``.

    Parameters
    ----------
    level1_path, output_path : path-like
        Level-1 NetCDF and the output ``spectra.nc``.
    f_center : float or callable, Hz
        Band centre, constant or ``f(t)`` (e.g. the identified first mode).
    bandwidth : float, Hz
        Band width of the envelopes.
    config : dict, optional
        Recorded in the provenance hash.
    inputs_extra : sequence of path-like
        Further inputs to hash (e.g. ``modes.nc``).

    Returns
    -------
    pathlib.Path
    """
    from ..errors import Level1Error
    from ..provenance import write_dataset

    rates = {"gnc": ("rate_pitch_est", "rate_yaw_est"), "lins": ("rate_pitch", "rate_yaw")}
    first = True
    out = Path(output_path)
    for group, rate_names in rates.items():
        try:
            g = xr.open_dataset(level1_path, group=group)
        except OSError as e:
            raise Level1Error(f"{level1_path}: cannot open group {group!r} ({e})") from e
        with g:
            t = g["time"].values.astype(float)
            fs = 1.0 / float(np.median(np.diff(t)))
            psd = xr.Dataset()
            for name, var in g.data_vars.items():
                if var.dims != ("time",) or not np.issubdtype(var.dtype, np.floating):
                    continue
                f, p = welch_psd(var.values, fs)
                u = var.attrs.get("units", "1")
                psd[name] = (("frequency",), p, {"units": f"({u})2 Hz-1", "long_name": f"PSD of {name}"})
            psd = psd.assign_coords(frequency=("frequency", f, {"units": "Hz"}))
            band = xr.Dataset(coords={"time": ("time", t, {"units": "s"})})
            for name in rate_names:
                if name not in g:
                    raise Level1Error(f"{level1_path}: group {group!r} has no variable {name!r}")
                b, e = tracked_bandpass_envelope(t, g[name].values.astype(float), fs, f_center, bandwidth)
                u = g[name].attrs.get("units", "1")
                band[f"{name}_band"] = (("time",), b, {"units": u, "long_name": f"{name} band-passed"})
                band[f"{name}_envelope"] = (("time",), e, {"units": u, "long_name": f"{name} band envelope"})
            for grp, ds in ((f"psd_{group}", psd), (f"band_{group}", band)):
                write_dataset(ds, out, title="Spectra and band-pass views", source="postflight.analysis.spectral",
                              config=config, inputs=[level1_path, *inputs_extra], group=grp,
                              mode="w" if first else "a")
                first = False
    return out
