"""Output-only modal identification: peer case, Au uncertainty law, drifting mode."""

import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from numpy.testing import assert_allclose
from scipy import signal

from postflight.analysis import modal

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "data"))
from pyoma2_example import example_data  # noqa: E402
from synthetic_modes import simulate_modes  # noqa: E402

from helpers.flights import decode_synthetic_flight  # noqa: E402  (tests/ is on sys.path: tests/conftest.py)
from helpers.truth_modes import truth_first_mode  # noqa: E402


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


# FEM first mode of a VV01-like first stage (convex: the rise steepens as propellant burns, then
# flattens at burn-out) and a "true" flight mode that departs from it by a slowly varying ratio,
# so the FEM shape helps the tracker but does not give it the answer.
FEM_T = np.array([0.0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 115])
FEM_F1 = np.array([3.771, 3.846, 3.924, 4.000, 4.072, 4.145, 4.222, 4.309, 4.411, 4.536, 4.700, 4.857, 4.875])
SEEDS = range(10)
TRACK_SPAN = 60.0  # s, three 20 s windows (docs/modal-identification.md, "Tracking")


def _fem_f1(t):
    return np.interp(t, FEM_T, FEM_F1)


def _true_f1(t):
    return _fem_f1(t) * (1.06 + 0.02 * np.sin(2 * np.pi * np.asarray(t) / 150.0))


@pytest.fixture(scope="module")
def flights():
    """Seeds 0-9 of the synthetic first-stage flight, identified in 20 s windows at 75 % overlap
    with the defaults of ``identify_sliding`` (three methods, median)."""
    return _drifting_flights(SEEDS)


# The single-mode tracking identification: SSI-COV alone, lags over one period of the lowest FEM
# first mode (``lag_periods=1``: 27 block rows at 100 Hz) and orders 2-10 (at most 5 pole pairs for
# one mode in band). Measured on seeds 0-9: per-window error RMS 0.81 % (189/200 windows identified)
# against 1.06 % (199/200) with the defaults (lags over one period of the 2 Hz band edge, orders to
# 40, median of three methods); on a stationary 4.2 Hz mode, 20 s windows, 10 seeds (block rows 25):
# 0.77 % = 1.24 x Au's law (docs/modal-identification.md, "Tracking acceptance").
SINGLE_MODE = dict(methods=("ssi",), lag_periods=1.0, ssi_orders=tuple(range(2, 11, 2)))


def _drifting_flights(seeds, **options):
    """Seeds of the synthetic first-stage flight identified in 20 s windows at 75 % overlap."""
    fs = 200.0
    t = np.arange(0, 115, 1 / fs)
    shape = np.sin(np.pi * (STATIONS / 30 - 0.5))[:, None]
    out = []
    for seed in seeds:
        y = simulate_modes(t, _true_f1(t)[:, None], [0.02], shape, rng=np.random.default_rng(seed))
        out.append(modal.identify_sliding(t, y, fs, fem_frequency=lambda tc: np.array([_fem_f1(tc)]),
                                          fem_shape=shape, stations=STATIONS, n_modes=1,
                                          window_s=20.0, overlap=0.75, **options))
    return out


@pytest.fixture(scope="module")
def flights_single():
    """Seeds 0-9 of the synthetic first-stage flight identified with ``SINGLE_MODE``."""
    return _drifting_flights(SEEDS, **SINGLE_MODE)


def _tracked_errors(flights, **track):
    """Relative error of the tracked first mode at every window centre, (n_seeds, n_windows)."""
    err = []
    for ds in flights:
        tc = ds.time.values
        tracked = modal.track_frequency(tc, ds.frequency.values[:, 0], **track)
        err.append(tracked / _true_f1(tc) - 1)
    return np.array(err)


def test_time_varying_mode_is_identified(flights):
    """Per-window identification of the drifting mode (4.0 -> 5.05 Hz, truth / FEM = 1.04-1.08).

    Measured (seeds 0-9): 199 of 200 windows identified, MAC > 0.9999, per-window
    error RMS 1.06 % and per-seed max 1.6-2.8 % (Au's law for a stationary 20 s
    window: 0.6 %; the drift and the estimator's own inefficiency add the rest).
    """
    err = np.array([ds.frequency.values[:, 0] / _true_f1(ds.time.values) - 1 for ds in flights])
    ok = np.isfinite(err)
    assert np.all(ok.sum(axis=1) >= ok.shape[1] - 1), ok.sum(axis=1)
    assert np.sqrt(np.mean(err[ok] ** 2)) < 0.013
    assert np.nanmax(np.abs(err)) < 0.035
    for ds in flights:
        assert np.all(ds.mac.values[np.isfinite(ds.frequency.values)] > 0.99)
    ds = flights[0]
    assert set(ds.method.values) == {"ssi", "lsce", "prce"}
    assert ds.frequency.attrs["units"] == "Hz"
    assert np.all(ds.frequency_std.values[np.isfinite(ds.frequency.values)] > 0)
    assert_allclose(ds.frequency_ratio.values[:, 0], ds.frequency.values[:, 0] / _fem_f1(ds.time.values),
                    rtol=1e-12)


def test_time_varying_mode_is_tracked(flights):
    """Tracked first mode over the first-stage flight, seeds 0-9 (the time-varying case).

    FEM-ratio track (``reference`` = FEM, 60 s span), measured: RMS 0.42-1.14 % per
    seed (0.77 % pooled), max 0.77-3.65 %, 83.5 % of the window centres within 1 %,
    4 of 10 seeds within 1 % everywhere. The plain 40 s track of the frequency on the
    same windows: RMS 0.49-1.14 % (0.78 %), max 0.95-2.51 %, 81 %, 2 of 10. The
    largest error of a seed sits at the first or last window in 6 of 10 seeds (the
    line is one-sided there); the 3.65 % is seed 5's last window, extrapolated from
    two windows at -1.4 and -2.3 %. Seeds 10-29: FEM-ratio 0.61 % pooled, max
    0.55-1.80 %; plain 0.67 %, 0.64-1.78 %.
    """
    err = _tracked_errors(flights, span_s=TRACK_SPAN, reference=_fem_f1)
    assert np.all(np.isfinite(err))
    rms = np.sqrt(np.mean(err ** 2, axis=1))
    assert np.all(rms < 0.0125), rms
    assert np.all(np.max(np.abs(err), axis=1) < 0.04)
    assert np.sqrt(np.mean(err ** 2)) < 0.0085
    assert np.mean(np.abs(err) < 0.01) >= 0.8


# Tracking acceptance (docs/modal-identification.md): against the reference first mode (for a flight the truth's closed-loop
# pole, here the structural mode itself since there is no loop), over window centres in 20-100 s:
# RMS error <= 1 %, and at every window |error| <= 2 x Au's law for that window (its reference
# frequency and damping, its length).
ACCEPT_SPAN = (20.0, 100.0)  # s
ACCEPT_RMS = 0.01
ACCEPT_AU = 2.0


def _acceptance(tc, tracked, f_ref, zeta_ref, window_s):
    """Tracking acceptance on the window centres ``tc`` (s) in ACCEPT_SPAN.

    Returns the centres used, the relative error, its RMS and ``|error| / (2 x Au bound)``
    per window (NaN error where nothing is tracked: the check then fails).
    """
    tol = 0.05  # s: window centres sit half a sample before the round second (modal.window_times)
    sel = (tc >= ACCEPT_SPAN[0] - tol) & (tc <= ACCEPT_SPAN[1] + tol)
    err = tracked[sel] / f_ref[sel] - 1
    cov, _ = modal.au_uncertainty(f_ref[sel], zeta_ref[sel], window_s)
    return tc[sel], err, float(np.sqrt(np.mean(err ** 2))), np.abs(err) / (ACCEPT_AU * cov)


def test_au_uncertainty_law():
    cf, cz = modal.au_uncertainty(F0, Z0, T_AU)
    assert_allclose(cf, np.sqrt(Z0 / (2 * np.pi * F0 * T_AU)), rtol=1e-12)
    assert_allclose(cz, np.sqrt(1 / (2 * np.pi * Z0 * F0 * T_AU)), rtol=1e-12)
    assert_allclose(cf, 0.00364, rtol=1e-3)  # the figure quoted in test_ssi_spread_follows_au_uncertainty_law
    assert_allclose(modal.au_uncertainty([4.0, 16.0], 0.02, [20.0, 5.0])[0], np.sqrt(0.02 / (2 * np.pi * 80)))


def _drifting_acceptance(flights):
    """Per seed: (RMS error, max |error| / (2 x Au), centres over the bound) of the FEM-ratio 60 s track."""
    out = []
    for ds in flights:
        tc = ds.time.values
        tracked = modal.track_frequency(tc, ds.frequency.values[:, 0], TRACK_SPAN, reference=_fem_f1)
        t_sel, err, rms, ratio = _acceptance(tc, tracked, _true_f1(tc), np.full(tc.shape, 0.02), 20.0)
        assert t_sel.size == 17 and np.isfinite(err).all(), (t_sel, err)
        out.append((rms, float(ratio.max()), t_sel[ratio > 1.0], ratio))
    return out


def test_time_varying_mode_tracking_acceptance_measured(flights, flights_single):
    """The tracking acceptance on the drifting mode, seeds 0-9, as far as it is met.

    Reference: the structural mode itself (``_true_f1``, zeta = 2 %, no loop); FEM-ratio track,
    60 s span; window centres 20-100 s (17 of 20). 2 x Au for a 20 s window: 1.14-1.23 %.

    Single-mode identification (``flights_single``, ``SINGLE_MODE``): 189 of 200 windows identified,
    per-window error RMS 0.81 %; tracked RMS 0.15-0.84 % per seed (0.52 % pooled), all <= 1 %;
    max / (2 x Au) 0.28-1.75, <= 1 in 7 of 10; 166 of 170 windows (97.6 %) within the bound. The
    misses are record-end windows, where the local line is one-sided: seed 4 at 20 s (1.15), seed 5
    at 100 s (1.35), seed 8 at 95-100 s (1.75). Hold-out seeds 10-19: docs/modal-identification.md.

    Pipeline defaults (``flights``: three methods, lags over one period of the 2 Hz band edge,
    orders to 40): RMS 0.32-1.05 % (0.67 % pooled), max / (2 x Au) 0.50-2.12, 6 of 10, 157 of 170
    (92.4 %). Thresholds one step below the measured figures.
    """
    acc = _drifting_acceptance(flights_single)
    rms = np.array([a[0] for a in acc])
    worst = np.array([a[1] for a in acc])
    within = np.concatenate([a[3] for a in acc]) <= 1.0
    assert np.all(rms <= ACCEPT_RMS), rms
    assert np.sum(worst <= 1.0) >= 7, worst
    assert np.mean(within) >= 0.96, np.mean(within)
    assert np.sqrt(np.mean(rms ** 2)) < 0.006
    base = _drifting_acceptance(flights)
    assert np.sum([(r <= ACCEPT_RMS) & (w <= 1.0) for r, w, _, _ in base]) >= 6
    assert np.mean(np.concatenate([a[3] for a in base]) <= 1.0) >= 0.9


@pytest.mark.xfail(strict=True, reason=(
    "tracking acceptance (RMS <= 1 % over 20-100 s and |error| <= 2 x Au per window) met by 7 of 10 "
    "seeds with the single-mode identification (6 of 10 with the pipeline defaults): every seed's RMS "
    "<= 1 % (0.15-0.84 %), the misses are record-end windows, seed 4 at 20 s 1.15 x, seed 5 at 100 s "
    "1.35 x, seed 8 at 95-100 s 1.75 x (docs/modal-identification.md, 'Tracking acceptance')"))
def test_time_varying_mode_tracking_acceptance(flights_single):
    for seed, (rms, worst, bad, _) in zip(SEEDS, _drifting_acceptance(flights_single)):
        assert rms <= ACCEPT_RMS, (seed, rms)
        assert worst <= 1.0, (seed, worst, bad)


def test_track_frequency_reproduces_linear_ratio():
    """A ratio linear in time is reproduced exactly under a curved reference.

    The plain track of the same noise-free frequency is off by up to 0.48 % at 80-90 s
    with a 40 s span (1.04 % with 60 s): the FEM curve steepens before burn-out.
    """
    tc = np.arange(10.0, 106.0, 5.0)
    ref = _fem_f1(tc)
    f = ref * (1.05 + 2e-4 * tc)
    assert_allclose(modal.track_frequency(tc, f, 40.0, reference=ref), f, rtol=1e-12)
    assert_allclose(modal.track_frequency(tc, f, 40.0, reference=_fem_f1), f, rtol=1e-12)
    assert np.max(np.abs(modal.track_frequency(tc, f, 40.0) / f - 1)) > 0.004


def test_track_frequency_is_weighted_least_squares():
    """Without robustness the track is the tricube-weighted straight-line fit at every window.

    Reference: the hat-matrix row ``e1^T (X^T W X)^-1 X^T W`` at each time. For 20 windows
    5 s apart and an 80 s span the noise gain ``sum(l^2)`` is 0.089 in the middle and 0.481
    (5.4 times) at the first and last window, where the fit is one-sided.
    """
    tc = np.arange(10.0, 106.0, 5.0)
    rows = np.array([modal.track_frequency(tc, e, 80.0, iterations=0) for e in np.eye(tc.size)]).T
    for j, t0 in enumerate(tc):
        d = np.abs(tc - t0) / 40.0
        w = np.where(d < 1, (1 - d ** 3) ** 3, 0.0)
        x = np.column_stack([np.ones(tc.size), tc - t0])
        hat = np.linalg.solve(x.T @ (w[:, None] * x), (w[:, None] * x).T)[0]
        assert_allclose(rows[j], hat, rtol=1e-9, atol=1e-12)
    gain = np.sum(rows ** 2, axis=1)
    assert_allclose(gain[[0, -1]] / gain[10], 5.4, rtol=0.01)


def test_track_frequency_validates_arguments():
    tc = np.arange(0.0, 100.0, 5.0)
    f = 4.0 + 0.01 * tc
    with pytest.raises(ValueError, match="one frequency per time"):
        modal.track_frequency(tc, f, 30.0, reference=np.ones((tc.size, 3)))
    with pytest.raises(ValueError, match="finite and > 0"):
        modal.track_frequency(tc, f, 30.0, reference=np.zeros(tc.size))
    with pytest.raises(ValueError, match="span_s must be > 0"):
        modal.track_frequency(tc, f, 0.0)
    with pytest.raises(ValueError, match="frequency has shape"):
        modal.track_frequency(tc, f[:-1], 30.0)
    assert np.all(np.isnan(modal.track_frequency(tc[:2], f[:2], 30.0)))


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


# ----------------------------------------------------------------------------- the first mode of a synthetic flight
ROOT = Path(__file__).resolve().parents[2]
VV01 = ROOT / "config" / "missions" / "VV01.yaml"
FLIGHT_SEED = 2012


def _closed_loop_truth(mission, truth_path, times):
    """Truth's first mode at ``times``: structural (open-loop) and frozen-time linear closed-loop frequency, Hz."""
    r = truth_first_mode(mission, truth_path, times)
    return r.structural, r.frequency, r.factor


@pytest.fixture(scope="module")
def vv01_flight(tmp_path_factory):
    """Seed-2012 VV01 flight: meso wind 1.6 m/s (excites mode 1), modal_frequency factor drawn in [1.0, 1.15]
    from the seed (1.0357; with the nuisance draw the truth is 1.0676 x FEM), backlash 0 (a linear loop, so
    the closed-loop truth is defined), decoded and identified exactly as pipeline.run_analysis does."""
    from postflight.config import load_config
    from postflight.vehicle.mission import load_mission

    tmp = tmp_path_factory.mktemp("vv01_modes")
    factor = float(np.random.default_rng(FLIGHT_SEED).uniform(1.0, 1.15))
    sc = {"mission": str(VV01), "seed": FLIGHT_SEED, "nuisance": 1.0,
          "sounding": str(ROOT / "resources" / "soundings" / "20110522_OUN_12Z.txt"),
          "effects": {"aeroelastic_wind": {"meso_rms": 1.6}, "modal_frequency": {"factor": factor},
                      "backlash": {"width_deg": 0.0}}}
    decode_synthetic_flight(tmp, sc)
    an = load_config(ROOT / "config" / "config.yaml")["analysis"]
    modal.identify_modes(tmp / "level1.nc", VV01, tmp / "modes.nc", methods=("ssi",),
                         window_s=float(an["modal_window"]), overlap=float(an["modal_overlap"]), decimate_to=100.0,
                         tol_frequency_far=an.get("modal_far_tolerance"))
    return tmp / "modes.nc", tmp / "truth.nc", load_mission(VV01)


def _flight_errors(vv01_flight):
    import xarray as xr

    from postflight.analysis.observation import first_mode_track

    modes_path, truth_path, mission = vv01_flight
    with xr.open_dataset(modes_path) as ds:
        tc = ds.time.values
        fw = ds.frequency.sel(mode=1).values
        ratio = ds.frequency_ratio.sel(mode=1).values
    f_ol, f_cl, r_truth = _closed_loop_truth(mission, truth_path, tc)
    tracked, ident = first_mode_track(modes_path, mission, tc)
    tracked = np.where(ident, tracked, np.nan)
    excited = (tc >= 10) & (tc <= 90)  # meso wind on; after 90 s a plant pole crosses mode 1 (no single CL pole)
    r = ratio[np.isfinite(ratio)]
    return tc, fw, tracked, f_ol, f_cl, excited, float(np.median(r)), r_truth


def test_vv01_first_mode_against_closed_loop_truth(vv01_flight):
    """First-mode tracking on a synthetic VV01 flight (10 s windows, 50 % overlap, SSI-COV, as the pipeline).

    The accelerometers see the closed-loop system (the TVC command is a function of the
    measured attitude, not an independent input), so the output-only frequency is to be
    compared with the truth's closed-loop pole: here 4.4 % (15 s) to 1.9 % (90 s) below the
    structural frequency (frozen-time loop of the truth's modifiers; -2.7 % for the
    pre-flight model, the bending filter being scheduled on the FEM, not on the truth).

    Measured with the vehicle model whose first mode is excited by the meso-scale wind, the
    sounding wind and the sensor noise only (no broadband structural force) and the redesigned
    TVC (docs/control.md). The 10 s SSI windows are sensitive to the numerical libraries: the same
    truth (1.0676 x FEM structural) identified with numpy 2.4.6 / scipy 1.17.1 / numba 0.68.1 and
    with numpy 2.2.6 / scipy 1.15.3 / numba 0.61.2 gives 13 and 10 windows with mode 1; tracked
    (``analysis.observation.first_mode_track``, 30 s span) vs closed loop over 43-72 s -1.6..+3.5 %
    and -1.1..+4.4 % (the track drifts up towards the structural frequency at 65-70 s), at 45-50 s
    -0.8/-1.3 % and -0.7/-1.1 %, there 6.5-7.0 % below the structural frequency in both: the shift is
    real where the mode is most excited; over the excited span at most 4.5 % and 4.9 % from the
    closed loop. The pipeline's single ratio (median over windows and planes) is -0.96 % and -0.51 %
    from the structural truth (docs/modal-identification.md). Thresholds one step above the larger of
    the two.
    """
    tc, fw, tracked, f_ol, f_cl, exc, ratio, r_truth = _flight_errors(vv01_flight)
    ok_win = np.isfinite(fw).any(axis=0)
    assert ok_win.sum() >= 10, ok_win.sum()
    e_cl = tracked / f_cl - 1
    e_ol = tracked / f_ol - 1
    early = (tc >= 43) & (tc <= 72)
    assert np.isfinite(e_cl[early]).all()
    assert np.all(np.abs(e_cl[early]) < 0.05), e_cl[early]
    peak = (tc >= 43) & (tc <= 52)
    assert np.all(np.abs(e_cl[peak]) < 0.02), e_cl[peak]
    assert np.all(e_ol[peak] < -0.06), e_ol[peak]
    assert np.nanmax(np.abs(e_cl[exc])) < 0.055, e_cl[exc]
    assert abs(ratio / r_truth - 1) < 0.045, (ratio, r_truth)


@pytest.mark.xfail(strict=True, reason=(
    "tracking acceptance unmet on the synthetic VV01 flight (meso wind the only structural excitation): "
    "with the redesigned TVC nothing is tracked at 20-30 s (the track starts at 35 s); tracked 35-100 s "
    "within -1.1..+2.7 % of the closed-loop truth (2.7 % at 85 s); with the previous TVC: nothing at "
    "20-40 s, RMS 0.84 % over 45-100 s, max 0.79 x (2 x Au) (docs/modal-identification.md, "
    "'Tracking acceptance')"))
def test_vv01_first_mode_tracking_acceptance(vv01_flight):
    """The tracking acceptance on the synthetic VV01 flight: the pipeline's track against the truth's
    closed-loop first mode (``tests/helpers/truth_modes.py``), window centres 20-100 s, Au's law per 10 s
    window with the truth's closed-loop frequency and damping. Measured: docs/modal-identification.md,
    "Tracking acceptance"."""
    modes_path, truth_path, mission = vv01_flight
    tc, fw, tracked, f_ol, f_cl, exc, ratio, r_truth = _flight_errors(vv01_flight)
    ref = truth_first_mode(mission, truth_path, tc)
    with xr.open_dataset(modes_path) as ds:
        win = float(ds.attrs["window_s"])
    t_sel, err, rms, bound = _acceptance(tc, tracked, ref.frequency, ref.damping, win)
    assert np.isfinite(err).all(), (t_sel[~np.isfinite(err)], err)
    assert rms <= ACCEPT_RMS, rms
    assert np.all(bound <= 1.0), (t_sel[bound > 1], bound[bound > 1])


def test_a_first_mode_far_from_the_fem_is_found_within_the_configured_tolerance():
    """A first mode at 1.4 x the FEM, lightly damped (a frequency fault near its stability edge): lost
    when poles must match the FEM within 25 %, found with far matches up to 50 % (config
    analysis.modal_far_tolerance; mode 2 of the vehicle sits at 3 x f1); a far pole whose shape is not
    the FEM's (MAC below 0.9) is not taken for the mode."""
    fs = 200.0
    t = np.arange(0, 40, 1 / fs)
    shape = np.sin(np.pi * (STATIONS / 30 - 0.5))[:, None]
    y = simulate_modes(t, 1.4 * _fem_f1(t)[:, None], [0.003], shape, rng=np.random.default_rng(3))
    run = dict(fem_frequency=lambda tc: np.array([_fem_f1(tc)]), stations=STATIONS, n_modes=1,
               window_s=10.0, overlap=0.5, **SINGLE_MODE)
    lost = modal.identify_sliding(t, y, fs, fem_shape=shape, **run)
    found = modal.identify_sliding(t, y, fs, fem_shape=shape, tol_frequency_far=0.5, **run)
    assert np.isnan(lost.frequency.isel(mode=0).values).all()
    ratio = found.frequency.isel(mode=0).values / _fem_f1(found.time.values)
    assert np.isfinite(ratio).mean() >= 0.8
    assert_allclose(np.nanmedian(ratio), 1.4, rtol=0.01)
    # the same pole against a FEM shape it resembles only partly (MAC 0.86, as the controller poles that
    # project on the first mode): a near pole of that shape would match (MAC >= 0.3), a far one does not
    other = np.sin(2 * np.pi * STATIONS / 30)[:, None]
    assert 0.3 < modal.mac(shape[:, 0], other[:, 0]) < 0.9
    far_other = modal.identify_sliding(t, y, fs, fem_shape=other, tol_frequency_far=0.5, **run)
    assert np.isnan(far_other.frequency.isel(mode=0).values).all()
