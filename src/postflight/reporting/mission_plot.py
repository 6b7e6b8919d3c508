"""One HTML page that draws a mission's vehicle model (``postflight mission plot``).

What a new vehicle's author checks by eye before running anything: mass, centre of mass and
inertia, vacuum thrust and mass flow, the axial and normal-force coefficients and the centre of
pressure over Mach, the normal-force distribution, the first three bending frequencies along the
flight, the mode shapes and slopes with the sensor stations marked, the aero-elastic coefficient
CNalphaPhi over time and Mach, and the mission's constants with their sources. The page is a
:class:`postflight.reporting.report.Report` (self-contained, figures embedded).

Example
-------
>>> write_mission_plot("config/missions/VV01.yaml", "VV01-model.html")   # doctest: +SKIP
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..vehicle.check import check_mission
from ..vehicle.mission import load_mission
from .figures._style import styled
from .report import Report

__all__ = ["write_mission_plot"]


@styled
def _mass_propulsion(m, t):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 2, figsize=(9.5, 6.0), sharex=True)
    ax[0, 0].plot(t, m.mass(t) / 1e3)
    ax[0, 0].set_ylabel("mass (t)")
    ax[0, 1].plot(t, m.xcg(t))
    ax[0, 1].set_ylabel("centre of mass (m from the nozzle exit)")
    ax[1, 0].plot(t, m.thrust_vac(t) / 1e6)
    ax[1, 0].set_ylabel("vacuum thrust (MN)")
    ax[1, 1].plot(t, m.inertia(t) / 1e6, label="transverse inertia (10^6 kg m2)")
    ax[1, 1].plot(t, m.mass_flow(t) / 1e3, label="mass flow (t/s)")
    ax[1, 1].legend(loc="upper right")
    for a in ax[1]:
        a.set_xlabel("time from lift-off (s)")
    for a in ax.flat:
        a.grid(alpha=0.3)
    fig.tight_layout()
    return fig


@styled
def _aerodynamics(m):
    import matplotlib.pyplot as plt

    mach = np.linspace(0.0, float(m.aero_normal.mach.max()), 400)
    fig, ax = plt.subplots(1, 3, figsize=(9.9, 3.6))
    ax[0].plot(mach, m.ca(mach))
    ax[0].set_ylabel("axial-force coefficient CA (1)")
    ax[1].plot(mach, m.cna(mach))
    ax[1].set_ylabel("normal-force slope CN-alpha (rad-1)")
    ax[2].plot(mach, m.xcp(mach))
    ax[2].set_ylabel("centre of pressure (m)")
    for a in ax:
        a.set_xlabel("Mach")
        a.grid(alpha=0.3)
    fig.tight_layout()
    return fig


@styled
def _distribution(m):
    import matplotlib.pyplot as plt

    d = m.aero_normal
    fig, ax = plt.subplots(figsize=(9.0, 3.6))
    for mach in (0.5, 0.9, 1.0, 1.2, 2.0, 4.0):
        if d.mach.min() <= mach <= d.mach.max():
            ax.plot(d.x.values, m.dcna_dx(mach), label=f"Mach {mach:g}")
    ax.set_xlabel("station from the nozzle exit (m)")
    ax.set_ylabel("dCN-alpha/dx (rad-1 m-1)")
    ax.legend(ncol=3)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


@styled
def _modes(m, t):
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(9.9, 7.5))
    gs = fig.add_gridspec(2, 3)
    a = fig.add_subplot(gs[0, :])
    f = m.modal_frequency(t)
    for k in range(f.shape[-1]):
        a.plot(t, f[:, k], label=f"mode {k + 1}")
    a.set_xlabel("time from lift-off (s)")
    a.set_ylabel("FEM frequency (Hz)")
    a.legend(ncol=3)
    a.grid(alpha=0.3)
    x = m.fem.x.values.astype(float)
    st = m.stations
    sensors = [("INS", st["ins"]), ("LINS", st["lins"])] + [(f"acc {i + 1}", s) for i, s in enumerate(st["acc"])]
    for j, tt in enumerate((0.0, 30.0, 100.0)):
        b = fig.add_subplot(gs[1, j])
        shape = m.mode_shape(tt, x)
        for k in range(shape.shape[1]):
            b.plot(x, shape[:, k], label=f"mode {k + 1}")
        for name, s in sensors:
            b.axvline(float(s), color="0.6", lw=0.8, ls=":")
        b.set_title(f"shapes at {tt:g} s (sensors dotted)")
        b.set_xlabel("station (m)")
        b.grid(alpha=0.3)
        if j == 0:
            b.set_ylabel("shape (kg-1/2)")
    fig.tight_layout()
    return fig


@styled
def _cnaphi(m, t):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9.0, 3.6))
    for mach in (0.5, 0.9, 1.0, 1.2, 2.0):
        ax.plot(t, [abs(m.cna_phi(tt, mach)[0]) for tt in t], label=f"Mach {mach:g}")
    ax.set_xlabel("time from lift-off (s)")
    ax.set_ylabel("|CNalphaPhi_1| (kg-1/2 rad-1)")
    ax.legend(ncol=5)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def write_mission_plot(mission_path, out_html) -> Path:
    """Write the vehicle-model page of a mission (module docstring).

    Parameters
    ----------
    mission_path : path-like
        Mission file.
    out_html : path-like
        HTML page to write.

    Returns
    -------
    pathlib.Path
        ``out_html``.

    Raises
    ------
    postflight.errors.MissionError
        The mission does not load (run ``postflight mission check`` for every problem).
    """
    import matplotlib.pyplot as plt

    m = load_mission(mission_path)
    end = float(m.q("trajectory", "end_time"))
    t = np.linspace(0.0, end, 300)
    rep = Report(f"vehicle model: {m.name}", subtitle=m.spec.get("description"))
    problems = check_mission(mission_path)
    rep.summary("mission check", problems or ["passes (postflight mission check)"], flag=bool(problems))
    def add(sec, fig, caption, fig_id):
        sec.figure(fig, caption, id=fig_id)
        plt.close(fig)

    add(rep.section("mass", "Mass and propulsion"), _mass_propulsion(m, t),
        "Mass, centre of mass, vacuum thrust, transverse inertia and mass flow (vehicle.files.mass_properties, "
        "propulsion).", "mass")
    sec = rep.section("aero", "Aerodynamics")
    add(sec, _aerodynamics(m), "Axial-force coefficient, normal-force slope and centre of pressure vs Mach "
                               "(aero_axial, aero_normal).", "aero")
    add(sec, _distribution(m), "Normal-force-slope distribution along the body at several Mach numbers "
                               "(aero_normal).", "distribution")
    add(sec, _cnaphi(m, t), "First-mode aero-elastic coefficient |CNalphaPhi_1| (the integral of the mode shape "
                            "against the distribution) vs time at several Mach numbers (Mission.cna_phi).", "cnaphi")
    sec = rep.section("modes", "Bending modes")
    add(sec, _modes(m, t), "FEM bending frequencies along the flight, and the mode shapes at three times with the "
                           "sensor stations (fem_modes, sensors).", "modes")
    rows = []
    for name, s in [("INS", m.stations["ins"]), ("LINS", m.stations["lins"])]:
        sl = m.mode_slope(30.0, [float(s)])[0]
        rows.append({"sensor": name, "station (m)": float(s),
                     **{f"mode {k + 1} slope at 30 s (rad m-1 kg-1/2)": float(v) for k, v in enumerate(sl)}})
    sec.table(rows, caption="Mode slopes at the rate sensors (what a rate gyro sees of each mode)", id="slopes",
              fmt=".4g")
    sec = rep.section("constants", "Constants and their sources")
    rows = []
    for s_name, s in m.spec.items():
        if not isinstance(s, dict):
            continue
        for k, e in s.items():
            if isinstance(e, dict) and "value" in e and "unit" in e:
                v = e["value"]
                rows.append({"key": f"{s_name}.{k}", "value": v if not isinstance(v, list) else
                             ", ".join(f"{x:g}" if isinstance(x, (int, float)) else str(x) for x in v),
                             "unit": e["unit"], "source": e.get("source", "")})
    sec.table(rows, caption="Every quantity of the mission file with its unit and source", id="constants", fmt=".6g")
    return rep.write(out_html)
