"""One feature set for any flight-like dataset: the flight, a reconstruction, a hypothesis simulation.

A dataset is first put in a common *view* (:func:`flight_view` for level-1 data,
:func:`simulation_views` for simulator output): per plane, the on-board estimated rate,
commanded TVC and attitude error at 25 Hz, the LINS rate and the accelerometers at a common
analysis rate.  :func:`compute_features` then computes the same quantities from every view.

Features (per plane, pitch and yaw):

``a4_est``, ``a4_lins``
    First-mode band envelope level (deg/s): the 98th percentile over the analysis window
    (the mission's ``diagnosis.feature_window``) of
    the envelope of the rate band-passed around the mode's own frequency track.  This is
    the quantity to explain.
``corr_time``
    Envelope correlation time (s): bursts a few seconds long versus a smooth hump.
``a4_centroid``
    Time centroid (s) of the estimated-rate envelope energy over the analysis window: *when* the
    mode is excited.  A wind forcing follows ``pdyn/Vrel`` (peak near 30 s on VEGA); a loop
    instability (delay, frequency, slope) or a limit cycle grows or stays through the flight.
``a4_burstiness``
    Peak-to-median ratio of that envelope (98th over 50th percentile): bursts (a random forcing
    of varying level) versus a steady oscillation.
``ins_lins_ratio``
    Median of the estimated-rate / LINS envelope ratio where the mode is above the noise.
``f1_ratio``, ``zeta1``
    Identified closed-loop first-mode frequency over the FEM prediction, and damping (SSI-COV
    on the accelerometers in sliding windows, median over windows).
``rigid_tvc_tail``, ``rigid_att_tail``
    Rigid-band (0.1-0.8 Hz) RMS of the TVC command and attitude error in the late flight
    (the mission's ``diagnosis.late_window``, low dynamic pressure; floored at 0.005 deg, the
    quiet level), where an actuator limit cycle or a rigid-loop
    degradation shows without being masked by the wind response.
``rigid_line``
    Line-to-background ratio of the strongest spectral line in the rigid band of the TVC
    command in the late flight (a limit cycle).
``tvc_ins_gain``, ``tvc_ins_phase``
    TVC-command / estimated-rate transfer at the mode frequency.  In a linear loop this is
    fixed by the controller whatever excites the mode (no evidence between causes).
"""

from __future__ import annotations

import logging
import warnings

import numpy as np
import scipy.signal as sg

from ..analysis import spectral
from .catalogue import FEATURES

__all__ = ["FEATURES", "flight_view", "simulation_views", "compute_features", "envelope_track", "ANALYSIS_RATE"]

log = logging.getLogger(__name__)

ANALYSIS_RATE = 200.0  # Hz, common rate of LINS and accelerometers in views
A4_PERCENTILE = 98.0  # the burst peaks, robust to a single outlier
RIGID_FLOOR = 0.005  # degree: rigid-band RMS below this is "quiet" (quantisation, unmodelled small wind)
RIGID_FILTER_ORDER = 2  # Butterworth order of the rigid band-pass: a short transient on a 0.1-0.8 Hz band
LINE_WINDOW = 12.0  # s, spectral window of the rigid-line search: 3 periods of the 0.25 Hz rigid closed loop
TRANSFER_WINDOW = 10.0  # s, window of the TVC/rate transfer: 40 periods at 4 Hz, several windows per flight
# modal identification of the first mode (SSI-COV, sliding windows)
MODAL_MARGIN = 5.0  # s, the identification windows overhang the feature window by half a window
MODAL_WINDOW = 10.0  # s, sliding-window length: 40 periods at 4 Hz
MODAL_OVERLAP = 0.5  # 1, overlap of consecutive windows
MODAL_BAND = (2.0, 8.0)  # Hz, default band the poles are searched in (the VEGA first mode +-50 %, clear of the rigid loop
#   and mode 2); a mission gives its own as diagnosis.modal_band
MODAL_RATE = 25.0  # Hz, decimated rate for MODAL_BAND (3.125 times its top); another band scales it with its top
MODAL_BLOCK_ROWS = 12  # block rows of the Hankel matrix: 0.48 s at 25 Hz, one period of the lowest searched pole
#   (the rate scales with the band, so the rows keep spanning one period of its lowest pole)
MODAL_ORDERS = tuple(range(2, 17, 2))  # even model orders of the stabilisation diagram, up to 8 pole pairs
MODAL_DZ = 0.1  # 1, damping tolerance of stable poles
MODAL_TOL = 0.15  # 1, a pole matches the first-mode track within 15 %


def _fill(t, x):
    """Bridge NaN gaps (lost frames) by linear interpolation, for filtering only; returns the count."""
    x = np.asarray(x, float).copy()
    bad = ~np.isfinite(x)
    if bad.any() and (~bad).sum() > 2:
        x[bad] = np.interp(t[bad], t[~bad], x[~bad])
    return x, int(bad.sum())


def _resample(t, x, fs_out):
    """Uniform resampling to ``fs_out`` by polyphase filtering (anti-aliased)."""
    from fractions import Fraction

    fs_in = 1.0 / np.median(np.diff(t))
    fr = Fraction(fs_out / fs_in).limit_denominator(100)
    y = sg.resample_poly(x, fr.numerator, fr.denominator, axis=0)
    ty = t[0] + np.arange(y.shape[0]) / fs_out
    return ty, y


def flight_view(groups: dict) -> dict:
    """Common view of level-1 data (``read_level1`` groups): degrees and m/s2 as in telemetry.

    Gaps (NaN samples) are bridged by interpolation and counted; the LINS rates and the
    accelerometers are resampled to the common analysis rate.

    Parameters
    ----------
    groups : dict of str to xarray.Dataset
        Level-1 groups from :func:`postflight.flightdata.level1.read_level1`; ``gnc``, ``lins``
        and ``acc`` are read (rates in deg/s, TVC commands and attitude errors in deg,
        accelerations in m/s2). ``lins`` may be absent (a flight without LINS).

    Returns
    -------
    dict
        ``t_gnc`` (s), ``rate_est``, ``tvc``, ``att_err`` (plane, time; deg/s, deg, deg),
        ``t_fast`` (s), ``lins`` (plane, time; deg/s; None without LINS, and ``t_fast`` is then the
        accelerometers' resampled time), ``acc`` (plane, time, station; m/s2),
        ``stations`` (station abscissae, m), ``gaps`` (number of samples bridged) and ``absent``
        (the optional level-1 groups the flight lacks, ``()`` or ``("lins",)``).
    """
    if "lins" not in groups:
        return _view_without_lins(groups)
    li, ac = groups["lins"], groups["acc"]
    view = _gnc_view(groups["gnc"])
    tl = li.time.values.astype(float)
    lr = []
    for n in ("rate_pitch", "rate_yaw"):
        x, nb = _fill(tl, li[n].values)
        view["gaps"] += nb
        lr.append(x)
    t2, y = _resample(tl, np.stack(lr, axis=-1), ANALYSIS_RATE)
    view["t_fast"] = t2
    view["lins"] = y.T
    _, ya = _acc_resampled(ac, view)
    n = min(len(t2), ya.shape[0])
    view["t_fast"] = t2[:n]
    view["lins"] = view["lins"][:, :n]
    view["acc"] = ya[:n].transpose(1, 0, 2)  # (plane, time, station)
    view["stations"] = ac.station.values.astype(float)
    view["absent"] = ()
    return view


def _gnc_view(g) -> dict:
    """The 25 Hz part of a view: estimated rates, TVC commands, attitude errors (gaps bridged, counted)."""
    tg = g.time.values.astype(float)
    view = {"t_gnc": tg, "gaps": 0}
    for key, names in {"rate_est": ("rate_pitch_est", "rate_yaw_est"), "tvc": ("tvc_pitch_cmd", "tvc_yaw_cmd"),
                       "att_err": ("attitude_error_pitch", "attitude_error_yaw")}.items():
        cols = []
        for n in names:
            x, nb = _fill(tg, g[n].values)
            view["gaps"] += nb
            cols.append(x)
        view[key] = np.stack(cols)
    return view


def _acc_resampled(ac, view: dict):
    """Accelerometers (time, plane, station; m/s2) bridged (counted in ``view["gaps"]``) and resampled."""
    ta = ac.time.values.astype(float)
    accs = []
    for n in ("acc_pitch", "acc_yaw"):
        a = ac[n].values.astype(float)
        cols = []
        for s in range(a.shape[1]):
            x, nb = _fill(ta, a[:, s])
            view["gaps"] += nb
            cols.append(x)
        accs.append(np.stack(cols, axis=-1))
    return _resample(ta, np.stack(accs, axis=0).transpose(1, 0, 2), ANALYSIS_RATE)


def _view_without_lins(groups: dict) -> dict:
    """:func:`flight_view` of a flight without LINS: the fast time base is the accelerometers' own."""
    ac = groups["acc"]
    view = _gnc_view(groups["gnc"])
    ty, ya = _acc_resampled(ac, view)
    view["t_fast"] = ty
    view["lins"] = None
    view["acc"] = ya.transpose(1, 0, 2)  # (plane, time, station)
    view["stations"] = ac.station.values.astype(float)
    view["absent"] = ("lins",)
    return view


def simulation_views(ds) -> list[dict]:
    """Common views of every case of a simulator output (:func:`postflight.simulation.simulate.simulate`).

    Parameters
    ----------
    ds : xarray.Dataset
        Simulator output with a ``case`` dimension (angles and rates in rad and rad/s, converted
        here to the telemetry's deg and deg/s; accelerations in m/s2).

    Returns
    -------
    list of dict
        One view per case, with the keys of :func:`flight_view` (``gaps`` is 0).
    """
    deg = np.rad2deg
    out = []
    for c in range(ds.sizes["case"]):
        d = ds.isel(case=c)
        out.append({
            "t_gnc": d.time_gnc.values, "gaps": 0,
            "rate_est": deg(d.rate_est.values.T), "tvc": deg(d.tvc_cmd.values.T), "att_err": deg(d.attitude_meas.values.T),
            "t_fast": d.time.values, "lins": deg(d.rate_lins.values.T),
            "acc": d.acc.values.transpose(1, 0, 2), "stations": d.station.values, "absent": (),
        })
    return out


def envelope_track(t, x, fs, f_center, halfwidth):
    """First-mode band envelope (same units as x) around the frequency track ``f_center`` (Hz).

    Parameters
    ----------
    t : array_like, s
        Sample times (uniform, ``1 / fs`` apart).
    x : array_like
        Signal ``[u]`` on ``t`` (the last axis is time).
    fs : float, Hz
        Sampling rate.
    f_center : float, array_like or callable, Hz
        Centre frequency: a constant, an array on ``t`` or ``f_center(t)``.
    halfwidth : float, Hz
        Half of the pass-band width.

    Returns
    -------
    ndarray, [u]
        Envelope (amplitude of the band component), as
        :func:`postflight.analysis.spectral.tracked_envelope`.
    """
    return spectral.tracked_envelope(t, x, fs, f_center, 2.0 * halfwidth)


def _sel(t, lo, hi):
    return (t >= lo) & (t <= hi)


def compute_features(view: dict, f1_track, f1_fem, *, window, tail, halfwidth, rigid_band, identify=True,
                     fem_shape=None, modal_band=MODAL_BAND) -> dict:
    """Feature values per plane for one view.

    Parameters
    ----------
    view : dict
        From :func:`flight_view` or :func:`simulation_views`.
    f1_track : callable
        ``f1_track(t) -> Hz``: the first-mode frequency track of this dataset (identified for
        the flight, FEM times the case's factor for a simulation).
    f1_fem : callable
        FEM prediction ``f1_fem(t) -> Hz`` (for the frequency ratio).
    window : (float, float), s
        Analysis window of the first-mode features (the mission's ``diagnosis.feature_window``).
    tail : (float, float), s
        Late-flight window of the rigid-band features (the mission's ``diagnosis.late_window``).
    halfwidth : float, Hz
        Half-width of the first-mode band (config ``analysis.band_halfwidth``).
    rigid_band : (float, float), Hz
        Rigid-mode band (config ``analysis.rigid_band``).
    modal_band : (float, float), Hz
        Band the first-mode poles are identified in (the mission's ``diagnosis.modal_band``;
        default :data:`MODAL_BAND`); the decimated rate is :data:`MODAL_RATE` scaled by its top.
    identify : bool
        Run the modal identification (SSI-COV) for ``f1_ratio`` and ``zeta1``.
    fem_shape : callable or None
        FEM mode shape passed to the modal identification (None: not used).

    Returns
    -------
    dict
        ``{feature: ndarray (2,)}`` for planes (pitch, yaw), plus ``"envelope_est"`` (2, n) on
        ``"t_env"`` (1 Hz) for figures. A view without LINS (``view["lins"]`` None) has the
        features that need it (``FeatureSpec.needs``: ``a4_lins``, ``ins_lins_ratio``) NaN; every
        other feature is computed as with LINS.
    """
    out = {k: np.full(2, np.nan) for k in FEATURES}
    tg, tf = view["t_gnc"], view["t_fast"]
    fsg = 1.0 / np.median(np.diff(tg))
    fsf = 1.0 / np.median(np.diff(tf))
    t_env = np.arange(np.ceil(tg[0]), np.floor(tg[-1]) + 1.0, 1.0)
    env_out = np.zeros((2, len(t_env)))
    wg = _sel(tg, *window)
    wf = _sel(tf, *window)
    has_lins = view.get("lins") is not None
    for p in range(2):
        e_est = envelope_track(tg, view["rate_est"][p], fsg, f1_track(tg), halfwidth)
        env_out[p] = np.interp(t_env, tg, e_est)
        out["a4_est"][p] = np.nanpercentile(e_est[wg], A4_PERCENTILE)
        if has_lins:
            e_lin = envelope_track(tf, view["lins"][p], fsf, f1_track(tf), halfwidth)
            out["a4_lins"][p] = np.nanpercentile(e_lin[wf], A4_PERCENTILE)
        out["corr_time"][p] = spectral.envelope_correlation_time(tg[wg], e_est[wg])
        e2 = np.nan_to_num(e_est[wg]) ** 2
        if e2.sum() > 0:
            out["a4_centroid"][p] = float(np.sum(tg[wg] * e2) / e2.sum())
        med = np.nanpercentile(e_est[wg], 50)
        if med > 0:
            out["a4_burstiness"][p] = float(out["a4_est"][p] / med)
        if has_lins:
            e_lin_g = np.interp(tg, tf, e_lin)
            strong = wg & (e_lin_g > np.nanpercentile(e_lin_g[wg], 50))
            out["ins_lins_ratio"][p] = np.nanmedian(e_est[strong] / e_lin_g[strong])
        # rigid band, late flight
        late = _sel(tg, *tail)
        for key, sig_ in (("rigid_tvc_tail", view["tvc"][p]), ("rigid_att_tail", view["att_err"][p])):
            xb = spectral.bandpass(sig_, fsg, rigid_band[0], rigid_band[1], order=RIGID_FILTER_ORDER)
            out[key][p] = max(float(np.sqrt(np.nanmean(xb[late] ** 2))), RIGID_FLOOR)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            line = spectral.narrowband_line(tg[late], view["tvc"][p][late], fsg, rigid_band, window_s=LINE_WINDOW)
        # a line only counts above the quiet level (otherwise the ratio measures a smooth transient)
        out["rigid_line"][p] = line.ratio if line.amplitude > RIGID_FLOOR else 1.0
        # TVC / estimated-rate transfer at the mode
        try:
            tr = spectral.transfer_at(tg[wg], view["rate_est"][p][wg], view["tvc"][p][wg], fsg, f1_track(tg[wg]),
                                      2.0 * halfwidth, window_s=TRANSFER_WINDOW)
            out["tvc_ins_gain"][p] = float(np.nanmedian(tr.gain))
            # circular mean of the window phases (rad, per TransferResult), reported in degrees
            out["tvc_ins_phase"][p] = float(np.degrees(np.angle(np.nanmean(np.exp(1j * tr.phase)))))
        except (ValueError, IndexError) as e:  # too short or incoherent: leave NaN, say so
            log.info("TVC transfer not computed: %s", e)
        if identify:
            f, z = _identify_mode1(tf, view["acc"][p], fsf, f1_track, f1_fem, fem_shape, window, modal_band)
            out["f1_ratio"][p] = f
            out["zeta1"][p] = z
    out["envelope_est"] = env_out
    out["t_env"] = t_env
    return out


def _identify_mode1(t, acc, fs, f1_prior, f1_fem, fem_shape, window, band=MODAL_BAND):
    """Median identified first-mode frequency / FEM and damping over sliding windows (SSI-COV).

    Poles are matched to the dataset's own first-mode track ``f1_prior`` (within
    :data:`MODAL_TOL`); the ratio is taken against the FEM prediction ``f1_fem``. Poles are searched
    in ``band`` (Hz) at :data:`MODAL_RATE` x ``band[1] / MODAL_BAND[1]`` (25 Hz for the default band).
    """
    band = (float(band[0]), float(band[1]))
    if not 0.0 < band[0] < band[1]:
        raise ValueError(f"modal band {band!r}: expected 0 < low < high, Hz")
    rate = MODAL_RATE * (band[1] / MODAL_BAND[1])
    from ..analysis.modal import identify_sliding

    sel = _sel(t, window[0] - MODAL_MARGIN, window[1] + MODAL_MARGIN)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = identify_sliding(t[sel], acc[sel], fs, fem_frequency=lambda tt: np.array([f1_prior(tt)]),
                               fem_shape=fem_shape, methods=("ssi",), window_s=MODAL_WINDOW, overlap=MODAL_OVERLAP,
                               n_modes=1, freq_band=band, decimate_to=rate, block_rows=MODAL_BLOCK_ROWS,
                               ssi_orders=list(MODAL_ORDERS), dz=MODAL_DZ, tol_frequency=MODAL_TOL)
    ratio = res.frequency.isel(mode=0).values / f1_fem(res.time.values)
    zeta = res.damping.isel(mode=0).values
    ok = np.isfinite(ratio) & np.isfinite(zeta)
    if ok.sum() == 0:
        return np.nan, np.nan
    return float(np.median(ratio[ok])), float(np.median(zeta[ok]))
