"""Every report figure of ``postflight.reporting.figures`` is readable at 100 % zoom in the report.

The report column is 62rem (992 CSS px) wide and scales wider images down (``max-width: 100%``).
A font of ``s`` pt in a PNG of ``w`` px rendered at ``dpi`` shows ``s * dpi / 72 * min(w, 992) / w``
CSS px tall; every text artist must reach 12 CSS px (9 pt at 96 px/in). Each figure function is
called on inputs of the shapes the stages pass (the VV01 mission model, its trajectory and frozen-time
stability computed here; seeded synthetic spectra, modes and SSI-COV poles), and the PNG rendering
(``report.figure_png``) is intercepted to measure the figure as it is saved.
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import xarray as xr  # noqa: E402

from postflight.reporting import report  # noqa: E402
from postflight.reporting.figures import _style  # noqa: E402
from postflight.reporting.figures.modes import plot_modes, plot_stabilisation  # noqa: E402
from postflight.reporting.figures.observation import plot_band, plot_spectrogram, plot_tvc  # noqa: E402
from postflight.reporting.figures.stability import plot_cnaphi, plot_margins, plot_nichols  # noqa: E402
from postflight.reporting.figures.trajectory import plot_trajectory  # noqa: E402
from postflight.reporting.figures.wind import plot_wind_efficiency  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
MISSION = ROOT / "config" / "missions" / "VV01.yaml"


@pytest.fixture(scope="module")
def vv01():
    from postflight.analysis.stability import stability_analysis
    from postflight.vehicle.atmosphere import Atmosphere
    from postflight.vehicle.mission import load_mission
    from postflight.vehicle.trajectory import compute_trajectory

    mission = load_mission(MISSION)
    traj = compute_trajectory(mission, Atmosphere("tropical"))
    return mission, traj, stability_analysis(mission, traj, [10.0, 30.0])


def _observation_groups(rng):
    t = np.arange(0.0, 116.0, 0.04)
    band = {}
    for key in ("ins", "lins"):
        ds = xr.Dataset(coords={"time": t})
        ds["f1"] = ("time", 3.8 + 0.01 * t)
        for plane in ("pitch", "yaw"):
            env = 1e-3 * (1 + 0.5 * np.sin(t / 7.0))
            b = env * np.sin(2 * np.pi * 4.0 * t) + 1e-4 * rng.standard_normal(t.size)
            if key == "lins":
                env = np.where(np.abs(t - 34.0) < 3.05, np.nan, env)  # a lost frame and its settling
                b = np.where(np.isfinite(env), b, np.nan)
            ds[f"{plane}_band"], ds[f"{plane}_envelope"] = ("time", b), ("time", env)
        band[key] = ds
    bursts = xr.Dataset({"sensor": ("burst", ["ins", "lins"]), "plane": ("burst", ["pitch", "yaw"]),
                         "start": ("burst", [25.0, 60.0]), "end": ("burst", [28.0, 64.0])})
    tr = np.arange(0.0, 116.0, 0.5)
    ratio = xr.Dataset({"ratio_pitch": ("time", 3 + 0.1 * rng.standard_normal(tr.size)),
                        "ratio_yaw": ("time", 3 + 0.1 * rng.standard_normal(tr.size)),
                        "ratio_predicted": ("time", np.full(tr.size, 3.0))}, coords={"time": tr})
    f = np.arange(0.0, 50.0, 0.25)
    ts = np.arange(2.0, 114.0, 1.0)
    s = 1e-8 * (1 + 100 * np.exp(-((f[:, None] - 4.0) / 0.3) ** 2)) * np.exp(rng.standard_normal((f.size, ts.size)))
    s[:, 32:36] = np.nan
    sg = xr.Dataset({"lins_pitch": (("frequency", "time"), s), "lins_yaw": (("frequency", "time"), s)},
                    coords={"frequency": f, "time": ts})
    tw = np.arange(10.0, 110.0, 10.0)
    tvc = xr.Dataset(coords={"time": tw})
    for plane in ("pitch", "yaw"):
        tvc[f"gain_{plane}"] = ("time", 0.5 + 0.05 * rng.standard_normal(tw.size))
        tvc[f"gain_std_{plane}"] = ("time", np.full(tw.size, 0.02))
        tvc[f"gain_predicted_{plane}"] = ("time", np.full(tw.size, 0.5))
        tvc[f"coherence_{plane}"] = ("time", np.full(tw.size, 0.8))
    rigid = xr.Dataset({f"{k}_{p}": ("time", 0.1 + 0.01 * rng.random(tw.size)) for k in ("attitude_error", "tvc")
                        for p in ("pitch", "yaw")}, coords={"time": tw})
    return {"band_ins": band["ins"], "band_lins": band["lins"], "bursts": bursts, "ratio": ratio,
            "spectrogram": sg, "tvc_check": tvc, "rigid": rigid}


def _modes(mission, rng):
    t = np.arange(5.0, 115.0, 5.0)
    f = mission.modal_frequency(t)
    fr = np.stack([f * (1 + 0.02 * rng.standard_normal(f.shape)) for _ in range(2)])
    return xr.Dataset({"frequency": (("plane", "window", "mode"), fr),
                       "frequency_std": (("plane", "window", "mode"), 0.01 * fr),
                       "damping": (("plane", "window", "mode"), np.full(fr.shape, 0.01))},
                      coords={"plane": ["pitch", "yaw"], "time": ("window", t), "mode": [1, 2, 3]})


def _stabilisation(rng):
    from postflight.analysis.modal import ssi_cov, stabilisation

    fs, n = 100.0, 6000
    t = np.arange(n) / fs
    y = np.zeros((n, 3))
    for fk, zk, shape in ((4.0, 0.01, (1.0, 0.5, -0.3)), (12.0, 0.02, (0.3, -1.0, 0.6))):
        e = rng.standard_normal(n)
        w = 2 * np.pi * fk
        h = np.exp(-zk * w * t[:400]) * np.sin(w * t[:400])
        y += np.convolve(e, h)[:n, None] * np.asarray(shape)[None, :]
    y += 0.05 * y.std() * rng.standard_normal(y.shape)
    return {"ssi": stabilisation(ssi_cov(y, fs, block_rows=30, orders=range(2, 31, 2)), freq_band=(1.0, 40.0))}


def _figures(vv01, tmp_path):
    """(name, callable drawing the figure into tmp_path) of every figure the stages draw."""
    mission, traj, stab = vv01
    rng = np.random.default_rng(2012)
    g = _observation_groups(rng)
    modes = _modes(mission, rng)
    ssi = _stabilisation(rng)
    return [
        ("trajectory", lambda: plot_trajectory(traj, tmp_path / "trajectory.png")),
        ("band_4hz", lambda: plot_band(g, tmp_path / "band_4hz.png")),
        ("spectrogram", lambda: plot_spectrogram(g["spectrogram"], g["band_ins"]["time"].values,
                                                 g["band_ins"]["f1"].values, tmp_path / "spectrogram.png")),
        ("tvc_check", lambda: plot_tvc(g["tvc_check"], g["rigid"], tmp_path / "tvc_check.png")),
        ("modes", lambda: plot_modes(modes, mission, tmp_path / "modes.png")),
        ("stabilisation", lambda: plot_stabilisation(ssi, 50.0, tmp_path / "stabilisation.png")),
        ("stabilisation_failed", lambda: plot_stabilisation({}, 50.0, tmp_path / "stabilisation_failed.png")),
        ("nichols", lambda: plot_nichols(stab, tmp_path / "nichols.png")),
        ("margins", lambda: plot_margins(stab, tmp_path / "margins.png")),
        ("cnaphi", lambda: plot_cnaphi(mission, traj, tmp_path / "cnaphi.png")),
        ("wind_efficiency", lambda: plot_wind_efficiency(traj, mission, None, 1.6, -3.0,
                                                         tmp_path / "wind_efficiency.png")),
    ]


def test_rendered_size_rule():
    # no down-scaling below the column width; above it the image shrinks to 992 px
    assert _style.rendered_px(9.0, 100, 750) == pytest.approx(12.5)
    assert _style.rendered_px(7.0, 110, 1386) == pytest.approx(7 * 110 / 72 * 992 / 1386)
    assert _style.rendered_px(7.0, 110, 1386) < _style.MIN_CSS_PX  # the old Nichols labels


def test_every_figure_font_is_at_least_9pt_at_100_percent(vv01, tmp_path, monkeypatch):
    seen = {}
    original = report.figure_png

    def measuring_png(fig, *, dpi=100):
        png = original(fig, dpi=dpi)
        width_px = fig.get_figwidth() * dpi
        sizes = _style.text_sizes(fig)
        assert sizes, "figure without text"
        smallest, text = min(sizes)
        seen[current] = (_style.rendered_px(smallest, dpi, width_px), smallest, text, width_px)
        return png

    monkeypatch.setattr(report, "figure_png", measuring_png)
    for current, draw in _figures(vv01, tmp_path):
        draw()
        assert current in seen, f"{current}: not saved through report.save_figure"
    small = {k: v for k, v in seen.items() if v[0] < _style.MIN_CSS_PX}
    assert not small, "fonts below 12 CSS px: " + "; ".join(
        f"{k}: {px:.1f} px ({pt:g} pt, {text!r}, PNG {w:.0f} px)" for k, (px, pt, text, w) in small.items())
