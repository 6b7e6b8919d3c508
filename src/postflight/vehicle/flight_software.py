"""The digital TVC controller: PD on attitude + PI on drift, velocity-scheduled gains, bending filter.

The controller runs at 25 Hz: sample (after the anti-aliasing filter), compute, output after
one computation period, zero-order hold.  The on-board rate is a filtered difference of the
INS attitude (:func:`estimator_step`).  The first bending mode is phase-stabilised by
the shaping filter on the attitude channel; the upper modes (which alias about 12.5 Hz) are
gain-stabilised by the low-pass parts of the chain.

Linear frozen-time models for design and stability analysis are built with python-control.
The same law in the time domain, one 25 Hz step at a time, is :func:`tvc_step` (numba), which
the simulator calls; its rate estimator (:func:`estimator_step`) and the anti-aliasing filter
in state form (:func:`antialias_accel`) stand next to their frequency-domain forms
(:meth:`Controller.estimator`, :meth:`Controller.antialias`, :func:`controller_tf`), and the
tests drive both with sinusoids to show that they agree.
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass, field

import numba as nb
import numpy as np
import scipy.signal as sig

from . import dynamics as _dynamics
from .dynamics import COL, FILTER_ORDER, INDEX
from .numba_cache import depend_on

__all__ = [
    "BendingFilter",
    "Controller",
    "design_gains",
    "design_targets",
    "plant_ss",
    "controller_tf",
    "open_loop",
    "closed_loop_modes",
    "rate_to_command",
    "DEFAULT_FILTER",
    "build_controller",
    "flight_software",
    "estimator_step",
    "antialias_accel",
    "law_row",
    "tvc_step",
    "TVC_STATE",
    "TVC_NSTATE",
]

SQRT2 = 1.4142135623730951  # sqrt(2): damping term of the 2nd-order Butterworth anti-aliasing filter


@dataclass(frozen=True)
class BendingFilter:
    """Shaping filter on the attitude channel: notch x lead x 2nd-order low-pass (order 5).

    The first bending mode is phase-stabilised: a wide, shallow notch centred on the
    *pre-flight* FEM first-mode frequency f1(t) sets the modal loop gain (its phase, opposite
    on either side of f1, keeps the modal loop on the damping side over the foreseen frequency
    scatter) and a lead section (s/wz + 1)/(s/wp + 1) sets the modal loop phase.  The
    corners follow f1(t) (the controller knows nothing else).  The low-pass gain-stabilises
    the upper modes.

    Parameters
    ----------
    f_lowpass : float, Hz
        Low-pass natural frequency.
    zeta_lowpass : float, 1
        Low-pass damping ratio.
    zero_ratio, pole_ratio : float, 1
        Lead corners relative to f1.
    notch_zeta_num, notch_zeta_den : float, 1
        Notch (s^2 + 2 zn w1 s + w1^2)/(s^2 + 2 zd w1 s + w1^2); depth zn/zd at f1.
    """

    f_lowpass: float = 20.0
    zeta_lowpass: float = 0.7
    zero_ratio: float = 0.5
    pole_ratio: float = 4.0
    notch_zeta_num: float = 0.1
    notch_zeta_den: float = 0.5

    ORDER = FILTER_ORDER  # the coefficient table's layout (postflight.vehicle.dynamics.FILTER_ORDER)

    def continuous(self, f1: float) -> ct.TransferFunction:
        """Continuous prototype H(s) at FEM first-mode frequency ``f1`` (Hz).

        Parameters
        ----------
        f1 : float, Hz
            FEM first-mode frequency the notch and lead corners follow.

        Returns
        -------
        control.TransferFunction
            H(s), 1 (rad/rad).
        """
        import control as ct

        return ct.tf(*self._polynomials(f1))

    def _polynomials(self, f1: float):
        """Numerator and denominator of :meth:`continuous` in powers of s: low-pass x lead-lag x notch.

        The products of the three sections' polynomials, the same numbers as python-control's
        transfer-function product (checked over f1 = 2-20 Hz), without importing it in the
        processes that only simulate.
        """
        wl = 2 * np.pi * self.f_lowpass
        w1 = 2 * np.pi * f1
        wz, wp = self.zero_ratio * w1, self.pole_ratio * w1
        num = np.polymul(np.polymul([wl**2], [1 / wz, 1]), [1, 2 * self.notch_zeta_num * w1, w1**2])
        den = np.polymul(np.polymul([1, 2 * self.zeta_lowpass * wl, wl**2], [1 / wp, 1]),
                         [1, 2 * self.notch_zeta_den * w1, w1**2])
        return num, den

    def discrete(self, f1: float, dt: float):
        """Discrete (b, a), bilinear transform, normalised so a[0] = 1 (order 5).

        Parameters
        ----------
        f1 : float, Hz
            FEM first-mode frequency (see :meth:`continuous`).
        dt : float, s
            Sample period.

        Returns
        -------
        b, a : ndarray
            Numerator and denominator in powers of z^-1, ``ORDER + 1`` coefficients each.
        """
        num, den = self._polynomials(f1)
        b, a = sig.bilinear(num, den, fs=1.0 / dt)
        b = np.concatenate([np.zeros(self.ORDER + 1 - len(b)), b])
        return b / a[0], a / a[0]


DEFAULT_FILTER = BendingFilter()


@dataclass
class Controller:
    """Parameters of the digital TVC law (one instance serves both planes).

    Parameters
    ----------
    dt : float, s
        Sample period (0.04 s at 25 Hz).
    schedule_v : array, m/s
        Velocity breakpoints of the gain schedule.
    kp, kd : arrays, rad/rad and s
        Attitude and rate gains at the breakpoints.
    kz, ki : arrays, rad s/m and rad/m
        Drift-velocity proportional and integral gains.
    bending : BendingFilter
        Shaping filter.
    rate_cutoff : float, Hz
        On-board rate estimator low-pass cut-off.
    aa_cutoff : float, Hz
        Anti-aliasing filter cut-off (2nd-order Butterworth).
    avionics_delay : float, s
        Pure delay of the avionics chain between command and actuator.
    """

    dt: float
    schedule_v: np.ndarray
    kp: np.ndarray
    kd: np.ndarray
    kz: np.ndarray
    ki: np.ndarray
    bending: BendingFilter = field(default_factory=BendingFilter)
    rate_cutoff: float = 2.0
    aa_cutoff: float = 8.0
    avionics_delay: float = 0.005
    # bending-filter designs by FEM f1 (Hz): a pure function of (bending, dt, f1), filled on use
    _filter_cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def gains(self, velocity):
        """Scheduled gains ``(Kp, Kd, Kz, Ki)`` at ``velocity`` (m/s).

        Parameters
        ----------
        velocity : float or array_like, m/s
            Vehicle velocity; linear interpolation in :attr:`schedule_v`, held beyond its ends.

        Returns
        -------
        Kp, Kd, Kz, Ki : ndarray
            rad/rad, s, rad s/m and rad/m, shape of ``velocity``.
        """
        v = np.asarray(velocity, float)
        f = lambda y: np.interp(v, self.schedule_v, y)  # noqa: E731
        return f(self.kp), f(self.kd), f(self.kz), f(self.ki)

    @property
    def estimator_pole(self) -> float:
        """Pole a of the discrete rate estimator w_k = a w_{k-1} + (1-a)(y_k - y_{k-1})/dt."""
        return float(np.exp(-2 * np.pi * self.rate_cutoff * self.dt))

    def estimator(self, zi):
        """Rate estimator E as a function of ``zi`` = z^-1: estimated rate w = E y.

        ``zi`` is an array (``exp(-j 2 pi f dt)``, giving the response in 1/s per rad/rad) or a
        python-control transfer function ``z**-1`` (giving E(z)) of the law
        ``w_k = a w_{k-1} + (1 - a) (y_k - y_{k-1}) / dt`` with ``a`` = :attr:`estimator_pole`
        that :func:`estimator_step` computes in the time domain.

        Parameters
        ----------
        zi : array_like, complex, or control.TransferFunction
            z^-1: ``exp(-j 2 pi f dt)`` values (1) or the discrete transfer function ``z**-1``.

        Returns
        -------
        ndarray or control.TransferFunction, 1/s
            E, estimated rate per attitude (rad/s per rad).
        """
        a = self.estimator_pole
        return (1 - a) / self.dt * (1 - zi) / (1 - a * zi)

    def antialias(self, s):
        """Anti-aliasing filter (2nd-order Butterworth at :attr:`aa_cutoff`) as a function of ``s``.

        ``s`` is an array (``j 2 pi f``, giving the complex response, 1) or a python-control
        ``s``; :func:`antialias_accel` is the same filter in state form.

        Parameters
        ----------
        s : array_like, complex, rad/s, or control.TransferFunction
            Laplace variable: ``j 2 pi f`` values or python-control's ``s``.

        Returns
        -------
        ndarray or control.TransferFunction, 1
        """
        wa = self.antialias_wn
        return wa ** 2 / (s ** 2 + SQRT2 * wa * s + wa ** 2)

    @property
    def antialias_wn(self) -> float:
        """Natural frequency (rad/s) of the anti-aliasing filter."""
        return 2 * np.pi * self.aa_cutoff

    def filter_coefficients(self, f1):
        """Discrete bending-filter (b, a) at FEM first-mode frequency ``f1`` (Hz).

        Memoised per controller (the design is a pure function of ``f1``); copies are returned.

        Parameters
        ----------
        f1 : float, Hz
            FEM first-mode frequency.

        Returns
        -------
        b, a : ndarray
            As :meth:`BendingFilter.discrete` at :attr:`dt`.
        """
        key = float(f1)
        if key not in self._filter_cache:
            self._filter_cache[key] = self.bending.discrete(key, self.dt)
        b, a = self._filter_cache[key]
        return b.copy(), a.copy()


# ------------------------------------------------------------------ the law in the time domain
# What the simulator runs (numba, compiled once and cached).  Each kernel is the time-domain
# form of the frequency-domain definition above; tests/unit/test_control.py drives them with
# sinusoids and compares the steady state with Controller.estimator / antialias / controller_tf.

@nb.njit(cache=True)
def estimator_step(a, dt, w_prev, y, y_prev):
    """One step of the on-board rate estimator ``w_k = a w_{k-1} + (1 - a) (y_k - y_{k-1}) / dt``.

    Parameters
    ----------
    a : float, 1
        Estimator pole (:attr:`Controller.estimator_pole`).
    dt : float, s
        Sample period.
    w_prev : float, rad/s
        Previous estimate.
    y, y_prev : float, rad
        Current and previous attitude samples.

    Returns
    -------
    float, rad/s
        The new estimate (frequency-domain form: :meth:`Controller.estimator`).
    """
    return a * w_prev + (1.0 - a) * (y - y_prev) / dt


@nb.njit(cache=True)
def antialias_accel(wa, u, x, xdot):
    """Second derivative of the anti-aliasing filter output, state form of :meth:`Controller.antialias`.

    ``x'' = wa^2 (u - x) - sqrt(2) wa x'`` (2nd-order Butterworth).

    Parameters
    ----------
    wa : float, rad/s
        Natural frequency (:attr:`Controller.antialias_wn`).
    u : float, rad
        Filter input (INS attitude).
    x : float, rad
        Filter output.
    xdot : float, rad/s
        Its derivative.

    Returns
    -------
    float, rad/s^2
    """
    return wa * wa * (u - x) - SQRT2 * wa * xdot


# State of the TVC law per plane (float array of TVC_NSTATE): previous attitude sample (rad),
# estimated rate (rad/s), drift-velocity integral (m), command computed at the last step and
# not yet sent (rad), then the bending filter's FILTER_ORDER direct-form-II-transposed states.
TVC_STATE = namedtuple("TvcState", ["y_prev", "rate", "integral", "pending", "filter0"])(0, 1, 2, 3, 4)
TVC_NSTATE = TVC_STATE.filter0 + FILTER_ORDER


@nb.njit(cache=True)
def tvc_step(y, drift, row, est_a, dt, max_def, first, state):
    """One 25 Hz step of the digital TVC law (both frequency-domain forms: :func:`controller_tf`).

    PD on the attitude through the bending filter, PI on the drift velocity, command limited
    to the maximum deflection and sent one computation period later:
    ``v = Kp y + Kd w`` with ``w`` from :func:`estimator_step`; ``u_k = H_f(z) v + Kz zdot + Ki I``
    with ``I_k = I_{k-1} + zdot_k dt``; the command out at step k is ``u_{k-1}``.

    Parameters
    ----------
    y : float, rad
        Measured attitude (AA-filtered INS attitude as sampled, noise and quantisation included).
    drift : float, m/s
        Drift velocity.
    row : array, float
        Coefficient-table row (:func:`postflight.vehicle.dynamics.coefficient_table`): the
        scheduled gains ``Kp, Kd, Kz, Ki`` and the bending filter ``fb0..``, ``fa1..``.
    est_a : float, 1
        Rate-estimator pole.
    dt : float, s
        Sample period.
    max_def : float, rad
        Command limit.
    first : bool
        First sample: the estimator starts from ``y`` (no step from zero).
    state : array, float (TVC_NSTATE,)
        Law state (layout :data:`TVC_STATE`), updated in place.

    Returns
    -------
    float, rad
        The command sent now (computed at the previous step); the command just computed is
        ``state[TVC_STATE.pending]`` and the rate estimate ``state[TVC_STATE.rate]``.
    """
    sent = state[TVC_STATE.pending]
    if first:
        state[TVC_STATE.y_prev] = y
    rate = estimator_step(est_a, dt, state[TVC_STATE.rate], y, state[TVC_STATE.y_prev])
    state[TVC_STATE.rate] = rate
    state[TVC_STATE.y_prev] = y
    v = row[COL.Kp] * y + row[COL.Kd] * rate
    # bending filter, direct form II transposed (a0 = 1)
    z0 = TVC_STATE.filter0
    n = FILTER_ORDER
    yf = row[COL.fb0] * v + state[z0]
    for m in range(n - 1):
        state[z0 + m] = row[COL.fb0 + m + 1] * v + state[z0 + m + 1] - row[COL.fa1 + m] * yf
    state[z0 + n - 1] = row[COL.fb0 + n] * v - row[COL.fa1 + n - 1] * yf
    state[TVC_STATE.integral] += drift * dt
    cmd = yf + row[COL.Kz] * drift + row[COL.Ki] * state[TVC_STATE.integral]
    if cmd > max_def:
        cmd = max_def
    elif cmd < -max_def:
        cmd = -max_def
    state[TVC_STATE.pending] = cmd
    return sent


depend_on((_dynamics,), tvc_step)  # it reads the coefficient table's column indices


def law_row(controller: Controller, velocity: float, f1_fem: float) -> np.ndarray:
    """The parameters :func:`tvc_step` reads, as one row: scheduled gains and bending filter.

    What the on-board software holds at one instant: the gains scheduled on the navigation
    ``velocity`` and the bending filter scheduled on the FEM first-mode frequency ``f1_fem``
    (on the 0.01 Hz grid the analysis model uses). For a caller that runs the flight software
    without the analysis model's coefficient table (e.g. an independent flight plant); the other
    columns of the row are zero.

    Parameters
    ----------
    controller : Controller
        The flight software's parameters (:func:`flight_software`).
    velocity : float, m/s
        Navigation velocity.
    f1_fem : float, Hz
        FEM first-mode frequency the filter is scheduled on.

    Returns
    -------
    ndarray, float (number of coefficient-table columns,)
        ``row[COL.Kp]``, ``row[COL.Kd]``, ``row[COL.Kz]``, ``row[COL.Ki]`` and the filter
        ``fb0..``, ``fa1..`` filled.
    """
    row = np.zeros(len(INDEX))
    kp, kd, kz, ki = controller.gains(float(velocity))
    row[COL.Kp], row[COL.Kd], row[COL.Kz], row[COL.Ki] = kp, kd, kz, ki
    b, a = controller.filter_coefficients(round(float(f1_fem), 2))
    row[COL.fb0:COL.fb0 + FILTER_ORDER + 1] = b
    row[COL.fa1:COL.fa1 + FILTER_ORDER] = a[1:]
    return row

def design_gains(row, *, f_rigid, zeta_rigid, drift_ratio):
    """PD + PI gains placing the rigid loop at ``f_rigid`` (Hz) with damping ``zeta_rigid``.

    From theta'' = mu_a theta - mu_c beta with beta = Kp theta + Kd theta':
    Kp = (w^2 + mu_a) / mu_c, Kd = 2 zeta w / mu_c.  The drift loop gains are a fraction
    ``drift_ratio`` of the attitude loop, converted by the velocity (Kz = ratio Kp / V).

    Parameters
    ----------
    row : array, float
        One row of :func:`postflight.vehicle.dynamics.coefficient_table` (``mu_alpha``, 1/s^2,
        ``mu_c``, 1/s^2, ``V``, m/s are read).
    f_rigid : float, Hz
        Rigid closed-loop design frequency.
    zeta_rigid : float, 1
        Rigid closed-loop design damping.
    drift_ratio : float, 1
        Drift-loop gain relative to the attitude loop.

    Returns
    -------
    kp, kd, kz, ki : float
        rad/rad, s, rad s/m and rad/m.
    """
    w = 2 * np.pi * f_rigid
    mu_a = row[INDEX["mu_alpha"]]
    mu_c = row[INDEX["mu_c"]]
    V = row[INDEX["V"]]
    mu_c = max(mu_c, 0.05)  # after burnout the schedule holds its last meaningful gains
    kp = (w**2 + max(mu_a, 0.0)) / mu_c
    kd = 2 * zeta_rigid * w / mu_c
    kz = drift_ratio * kp / max(V, 50.0) * 0.3
    ki = kz * 0.05
    return kp, kd, kz, ki


def _delay_ss(tau: float, order: int = 3):
    import control as ct

    if tau <= 0:
        return ct.ss([], [], [], [[1.0]])
    num, den = ct.pade(tau, order)
    return ct.ss(ct.tf(num, den))


def plant_ss(row, *, actuator_wn, actuator_zeta, aa_cutoff, delay=0.0, n_modes=3, ins_slope=None):
    """Continuous frozen plant: input actuator command (rad), outputs [AA-filtered INS attitude (rad), drift velocity (m/s)].

    Parameters
    ----------
    row : array
        One row of :func:`postflight.vehicle.dynamics.coefficient_table`.
    actuator_wn : float, rad/s
    actuator_zeta : float, 1
    aa_cutoff : float, Hz
    delay : float, s
        Pure delay on the actuator command (Pade, order 3).
    n_modes : int
        Number of bending modes in the model (the first ``n_modes`` of the row).
    ins_slope : sequence of float, rad/(m kg1/2), optional
        Modal slopes at the INS, one per mode, replacing the row's ``slope_ins{k}``; None: the row's.

    Returns
    -------
    control.StateSpace
        Continuous, one input, two outputs.
    """
    import control as ct

    c = lambda n: row[INDEX[n]]  # noqa: E731
    V = c("V")
    nm = n_modes
    n = 3 + 2 * nm + 2 + 2
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    # states: theta, thetadot, zdot, (q, qdot)*nm, xm, xmdot, aa, aadot
    ith, ithd, izd = 0, 1, 2
    iq = [3 + 2 * k for k in range(nm)]
    ixm = 3 + 2 * nm
    iaa = ixm + 2
    # alpha = theta - zdot/V
    A[ith, ithd] = 1.0
    A[ithd, ith] = c("mu_alpha")
    A[ithd, izd] = -c("mu_alpha") / V
    A[ithd, ixm] = -c("mu_c")
    A[izd, ith] = c("TmD_over_m") + c("Na_over_m")
    A[izd, izd] = -c("Na_over_m") / V
    A[izd, ixm] = c("T_over_m")
    for k in range(nm):
        w, z = c(f"w{k + 1}"), c(f"zeta{k + 1}")
        A[iq[k], iq[k] + 1] = 1.0
        A[iq[k] + 1, iq[k]] = -(w**2)
        A[iq[k] + 1, iq[k] + 1] = -2 * z * w
        A[iq[k] + 1, ixm] = c(f"tvc_gf{k + 1}")
        A[iq[k] + 1, ith] = c(f"aero_gf{k + 1}")
        A[iq[k] + 1, izd] = -c(f"aero_gf{k + 1}") / V
        for j in range(nm):  # aero-elastic stiffness and damping (dynamics.py)
            A[iq[k] + 1, iq[j]] -= c(f"aeK{k + 1}{j + 1}")
            A[iq[k] + 1, iq[j] + 1] -= c(f"aeC{k + 1}{j + 1}")
    wa = actuator_wn
    A[ixm, ixm + 1] = 1.0
    A[ixm + 1, ixm] = -(wa**2)
    A[ixm + 1, ixm + 1] = -2 * actuator_zeta * wa
    B[ixm + 1, 0] = wa**2
    # INS attitude = theta + sum slope_k q_k -> AA filter: the linear coefficients of its state
    # form (antialias_accel is linear in (u, x, xdot): evaluate it on unit vectors)
    wf = 2 * np.pi * aa_cutoff
    g_u, g_x, g_xd = (float(antialias_accel(wf, *e)) for e in np.eye(3))
    A[iaa, iaa + 1] = 1.0
    A[iaa + 1, iaa] = g_x
    A[iaa + 1, iaa + 1] = g_xd
    A[iaa + 1, ith] += g_u
    for k in range(nm):
        s = c(f"slope_ins{k + 1}") if ins_slope is None else ins_slope[k]
        A[iaa + 1, iq[k]] += g_u * s
    C = np.zeros((2, n))
    C[0, iaa] = 1.0
    C[1, izd] = 1.0
    P = ct.ss(A, B, C, np.zeros((2, 1)))
    if delay > 0:
        P = P * _delay_ss(delay)
    return P


def controller_tf(ctrl: Controller, row, extra_samples: int = 0):
    """Discrete controller C(z): inputs [attitude (rad), drift velocity (m/s)], output command (rad).

    Includes the rate estimator, the bending filter, the drift PI and one computation delay
    (plus ``extra_samples`` whole-sample delays).

    Parameters
    ----------
    ctrl : Controller
        The TVC law (sample period, rate estimator).
    row : array, float
        One row of :func:`postflight.vehicle.dynamics.coefficient_table` (scheduled gains and
        bending-filter coefficients).
    extra_samples : int
        Whole controller samples of delay added to the computation delay.

    Returns
    -------
    control.StateSpace
        Discrete, sample period ``ctrl.dt``, two inputs, one output.
    """
    import control as ct

    dt = ctrl.dt
    kp, kd, kz, ki = row[COL.Kp], row[COL.Kd], row[COL.Kz], row[COL.Ki]
    z = ct.tf([1, 0], [1], dt)
    est = ctrl.estimator(z**-1)
    n = FILTER_ORDER
    b = row[COL.fb0:COL.fb0 + n + 1]
    af = np.concatenate([[1.0], row[COL.fa1:COL.fa1 + n]])
    hf = ct.tf(b, af, dt)
    att = hf * (kp + kd * est)
    drift = kz + ki * dt / (1 - z**-1)  # I_k = I_{k-1} + zdot_k dt, as tvc_step sums it
    delay = z ** -(1 + extra_samples)
    att = ct.ss(ct.minreal(att * delay, verbose=False))
    drift = ct.ss(ct.minreal(drift * delay, verbose=False))
    # two-input, one-output state space without slycot: block-diagonal states, summed outputs
    A = _blkdiag(att.A, drift.A)
    B = _blkdiag(att.B, drift.B)
    C = np.hstack([att.C, drift.C])
    D = np.hstack([att.D, drift.D])
    return ct.ss(A, B, C, D, dt)


def _blkdiag(a, b):
    out = np.zeros((a.shape[0] + b.shape[0], a.shape[1] + b.shape[1]))
    out[: a.shape[0], : a.shape[1]] = a
    out[a.shape[0]:, a.shape[1]:] = b
    return out


def open_loop(ctrl: Controller, row, *, actuator_wn, actuator_zeta, extra_delay=0.0, ins_slope=None):
    """Discrete loop transfer L(z), broken at the actuator input, for negative-feedback margins.

    The continuous plant (actuator, rigid body, modes, INS, AA filter and the fractional
    part of the pure delay, Pade) is discretised with a zero-order hold at the controller
    rate; whole samples of delay are exact z^-1 factors.

    Parameters
    ----------
    ctrl : Controller
        The TVC law.
    row : array, float
        One row of :func:`postflight.vehicle.dynamics.coefficient_table`.
    actuator_wn : float, rad/s
        Actuator natural frequency.
    actuator_zeta : float, 1
        Actuator damping ratio.
    extra_delay : float, s
        Pure delay added to ``ctrl.avionics_delay``.
    ins_slope : sequence of float, rad/(m kg1/2), optional
        Modal slopes at the INS (see :func:`plant_ss`); None: the row's.

    Returns
    -------
    L : control.StateSpace
        Discrete loop transfer, for negative feedback.
    Pd : control.StateSpace
        ZOH-discretised plant.
    C : control.StateSpace
        Discrete controller (:func:`controller_tf`).
    """
    import control as ct

    tau = ctrl.avionics_delay + extra_delay
    n_whole = int(np.floor(tau / ctrl.dt + 1e-9))
    frac = tau - n_whole * ctrl.dt
    P = plant_ss(row, actuator_wn=actuator_wn, actuator_zeta=actuator_zeta,
                 aa_cutoff=ctrl.aa_cutoff, delay=frac, ins_slope=ins_slope)
    Pd = ct.c2d(P, ctrl.dt, method="zoh")
    C = controller_tf(ctrl, row, extra_samples=n_whole)
    # u_out = C P u_in; closing u_in = u_out is positive feedback of CP = negative feedback of -CP
    L = -ct.series(Pd, C)
    return L, Pd, C


def closed_loop_modes(L):
    """Closed-loop poles of 1/(1+L) as continuous-equivalent frequency (Hz) and damping (1).

    Parameters
    ----------
    L : control.StateSpace, discrete
        Loop transfer for negative feedback.

    Returns
    -------
    frequency : ndarray, Hz
    damping : ndarray, 1
    s : ndarray, complex, rad/s
        Continuous-equivalent poles ``log(z) / dt`` with positive imaginary part.
    """
    import control as ct

    cl = ct.feedback(L, 1, sign=-1)
    zp = np.asarray(cl.poles())
    s = np.log(zp.astype(complex)) / L.dt
    s = s[np.imag(s) > 1e-6]
    wn = np.abs(s)
    return wn / (2 * np.pi), -np.real(s) / wn, s


def design_targets(mission, velocity=None):
    """Design targets of the rigid loop, ``control.rigid_frequency`` (Hz) and ``control.rigid_damping`` (1).

    Each is a scalar (the same target at every breakpoint) or a list with one value per
    ``control.schedule_velocities`` breakpoint.

    Parameters
    ----------
    mission : postflight.vehicle.mission.Mission
    velocity : float or array, m/s, optional
        None: the targets at the breakpoints; otherwise interpolated (linearly, clamped) at
        ``velocity``.

    Returns
    -------
    tuple of ndarray
        Frequency targets (Hz) and damping targets (1).
    """
    vs = np.atleast_1d(mission.q("control", "schedule_velocities")).astype(float)
    out = []
    for key in ("rigid_frequency", "rigid_damping"):
        v = np.atleast_1d(mission.q("control", key)).astype(float)
        if v.size not in (1, vs.size):
            from ..errors import MissionError

            raise MissionError(f"{mission.path}: key control.{key}: expected a scalar or {vs.size} values (one per "
                               f"control.schedule_velocities breakpoint), got {v.size}")
        v = np.broadcast_to(v, vs.shape)
        out.append(v.copy() if velocity is None else np.interp(velocity, vs, v))
    return out[0], out[1]


def build_controller(mission, trajectory, *, bending: BendingFilter | None = None) -> Controller:
    """The flight software's TVC law for ``mission``, scheduled along the pre-flight ``trajectory``.

    Gains follow :func:`design_gains` at each velocity breakpoint of
    ``control.schedule_velocities`` (frozen coefficients at the time the pre-flight trajectory
    passes that velocity); the bending filter is ``control.bending_filter`` =
    [f_lowpass Hz, zeta_lowpass, zero_ratio, pole_ratio, notch_zeta_num, notch_zeta_den]
    (see :class:`BendingFilter`).

    Parameters
    ----------
    mission : postflight.vehicle.mission.Mission
    trajectory : xarray.Dataset
        Pre-flight trajectory (``time``, s, ``velocity``, m/s).
    bending : BendingFilter, optional
        Shaping filter; None: the mission's ``control.bending_filter``.

    Returns
    -------
    Controller

    Raises
    ------
    postflight.errors.MissionError
        ``control.bending_filter`` does not have 6 values.
    """
    from .dynamics import coefficient_table

    cq = lambda k: mission.q("control", k)  # noqa: E731
    dt = 1.0 / cq("sample_rate")
    vs = np.atleast_1d(cq("schedule_velocities")).astype(float)
    tt, vv = trajectory.time.values, trajectory.velocity.values
    imax = int(np.argmax(vv))
    tv = np.interp(vs, vv[: imax + 1], tt[: imax + 1])
    rows = coefficient_table(mission, trajectory, tv, None)
    f_r, z_r = design_targets(mission)
    g = np.array([design_gains(r, f_rigid=fk, zeta_rigid=zk, drift_ratio=cq("drift_gain"))
                  for r, fk, zk in zip(rows, f_r, z_r)])
    if bending is None:
        bf = np.atleast_1d(mission.spec["control"]["bending_filter"]["value"]).astype(float)
        if bf.size != 6:
            from ..errors import MissionError

            raise MissionError(f"{mission.path}: key control.bending_filter: expected [f_lowpass, zeta_lowpass, "
                               f"zero_ratio, pole_ratio, notch_zeta_num, notch_zeta_den], got {bf.tolist()}")
        bending = BendingFilter(*bf)
    return Controller(
        dt=dt, schedule_v=vs, kp=g[:, 0], kd=g[:, 1], kz=g[:, 2], ki=g[:, 3], bending=bending,
        rate_cutoff=mission.spec["sensors"]["rate_estimator_cutoff"]["value"],
        aa_cutoff=mission.spec["sensors"]["antialias_cutoff"]["value"],
        avionics_delay=cq("avionics_delay"),
    )


def flight_software(mission) -> Controller:
    """The TVC law as flown: gains scheduled on the pre-flight trajectory (model atmosphere, no sounding).

    Both the synthetic truth and every analysis simulation use this, so the analysts know
    the flight software exactly, as they would in reality. A mission that gives its own law in
    ``control.flight_software`` (a file or a plugin, :mod:`postflight.vehicle.flight_software_io`)
    flies that one instead of the designed one.

    Parameters
    ----------
    mission : postflight.vehicle.mission.Mission

    Returns
    -------
    Controller
    """
    from .atmosphere import Atmosphere
    from .flight_software_io import given_flight_software
    from .trajectory import compute_trajectory

    given = given_flight_software(mission)
    if given is not None:
        return given

    pre = compute_trajectory(mission, Atmosphere(mission.spec["atmosphere"]["model"]))
    return build_controller(mission, pre)


def rate_to_command(controller, velocity, f_fem, f, *, delay_samples=0):
    """Controller transfer from the on-board estimated rate to the TVC command at ``f``.

    The flight software computes ``u = H_f(z) (Kp y + Kd w)`` with ``w = E(z) y`` the rate
    estimate, so ``u / w = H_f(z) (Kp / E(z) + Kd) z^-d``, with the gains at ``velocity``
    and the bending filter scheduled on the FEM first-mode frequency ``f_fem``.

    Parameters
    ----------
    controller : postflight.vehicle.flight_software.Controller
        The flight software (:func:`postflight.vehicle.flight_software.flight_software`).
    velocity, f_fem, f : array_like, m/s, Hz, Hz
        Navigation velocity, FEM first-mode frequency and the analysis frequency, one
        value per window.
    delay_samples : int
        Whole controller samples between the recorded rate and the recorded command
        (0: the telemetry records the command when computed).

    Returns
    -------
    ndarray, complex, degree/(degree/s) = s
        ``u / w`` at each ``f``.
    """
    velocity, f_fem, f = (np.atleast_1d(np.asarray(a, float)) for a in (velocity, f_fem, f))
    dt = controller.dt
    out = np.empty(f.shape, complex)
    for i, (v, ff, fr) in enumerate(zip(velocity, f_fem, f)):
        kp, kd, _, _ = (float(g) for g in controller.gains(v))
        b, af = controller.filter_coefficients(ff)
        z = np.exp(2j * np.pi * fr * dt)
        zi = 1 / z
        hf = np.polyval(b[::-1], zi) / np.polyval(af[::-1], zi)
        est = controller.estimator(zi)
        out[i] = hf * (kp / est + kd) * zi ** int(delay_samples)
    return out
