"""Figures of the frozen-time stability analysis: Nichols charts, margins vs time, CNaPhi vs time.

"The paper" is *TVC Control, First Bending Mode and Aero-elasticity: Post flight reconstruction of
VEGA LARES mission*.
"""

from __future__ import annotations

import numpy as np

from ..report import save_figure
from ._style import DPI, styled

__all__ = ["plot_nichols", "plot_margins", "plot_cnaphi"]


def _wrap_nichols(phase, gain):
    """Phase wrapped to [-360, 0) deg with NaN breaks where it wraps (for plotting)."""
    p = np.mod(phase, 360.0) - 360.0
    jump = np.abs(np.diff(p)) > 180.0
    p, g = p.copy(), gain.copy()
    idx = np.nonzero(jump)[0] + 1
    return np.insert(p, idx, np.nan), np.insert(g, idx, np.nan)


@styled
def plot_nichols(ds, path):
    """Multi-panel Nichols chart (one panel per analysis time) with the backlash -1/N locus and limit cycles.

    Parameters
    ----------
    ds : xarray.Dataset
        Output of :func:`stability_analysis`.
    path : path-like
        PNG to write.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    nt = ds.sizes["time"]
    ncol = 3
    nrow = int(np.ceil(nt / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(9.9, 2.9 * nrow + 1.0), squeeze=False, sharex=True, sharey=True)
    f = ds.frequency.values
    lp, lg = _wrap_nichols(ds.df_locus_phase_deg.values, ds.df_locus_gain_db.values)
    for i, ax in enumerate(axes.ravel()):
        if i >= nt:
            ax.set_axis_off()
            continue
        d = ds.isel(time=i)
        p, g = _wrap_nichols(d.nichols_phase_deg.values, d.nichols_gain_db.values)
        ax.plot(p, g, lw=1.0, color="C0")
        ax.plot(lp, lg, lw=1.2, color="C3", ls="--")
        ax.plot([-180], [0], "k+", ms=10, mew=1.5)
        # the first mode and the rigid crossover: markers, named in the figure legend
        for fr, mk in ((float(d.mode1_fem_frequency), "s"), (float(d.rigid_crossover_frequency), "o")):
            if np.isfinite(fr):
                k = int(np.argmin(np.abs(f - fr)))
                pk = np.mod(d.nichols_phase_deg.values[k], 360.0) - 360.0
                ax.plot(pk, d.nichols_gain_db.values[k], mk, color="C0", mfc="none", ms=6, clip_on=False)
        lc = []
        for fc, ac, st in zip(d.limit_cycle_frequency.values, d.limit_cycle_amplitude.values,
                              d.limit_cycle_stable.values):
            if np.isfinite(fc):
                k = int(np.argmin(np.abs(f - fc)))
                pk = np.mod(d.nichols_phase_deg.values[k], 360.0) - 360.0
                ax.plot(pk, d.nichols_gain_db.values[k], "*", color="C3", ms=11)
                lc.append(f"LC {fc:.2f} Hz, {ac:.3f} deg{'' if st else ' (unstable)'}")
        # limit cycles written in the free lower-right corner, away from the loci at -180 deg
        if lc:
            ax.text(0.98, 0.03, "\n".join(lc), transform=ax.transAxes, ha="right", va="bottom", color="C3",
                    fontsize=9, bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1.5})
        ax.set_xlim(-360, 0)
        ax.set_ylim(-40, 40)
        ax.set_xticks(np.arange(-360, 1, 90))
        ax.grid(alpha=0.3)
        ax.set_title(f"t = {float(d.time):.1f} s")
    handles = [plt.Line2D([], [], color="C0", lw=1.0, label="L(jw)"),
               plt.Line2D([], [], color="C3", ls="--", lw=1.2,
                          label=f"-1/N(A), backlash {ds.attrs['backlash_width_deg']:.2f} deg"),
               plt.Line2D([], [], color="C0", marker="s", mfc="none", ls="none", label="f1 (FEM)"),
               plt.Line2D([], [], color="C0", marker="o", mfc="none", ls="none", label="wc (rigid crossover)"),
               plt.Line2D([], [], color="C3", marker="*", ms=10, ls="none", label="limit cycle (LC)")]
    fig.legend(handles=handles, loc="lower center", ncol=3, frameon=False)
    fig.supxlabel("open-loop phase (deg)", y=0.075)
    fig.supylabel("open-loop gain (dB)")
    fig.suptitle(f"{ds.attrs.get('mission', '')} frozen TVC loop, Nichols (loop broken at the actuator input)")
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    save_figure(fig, path, dpi=DPI)
    plt.close(fig)
    return path


@styled
def plot_margins(ds, path):
    """Margins, rigid and first-mode closed-loop poles vs analysis time (PNG at ``path``).

    Parameters
    ----------
    ds : xarray.Dataset
        Output of :func:`stability_analysis`.
    path : path-like
        PNG to write.

    Returns
    -------
    path-like
        ``path``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = ds.time.values
    fig, ax = plt.subplots(2, 2, figsize=(9.9, 7.5), sharex=True)

    def margin_panel(a, curves, lines, ylabel):
        # curves: (values, style, label); lines: the (dotted, dashed) reference margins
        for y, style, lab in curves:
            a.plot(t, y, style, label=lab)
        a.axhline(lines[0], color="k", ls=":", lw=1)
        a.axhline(lines[1], color="k", ls="--", lw=0.8)
        a.set_ylabel(ylabel)
        a.legend()

    margin_panel(ax[0, 0], [(ds[k], "o-", lab) for k, lab in (("gm_low_db", "GM low (aero)"),
                                                               ("gm_high_db", "GM high (rigid)"))]
                 + [((ds.mode_gain_margin_db if "mode_gain_margin_db" in ds else -ds.mode_peak_gain_db).values[:, j],
                     "s--", f"mode {k} gain stabilisation")
                    for j, k in enumerate(ds.upper_mode.values)], (4.5, 6.0), "gain margin (dB)")
    margin_panel(ax[0, 1], [(ds.pm_rigid_deg, "o-", "PM rigid"), (ds.pm_mode1_deg, "s-", "PM mode 1")],
                 (25, 30), "phase margin (deg)")
    a = ax[1, 0]
    a.plot(t, ds.rigid_frequency, "o-", label="rigid closed-loop frequency (Hz)")
    a.plot(t, ds.rigid_damping, "s-", label="rigid closed-loop damping (1)")
    a.plot(t, ds.delay_margin_s, "^-", label="delay margin (s)")
    a.axhspan(0.2, 0.5, color="C0", alpha=0.08)
    a.set_xlabel("time from lift-off (s)")
    lo, hi = a.get_ylim()
    a.set_ylim(lo, hi + 0.5 * (hi - lo))  # headroom: the legend above the curves, not on them
    a.legend(loc="upper center")
    a = ax[1, 1]
    for j, fs in enumerate(ds.freq_scatter.values):
        a.plot(t, 100 * ds.mode1_added_damping_scatter.values[:, j], "o-", label=f"f1 x {fs:.2f}")
    a.axhline(0, color="k", lw=0.8)
    a.set_ylabel("first-mode damping added by the loop (%)")
    a.set_xlabel("time from lift-off (s)")
    a.legend()
    for a in ax.ravel():
        a.grid(alpha=0.3)
        for key, ls in (("transonic_time", "-."), ("max_q_time", ":")):
            tv = ds.attrs.get(key, np.nan)
            if np.isfinite(tv):
                a.axvline(tv, color="0.5", ls=ls, lw=0.8)
    fig.suptitle(f"{ds.attrs.get('mission', '')} frozen TVC loop vs time (dash-dot: Mach 1, dotted: max-q)")
    fig.tight_layout()
    save_figure(fig, path, dpi=DPI)
    plt.close(fig)
    return path


@styled
def plot_cnaphi(mission, traj, path):
    """CNaPhi_k of modes 1-3 vs time along ``traj`` with the transonic instant marked (paper Figure 7).

    Parameters
    ----------
    mission : postflight.vehicle.mission.Mission
    traj : xarray.Dataset
        Trajectory (``time``, s, ``mach``, 1; attributes ``burnout_time``, ``mach1_time``, s).
    path : path-like
        PNG to write.

    Returns
    -------
    path-like
        ``path``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ...vehicle.dynamics import cna_phi_vs_time

    t = traj.time.values
    t = t[t <= min(t[-1], traj.attrs.get("burnout_time", t[-1]))][::5]
    c = cna_phi_vs_time(mission, traj, t)
    fig, ax = plt.subplots(figsize=(7, 4))
    for k in range(c.shape[1]):
        ax.plot(t, c[:, k], label=f"mode {k + 1}")
    tv = traj.attrs.get("mach1_time", np.nan)
    if np.isfinite(tv):
        ax.axvline(tv, color="0.4", ls="-.", lw=1, label=f"Mach 1 ({tv:.1f} s)")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("time from lift-off (s)")
    ax.set_ylabel("CNaPhi (kg-1/2 rad-1)")
    ax.set_title(f"{mission.name}: aero-elastic integral CNaPhi = int Phi dCNa/dx dx")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save_figure(fig, path, dpi=DPI)
    plt.close(fig)
    return path
