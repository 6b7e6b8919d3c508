"""Frozen-time coefficients of the pitch/yaw rigid + flexible launcher model along the trajectory.

Model per plane (SISO, pitch and yaw identical but for the wind), perturbations about the
reference trajectory; z is the lateral drift normal to the velocity, theta the attitude:

    alpha      = theta - zdot / V + W / V
    I thetaddot = N_alpha (xcp - xcg) alpha - T (xcg - xg) beta
    m zddot     = (T - D) theta + N_alpha alpha + T beta
    qddot_k + 2 zeta_k w_k qdot_k + w_k^2 q_k + sum_j (Ka_kj q_j + Ca_kj qdot_j) =
                  T Phi_k(xg) beta + pdyn Sref CNaPhi_k alpha + Phi_k(x_f) F(t)

with N_alpha = pdyn Sref CNa, CNaPhi_k = int Phi_k(x) dCNa/dx dx (the aero-elastic integral of
the paper, eq. 3) and F a broadband random lateral force at the fairing shoulder x_f.  Modes
have unit generalised mass.  The aero-elastic forcing uses the rigid angle of attack, wind
included (the paper's eq. (2) forcing).  The elastic motion adds a local incidence along the
body, alpha_e(x) = sum_j Phi'_j(x) q_j - Phi_j(x) qdot_j / V (stations x increase forward, so
the section rotates by Phi' q, the sign the INS sees; the section's lateral velocity is a
relative wind), whose generalised force, moved to the left-hand side, is the aero-elastic
stiffness and damping (s-2 and s-1, columns ``aeK{k}{j}``, ``aeC{k}{j}``):

    Ka_kj = -pdyn Sref int Phi_k dCNa/dx Phi'_j dx,   Ca_kj = pdyn Sref int Phi_k dCNa/dx Phi_j dx / V

(``Modifiers(aeroelastic=False)`` sets them to zero).  The force of alpha_e on the rigid body
and the rigid pitch-rate incidence are not modelled.
Wind is taken constant over the body: valid for wavelengths above ~50 m (the meso band);
shorter turbulence acts above the first mode and is off by default.

INS and LINS see theta + sum_k Phi'_k(x) q_k; accelerometers see
zddot + (x - xcg) thetaddot + sum_k Phi_k(x) qddot_k.
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass

import numpy as np

__all__ = ["COEFS", "INDEX", "COL", "MODE", "MODE_STRIDE", "ACC", "ACC_STRIDE", "N_MODES", "NACC_MAX", "FILTER_ORDER",
           "Modifiers", "coefficient_table", "aeroelastic_integrals", "FORCE_STATION", "force_station"]

FORCE_STATION = 25.6  # m, VEGA's fairing shoulder: where buffet-like broadband excitation is applied by default


def force_station(mission) -> float:
    """Station (m) of the broadband structural force on the modes.

    The mission's ``structural_excitation.station`` when given; else :data:`FORCE_STATION` (VEGA's
    fairing shoulder) on the body, clipped to ``vehicle.length`` (a mission without a structural
    excitation applies no force there; one with an excitation on a shorter body must give the
    station, ``postflight mission check`` says so).

    Parameters
    ----------
    mission : postflight.vehicle.mission.Mission

    Returns
    -------
    float, m
    """
    se = mission.spec.get("structural_excitation") or {}
    if "station" in se:
        return float(mission.q("structural_excitation", "station"))
    return min(FORCE_STATION, float(mission.q("vehicle", "length")))

# Column layout of the coefficient table (per time row), written once here.
_BASE = ["V", "mu_alpha", "mu_c", "Na_over_m", "TmD_over_m", "T_over_m", "xcg"]
_PER_MODE = ["w", "zeta", "tvc_gf", "aero_gf", "slope_ins", "slope_lins", "phi_force"]
_PER_ACC = ["lever", "phi"]  # lever arm, then the shapes of modes 1-3 at the station
N_MODES = 3
NACC_MAX = 8
FILTER_ORDER = 5  # order of the bending filter (notch 2 + lead 1 + low-pass 2): b0..b5, a1..a5
COEFS: list[str] = list(_BASE)
for _k in range(N_MODES):
    COEFS += [f"{n}{_k + 1}" for n in _PER_MODE]
for _s in range(NACC_MAX):
    COEFS += [f"acc_lever{_s}"] + [f"acc_phi{_s}_{_k + 1}" for _k in range(N_MODES)]
COEFS += [f"fb{i}" for i in range(FILTER_ORDER + 1)] + [f"fa{i}" for i in range(1, FILTER_ORDER + 1)]
COEFS += ["Kp", "Kd", "Kz", "Ki"]
# aero-elastic stiffness (s-2) and damping (s-1) matrices, row k = mode k's equation:
# the kernels read mode k, coordinate j at ``COL.aeK11 + N_MODES * k + j`` (0-based k, j)
COEFS += [f"aeK{_k + 1}{_j + 1}" for _k in range(N_MODES) for _j in range(N_MODES)]
COEFS += [f"aeC{_k + 1}{_j + 1}" for _k in range(N_MODES) for _j in range(N_MODES)]
INDEX = {n: i for i, n in enumerate(COEFS)}

# Named column indices for code that cannot look names up (numba kernels read these
# namedtuples as compile-time constants): ``row[COL.V]``, ``row[COL.Kp]``; mode k (0-based)
# quantity q at ``COL.w1 + MODE_STRIDE * k + MODE.q``; accelerometer s at
# ``COL.acc_lever0 + ACC_STRIDE * s + ACC.lever`` and its mode-k shape at ``... + ACC.phi + k``.
COL = namedtuple("CoefficientColumns", COEFS)(*range(len(COEFS)))
MODE_STRIDE = len(_PER_MODE)
MODE = namedtuple("ModeColumns", _PER_MODE)(*range(MODE_STRIDE))
ACC_STRIDE = 1 + N_MODES
ACC = namedtuple("AccColumns", _PER_ACC)(0, 1)


@dataclass(frozen=True)
class Modifiers:
    """Deviations of one simulated case from the pre-flight model (all default to none).

    Parameters
    ----------
    thrust : float, 1
        Thrust multiplier.
    mass : float, 1
        Mass and inertia multiplier.
    cna : float, 1
        Normal-force-slope multiplier (also scales CNaPhi).
    xcp_shift : float, m
        Centre-of-pressure shift.
    freq : tuple of 3 float, 1
        Modal frequency multipliers for modes 1-3.
    zeta : tuple of 3 float or None, 1
        Structural damping ratios replacing the FEM values (None keeps them).
    slope_ins : tuple of 3 float, 1
        Multipliers of the modal slope at the INS.
    shape : tuple of 3 float, 1
        Multipliers of the whole mode shape (all stations) - FEM shape uncertainty.
    aeroelastic : bool
        Include the aero-elastic stiffness and damping of the modes (False: the columns
        ``aeK``/``aeC`` are zero and the model is the one without them).
    cnaphi_scale : float, 1
        Factor on the modal aero-elastic forcing only (the ``aero_gf`` columns, pdyn Sref
        CNaPhi_k, every mode), on top of ``cna``; the aero-elastic stiffness and damping keep
        the prediction's distribution. 1 (default) leaves the table bit-for-bit unchanged.
    freq_ramp : tuple of 2 float or None
        ``(factor_end, t_end)``: modal frequencies (all modes, as a uniform stiffness change
        would) multiplied by ``1 + (factor_end - 1) * clip(t / t_end, 0, 1)``, on top of
        ``freq`` (``factor_end`` 1, ``t_end`` s). None (default): no drift.
    """

    thrust: float = 1.0
    mass: float = 1.0
    cna: float = 1.0
    xcp_shift: float = 0.0
    freq: tuple = (1.0, 1.0, 1.0)
    zeta: tuple | None = None
    slope_ins: tuple = (1.0, 1.0, 1.0)
    shape: tuple = (1.0, 1.0, 1.0)
    aeroelastic: bool = True
    cnaphi_scale: float = 1.0
    freq_ramp: tuple | None = None


_AE_TABLES: dict = {}


def aeroelastic_integrals(mission):
    """Nodes and integrals of the aero-elastic stiffness and damping of the modes.

    ``IK[t, m, k, j] = int Phi_k dCNa/dx Phi'_j dx`` (m-1 kg-1 rad-1) and
    ``IC[t, m, k, j] = int Phi_k dCNa/dx Phi_j dx`` (kg-1 rad-1) on the FEM time nodes and the
    Mach nodes of the normal-force distribution (shapes and distribution are linear
    interpolants between them, as for ``Mission.cna_phi``), trapezoid on the distribution's
    stations.  Memoised per mission object.

    Parameters
    ----------
    mission : postflight.vehicle.mission.Mission
        Gives the FEM mode shapes and slopes and the normal-force distribution ``aero_normal``.

    Returns
    -------
    tuple
        FEM times (s), Mach nodes (1), IK, IC (n_time, n_mach, 3, 3).
    """
    key = id(mission)
    hit = _AE_TABLES.get(key)
    if hit is not None and hit[0] is mission:
        return hit[1]
    ft = mission.fem.time.values.astype(float)
    d = mission.aero_normal
    xa = d.x.values.astype(float)
    dcna = d.dcna_dx.values.astype(float)  # (n_mach, n_x)
    phi = np.stack([mission.mode_shape(t, xa) for t in ft])  # (n_t, n_x, 3)
    dphi = np.stack([mission.mode_slope(t, xa) for t in ft])
    w = dcna[None, :, :, None, None] * phi[:, None, :, :, None]  # (t, m, x, k, 1)
    IK = np.trapezoid(w * dphi[:, None, :, None, :], xa, axis=2)
    IC = np.trapezoid(w * phi[:, None, :, None, :], xa, axis=2)
    out = (ft, d.mach.values.astype(float), IK, IC)
    _AE_TABLES[key] = (mission, out)
    return out


def _bilinear(tn, mn, table, t, mach):
    """``table`` (n_t, n_m, ...) at (t, mach) arrays, bilinear, clamped to the nodes."""
    def idx(grid, v):
        v = np.clip(v, grid[0], grid[-1])
        i = np.clip(np.searchsorted(grid, v, side="right") - 1, 0, len(grid) - 2)
        return i, (v - grid[i]) / (grid[i + 1] - grid[i])
    i, a = idx(tn, np.asarray(t, float))
    j, b = idx(mn, np.asarray(mach, float))
    sh = (slice(None),) + (None,) * (table.ndim - 2)
    a, b = a[sh], b[sh]
    return ((1 - a) * (1 - b) * table[i, j] + a * (1 - b) * table[i + 1, j]
            + (1 - a) * b * table[i, j + 1] + a * b * table[i + 1, j + 1])


def coefficient_table(mission, traj, times, controller, modifiers: Modifiers = Modifiers()):
    """Frozen coefficients of the model at ``times`` (s).

    Parameters
    ----------
    mission : postflight.vehicle.mission.Mission
        Pre-flight model.
    traj : xarray.Dataset
        Trajectory (velocity m/s, mach, dynamic_pressure Pa, pressure Pa, mass kg) on ``time`` s.
    times : array, s
        Rows of the table.
    controller : postflight.vehicle.flight_software.Controller or None
        Gain schedule ``controller.gains(V)`` and bending filter scheduled on the pre-flight
        FEM first-mode frequency; None leaves gains and filter at zero (open loop).
    modifiers : Modifiers
        Case deviations.

    Returns
    -------
    ndarray, shape (len(times), len(COEFS))
    """
    times = np.asarray(times, float)
    tt = traj.time.values
    V = np.maximum(np.interp(times, tt, traj.velocity.values), 1.0)
    mach = np.interp(times, tt, traj.mach.values)
    qbar = np.interp(times, tt, traj.dynamic_pressure.values)
    pamb = np.interp(times, tt, traj.pressure.values)
    mod = modifiers
    T = mission.thrust(times, pamb) * mod.thrust
    m = mission.mass(times) * mod.mass
    inertia = mission.inertia(times) * mod.mass
    xcg = mission.xcg(times)
    xg = mission.gimbal_station
    sref = mission.sref
    cna = mission.cna(mach) * mod.cna
    xcp = mission.xcp(mach) + mod.xcp_shift
    drag = qbar * sref * mission.ca(mach)
    Na = qbar * sref * cna
    out = np.zeros((len(times), len(COEFS)))
    c = lambda name: INDEX[name]  # noqa: E731
    out[:, c("V")] = V
    out[:, c("mu_alpha")] = Na * (xcp - xcg) / inertia
    out[:, c("mu_c")] = T * (xcg - xg) / inertia
    out[:, c("Na_over_m")] = Na / m
    out[:, c("TmD_over_m")] = (T - drag) / m
    out[:, c("T_over_m")] = T / m
    out[:, c("xcg")] = xcg
    freq = mission.modal_frequency(times) * np.asarray(mod.freq)[None, :]
    if mod.freq_ramp is not None:
        f_end, t_ramp = (float(v) for v in mod.freq_ramp)
        if not t_ramp > 0:
            raise ValueError(f"modifiers.freq_ramp={mod.freq_ramp!r}: expected (factor, end time > 0 s)")
        freq = freq * (1.0 + (f_end - 1.0) * np.clip(times / t_ramp, 0.0, 1.0))[:, None]
    zeta = mission.modal_damping() if mod.zeta is None else np.asarray(mod.zeta, float)
    st = mission.stations
    acc = st["acc"]
    if len(acc) > NACC_MAX:
        raise ValueError(f"at most {NACC_MAX} accelerometer stations are supported, got {len(acc)}")
    fem_t, phi_t, slope_t, coarse, cnaphi_c, filt = _fixed_parts(mission, traj, times, controller)
    shape_mult = np.asarray(mod.shape)
    for k in range(3):
        def at(arr, j):
            return np.interp(times, fem_t, arr[:, j, k]) * shape_mult[k]
        out[:, c(f"w{k + 1}")] = 2 * np.pi * freq[:, k]
        out[:, c(f"zeta{k + 1}")] = zeta[k]
        out[:, c(f"tvc_gf{k + 1}")] = T * at(phi_t, 0)
        cnaphi = np.interp(times, coarse, cnaphi_c[:, k]) * mod.cna * shape_mult[k]
        out[:, c(f"aero_gf{k + 1}")] = qbar * sref * cnaphi * mod.cnaphi_scale  # x 1.0 is exact
        out[:, c(f"slope_ins{k + 1}")] = at(slope_t, 1) * mod.slope_ins[k]
        out[:, c(f"slope_lins{k + 1}")] = at(slope_t, 2)
        out[:, c(f"phi_force{k + 1}")] = at(phi_t, 3)
        for s in range(len(acc)):
            out[:, c(f"acc_phi{s}_{k + 1}")] = at(phi_t, 4 + s)
    for s in range(len(acc)):
        out[:, c(f"acc_lever{s}")] = acc[s] - xcg
    if mod.aeroelastic:
        ft_n, mach_n, IK, IC = aeroelastic_integrals(mission)
        sk = shape_mult[:, None] * shape_mult[None, :] * mod.cna
        qs = (qbar * sref)[:, None, None]
        K = -qs * _bilinear(ft_n, mach_n, IK, times, mach) * sk
        C = qs * _bilinear(ft_n, mach_n, IC, times, mach) * sk / V[:, None, None]
        out[:, COL.aeK11:COL.aeK11 + N_MODES * N_MODES] = K.reshape(len(times), -1)
        out[:, COL.aeC11:COL.aeC11 + N_MODES * N_MODES] = C.reshape(len(times), -1)
    if controller is not None:
        kp, kd, kz, ki = controller.gains(V)
        out[:, c("Kp")], out[:, c("Kd")], out[:, c("Kz")], out[:, c("Ki")] = kp, kd, kz, ki
        out[:, COL.fb0:COL.fb0 + FILTER_ORDER + 1] = filt[0]
        out[:, COL.fa1:COL.fa1 + FILTER_ORDER] = filt[1]
    return out


#: Parts of :func:`coefficient_table` that no case modifier changes, per (mission, trajectory, times,
#: controller): an analysis builds hundreds of tables on the same four (every ensemble member has its
#: own modifiers). Entries hold their objects and are matched by identity; the oldest goes first.
_FIXED_CACHE: list = []
_FIXED_CACHE_SIZE = 8


def _fixed_parts(mission, traj, times, controller):
    """Mode geometry at the FEM times, CNaPhi on a 1 s grid and the bending-filter rows at ``times``.

    Returns
    -------
    tuple
        ``fem_t`` (s), ``phi_t`` and ``slope_t`` (FEM time, station, mode) at the gimbal, INS, LINS,
        force station and accelerometers (kg-1/2, kg-1/2 m-1), ``coarse`` (s), ``cnaphi_c``
        (coarse time, mode; kg-1/2 rad-1), and the filter's (b, a[1:]) rows at ``times`` (None
        without a controller).  The arrays are shared between calls: read them, never write.
    """
    key = times.tobytes()
    for entry in _FIXED_CACHE:
        if entry[0] is mission and entry[1] is traj and entry[2] is controller and entry[3] == key:
            return entry[4]
    st = mission.stations
    tt = traj.time.values
    # geometry of the modes, evaluated on a coarse time grid then interpolated (they vary slowly)
    fem_t = mission.fem.time.values
    xs = np.concatenate([[mission.gimbal_station, st["ins"], st["lins"], force_station(mission)], st["acc"]])
    phi_t = np.stack([mission.mode_shape(tk, xs) for tk in fem_t])  # (nt, nx, 3)
    slope_t = np.stack([mission.mode_slope(tk, xs) for tk in fem_t])
    # the aero-elastic integral depends on Mach and time: evaluate row by row on a coarse grid
    coarse = np.unique(np.concatenate([np.arange(times[0], times[-1] + 1.0, 1.0), [times[-1]]]))
    mach_c = np.interp(coarse, tt, traj.mach.values)
    cnaphi_c = np.stack([mission.cna_phi(tk, mk) for tk, mk in zip(coarse, mach_c)])
    filt = None
    if controller is not None:
        f1_fem = mission.modal_frequency(times)[:, 0]  # the controller knows the FEM only
        grid = np.round(f1_fem, 2)  # filter scheduled on a 0.01 Hz grid of the FEM f1
        fb = np.empty((len(times), FILTER_ORDER + 1))
        fa = np.empty((len(times), FILTER_ORDER))
        cache = {}
        for i, f1 in enumerate(grid):
            if f1 not in cache:
                cache[f1] = controller.filter_coefficients(f1)
            b, a = cache[f1]
            fb[i], fa[i] = b, a[1:]
        filt = (fb, fa)
    parts = (fem_t, phi_t, slope_t, coarse, cnaphi_c, filt)
    _FIXED_CACHE.append((mission, traj, controller, key, parts))
    del _FIXED_CACHE[:-_FIXED_CACHE_SIZE]
    return parts


def cna_phi_vs_time(mission, traj, times=None):
    """CNaPhi_k (kg-1/2 rad-1) along the trajectory, shape (len(times), 3) - the paper's Figure 7."""
    if times is None:
        times = traj.time.values
    mach = np.interp(times, traj.time.values, traj.mach.values)
    return np.stack([mission.cna_phi(t, mk) for t, mk in zip(times, mach)])
