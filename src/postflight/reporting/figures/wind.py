"""Figure of the wind stage: wavelength at the first mode, meso-scale PSD and wind efficiency vs time."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...vehicle.wind import meso_psd_level
from ..report import save_figure
from ._style import DPI, styled

__all__ = ["plot_wind_efficiency"]


@styled
def plot_wind_efficiency(traj_ds, mission, f_mode_hz, meso_rms, slope, path, *, band=(50.0, 2000.0),
                         t_range=(5.0, 90.0)):
    """The paper's Figure 8: wavelength mapped to the mode frequency, meso PSD seen at it, pdyn/Vrel.

    Top: wavelength ``V / f`` (paper's definition; the vertical wavelength ``V sin(gamma) / f``
    dashed) with the meso band shaded. Middle: meso-scale PSD in the time domain at ``f``:
    the vehicle climbs through the profile at ``w = V sin(gamma)``, so the temporal frequency
    ``f`` samples the vertical wavenumber ``k = f / w`` and ``S_t(f) = S_z(k) / w``
    ((m/s)^2/Hz). Bottom: ``pdyn / Vrel`` (Pa s/m).

    Parameters
    ----------
    traj_ds : xarray.Dataset
        Trajectory.
    mission : Mission or None
        Used for the FEM first-mode frequency when ``f_mode_hz`` is None.
    f_mode_hz : float or None, Hz
    meso_rms : float, m/s
        Band RMS per component.
    slope : float, 1
    path : str or Path
        Output PNG.
    band : (float, float), m
        Meso-scale wavelength band (shaded, and the support of the PSD).
    t_range : (float, float), s
        Flight-time interval plotted.

    Returns
    -------
    Path
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ds = traj_ds.sel(time=slice(*t_range))
    t = ds.time.values
    v = ds.velocity.values
    w = np.maximum(v * np.sin(ds.flight_path_angle.values), 1e-3)
    if f_mode_hz is None:
        if mission is None:
            raise ValueError("f_mode_hz: expected a frequency in Hz or a mission with FEM modes")
        f = np.asarray(mission.modal_frequency(t))[..., 0]
        flabel = "FEM mode 1"
    else:
        f = np.full_like(t, float(f_mode_hz))
        flabel = f"{float(f_mode_hz):g} Hz"
    c = meso_psd_level(meso_rms, slope, band)
    kz = f / w
    inband = (kz >= 1 / band[1]) & (kz <= 1 / band[0])
    st = np.where(inband, c * kz**slope / w, np.nan)
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(7, 8), constrained_layout=True)
    ax[0].plot(t, v / f, label="V / f")
    ax[0].plot(t, w / f, "--", label="V sin(gamma) / f (vertical)")
    ax[0].axhspan(band[0], band[1], color="0.9", label="meso band")
    ax[0].set_yscale("log")
    ax[0].set_ylabel("wavelength (m)")
    ax[0].set_title(f"wavelength mapped to {flabel}")
    ax[0].legend(loc="upper left")
    ax[1].semilogy(t, st)
    ax[1].set_ylabel("PSD at f ((m/s)$^2$/Hz)")
    ax[1].set_title(f"meso-scale wind PSD seen at {flabel} (rms {meso_rms:g} m/s, slope {slope:g})")
    ax[2].plot(t, ds.pdyn_over_velocity.values)
    ax[2].set_ylabel("pdyn / Vrel (Pa s/m)")
    ax[2].set_xlabel("time from lift-off (s)")
    ax[2].set_title("wind efficiency")
    for a in ax:
        a.grid(True, alpha=0.3)
    path = save_figure(fig, path, dpi=DPI)
    plt.close(fig)
    return path
