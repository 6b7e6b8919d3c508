"""Output-only modal identification: peer case, Au uncertainty law, drifting mode."""

import sys
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from postflight import modal

sys.path.insert(0, str(Path(__file__).parent / "data"))
from pyoma2_example import example_data  # noqa: E402
from synthetic_modes import simulate_modes  # noqa: E402


@pytest.fixture(scope="module")
def peer():
    return example_data()


def _check_peer(modes, fn, phi):
    assert len(modes) == 5, modes.frequency
    assert_allclose(modes.frequency, fn, rtol=0.005)
    assert_allclose(modes.damping, 0.02, rtol=0.25)
    macs = np.diag(modal.mac(modes.shape.T, phi))
    assert np.all(macs > 0.95), macs


def test_mac_basics():
    a = np.array([1.0, 2.0, 3.0])
    assert modal.mac(a, -2j * a) == pytest.approx(1.0)
    assert modal.mac(np.array([1.0, 0]), np.array([0, 1.0])) == pytest.approx(0.0)
    with pytest.raises(ValueError, match="same number of channels"):
        modal.mac(a, a[:2])


def test_peer_ssi_cov(peer):
    """pyOMA2 example (5-DOF shear frame): SSI-COV, block_rows 120 (1.2 s of lags, one period of mode 1)."""
    y, _, (fn, xi, phi) = peer
    st = modal.stabilisation(modal.ssi_cov(y, 100.0, block_rows=120, orders=range(2, 61, 2)), freq_band=(0.3, 20))
    _check_peer(st.modes, fn, phi)


def test_peer_lsce(peer):
    """pyOMA2 example: NExT (reference DOF 1, 5 s of lags) + LSCE with a lag stride of 4 (25 Hz)."""
    y, _, (fn, xi, phi) = peer
    corr = modal.next_correlations(y, 100.0, 0, 5.0)
    st = modal.stabilisation(modal.ce_sweep(corr, 100.0, range(10, 41, 2), method="lsce", lag_step=4),
                             freq_band=(0.3, 20))
    _check_peer(st.modes, fn, phi)


def test_prce_separates_repeated_modes():
    """Two modes 1 % apart (half-power bands overlap), two references: PRCE separates them.

    Measured: frequencies within 0.2 %, MAC 0.98 and 0.85 against the true shapes.
    """
    rng = np.random.default_rng(7)
    fs, t = 50.0, np.arange(0, 300, 1 / 50.0)
    shapes = np.array([[1.0, 0.2], [0.6, -0.8], [0.1, 1.0], [-0.5, 0.4]])
    f = np.column_stack([np.full(t.size, 4.0), np.full(t.size, 4.04)])
    y = simulate_modes(t, f, [0.01, 0.01], shapes, rng=rng)
    corr = modal.next_correlations(y, fs, [0, 2], 4.0)
    st = modal.stabilisation(modal.ce_sweep(corr, fs, range(4, 21, 2), method="prce", lag_step=3),
                             freq_band=(3, 5), cluster_df=0.004)
    assert len(st.modes) == 2, st.modes.frequency
    assert_allclose(st.modes.frequency, [4.0, 4.04], rtol=0.002)
    m = modal.mac(st.modes.shape.T, shapes)
    assert m[0, 0] > 0.95 and m[1, 1] > 0.8


def test_ssi_validates_arguments():
    y = np.random.default_rng(0).standard_normal((1000, 2))
    with pytest.raises(ValueError, match="orders must lie"):
        modal.ssi_cov(y, 10.0, block_rows=5, orders=[20])
    y[3, 1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        modal.ssi_cov(y, 10.0, block_rows=5, orders=[2])
    with pytest.raises(ValueError, match="unknown option"):
        modal.identify_sliding(np.arange(1000) / 10, y, 10.0, windw_s=5)


F0, Z0, FS_AU, T_AU = 4.0, 0.02, 50.0, 60.0


def _au_run(seed):
    w0 = 2 * np.pi * F0
    b, a = signal.cont2discrete(([1.0], [1, 2 * Z0 * w0, w0 ** 2]), 1 / FS_AU, method="zoh")[:2]
    rng = np.random.default_rng(seed)
    n, nburn = int(T_AU * FS_AU), int(20 / (Z0 * w0) * FS_AU)
    x = signal.lfilter(np.squeeze(b), a, rng.standard_normal(n + nburn))[nburn:]
    y = x + 0.1 * np.std(x) * rng.standard_normal(n)  # 20 dB SNR
    st = modal.stabilisation(modal.ssi_cov(y, FS_AU, block_rows=12, orders=range(2, 11, 2)),
                             freq_band=(2, 8), dz=0.1)
    if len(st.modes) == 0:
        return np.nan, np.nan
    k = np.argmin(np.abs(st.modes.frequency - F0))
    return st.modes.frequency[k], st.modes.damping[k]


def test_ssi_spread_follows_au_uncertainty_law():
    """Single 4 Hz mode, 2 % damping, 20 dB SNR, 60 s windows (Nc = 240), 200 seeds.

    Au's law: frequency c.o.v. sqrt(zeta / (2 pi Nc)) = 0.364 %, damping c.o.v.
    sqrt(1 / (2 pi zeta Nc)) = 18.2 %. Measured (SSI-COV, block_rows 12, orders
    2..10, median over stable poles): 196/200 windows identified, frequency c.o.v.
    0.432 % (1.19 x law), damping c.o.v. 22.7 % (1.25 x law), mean damping 2.06 %.
    Sampling error of a std from ~200 seeds is ~5 %, so the factor-1.5 bound is a
    real test of the estimator, not of the seed draw.
    """
    r = np.array([_au_run(s) for s in range(200)])
    ok = np.isfinite(r[:, 0])
    assert ok.sum() >= 190
    f, z = r[ok].T
    nc = F0 * T_AU
    cov_f_law = np.sqrt(Z0 / (2 * np.pi * nc))
    cov_z_law = np.sqrt(1 / (2 * np.pi * Z0 * nc))
    ratio_f = (np.std(f, ddof=1) / np.mean(f)) / cov_f_law
    ratio_z = (np.std(z, ddof=1) / np.mean(z)) / cov_z_law
    assert 1 / 1.5 < ratio_f < 1.5, ratio_f
    assert 1 / 1.5 < ratio_z < 1.5, ratio_z
    assert np.mean(f) == pytest.approx(F0, rel=0.002)
    assert np.mean(z) == pytest.approx(Z0, rel=0.1)


STATIONS = np.array([3.0, 7.5, 12.8, 17.5, 22.0, 26.0])


@pytest.fixture(scope="module")
def drifting():
    fs = 200.0
    t = np.arange(0, 115, 1 / fs)
    f1 = np.interp(t, [0, 110, 115], [3.8, 4.9, 4.9])
    shape = np.sin(np.pi * (STATIONS / 30 - 0.5))[:, None]
    y = simulate_modes(t, f1[:, None], [0.02], shape, rng=np.random.default_rng(0))
    return t, y, fs, f1, shape


def test_time_varying_mode_is_tracked(drifting):
    """Mode drifting 3.8 -> 4.9 Hz over 110 s, 2 % damping, 6 accelerometers, 20 dB.

    Measured (seed 0, 20 s windows, 75 % overlap, all three methods, LOWESS track
    over 40 s): per-window max error 1.8 %, tracked max error 1.04 %, tracked RMS
    0.67 %. Over seeds 0-3 the tracked RMS is 0.67-1.06 % and the max 1.0-2.5 %:
    the issue's "within 1 %" holds in RMS, not at every window (see
    docs/modal-identification.md, the drift/Nc trade-off bounds the per-window
    c.o.v. near 0.7 %).
    """
    t, y, fs, f1, shape = drifting
    ds = modal.identify_sliding(t, y, fs, fem_frequency=lambda tc: np.array([np.interp(tc, t, f1) * 0.93]),
                                fem_shape=shape, stations=STATIONS, n_modes=1, window_s=20.0, overlap=0.75)
    truth = np.interp(ds.time.values, t, f1)
    assert np.all(np.isfinite(ds.frequency.values))
    assert np.all(ds.mac.values > 0.99)
    tracked = modal.track_frequency(ds.time.values, ds.frequency.values[:, 0], 40.0)
    err = tracked / truth - 1
    assert np.sqrt(np.mean(err ** 2)) < 0.01
    assert np.max(np.abs(err)) < 0.015
    assert np.max(np.abs(ds.frequency.values[:, 0] / truth - 1)) < 0.03
    assert set(ds.method.values) == {"ssi", "lsce", "prce"}
    assert ds.frequency.attrs["units"] == "Hz"
    assert np.all(ds.frequency_std.values > 0)
    assert_allclose(ds.frequency_ratio.values[:, 0], ds.frequency.values[:, 0] / (truth * 0.93), rtol=1e-12)


def test_stabilisation_plot_and_missing_window(drifting):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t, y, fs, f1, shape = drifting
    y = y.copy()
    y[(t > 50) & (t < 51)] = np.nan
    ds, stab = modal.identify_sliding(t, y, fs, fem_frequency=np.array([4.0]), stations=STATIONS, n_modes=1,
                                      window_s=20.0, overlap=0.5, return_stabilisation=True,
                                      methods=("ssi",))
    gap = (ds.window_start.values < 51) & (ds.window_end.values > 50)
    assert np.all(np.isnan(ds.frequency.values[gap]))
    assert np.any(np.isfinite(ds.frequency.values[~gap]))
    fig, ax = plt.subplots()
    if "ssi" in stab:
        stab["ssi"].plot(ax)
        assert ax.get_xlabel() == "frequency (Hz)"
    plt.close(fig)
