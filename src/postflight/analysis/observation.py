"""What the flight shows: spectra per phase, the first-mode band and its bursts, the TVC check, the INS/LINS ratio.

The numerics of the ``analyse_spectra`` stage (:func:`observation_groups`), the first-mode
frequency track the band follows (:func:`first_mode_track`) and the stabilisation diagram
of the ``identify_modes`` stage (:func:`stabilisation_of_best_window`). Plots are in
:mod:`postflight.reporting.figures`; files are written by :mod:`postflight.stages`.
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from ..errors import Level1Error
from ..flightdata.groups import has_group, open_group, uniform_rate, variable
from ..vehicle.flight_software import flight_software, rate_to_command
from .modal import identify_sliding, track_frequency
from .spectral import (band_level_vs_time, demodulation_settling_time, detect_bursts, lowpass, spectrogram,
                       tracked_bandpass_envelope, transfer_at, welch_psd)

__all__ = ["PLANES", "first_mode_track", "observation_groups", "stabilisation_of_best_window"]

PLANES = ("pitch", "yaw")
_PLANES = PLANES


def _decimate_nan(x: np.ndarray, fs: float, target: float) -> tuple[np.ndarray, int]:
    """NaN-aware anti-aliased decimation of the last axis to about ``target`` Hz (integer factor)."""
    q = max(1, int(fs // target))
    if q == 1:
        return x, 1
    y = lowpass(x, fs, 0.4 * fs / q, order=6, axis=0)
    return y[::q], q


def _moving_average_nan(x: np.ndarray, n: int) -> np.ndarray:
    """Centred moving average over ``n`` samples ignoring NaN (NaN where all are NaN)."""
    if n <= 1:
        return x.copy()
    ok = np.isfinite(x)
    k = np.ones(n)
    num = np.convolve(np.where(ok, x, 0.0), k, mode="same")
    den = np.convolve(ok.astype(float), k, mode="same")
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / np.maximum(den, 1e-300), np.nan)


def _guard_gaps(x: np.ndarray, y: np.ndarray, fs: float, guard_s: float) -> np.ndarray:
    """``y`` with NaN within ``guard_s`` of any NaN sample of ``x`` (filter edge transients)."""
    bad = ~np.isfinite(x)
    if not bad.any():
        return y
    n = max(1, int(round(guard_s * fs)))
    spread = np.convolve(bad.astype(float), np.ones(2 * n + 1), mode="same") > 0
    return np.where(spread, np.nan, y)


def first_mode_track(modes_path, mission, time, *, span_s=None):
    """Tracked first-mode frequency on ``time``: identified where available, FEM elsewhere.

    The per-window mode-1 frequencies of both planes (median over planes) are smoothed
    with :func:`postflight.analysis.modal.track_frequency` over ``span_s`` (default three windows)
    and interpolated on ``time``; outside the identified span, or without ``modes_path``,
    the FEM first-mode frequency is used.

    Parameters
    ----------
    modes_path : path-like or None
        ``modes.nc``.
    mission : Mission
        For the FEM fallback.
    time : array_like, s
        Where the track is wanted.
    span_s : float, s, optional
        Span of the smoothing.

    Returns
    -------
    f1 : ndarray, Hz
        Tracked frequency on ``time``.
    identified : ndarray of bool
        True where the value comes from the identification.
    """
    time = np.asarray(time, float)
    fem = mission.modal_frequency(time)[..., 0]
    if modes_path is None:
        return fem, np.zeros(time.shape, bool)
    with xr.open_dataset(modes_path) as m:
        tw = m["time"].values.astype(float)
        with np.errstate(all="ignore"):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                fw = np.nanmedian(m["frequency"].sel(mode=1).values, axis=0)
        win = float(m.attrs.get("window_s", 10.0))
    tr = track_frequency(tw, fw, span_s or 3.0 * win)
    ok = np.isfinite(tr)
    if ok.sum() < 2:
        return fem, np.zeros(time.shape, bool)
    inside = (time >= tw[ok].min()) & (time <= tw[ok].max())
    f1 = np.where(inside, np.interp(time, tw[ok], tr[ok]), fem)
    return f1, inside


def _psd_by_phase(t, x, fs, phases):
    """Welch PSD of ``x`` (time first) in each phase: (frequency, array (n_phase, n_freq, ...))."""
    nper = min(int(2 ** np.ceil(np.log2(4.0 * fs))), int(min(p[1] - p[0] for p in phases) * fs))
    nper = int(2 ** np.floor(np.log2(max(nper, 16))))
    rows = []
    f = None
    for t0, t1 in phases:
        sel = (t >= t0) & (t < t1)
        if sel.sum() < nper:
            rows.append(None)
            continue
        f, p = welch_psd(x[sel], fs, nperseg=nper, axis=0)
        rows.append(p)
    if f is None:
        raise Level1Error(f"no flight phase {phases} holds {nper} samples at {fs:.3g} Hz")
    shape = next(r for r in rows if r is not None).shape
    return f, np.stack([r if r is not None else np.full(shape, np.nan) for r in rows])


def observation_groups(level1_path, mission, analysis: dict, *, modes_path=None) -> dict:
    """Spectra, first-mode band, bursts, TVC check, rigid band and INS/LINS ratio of one flight.

    The groups of ``spectra.nc``:

    ``psd_gnc``, ``psd_lins``, ``psd_acc``
        Welch PSD per flight phase (``analysis.phases``; dims ``phase``, ``frequency``
        [, ``station``]) of the estimated rates, attitude errors and TVC commands (25 Hz),
        the LINS rates and the accelerometers (both anti-alias decimated to about 100 Hz).
    ``spectrogram``
        Spectrograms (4 s Hann, 75 % overlap) of the INS estimated and LINS rates.
    ``band_ins``, ``band_lins``
        Band-pass around the tracked first mode (``f1`` from ``modes.nc``, FEM elsewhere;
        width ``2 * analysis.band_halfwidth``), envelope and smoothed envelope
        (``analysis.envelope_smoothing``), per plane.
    ``bursts``
        Envelope bursts above twice the median smoothed envelope for at least the smoothing
        time: sensor, plane, start, end, peak time and amplitude.
    ``tvc_check``
        In ``analysis.modal_window`` windows: flight transfer estimated rate -> TVC command
        at ``f1`` (gain, phase, coherence, standard errors; :func:`postflight.analysis.spectral.transfer_at`),
        the controller's own transfer (:func:`postflight.vehicle.flight_software.rate_to_command`) and their ratio.
    ``rigid``
        RMS in ``analysis.rigid_band`` of attitude errors and TVC commands vs time.
    ``ratio``
        INS/LINS first-mode amplitude ratio vs time (INS corrected for the anti-aliasing
        filter and the rate estimator at ``f1``) and the predicted ratio of mode-1 slopes.

    A level-1 file without LINS (an optional group, docs/level1.md) gives no ``psd_lins``,
    ``band_lins`` and ``ratio`` groups and no LINS spectrograms (the ``spectrogram`` group holds
    the INS ones); every group keeps the attribute ``absent_groups = "lins"`` and the rest is
    computed as with LINS.

    Parameters
    ----------
    level1_path : path-like
        Level-1 NetCDF.
    mission : Mission
        Pre-flight model (FEM frequencies and slopes, flight software).
    analysis : dict
        The ``analysis`` section of the configuration.
    modes_path : path-like, optional
        ``modes.nc`` for the tracked first-mode frequency.

    Returns
    -------
    dict of str to xarray.Dataset
        The groups, in the order they are written.
    """
    an = analysis
    phases = [tuple(map(float, p)) for p in an["phases"]]
    bw = 2.0 * float(an["band_halfwidth"])
    smooth_s = float(an["envelope_smoothing"])
    win = float(an["modal_window"])
    gnc = open_group(level1_path, "gnc")
    has_lins = has_group(level1_path, "lins")
    acc = open_group(level1_path, "acc")
    tg = gnc["time"].values.astype(float)
    fsg = uniform_rate(tg, f"{level1_path} group gnc")
    ta_full = acc["time"].values.astype(float)
    fsa_full = uniform_rate(ta_full, f"{level1_path} group acc")

    g = {n: variable(gnc, n, level1_path, "gnc") for n in (
        "rate_pitch_est", "rate_yaw_est", "attitude_error_pitch", "attitude_error_yaw",
        "tvc_pitch_cmd", "tvc_yaw_cmd", "nav_velocity")}
    if has_lins:
        lins = open_group(level1_path, "lins")
        tl_full = lins["time"].values.astype(float)
        fsl_full = uniform_rate(tl_full, f"{level1_path} group lins")
        lr = np.column_stack([variable(lins, f"rate_{p}", level1_path, "lins") for p in _PLANES])
        lr, ql = _decimate_nan(lr, fsl_full, 100.0)
        tl, fsl = tl_full[::ql], fsl_full / ql
    ap = acc["acc_pitch"].transpose("time", "station").values.astype(float)
    ay = acc["acc_yaw"].transpose("time", "station").values.astype(float)
    stations = acc["station"].values.astype(float)
    ap, qa = _decimate_nan(ap, fsa_full, 100.0)
    ay, _ = _decimate_nan(ay, fsa_full, 100.0)
    ta, fsa = ta_full[::qa], fsa_full / qa

    groups: dict[str, xr.Dataset] = {}
    phase_coord = {"phase": ("phase", np.arange(1, len(phases) + 1), {"units": "1", "long_name": "flight phase"}),
                   "phase_start": ("phase", [p[0] for p in phases], {"units": "s", "long_name": "phase start"}),
                   "phase_end": ("phase", [p[1] for p in phases], {"units": "s", "long_name": "phase end"})}
    # --- PSD per phase
    psd = xr.Dataset(coords=phase_coord)
    for name in ("rate_pitch_est", "rate_yaw_est", "attitude_error_pitch", "attitude_error_yaw",
                 "tvc_pitch_cmd", "tvc_yaw_cmd"):
        f, p = _psd_by_phase(tg, g[name], fsg, phases)
        u = gnc[name].attrs.get("units", "1")
        psd[name] = (("phase", "frequency"), p, {"units": f"({u})2 Hz-1", "long_name": f"Welch PSD of {name}"})
    groups["psd_gnc"] = psd.assign_coords(frequency=("frequency", f, {"units": "Hz", "long_name": "frequency"}))
    if has_lins:
        psd = xr.Dataset(coords=phase_coord)
        for j, plane in enumerate(_PLANES):
            f, p = _psd_by_phase(tl, lr[:, j], fsl, phases)
            psd[f"rate_{plane}"] = (("phase", "frequency"), p, {"units": "(degree/s)2 Hz-1",
                                                                 "long_name": f"Welch PSD of LINS rate_{plane}"})
        groups["psd_lins"] = psd.assign_coords(frequency=("frequency", f, {"units": "Hz", "long_name": "frequency"}))
    psd = xr.Dataset(coords={**phase_coord, "station": ("station", stations, {"units": "m", "long_name": "station"})})
    for plane, arr in (("pitch", ap), ("yaw", ay)):
        f, p = _psd_by_phase(ta, arr, fsa, phases)
        psd[f"acc_{plane}"] = (("phase", "frequency", "station"), p,
                               {"units": "(m/s2)2 Hz-1", "long_name": f"Welch PSD of acc_{plane}"})
    groups["psd_acc"] = psd.assign_coords(frequency=("frequency", f, {"units": "Hz", "long_name": "frequency"}))

    # --- spectrograms (LINS decimated to ~100 Hz, INS at 25 Hz), 4 s windows
    sgd = {}
    for j, plane in enumerate(_PLANES if has_lins else ()):
        # a lost frame stays NaN: its segments come out NaN (zero-filled, the step at the
        # gap's edges put a broadband stripe over the 4 s of segments that contain it)
        fq, ts, s = spectrogram(lr[:, j] - np.nanmean(lr[:, j]), fsl, window_s=4.0, overlap=0.75)
        sgd[f"lins_{plane}"] = s
    fi, tsi, si = spectrogram(np.nan_to_num(g["rate_pitch_est"]), fsg, window_s=4.0, overlap=0.75)
    if has_lins:
        sg = xr.Dataset(
            {k: (("frequency", "time"), v, {"units": "(degree/s)2 Hz-1",
                                            "long_name": f"spectrogram of {k.replace('_', ' rate ')}"})
             for k, v in sgd.items()},
            coords={"frequency": ("frequency", fq, {"units": "Hz", "long_name": "frequency"}),
                    "time": ("time", ts + tl[0], {"units": "s", "long_name": "segment centre time"})})
    else:
        sg = xr.Dataset()
    for j, plane in enumerate(_PLANES):
        _, _, s = spectrogram(np.nan_to_num(g[f"rate_{plane}_est"]), fsg, window_s=4.0, overlap=0.75)
        sg[f"ins_{plane}"] = (("frequency_ins", "time_ins"), s,
                              {"units": "(degree/s)2 Hz-1", "long_name": f"spectrogram of INS estimated rate {plane}"})
    sg = sg.assign_coords(frequency_ins=("frequency_ins", fi, {"units": "Hz", "long_name": "frequency"}),
                          time_ins=("time_ins", tsi + tg[0], {"units": "s", "long_name": "segment centre time"}))
    groups["spectrogram"] = sg

    # --- tracked first-mode band, envelopes, bursts
    f1g, ident_g = first_mode_track(modes_path, mission, tg, span_s=3.0 * win)
    sensors = [("ins", tg, fsg, lambda p: g[f"rate_{p}_est"], f1g)]
    if has_lins:
        f1l, _ = first_mode_track(modes_path, mission, tl, span_s=3.0 * win)
        sensors.append(("lins", tl, fsl, lambda p: lr[:, _PLANES.index(p)], f1l))
    bursts = []
    for key, t, fs, sig_of, f1 in sensors:
        ds = xr.Dataset(coords={"time": ("time", t, {"units": "s", "long_name": "time from lift-off"})})
        ds["f1"] = ("time", f1, {"units": "Hz", "long_name": "band centre: tracked first-mode frequency"})
        for plane in _PLANES:
            x = sig_of(plane)
            b, e = tracked_bandpass_envelope(t, x, fs, f1, bw)
            # the gap reaches into the band as far as the low-pass response (1 % of its peak);
            # the smoothing ignores NaN and needs no margin of its own
            b, e = (_guard_gaps(x, v, fs, demodulation_settling_time(fs, bw)) for v in (b, e))
            es = _moving_average_nan(e, max(1, int(round(smooth_s * fs))))
            ds[f"{plane}_band"] = ("time", b, {"units": "degree/s", "long_name": f"{plane} rate, first-mode band"})
            ds[f"{plane}_envelope"] = ("time", e, {"units": "degree/s", "long_name": f"{plane} first-mode envelope"})
            ds[f"{plane}_envelope_smooth"] = ("time", es, {"units": "degree/s",
                                                           "long_name": f"{plane} envelope, {smooth_s} s smoothing"})
            thr = 2.0 * float(np.nanmedian(es))
            for bu in detect_bursts(t, es, thr, min_duration=smooth_s):
                bursts.append((key, plane, bu.start, bu.end, bu.peak_time, bu.peak_amplitude, thr))
        ds.attrs.update(bandwidth_hz=bw, envelope_smoothing_s=smooth_s,
                        band_centre="identified first mode (modes.nc) where available, FEM elsewhere")
        groups[f"band_{key}"] = ds
    cols = list(zip(*bursts)) if bursts else [[] for _ in range(7)]
    cu = lambda u, ln: {"units": u, "long_name": ln}  # noqa: E731
    groups["bursts"] = xr.Dataset(
        {"sensor": ("burst", np.array(cols[0], dtype=str), cu("1", "sensor (ins or lins)")),
         "plane": ("burst", np.array(cols[1], dtype=str), cu("1", "plane")),
         "start": ("burst", np.array(cols[2], float), cu("s", "burst start")),
         "end": ("burst", np.array(cols[3], float), cu("s", "burst end")),
         "peak_time": ("burst", np.array(cols[4], float), cu("s", "time of the envelope peak")),
         "peak_amplitude": ("burst", np.array(cols[5], float), cu("degree/s", "envelope peak")),
         "threshold": ("burst", np.array(cols[6], float), cu("degree/s", "detection threshold"))},
        attrs={"rule": "smoothed envelope above twice its median for at least envelope_smoothing"})

    # --- TVC check
    ctrl = flight_software(mission)
    tvc = xr.Dataset()
    for plane in _PLANES:
        tr = transfer_at(tg, g[f"rate_{plane}_est"], g[f"tvc_{plane}_cmd"], fsg, f1g, bw, win)
        tc = tr.time
        v = np.interp(tc, tg[np.isfinite(g["nav_velocity"])], g["nav_velocity"][np.isfinite(g["nav_velocity"])])
        fc = np.interp(tc, tg, f1g)
        hp = rate_to_command(ctrl, v, mission.modal_frequency(tc)[..., 0], fc)
        tvc = tvc.assign_coords(time=("time", tc, {"units": "s", "long_name": "window centre time"}))
        tvc[f"gain_{plane}"] = ("time", tr.gain, cu("s", f"|TVC/rate| {plane}, flight"))
        tvc[f"phase_{plane}"] = ("time", tr.phase, cu("rad", f"phase TVC/rate {plane}, flight"))
        tvc[f"coherence_{plane}"] = ("time", tr.coherence, cu("1", f"coherence {plane}"))
        tvc[f"gain_std_{plane}"] = ("time", tr.gain_std, cu("s", f"gain standard error {plane}"))
        tvc[f"phase_std_{plane}"] = ("time", tr.phase_std, cu("rad", f"phase standard error {plane}"))
        tvc[f"gain_predicted_{plane}"] = ("time", np.abs(hp), cu("s", f"|TVC/rate| {plane}, controller"))
        tvc[f"phase_predicted_{plane}"] = ("time", np.angle(hp), cu("rad", f"phase TVC/rate {plane}, controller"))
        with np.errstate(invalid="ignore", divide="ignore"):
            tvc[f"gain_ratio_{plane}"] = ("time", tr.gain / np.abs(hp), cu("1", f"flight / controller gain {plane}"))
            tvc[f"gain_ratio_std_{plane}"] = ("time", tr.gain_std / np.abs(hp), cu("1", "standard error of the ratio"))
        tvc[f"phase_difference_{plane}"] = ("time", np.angle(np.exp(1j * (tr.phase - np.angle(hp)))),
                                            cu("rad", f"flight minus controller phase {plane}"))
    tvc.attrs.update(window_s=win, bandwidth_hz=bw, controller="postflight.vehicle.flight_software.flight_software",
                     relation="u/w = H_f(z) (Kp/E(z) + Kd), gains at nav_velocity, filter on the FEM f1")
    groups["tvc_check"] = tvc

    # --- rigid band
    band = tuple(float(b) for b in an["rigid_band"])
    rwin = max(win, 1.0 / band[0])
    rigid = xr.Dataset()
    for plane in _PLANES:
        tc, ra = band_level_vs_time(tg, g[f"attitude_error_{plane}"], fsg, band, rwin, step_s=rwin / 4)
        _, rt = band_level_vs_time(tg, g[f"tvc_{plane}_cmd"], fsg, band, rwin, step_s=rwin / 4)
        rigid = rigid.assign_coords(time=("time", tc, {"units": "s", "long_name": "window centre time"}))
        rigid[f"attitude_error_{plane}"] = ("time", ra, cu("degree", f"rigid-band RMS of attitude_error_{plane}"))
        rigid[f"tvc_{plane}"] = ("time", rt, cu("degree", f"rigid-band RMS of tvc_{plane}_cmd"))
    rigid.attrs.update(band_hz=list(band), window_s=rwin)
    groups["rigid"] = rigid

    # --- INS / LINS first-mode amplitude ratio vs predicted slope ratio
    if not has_lins:
        for ds in groups.values():
            ds.attrs["absent_groups"] = "lins"
        return groups
    st = mission.stations
    tt = np.arange(np.ceil(max(tg[0], tl[0])), np.floor(min(tg[-1], tl[-1])) + 1e-9, 0.5)
    fr = np.interp(tt, tg, f1g)
    w = 2 * np.pi * fr
    est = ctrl.estimator(np.exp(-1j * w * ctrl.dt))
    aa = ctrl.antialias(1j * w)
    onboard = np.abs(aa * est) / w
    slopes = np.array([mission.mode_slope(float(x), [st["ins"], st["lins"]])[:, 0] for x in tt])
    rat = xr.Dataset(coords={"time": ("time", tt, {"units": "s", "long_name": "time from lift-off"})})
    rat["ratio_predicted"] = ("time", np.abs(slopes[:, 0] / slopes[:, 1]),
                              cu("1", "FEM mode-1 slope at the INS over slope at the LINS"))
    rat["onboard_gain"] = ("time", onboard, cu("1", "anti-aliasing x rate-estimator gain at f1 (estimate/true rate)"))
    for plane in _PLANES:
        ei = np.interp(tt, tg, groups["band_ins"][f"{plane}_envelope_smooth"].values)
        el = np.interp(tt, tl, groups["band_lins"][f"{plane}_envelope_smooth"].values)
        with np.errstate(invalid="ignore", divide="ignore"):
            rat[f"ratio_{plane}"] = ("time", ei / onboard / el,
                                     cu("1", f"INS/LINS first-mode amplitude, {plane}, INS corrected for on-board filtering"))
    groups["ratio"] = rat
    return groups


def stabilisation_of_best_window(level1_path, modes: xr.Dataset, mission, opts: dict):
    """SSI-COV stabilisation diagram of the pitch window whose first mode is best identified.

    The window with the smallest first-mode frequency uncertainty in ``modes`` (the middle
    window if none is identified) is identified again with the same preprocessing, as one
    window, keeping the stabilisation data.

    Parameters
    ----------
    level1_path : path-like
        Level-1 NetCDF (group ``acc``).
    modes : xarray.Dataset
        The sliding-window identification (``modes.nc``).
    mission : Mission
        FEM frequencies and shapes (the identification's reference).
    opts : dict
        Options of :func:`postflight.analysis.modal.identify_sliding` used for ``modes``
        (``window_s``, s; ``overlap``, 1; ``decimate_to``, Hz).

    Returns
    -------
    time : float, s
        Centre of the window.
    stabilisation : dict
        ``{"ssi": StabilisationDiagram}``, empty when SSI-COV fails on the window.
    """
    fstd = modes["frequency_std"].sel(plane="pitch").values[:, 0]
    w = int(np.nanargmin(fstd)) if np.isfinite(fstd).any() else modes.sizes["window"] // 2
    acc = open_group(level1_path, "acc")
    da = acc["acc_pitch"].transpose("time", "station")
    t = da["time"].values.astype(float)
    sel = (t >= float(modes["window_start"].values[w])) & (t <= float(modes["window_end"].values[w]))
    fs = uniform_rate(t, f"{level1_path} group acc")
    x = da["station"].values.astype(float)
    tc = float(modes["time"].values[w])
    _, stab = identify_sliding(t[sel], da.values[sel], fs, fem_frequency=mission.modal_frequency(tc),
                               fem_shape=mission.mode_shape(tc, x), stations=x, methods=("ssi",),
                               return_stabilisation=True, **{**opts, "overlap": 0.0,
                                                             "window_s": float(sel.sum() - 1) / fs})
    return tc, stab
