"""Spectral tools against signals with known answers."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from postflight.analysis import spectral

FS = 200.0


def test_welch_psd_white_noise_level_and_nan_segments():
    rng = np.random.default_rng(0)
    x = rng.standard_normal(int(200 * FS))  # unit variance -> one-sided PSD 2/fs
    f, p = spectral.welch_psd(x, FS)
    assert f[1] - f[0] <= 0.25
    assert_allclose(np.median(p[5:-5]), 2 / FS, rtol=0.05)
    x[1000:1010] = np.nan
    f2, p2 = spectral.welch_psd(x, FS)
    assert np.all(np.isfinite(p2))
    assert_allclose(np.median(p2[5:-5]), 2 / FS, rtol=0.05)


def test_welch_psd_equals_scipy_without_nan():
    x = np.random.default_rng(1).standard_normal((2, 4096))
    f, p = spectral.welch_psd(x, FS, nperseg=512)
    f0, p0 = signal.welch(x, fs=FS, nperseg=512)
    assert_allclose(p, p0)


def test_welch_psd_rejects_bad_nperseg():
    with pytest.raises(ValueError, match="nperseg"):
        spectral.welch_psd(np.zeros(100), FS, nperseg=1000)


def test_spectrogram_peak_tracks_tone():
    t = np.arange(0, 20, 1 / FS)
    x = np.sin(2 * np.pi * 7.0 * t)
    f, tt, s = spectral.spectrogram(x, FS, window_s=4.0, overlap=0.5)
    assert_allclose(f[np.argmax(s, axis=0)], 7.0, atol=0.25)


def test_bandpass_keeps_inband_rejects_outband_and_nan():
    t = np.arange(0, 30, 1 / FS)
    x = np.sin(2 * np.pi * 4 * t) + np.sin(2 * np.pi * 20 * t)
    x[3000:3100] = np.nan
    y = spectral.bandpass(x, FS, 3.0, 5.0)
    assert np.all(np.isnan(y[3000:3100]))
    ok = slice(400, 2600)
    assert_allclose(y[ok], np.sin(2 * np.pi * 4 * t[ok]), atol=0.03)
    with pytest.raises(ValueError, match="f_lo < f_hi"):
        spectral.bandpass(x, FS, 5.0, 3.0)


def test_tracked_envelope_of_chirp_recovers_amplitude():
    t = np.arange(0, 110, 1 / FS)
    f = 3.8 + 1.1 * t / 110
    phase = 2 * np.pi * np.cumsum(f) / FS
    amp = 0.7 + 0.2 * np.sin(2 * np.pi * t / 40)
    rng = np.random.default_rng(2)
    x = amp * np.sin(phase) + np.sin(2 * np.pi * 12 * t) + 0.1 * rng.standard_normal(t.size)
    band, env = spectral.tracked_bandpass_envelope(t, x, FS, f, 1.0)
    inner = (t > 5) & (t < 105)
    assert_allclose(env[inner], amp[inner], atol=0.05)
    assert_allclose(band[inner], (amp * np.sin(phase))[inner], atol=0.08)
    band2, env2 = spectral.tracked_bandpass_envelope(t, x, FS, lambda tt: 3.8 + 1.1 * tt / 110, 1.0)
    assert_allclose(env2, env)


def test_detect_bursts_finds_known_intervals():
    t = np.arange(0, 60, 0.01)
    env = np.full(t.size, 0.1)
    env[(t >= 10) & (t < 14)] = 1.0
    env[(t >= 30) & (t < 30.2)] = 2.0  # too short
    env[(t >= 40) & (t < 45)] = 0.5 + 0.1 * np.arange(np.sum((t >= 40) & (t < 45))) / 500
    bursts = spectral.detect_bursts(t, env, 0.3, min_duration=1.0)
    assert len(bursts) == 2
    assert_allclose([bursts[0].start, bursts[0].end], [10.0, 13.99], atol=1e-9)
    assert bursts[1].peak_time == pytest.approx(44.99)
    assert bursts[1].peak_amplitude == pytest.approx(0.5 + 0.1 * 499 / 500)


def test_band_level_vs_time_rms_of_sinusoid():
    t = np.arange(0, 60, 1 / FS)
    x = np.where(t < 30, 1.0, 2.0) * np.sin(2 * np.pi * 0.4 * t) + np.sin(2 * np.pi * 5 * t)
    tc, rms = spectral.band_level_vs_time(t, x, FS, (0.1, 0.8), window_s=10.0, step_s=5.0)
    assert_allclose(rms[tc < 20][1:], 1 / np.sqrt(2), rtol=0.05)
    assert_allclose(rms[tc > 40][:-1], 2 / np.sqrt(2), rtol=0.05)


def test_narrowband_line_frequency_amplitude_ratio():
    rng = np.random.default_rng(3)
    t = np.arange(0, 120, 1 / FS)
    x = 0.3 * np.sin(2 * np.pi * 4.13 * t) + 0.2 * rng.standard_normal(t.size)
    line = spectral.narrowband_line(t, x, FS, (2.0, 8.0), window_s=8.0)
    assert line.frequency == pytest.approx(4.13, abs=0.02)
    assert line.amplitude == pytest.approx(0.3, rel=0.1)
    assert line.ratio > 100
    noise = spectral.narrowband_line(t, 0.2 * rng.standard_normal(t.size), FS, (2.0, 8.0))
    assert noise.ratio < 10


def test_transfer_at_recovers_gain_and_phase():
    rng = np.random.default_rng(4)
    t = np.arange(0, 100, 1 / FS)
    f = 4.0 + 0.5 * t / 100
    x_in = signal.lfilter(*signal.butter(2, [3, 6], "bandpass", fs=FS), rng.standard_normal(t.size))
    # output = 2.5 x delayed by 20 ms -> phase -2 pi f 0.02
    d = 4
    x_out = 2.5 * np.concatenate([np.zeros(d), x_in[:-d]]) + 0.05 * rng.standard_normal(t.size)
    r = spectral.transfer_at(t, x_in, x_out, FS, f, 1.0, window_s=10.0)
    inner = (r.time > 8) & (r.time < 92)
    assert_allclose(r.gain[inner], 2.5, rtol=0.03)
    fc = 4.0 + 0.5 * r.time / 100
    assert_allclose(r.phase[inner], -2 * np.pi * fc[inner] * d / FS, atol=0.03)
    assert np.all(r.coherence[inner] > 0.95)
    assert np.all(r.gain_std[inner] < 0.05 * r.gain[inner])
    # pure noise output: low coherence, large relative uncertainty
    r2 = spectral.transfer_at(t, x_in, rng.standard_normal(t.size), FS, 4.0, 1.0, window_s=10.0)
    assert np.nanmedian(r2.coherence) < 0.3
    assert np.nanmedian(r2.gain_std / r2.gain) > 0.2


def test_envelope_correlation_time_of_ou_process():
    # exponential autocorrelation exp(-|tau|/tc): the 1/e lag is tc
    rng = np.random.default_rng(5)
    dt, tc = 0.04, 2.0
    n = 200000
    a = np.exp(-dt / tc)
    e = signal.lfilter([np.sqrt(1 - a * a)], [1, -a], rng.standard_normal(n))
    t = np.arange(n) * dt
    assert spectral.envelope_correlation_time(t, e + 3.0) == pytest.approx(tc, rel=0.1)
    smooth = np.exp(-((t - t.mean()) / 600) ** 2)
    assert spectral.envelope_correlation_time(t, smooth) > 50 * tc


def test_welch_psd_nan_keeps_axis_layout():
    """With NaN, the PSD keeps frequency on ``axis`` (regression: it was transposed for axis=0)."""
    from postflight.analysis.spectral import welch_psd

    x = np.random.default_rng(0).standard_normal((4000, 6))
    _, p_clean = welch_psd(x, 100.0, nperseg=256, axis=0)
    x[100, 2] = np.nan
    _, p_nan = welch_psd(x, 100.0, nperseg=256, axis=0)
    assert p_nan.shape == p_clean.shape == (129, 6)
    np.testing.assert_allclose(p_nan[:, 0], p_clean[:, 0], rtol=0.2)


def test_demodulation_settling_time_bounds_the_gap_transient():
    """Beyond the settling time a 0.1 s gap leaves the band and envelope of a sine within 1 %."""
    from postflight.analysis.spectral import demodulation_settling_time, tracked_bandpass_envelope

    fs, bw = 3900.0 / 38, 1.2
    guard = demodulation_settling_time(fs, bw)
    assert 2.5 < guard < 3.5
    t = np.arange(0.0, 60.0, 1 / fs)
    for fc in (3.8, 4.6, 5.2):
        x = np.sin(2 * np.pi * fc * t)
        b0, e0 = tracked_bandpass_envelope(t, x, fs, fc, bw)
        gap = (t >= 30.0) & (t < 30.1)
        xg = np.where(gap, np.nan, x)
        b, e = tracked_bandpass_envelope(t, xg, fs, fc, bw)
        far = (np.abs(t - 30.05) > 0.05 + guard) & (t > 5) & (t < 55)
        assert np.max(np.abs(e - e0)[far]) < 0.01
        assert np.max(np.abs(b - b0)[far]) < 0.01
    with pytest.raises(ValueError, match="tol"):
        demodulation_settling_time(fs, bw, tol=1.5)
