"""Time coverage of decoded channels (first/last sample, gaps) and its check against the analysis windows.

A recording cut short, or with a long hole, still decodes: every intact frame is kept and
the counts say how many were lost. What the counts do not say is *where* the data are
missing. :func:`channel_coverage` measures it per channel (seconds from lift-off) and
:func:`check_windows` compares it with the mission's analysis windows, returning
plain-words warnings (the caller logs them and stores them with the quality record).

Thresholds (docs/telemetry-format.md, "Time coverage"):

- :data:`GAP_TOLERANCE_S` = 0.25 s: a hole inside a window, or a window edge not reached
  by the data, up to this long is accepted. It is longer than one lost frame of every
  channel of the default recorder (0.2 s GNC, 0.1 s LINS and accelerometers), which the
  diagnosis bridges by linear interpolation (``postflight.diagnosis.features``), and it is
  one period of the 4 Hz first mode the feature window measures: a longer hole erases
  whole cycles, which no interpolation restores.
- :data:`MISSING_FRACTION_TOLERANCE` = 1 %: short holes that each pass the gap tolerance
  but together remove more than 1 % of a window are flagged too (one lost LINS frame is
  0.12 % of the 85 s VV01 feature window).
"""

from __future__ import annotations

import logging

import numpy as np

__all__ = ["GAP_TOLERANCE_S", "MISSING_FRACTION_TOLERANCE", "LISTED_GAP_SAMPLES", "MAX_LISTED_GAPS",
           "COVERAGE_UNITS", "channel_coverage", "group_coverage", "check_windows", "coverage_record"]

log = logging.getLogger(__name__)

GAP_TOLERANCE_S = 0.25  # s, longest accepted hole or unreached window edge (see module docstring)
MISSING_FRACTION_TOLERANCE = 0.01  # 1, largest accepted missing fraction of a window
LISTED_GAP_SAMPLES = 3  # a gap of at least this many missing samples is listed with its start and end
MAX_LISTED_GAPS = 100  # gaps listed per channel (longest first); the others are counted in gaps_not_listed

#: Units of the coverage record's quantities (also in the key names).
COVERAGE_UNITS = {"first_time_s": "s", "last_time_s": "s", "sample_period_s": "s", "gap_total_s": "s",
                  "gaps.start_s": "s", "gaps.end_s": "s", "gaps.duration_s": "s", "nominal_span_s": "s",
                  "windows.window_s": "s", "windows.uncovered_start_s": "s", "windows.uncovered_end_s": "s",
                  "windows.missing_s": "s", "windows.longest_gap_s": "s", "windows.covered_fraction": "1",
                  "gap_tolerance_s": "s", "missing_fraction_tolerance": "1"}


def _runs(time, present, dt):
    """Holes between present samples: (index before, index after, missing samples) of each."""
    idx = np.flatnonzero(present)
    if idx.size < 2:
        return idx, np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64)
    tp = time[idx]
    missing = np.round(np.diff(tp) / dt).astype(np.int64) - 1
    hole = np.flatnonzero(missing > 0)
    return idx, idx[hole], idx[hole + 1], missing[hole]


def channel_coverage(time, present, *, sample_rate=None, frame_start=None, frame_file=None) -> dict:
    """Time coverage of one channel: first and last sample, gaps.

    Parameters
    ----------
    time : array_like, s
        Time axis of the channel (from lift-off), increasing.
    present : array_like of bool
        Which samples hold data (the decoder writes NaN where no frame landed).
    sample_rate : float, Hz, optional
        Nominal rate; ``None`` derives it from the median time step.
    frame_start : array_like of int, optional
        Sample index of the first sample of each frame, increasing (decoder only); with
        ``frame_file`` it names the file of the first and last frame and of the frame
        before each gap.
    frame_file : sequence of str, optional
        File name of each frame in ``frame_start``.

    Returns
    -------
    dict
        ``first_time_s``, ``last_time_s`` (times of the first and last present sample, s;
        ``None`` without data), ``sample_period_s``, ``samples_present``, ``gap_count``,
        ``gap_total_s`` (missing samples x sample period, s), ``gaps`` (holes of at least
        :data:`LISTED_GAP_SAMPLES` samples, longest first, at most :data:`MAX_LISTED_GAPS`:
        ``start_s`` = first missing sample, ``end_s`` = first sample after the hole,
        ``duration_s``, and with frames ``file_before``/``file_after``, the files of the
        frames around the hole), ``gaps_not_listed``, and ``first_file``/``last_file`` when
        frames are given. Private ``_holes`` (all holes, start and end, s) and ``_hole_files``
        serve :func:`check_windows` and are not stored.
    """
    time = np.asarray(time, float)
    present = np.asarray(present, bool)
    if sample_rate is not None and sample_rate > 0:
        dt = 1.0 / float(sample_rate)
    elif time.size > 1:
        dt = float(np.median(np.diff(time)))
    else:
        dt = float("nan")
    idx, before, after, missing = _runs(time, present, dt)
    out = {"first_time_s": None, "last_time_s": None, "sample_period_s": dt, "samples_present": int(idx.size),
           "gap_count": int(missing.size), "gap_total_s": float(missing.sum() * dt) if missing.size else 0.0,
           "gaps": [], "gaps_not_listed": 0}
    if idx.size == 0:
        out["_holes"], out["_hole_files"] = np.zeros((0, 2)), []
        return out
    out["first_time_s"] = float(time[idx[0]])
    out["last_time_s"] = float(time[idx[-1]])
    starts = time[before] + dt
    ends = time[after]
    out["_holes"] = np.stack([starts, ends], axis=1) if missing.size else np.zeros((0, 2))

    def file_of(i):
        if frame_start is None or frame_file is None:
            return None
        k = int(np.searchsorted(np.asarray(frame_start), i, side="right")) - 1
        return str(frame_file[max(k, 0)])

    out["_hole_files"] = [(file_of(b), file_of(a)) for b, a in zip(before, after)]
    if frame_start is not None and frame_file is not None:
        out["first_file"] = file_of(idx[0])
        out["last_file"] = file_of(idx[-1])
    listed = np.flatnonzero(missing >= LISTED_GAP_SAMPLES)
    listed = listed[np.argsort(-missing[listed], kind="stable")]
    out["gaps_not_listed"] = int(max(listed.size - MAX_LISTED_GAPS, 0))
    for j in sorted(listed[:MAX_LISTED_GAPS], key=lambda j: starts[j]):
        g = {"start_s": round(float(starts[j]), 6), "end_s": round(float(ends[j]), 6),
             "duration_s": round(float(missing[j] * dt), 6)}
        fb, fa = out["_hole_files"][j]
        if fb is not None:
            g["file_before"], g["file_after"] = fb, fa
        out["gaps"].append(g)
    return out


def group_coverage(ds) -> dict:
    """:func:`channel_coverage` of one level-1 or decoded group (a sample is present where any variable is finite).

    Parameters
    ----------
    ds : xarray.Dataset
        Group with a ``time`` coordinate (s from lift-off); ``sample_rate_hz`` attribute used if present.

    Returns
    -------
    dict
    """
    t = np.asarray(ds["time"].values, float)
    present = np.zeros(t.size, bool)
    for v in ds.data_vars.values():
        if "time" in v.dims:
            a = np.isfinite(np.asarray(v.transpose("time", ...).values, float)).reshape(t.size, -1)
            present |= a.any(axis=1)
    return channel_coverage(t, present, sample_rate=ds.attrs.get("sample_rate_hz"))


def _span_text(c):
    return f"from {c['first_time_s']:.2f} s to {c['last_time_s']:.2f} s"


def check_windows(coverage: dict, windows: dict, *, source: str, tolerance_s: float = GAP_TOLERANCE_S,
                  fraction_tolerance: float = MISSING_FRACTION_TOLERANCE) -> tuple[dict, list]:
    """Compare channel coverage with analysis windows.

    Parameters
    ----------
    coverage : dict
        Channel name -> output of :func:`channel_coverage` (with its ``_holes``).
    windows : dict
        Window name (``"diagnosis.feature_window"``) -> (start, end), s from lift-off.
    source : str
        What the data come from (telemetry directory or files), named in every warning.
    tolerance_s : float, s
        Longest accepted hole inside a window, or stretch of a window before the first or
        after the last sample (:data:`GAP_TOLERANCE_S`).
    fraction_tolerance : float, 1
        Largest accepted missing fraction of a window (:data:`MISSING_FRACTION_TOLERANCE`).

    Returns
    -------
    per_channel : dict
        Channel -> window name -> ``window_s``, ``covered_fraction``, ``uncovered_start_s``,
        ``uncovered_end_s``, ``missing_s`` (inside the window, in holes), ``longest_gap_s``,
        ``flags`` (short phrases, e.g. ``"ends at 83.0 s, window to 100 s"``; empty if covered).
    warnings : list of str
        One plain-words line per flagged channel and window, naming ``source``, the channel,
        the covered span and the window.
    """
    if tolerance_s < 0 or not np.isfinite(tolerance_s):
        raise ValueError(f"tolerance_s must be a finite number >= 0, got {tolerance_s!r}")
    per, warnings = {}, []
    for ch, c in coverage.items():
        per[ch] = {}
        for wname, (w0, w1) in windows.items():
            w0, w1 = float(w0), float(w1)
            length = w1 - w0
            r = {"window_s": [w0, w1], "covered_fraction": 0.0, "uncovered_start_s": length,
                 "uncovered_end_s": 0.0, "missing_s": 0.0, "longest_gap_s": 0.0, "flags": []}
            per[ch][wname] = r
            where = f"{source}: channel {ch}"
            wtext = f"{wname} ({w0:g} to {w1:g} s)"
            if c.get("first_time_s") is None:
                r["flags"].append("no data")
                warnings.append(f"{where}: no data at all; {wtext} not covered")
                continue
            first, last = c["first_time_s"], c["last_time_s"] + c["sample_period_s"]
            r["uncovered_start_s"] = float(np.clip(first - w0, 0.0, length))
            r["uncovered_end_s"] = float(np.clip(w1 - last, 0.0, length))
            holes = np.asarray(c.get("_holes", np.zeros((0, 2))), float).reshape(-1, 2)
            inside = np.clip(np.minimum(holes[:, 1], w1) - np.maximum(holes[:, 0], w0), 0.0, None)
            r["missing_s"] = float(inside.sum())
            r["longest_gap_s"] = float(inside.max()) if inside.size else 0.0
            lost = min(r["uncovered_start_s"] + r["uncovered_end_s"] + r["missing_s"], length)
            r["covered_fraction"] = float(1.0 - lost / length) if length > 0 else 1.0
            span = f"data {_span_text(c)}"  # first and last sample
            pct = f"{100 * r['covered_fraction']:.1f} % of the window covered"
            if r["uncovered_start_s"] >= length and first >= w1:
                r["flags"].append(f"starts at {first:.1f} s, after the window ({w0:g}-{w1:g} s)")
            elif r["uncovered_end_s"] >= length:
                r["flags"].append(f"ends at {c['last_time_s']:.1f} s, before the window ({w0:g}-{w1:g} s)")
            else:
                if r["uncovered_start_s"] > tolerance_s:
                    r["flags"].append(f"starts at {first:.1f} s, window from {w0:g} s")
                if r["uncovered_end_s"] > tolerance_s:
                    r["flags"].append(f"ends at {c['last_time_s']:.1f} s, window to {w1:g} s")
            big = np.flatnonzero(inside > tolerance_s)
            if big.size:
                k = int(big[np.argmax(inside[big])])
                files = (c.get("_hole_files") or [])[k:k + 1]
                where_gap = ""
                if files and files[0][0] is not None:
                    fb, fa = files[0]
                    where_gap = f" (after a frame in {fb})" if fb == fa else f" (between {fb} and {fa})"
                r["flags"].append(f"{big.size} gap{'s' if big.size > 1 else ''} > {tolerance_s:g} s, longest "
                                  f"{holes[k, 0]:.2f}-{holes[k, 1]:.2f} s{where_gap}")
            elif length > 0 and r["missing_s"] / length > fraction_tolerance:
                r["flags"].append(f"{100 * r['missing_s'] / length:.1f} % of the window missing in "
                                  f"{np.count_nonzero(inside)} short gaps")
            if r["flags"]:
                last_file = f", last frame in {c['last_file']}" if c.get("last_file") else ""
                warnings.append(f"{where}: {span}{last_file}; {wtext}: {'; '.join(r['flags'])} ({pct})")
    return per, warnings


def coverage_record(coverage: dict, windows=None, *, source: str, flight_duration=None) -> tuple[dict, list]:
    """The ``coverage`` entry of the quality record and its warnings (each also logged as a WARNING).

    Parameters
    ----------
    coverage : dict
        Channel name -> output of :func:`channel_coverage`.
    windows : dict, optional
        Analysis windows, name -> (start, end), s from lift-off; ``None`` or empty: no check.
    source : str
        Telemetry directory or file named in the warnings.
    flight_duration : float, s, optional
        Flight duration from lift-off (the mission's ``trajectory.end_time``): the nominal span
        is then 0 to it; ``None`` takes the span of the longest channel (earliest first
        sample to latest last sample of all channels).

    Returns
    -------
    record : dict
        ``units``, ``nominal_span_s``, ``nominal_span_from`` (which of the two), ``gap_tolerance_s``,
        ``missing_fraction_tolerance``, ``windows_s`` and ``channels[name]``: the
        :func:`channel_coverage` keys, ``nominal_covered_fraction`` and ``windows[name]``
        (see :func:`check_windows`).
    warnings : list of str
        Plain-words lines, one per flagged channel and window.
    """
    windows = {k: (float(a), float(b)) for k, (a, b) in (windows or {}).items()}
    if flight_duration is not None:
        span = (0.0, float(flight_duration))
        span_from = f"mission flight duration (trajectory.end_time, {float(flight_duration):g} s from lift-off)"
    else:
        firsts = [c["first_time_s"] for c in coverage.values() if c.get("first_time_s") is not None]
        lasts = [c["last_time_s"] + c["sample_period_s"] for c in coverage.values()
                 if c.get("last_time_s") is not None]
        span = (min(firsts), max(lasts)) if firsts else (0.0, 0.0)
        span_from = "longest channel (earliest first to latest last sample; no flight duration given)"
    nominal, _ = check_windows(coverage, {"nominal": span}, source=source)
    per, warnings = check_windows(coverage, windows, source=source)
    channels = {}
    for ch, c in coverage.items():
        d = {k: v for k, v in c.items() if not k.startswith("_")}
        d["nominal_covered_fraction"] = nominal[ch]["nominal"]["covered_fraction"]
        d["windows"] = per[ch]
        channels[ch] = d
    for w in warnings:
        log.warning("%s", w)
    record = {"units": dict(COVERAGE_UNITS), "nominal_span_s": [float(span[0]), float(span[1])],
              "nominal_span_from": span_from, "gap_tolerance_s": GAP_TOLERANCE_S,
              "missing_fraction_tolerance": MISSING_FRACTION_TOLERANCE,
              "windows_s": {k: [a, b] for k, (a, b) in windows.items()}, "channels": channels}
    return record, warnings
