"""Batched closed-loop simulation of the flexible launcher in pitch and yaw (numba kernel).

One call simulates N cases at once (parameter sets and wind realisations on a ``case``
dimension).  The plant (rigid body, 3 bending modes, EMA with rate/deflection limits and
backlash, anti-aliasing filter) is integrated with fixed-step RK4 at ``plant_rate``; the
digital controller runs every ``plant_rate / 25`` steps (sample, compute, output one period
later, zero-order hold), followed by the pure delay of the avionics chain.  Coefficients are
frozen over each controller period and interpolated along the trajectory between periods.
"""

from __future__ import annotations

import logging
from collections import namedtuple
from dataclasses import dataclass, field

import numba as nb
import numpy as np
import xarray as xr

from ..vehicle import dynamics as _dynamics
from ..vehicle import flight_software as _flight_software
from ..vehicle.dynamics import ACC, ACC_STRIDE, COEFS, COL, MODE, MODE_STRIDE, N_MODES, NACC_MAX, Modifiers, coefficient_table
from ..vehicle.flight_software import TVC_NSTATE, TVC_STATE, antialias_accel, tvc_step
from ..vehicle.numba_cache import depend_on

__all__ = ["Case", "SimulationSetup", "simulate", "FAST_SIGNALS", "GNC_SIGNALS"]

log = logging.getLogger(__name__)

FAST_SIGNALS = ["attitude", "rate_ins", "rate_lins", "q1", "q2", "q3", "deflection", "attitude_ins"] + [
    f"acc{s}" for s in range(NACC_MAX)
]
GNC_SIGNALS = ["attitude_meas", "rate_est", "tvc_cmd", "drift_velocity"]
_NF = len(FAST_SIGNALS)
_NG = len(GNC_SIGNALS)
# Plant states per plane: rigid attitude (rad), its rate (rad/s), drift velocity (m/s), the modal
# coordinates and their rates (q_k at _Q + 2k, qdot_k at _Q + 2k + 1), motor-side nozzle angle
# (rad) and rate, anti-aliasing filter output (rad) and its derivative.
_TH, _THD, _ZD, _Q = 0, 1, 2, 3
_XM = _Q + 2 * N_MODES
_XMD, _AA, _AAD = _XM + 1, _XM + 2, _XM + 3
_NS = _AAD + 1
_O = namedtuple("FastSignals", FAST_SIGNALS)(*range(len(FAST_SIGNALS)))  # columns of out_fast
_G = namedtuple("GncSignals", GNC_SIGNALS)(*range(len(GNC_SIGNALS)))  # columns of out_gnc


@dataclass
class Case:
    """One simulated flight.

    Parameters
    ----------
    modifiers : Modifiers
        Deviations from the pre-flight model (scatter, hypothesis parameters).
    extra_delay : float, s
        Extra pure delay in the TVC chain (added to the avionics delay).
    backlash : float or None, rad
        Actuator backlash total width (None: the mission's nominal value).
    wind : ndarray (2, n) or None, m/s
        Wind normal to the body in the pitch and yaw planes on the setup's wind grid.
    seed : int
        Seed of this case's structural excitation and sensor noise.
    """

    modifiers: Modifiers = field(default_factory=Modifiers)
    extra_delay: float = 0.0
    backlash: float | None = None
    wind: np.ndarray | None = None
    seed: int = 0


@dataclass
class SimulationSetup:
    """What is common to every case of a batch.

    Parameters
    ----------
    mission : postflight.vehicle.mission.Mission
    trajectory : xarray.Dataset
    controller : postflight.vehicle.flight_software.Controller
    plant_rate : float, Hz
        Integration rate; a multiple of the 25 Hz controller rate.
    out_rate : float, Hz
        Rate of the fast outputs (a divisor of ``plant_rate``).
    t_end : float, s
    wind_rate : float, Hz
        Rate of the wind input grid.
    force_rate : float, Hz
        Rate of the broadband structural force (white, held between samples).
    table_dt : float, s
        Time step of the coefficient table (:func:`postflight.vehicle.dynamics.coefficient_table`);
        the kernel interpolates it linearly and freezes the coefficients over each controller period.
    """

    mission: object
    trajectory: xr.Dataset
    controller: object
    plant_rate: float = 1000.0
    out_rate: float = 200.0
    t_end: float = 116.0
    wind_rate: float = 200.0
    force_rate: float = 100.0
    table_dt: float = 0.1

    @property
    def wind_time(self) -> np.ndarray:
        """Time grid (s) of the wind input."""
        return np.arange(int(round(self.t_end * self.wind_rate)) + 2) / self.wind_rate


@nb.njit(cache=True)
def _step_plane(x, beta, u, W, F, c, dt, act_wn, act_z, aa_wn, k1, k2, k3, k4, xt):
    # RK4 on the plant states of one plane; beta, u, W, F frozen over the step
    for stage in range(4):
        if stage == 0:
            for i in range(_NS):
                xt[i] = x[i]
            kk = k1
        elif stage == 1:
            for i in range(_NS):
                xt[i] = x[i] + 0.5 * dt * k1[i]
            kk = k2
        elif stage == 2:
            for i in range(_NS):
                xt[i] = x[i] + 0.5 * dt * k2[i]
            kk = k3
        else:
            for i in range(_NS):
                xt[i] = x[i] + dt * k3[i]
            kk = k4
        _f(xt, beta, u, W, F, c, act_wn, act_z, aa_wn, kk)
    for i in range(_NS):
        x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@nb.njit(cache=True)
def _ins_attitude(x, c):
    # attitude the INS sees: rigid + sum of modal slopes at the INS times the modal coordinates
    th = x[_TH]
    for k in range(N_MODES):
        th += c[COL.w1 + MODE_STRIDE * k + MODE.slope_ins] * x[_Q + 2 * k]
    return th


@nb.njit(cache=True)
def _f(x, beta, u, W, F, c, act_wn, act_z, aa_wn, out):
    # plant right-hand side (the model of postflight.vehicle.dynamics) for one plane
    V = c[COL.V]
    alpha = x[_TH] - x[_ZD] / V + W / V
    out[_TH] = x[_THD]
    out[_THD] = c[COL.mu_alpha] * alpha - c[COL.mu_c] * beta
    out[_ZD] = c[COL.TmD_over_m] * x[_TH] + c[COL.Na_over_m] * alpha + c[COL.T_over_m] * beta
    for k in range(N_MODES):
        b = COL.w1 + MODE_STRIDE * k
        w = c[b + MODE.w]
        iq = _Q + 2 * k
        out[iq] = x[iq + 1]
        # aero-elastic stiffness and damping (zero columns leave the sum exactly unchanged)
        ae = 0.0
        for j in range(N_MODES):
            ae += c[COL.aeK11 + N_MODES * k + j] * x[_Q + 2 * j] + c[COL.aeC11 + N_MODES * k + j] * x[_Q + 2 * j + 1]
        out[iq + 1] = (-2.0 * c[b + MODE.zeta] * w * x[iq + 1] - w * w * x[iq]
                       + c[b + MODE.tvc_gf] * beta + c[b + MODE.aero_gf] * alpha + c[b + MODE.phi_force] * F) - ae
    out[_XM] = x[_XMD]
    out[_XMD] = act_wn * act_wn * (u - x[_XM]) - 2.0 * act_z * act_wn * x[_XMD]
    out[_AA] = x[_AAD]
    out[_AAD] = antialias_accel(aa_wn, _ins_attitude(x, c), x[_AA], x[_AAD])


@nb.njit(parallel=True, cache=True)
def _kernel(tab, tab_dt, wind, wind_dt, force, force_dt, att_noise, nsteps, dt, ctrl_every, out_every,
            est_a, aa_wn, act_wn, act_z, max_def, max_rate, backlash, delay_steps,
            quantum, nacc, out_fast, out_gnc):
    # One case per iteration; the per-case work lives in its own function so that its work
    # arrays are private to the iteration (numba hoists allocations out of a prange body,
    # which would share them between threads).
    for ci in nb.prange(tab.shape[0]):
        _run_case(ci, tab, tab_dt, wind, wind_dt, force, force_dt, att_noise, nsteps, dt, ctrl_every, out_every,
                  est_a, aa_wn, act_wn, act_z, max_def, max_rate, backlash, delay_steps,
                  quantum, nacc, out_fast, out_gnc)


@nb.njit(cache=True)
def _run_case(ci, tab, tab_dt, wind, wind_dt, force, force_dt, att_noise, nsteps, dt, ctrl_every, out_every,
              est_a, aa_wn, act_wn, act_z, max_def, max_rate, backlash, delay_steps,
              quantum, nacc, out_fast, out_gnc):
    ncoef = tab.shape[2]
    T = dt * ctrl_every
    x = np.zeros((2, _NS))
    beta = np.zeros(2)
    k1 = np.zeros(_NS)
    k2 = np.zeros(_NS)
    k3 = np.zeros(_NS)
    k4 = np.zeros(_NS)
    xt = np.zeros(_NS)
    d = np.zeros(_NS)
    c = np.zeros(ncoef)
    law = np.zeros((2, TVC_NSTATE))
    applied = np.zeros(2)
    nbuf = delay_steps[ci] + 1
    ubuf = np.zeros((2, nbuf))
    half = 0.5 * backlash[ci]
    kctrl = 0
    iout = 0
    for i in range(nsteps):
        t = i * dt
        if i % ctrl_every == 0:
            # coefficients frozen over this controller period
            s = t / tab_dt
            j = int(s)
            if j >= tab.shape[1] - 1:
                j = tab.shape[1] - 2
                fr = 1.0
            else:
                fr = s - j
            for m in range(ncoef):
                c[m] = (1.0 - fr) * tab[ci, j, m] + fr * tab[ci, j + 1, m]
            for p in range(2):
                # the INS attitude after the AA filter, sampled with its noise and resolution
                y = x[p, _AA] + att_noise[ci, p, kctrl]
                if quantum > 0.0:
                    y = np.floor(y / quantum + 0.5) * quantum
                # the flight software: sends the command computed last period, computes the next
                applied[p] = tvc_step(y, x[p, _ZD], c, est_a, T, max_def, kctrl == 0, law[p])
                g = out_gnc[ci, kctrl, p]
                g[_G.attitude_meas] = y
                g[_G.rate_est] = law[p, TVC_STATE.rate]
                g[_G.tvc_cmd] = law[p, TVC_STATE.pending]
                g[_G.drift_velocity] = x[p, _ZD]
            kctrl += 1
        sw = t / wind_dt
        jw = int(sw)
        fw = sw - jw
        sf = int(t / force_dt)
        for p in range(2):
            ubuf[p, i % nbuf] = applied[p]
            u = ubuf[p, (i - delay_steps[ci]) % nbuf] if i >= delay_steps[ci] else 0.0
            W = (1.0 - fw) * wind[ci, p, jw] + fw * wind[ci, p, jw + 1]
            F = force[ci, p, sf]
            if i % out_every == 0:
                _f(x[p], beta[p], u, W, F, c, act_wn, act_z, 2.0 * np.pi, d)
                o = out_fast[ci, iout, p]
                th_ins_rate = x[p, _THD]
                lins_rate = x[p, _THD]
                for k in range(N_MODES):
                    b = COL.w1 + MODE_STRIDE * k
                    th_ins_rate += c[b + MODE.slope_ins] * x[p, _Q + 2 * k + 1]
                    lins_rate += c[b + MODE.slope_lins] * x[p, _Q + 2 * k + 1]
                    o[_O.q1 + k] = x[p, _Q + 2 * k]
                o[_O.attitude] = x[p, _TH]
                o[_O.rate_ins] = th_ins_rate
                o[_O.rate_lins] = lins_rate
                o[_O.deflection] = beta[p]
                o[_O.attitude_ins] = _ins_attitude(x[p], c)
                for sa in range(nacc):
                    b0 = COL.acc_lever0 + ACC_STRIDE * sa
                    a = d[_ZD] + c[b0 + ACC.lever] * d[_THD]
                    for k in range(N_MODES):
                        a += c[b0 + ACC.phi + k] * d[_Q + 2 * k + 1]
                    o[_O.acc0 + sa] = a
            _step_plane(x[p], beta[p], u, W, F, c, dt, act_wn, act_z, aa_wn, k1, k2, k3, k4, xt)
            # EMA limits (rate, then deflection) on the motor side
            if x[p, _XMD] > max_rate:
                x[p, _XMD] = max_rate
            elif x[p, _XMD] < -max_rate:
                x[p, _XMD] = -max_rate
            if x[p, _XM] > max_def:
                x[p, _XM] = max_def
                if x[p, _XMD] > 0.0:
                    x[p, _XMD] = 0.0
            elif x[p, _XM] < -max_def:
                x[p, _XM] = -max_def
                if x[p, _XMD] < 0.0:
                    x[p, _XMD] = 0.0
            # backlash (play operator) between motor and nozzle
            if x[p, _XM] - beta[p] > half:
                beta[p] = x[p, _XM] - half
            elif x[p, _XM] - beta[p] < -half:
                beta[p] = x[p, _XM] + half
        if i % out_every == 0:
            iout += 1


# the kernels inline the flight software's step and the table's column indices: a cached
# kernel is reused only with the same flight_software.py and dynamics.py
depend_on((_flight_software, _dynamics), _step_plane, _ins_attitude, _f, _kernel, _run_case)


def simulate(setup: SimulationSetup, cases: list[Case], *, output_noise: bool = True) -> xr.Dataset:
    """Simulate ``cases`` and return every telemetry-like signal plus true internal states.

    Parameters
    ----------
    setup : SimulationSetup
        What the cases share (mission, trajectory, controller, rates, duration).
    cases : list of Case
        The flights to simulate, one entry of the ``case`` dimension each.
    output_noise : bool
        Add the sensor noise of the telemetered LINS rate and accelerometer channels (seeded
        from each case's ``seed``); False: noise-free outputs.  The attitude noise seen by the
        controller is always in.

    Returns
    -------
    xarray.Dataset
        Dimensions ``case``, ``time`` (fast outputs at ``out_rate``), ``time_gnc`` (25 Hz),
        ``plane`` (pitch, yaw), ``mode``, ``station``.  Angles in rad, rates in rad/s.
    """
    m = setup.mission
    ctrl = setup.controller
    if abs(setup.plant_rate * ctrl.dt - round(setup.plant_rate * ctrl.dt)) > 1e-9:
        raise ValueError(f"plant_rate {setup.plant_rate} Hz is not a multiple of the controller rate")
    ctrl_every = int(round(setup.plant_rate * ctrl.dt))
    out_every = int(round(setup.plant_rate / setup.out_rate))
    if abs(out_every * setup.out_rate - setup.plant_rate) > 1e-6:
        raise ValueError(f"out_rate {setup.out_rate} Hz does not divide plant_rate {setup.plant_rate} Hz")
    dt = 1.0 / setup.plant_rate
    nsteps = int(round(setup.t_end * setup.plant_rate))
    nctrl = (nsteps + ctrl_every - 1) // ctrl_every
    nout = (nsteps + out_every - 1) // out_every
    ttab = np.arange(0.0, setup.t_end + 2 * setup.table_dt, setup.table_dt)
    n = len(cases)
    tabs = {}
    tab = np.empty((n, len(ttab), len(COEFS)))
    for i, cs in enumerate(cases):
        key = cs.modifiers
        if key not in tabs:
            tabs[key] = coefficient_table(m, setup.trajectory, ttab, ctrl, cs.modifiers)
        tab[i] = tabs[key]
    wt = setup.wind_time
    wind = np.zeros((n, 2, len(wt)))
    nforce = int(setup.t_end * setup.force_rate) + 2
    force = np.empty((n, 2, nforce))
    att_noise = np.empty((n, 2, nctrl))
    psd = m.q("structural_excitation", "force_psd") if "structural_excitation" in m.spec else 0.0
    sigma_f = np.sqrt(psd * setup.force_rate / 2.0)  # one-sided PSD -> variance of held white samples
    sigma_att = m.q("sensors", "attitude_noise")
    for i, cs in enumerate(cases):
        if cs.wind is not None:
            if cs.wind.shape != (2, len(wt)):
                raise ValueError(f"case {i}: wind must have shape (2, {len(wt)}), got {cs.wind.shape}")
            wind[i] = cs.wind
        rng = np.random.default_rng([cs.seed, 1])
        force[i] = rng.standard_normal((2, nforce)) * sigma_f
        att_noise[i] = rng.standard_normal((2, nctrl)) * sigma_att
    nominal_bl = m.q("actuator", "backlash")
    backlash = np.array([nominal_bl if cs.backlash is None else cs.backlash for cs in cases], float)
    delay_steps = np.array(
        [int(round((ctrl.avionics_delay + cs.extra_delay) * setup.plant_rate)) for cs in cases], np.int64
    )
    nacc = len(m.stations["acc"])
    out_fast = np.zeros((n, nout, 2, _NF))
    out_gnc = np.zeros((n, nctrl, 2, _NG))
    _kernel(tab, setup.table_dt, wind, 1.0 / setup.wind_rate, force, 1.0 / setup.force_rate, att_noise,
            nsteps, dt, ctrl_every, out_every, ctrl.estimator_pole, ctrl.antialias_wn,
            2 * np.pi * m.q("actuator", "natural_frequency"), m.q("actuator", "damping"),
            m.q("actuator", "max_deflection"), m.q("actuator", "max_rate"), backlash, delay_steps,
            m.q("sensors", "attitude_quantum"), nacc, out_fast, out_gnc)
    return _to_dataset(setup, cases, out_fast, out_gnc, nacc, output_noise)


def _to_dataset(setup, cases, out_fast, out_gnc, nacc, output_noise):
    m = setup.mission
    n, nout = out_fast.shape[:2]
    t = np.arange(nout) / setup.out_rate
    tg = np.arange(out_gnc.shape[1]) * setup.controller.dt
    planes = ["pitch", "yaw"]
    F = {k: out_fast[..., i] for i, k in enumerate(FAST_SIGNALS)}
    G = {k: out_gnc[..., i] for i, k in enumerate(GNC_SIGNALS)}
    # contiguous columns of out_fast (FAST_SIGNALS order): a slice copy, not a stack of strided views
    a0, q0 = FAST_SIGNALS.index("acc0"), FAST_SIGNALS.index("q1")
    acc = out_fast[..., a0:a0 + nacc].copy()
    lins = F["rate_lins"].copy()
    if output_noise:
        # sensor noise of the telemetered channels, scaled to the output rate as an ideal
        # anti-aliased decimation of the sensor's own rate would give
        for i, cs in enumerate(cases):
            rng = np.random.default_rng([cs.seed, 2])
            s_l = m.q("sensors", "lins_rate_noise")  # rad/s (the mission gives degree/s)
            s_l *= np.sqrt(min(1.0, setup.out_rate / m.spec["sensors"]["lins_sample_rate"]["value"]))
            lins[i] += rng.standard_normal(lins[i].shape) * s_l
            s_a = m.q("sensors", "accelerometer_noise") * np.sqrt(
                min(1.0, setup.out_rate / m.spec["sensors"]["accelerometer_sample_rate"]["value"]))
            acc[i] += rng.standard_normal(acc[i].shape) * s_a
    cu = lambda u, ln: {"units": u, "long_name": ln}  # noqa: E731
    ds = xr.Dataset(
        {
            "attitude": (("case", "time", "plane"), F["attitude"], cu("rad", "rigid attitude perturbation")),
            "attitude_ins": (("case", "time", "plane"), F["attitude_ins"], cu("rad", "true attitude at the INS (rigid + elastic)")),
            "rate_ins_true": (("case", "time", "plane"), F["rate_ins"], cu("rad s-1", "true angular rate at the INS")),
            "rate_lins": (("case", "time", "plane"), lins, cu("rad s-1", "LINS angular rate")),
            "modal_coordinate": (("case", "time", "plane", "mode"), out_fast[..., q0:q0 + 3].copy(),
                                 cu("m kg1/2", "bending-mode generalised coordinate")),
            "deflection": (("case", "time", "plane"), F["deflection"], cu("rad", "nozzle deflection")),
            "acc": (("case", "time", "plane", "station"), acc, cu("m s-2", "lateral acceleration")),
            "attitude_meas": (("case", "time_gnc", "plane"), G["attitude_meas"], cu("rad", "sampled INS attitude (after anti-aliasing)")),
            "rate_est": (("case", "time_gnc", "plane"), G["rate_est"], cu("rad s-1", "on-board estimated rate")),
            "tvc_cmd": (("case", "time_gnc", "plane"), G["tvc_cmd"], cu("rad", "commanded TVC deflection")),
            "drift_velocity": (("case", "time_gnc", "plane"), G["drift_velocity"], cu("m s-1", "drift velocity")),
        },
        coords={
            "case": ("case", np.arange(n), cu("1", "simulated case")),
            "time": ("time", t, cu("s", "time from lift-off")),
            "time_gnc": ("time_gnc", tg, cu("s", "time from lift-off (GNC samples)")),
            "plane": ("plane", planes, cu("1", "control plane")),
            "mode": ("mode", np.arange(1, 4), cu("1", "bending mode")),
            "station": ("station", m.stations["acc"], cu("m", "accelerometer station from nozzle exit")),
        },
    )
    return ds
