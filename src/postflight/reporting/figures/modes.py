"""Figure 3 of the report (identified modes against the FEM) and the stabilisation diagram."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from ..report import save_figure  # noqa: E402
from ._style import DPI, styled  # noqa: E402

__all__ = ["plot_modes", "plot_stabilisation"]


@styled
def plot_modes(ds: xr.Dataset, mission, path) -> Path:
    """Identified modal frequencies and first-mode damping against the FEM and its scatter (Figure 3).

    Parameters
    ----------
    ds : xarray.Dataset
        ``modes.nc``.
    mission : Mission
        FEM frequencies, damping and the foreseen frequency scatter.
    path : path-like
        PNG to write.

    Returns
    -------
    pathlib.Path
    """
    scatter = float(np.atleast_1d(mission.q("scatter", "modal_frequency"))[0])
    t = ds["time"].values
    fem_t = np.linspace(float(t.min()), float(t.max()), 200)
    fem = mission.modal_frequency(fem_t)
    nm = ds.sizes["mode"]
    fig, ax = plt.subplots(nm + 1, 1, figsize=(7.5, 2.4 * (nm + 1) + 0.4), sharex=True)
    for k in range(nm):
        a = ax[k]
        a.fill_between(fem_t, fem[:, k] * (1 - scatter), fem[:, k] * (1 + scatter), color="0.85",
                       label=f"FEM +-{100 * scatter:.0f} % scatter")
        a.plot(fem_t, fem[:, k], "k-", lw=1, label="FEM")
        for plane, mk in zip(ds["plane"].values, ("o", "s")):
            f = ds["frequency"].sel(plane=plane).values[:, k]
            s = ds["frequency_std"].sel(plane=plane).values[:, k]
            a.errorbar(t, f, yerr=s, fmt=mk, ms=3.5, lw=0.8, capsize=2, label=f"identified, {plane}")
        a.set_ylabel(f"mode {k + 1} (Hz)")
        a.grid(alpha=0.3)
    ax[0].legend(ncol=4, loc="lower left", bbox_to_anchor=(0, 1.0), frameon=False)
    for plane, mk in zip(ds["plane"].values, ("o", "s")):
        z = ds["damping"].sel(plane=plane).values[:, 0]
        ax[-1].plot(t, 100 * z, mk, ms=3.5, label=f"identified, {plane}")
    ax[-1].axhline(100 * mission.modal_damping()[0], color="k", lw=1, label="FEM structural")
    ax[-1].set_ylabel("mode 1 damping (%)")
    ax[-1].set_xlabel("time from lift-off (s)")
    ax[-1].legend(ncol=3, loc="lower left", bbox_to_anchor=(0, 1.0), frameon=False)
    ax[-1].grid(alpha=0.3)
    fig.tight_layout()
    out = save_figure(fig, path, dpi=DPI)
    plt.close(fig)
    return out


@styled
def plot_stabilisation(stabilisation: dict, time: float, path) -> Path:
    """The SSI-COV stabilisation diagram of one window (a note when SSI-COV failed on it).

    Parameters
    ----------
    stabilisation : dict
        ``{"ssi": StabilisationDiagram}`` or empty
        (:func:`postflight.analysis.observation.stabilisation_of_best_window`).
    time : float, s
        Centre of the window (title).
    path : path-like
        PNG to write.

    Returns
    -------
    pathlib.Path
    """
    fig, axs = plt.subplots(figsize=(7.5, 4.5))
    if "ssi" in stabilisation:
        stabilisation["ssi"].plot(axs)
        axs.set_title(f"SSI-COV stabilisation, pitch accelerometers, window {time:.1f} s")
        # the legend of Stabilisation.plot (loc="best") sits on poles: move it right of the axes
        axs.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=9)
    else:
        axs.text(0.5, 0.5, "SSI-COV failed on this window", ha="center", transform=axs.transAxes)
    fig.tight_layout()
    out = save_figure(fig, path, dpi=DPI)
    plt.close(fig)
    return out
