"""PFTM-1 recorder telemetry: frame format, meta.yaml, encoder with fault injection, robust decoder.

The format is specified in ``docs/telemetry-format.md``. A telemetry directory holds one or
more ``*.pftm`` frame streams and a ``meta.yaml``; :func:`decode_directory` turns it into one
``xarray.Dataset`` per channel (``gnc``, ``lins``, ``acc``) plus a quality record, and
:func:`write_telemetry` writes such a directory (optionally with injected faults).

The byte-level work (sync search, CRC-16/CCITT-FALSE, header fields, payload byteswap into
the output arrays, time axis) runs in numba kernels; per-frame bookkeeping (duplicates,
ordering, counter gaps) is numpy/Python over a few thousand frames. The CRC is about half of
the decode time (``benchmarks/bench_decode.py``). It stays on one thread: CRCs of all frames
in a numba ``prange`` measured 2x faster on an idle 2-core machine (1.4 against 2.9 ms for
the benchmark's 9.6 MB) but 2.5x slower than one thread when other jobs load both cores.
"""

from __future__ import annotations

import logging
import math
from pathlib import Path

import numba
import numpy as np
import xarray as xr
import yaml

from ..errors import ConfigError, TelemetryError
from .coverage import channel_coverage, coverage_record

__all__ = [
    "SYNC",
    "VERSION",
    "HEADER_SIZE",
    "CRC_SIZE",
    "CHANNEL_IDS",
    "FAULT_KINDS",
    "crc16",
    "gnc_fields",
    "lins_fields",
    "acc_fields",
    "default_meta",
    "validate_meta",
    "read_meta",
    "write_meta",
    "encode_frame",
    "encode_channel",
    "write_telemetry",
    "decode_stream",
    "decode_directory",
]

log = logging.getLogger(__name__)

SYNC = b"\x1a\xcf\xfc\x1d"
VERSION = 1
HEADER_SIZE = 20
CRC_SIZE = 2
CHANNEL_IDS = {"gnc": 1, "lins": 2, "acc": 3}
FAULT_KINDS = ("drop", "bitflip", "truncate", "garbage", "duplicate", "swap")
_SYNC_BYTE0 = SYNC[0]

# --------------------------------------------------------------------------- CRC tables
def _crc_tables() -> np.ndarray:
    """Slice-by-16 tables for CRC-16/CCITT-FALSE (poly 0x1021, MSB first).

    ``T[k, b]`` is the register contribution of byte ``b`` followed by ``k`` zero bytes. int32
    keeps the tables at 16 kB, well inside L1 (int64 measured 15% slower).
    """
    t = np.zeros((16, 256), np.int64)
    for i in range(256):
        c = i << 8
        for _ in range(8):
            c = ((c << 1) ^ 0x1021) if c & 0x8000 else (c << 1)
        t[0, i] = c & 0xFFFF
    for k in range(1, 16):
        v = t[k - 1]
        t[k] = ((v << 8) & 0xFFFF) ^ t[0][(v >> 8) & 0xFF]
    return t.astype(np.int32)


_T = _crc_tables()


@numba.njit(cache=True, nogil=True)
def _crc_kernel(buf, start, stop, T):  # pragma: no cover - compiled
    """CRC-16/CCITT-FALSE of buf[start:stop], 16 bytes per step.

    Only the first two bytes of a step depend on the register; their lookups are xored in
    last, so the other fourteen overlap the previous step (measured 1.5x faster than xoring in
    byte order, which chains all sixteen on the register; 1.8x faster than slice-by-8).
    """
    c = np.int64(0xFFFF)
    i = start
    while i + 16 <= stop:
        b = buf[i:i + 16]
        x = (T[13, b[2]] ^ T[12, b[3]] ^ T[11, b[4]] ^ T[10, b[5]] ^ T[9, b[6]] ^ T[8, b[7]]
             ^ T[7, b[8]] ^ T[6, b[9]] ^ T[5, b[10]] ^ T[4, b[11]] ^ T[3, b[12]]
             ^ T[2, b[13]] ^ T[1, b[14]] ^ T[0, b[15]])
        c = x ^ T[15, ((c >> 8) ^ b[0]) & 0xFF] ^ T[14, (c ^ b[1]) & 0xFF]
        i += 16
    while i < stop:
        c = ((c << 8) & 0xFFFF) ^ T[0, ((c >> 8) ^ buf[i]) & 0xFF]
        i += 1
    return c


@numba.njit(cache=True, nogil=True)
def _crc_rows(frames, T, out):  # pragma: no cover - compiled
    """CRC of bytes 4..L-3 of every row of a (nframes, L) uint8 array into out."""
    L = frames.shape[1]
    for r in range(frames.shape[0]):
        out[r] = _crc_kernel(frames[r], 4, L - 2, T)


def crc16(data) -> int:
    """CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final xor) of ``data``.

    Parameters
    ----------
    data : bytes-like
        Bytes to checksum.

    Returns
    -------
    int
        The 16-bit CRC (``crc16(b"123456789") == 0x29B1``).
    """
    buf = np.frombuffer(bytes(data), np.uint8)
    return int(_crc_kernel(buf, 0, buf.size, _T))


# --------------------------------------------------------------------------- scanner
# Record kinds produced by the scanner.
_GOOD, _CRC_FAIL, _SKIP, _UNKNOWN, _BAD_LENGTH, _BAD_VERSION = 0, 1, 2, 3, 4, 5
# Frame-candidate statuses.
_INVALID, _VALID, _VALID_UNKNOWN, _VALID_MISMATCH = 0, 1, 2, 3


@numba.njit(cache=True, nogil=True)
def _is_sync(buf, p, n):  # pragma: no cover - compiled
    return (p + 4 <= n and buf[p] == 0x1A and buf[p + 1] == 0xCF
            and buf[p + 2] == 0xFC and buf[p + 3] == 0x1D)


@numba.njit(cache=True, nogil=True)
def _find_sync(buf, p, stop):  # pragma: no cover - compiled
    """First sync marker starting in [p, stop) and fitting in the buffer, else stop."""
    n = buf.size
    while p < stop:
        if buf[p] == 0x1A and _is_sync(buf, p, n):
            return p
        p += 1
    return stop


@numba.njit(cache=True, nogil=True)
def _candidate(buf, p, explen, T):  # pragma: no cover - compiled
    """Status and total length of the frame candidate at sync position p."""
    n = buf.size
    if p + HEADER_SIZE > n:
        return _INVALID, 0
    ch = np.int64(buf[p + 5])
    N = (np.int64(buf[p + 6]) << 8) | np.int64(buf[p + 7])
    L = N + HEADER_SIZE + CRC_SIZE
    if p + L > n:
        return _INVALID, L
    stored = (np.int64(buf[p + L - 2]) << 8) | np.int64(buf[p + L - 1])
    if _crc_kernel(buf, p + 4, p + L - 2, T) != stored:
        return _INVALID, L
    e = explen[ch]
    if e < 0:
        return _VALID_UNKNOWN, L
    if e != N:
        return _VALID_MISMATCH, L
    return _VALID, L


@numba.njit(cache=True, nogil=True)
def _scan(buf, pos, explen, T, recs):  # pragma: no cover - compiled
    """Walk the stream from pos, writing records (kind, offset, channel, length) into recs.

    Returns (number of records, position reached). Stops early when recs is full or on a
    fatal record (_BAD_LENGTH, _BAD_VERSION).
    """
    n = buf.size
    k = 0
    cap = recs.shape[0]
    while pos < n and k < cap:
        accepted = False
        st = _INVALID
        L = 0
        if _is_sync(buf, pos, n):
            st, L = _candidate(buf, pos, explen, T)
            if st != _INVALID:
                accepted = True
                end = pos + L
                if not (end == n or _is_sync(buf, end, n)):
                    # Unconfirmed: reject if a valid frame starts inside this one (a CRC
                    # false positive on a truncated or spliced frame must not swallow it).
                    q = _find_sync(buf, pos + 1, end)
                    while q < end:
                        st2, L2 = _candidate(buf, q, explen, T)
                        if st2 == _VALID or st2 == _VALID_UNKNOWN:
                            accepted = False
                            break
                        q = _find_sync(buf, q + 1, end)
                    if st == _VALID_MISMATCH:
                        accepted = False  # too weak to call the meta wrong
        if accepted:
            recs[k, 1] = pos
            recs[k, 2] = buf[pos + 5]
            recs[k, 3] = L
            if buf[pos + 4] != VERSION:
                recs[k, 0] = _BAD_VERSION
                return k + 1, pos
            if st == _VALID_MISMATCH:
                recs[k, 0] = _BAD_LENGTH
                return k + 1, pos
            recs[k, 0] = _GOOD if st == _VALID else _UNKNOWN
            k += 1
            pos += L
        else:
            is_frame = _is_sync(buf, pos, n)
            q = _find_sync(buf, pos + 1, n)
            recs[k, 0] = _CRC_FAIL if is_frame else _SKIP
            recs[k, 1] = pos
            recs[k, 2] = buf[pos + 5] if (is_frame and pos + 6 <= n) else -1
            recs[k, 3] = q - pos
            k += 1
            pos = q
    return k, pos


@numba.njit(cache=True, nogil=True)
def _place(buf, offsets, starts, nvalues, nfields, out):  # pragma: no cover - compiled
    """Byteswap the payloads of the frames at offsets into out (flat uint32 view of the
    native float32 samples), frame i from sample starts[i] on, nvalues values per frame.

    Written on per-frame slices so that LLVM vectorises the inner loop (20x faster than
    indexing buf and out at computed offsets); uint32 shift counts keep it in 32 bits.
    """
    for i in range(offsets.size):
        src = buf[offsets[i] + HEADER_SIZE:offsets[i] + HEADER_SIZE + 4 * nvalues]
        dst = out[starts[i] * nfields:starts[i] * nfields + nvalues]
        for j in range(nvalues):
            dst[j] = ((np.uint32(src[4 * j]) << np.uint32(24))
                      | (np.uint32(src[4 * j + 1]) << np.uint32(16))
                      | (np.uint32(src[4 * j + 2]) << np.uint32(8)) | np.uint32(src[4 * j + 3]))


@numba.njit(cache=True, nogil=True)
def _time_axis(t0, fs, n):  # pragma: no cover - compiled
    """``t0 + arange(n) / fs`` (bit-identical to numpy) in one pass and one allocation."""
    out = np.empty(n)
    for i in range(n):
        out[i] = t0 + i / fs
    return out


# --------------------------------------------------------------------------- meta.yaml
def gnc_fields() -> list[dict]:
    """Fields of the GNC channel, in payload order (names from docs/conventions.md)."""
    f = [{"name": f"ins_q{i}", "units": "1",
          "long_name": f"INS attitude quaternion component {i} (scalar first)"} for i in range(4)]
    for ax, sym in (("roll", "p"), ("pitch", "q"), ("yaw", "r")):
        f.append({"name": f"rate_{ax}_est", "units": "degree/s",
                  "long_name": f"on-board estimated {ax} rate {sym}"})
    for pl in ("pitch", "yaw"):
        f.append({"name": f"attitude_error_{pl}", "units": "degree",
                  "long_name": f"guidance attitude error, {pl} plane"})
    for pl in ("pitch", "yaw"):
        f.append({"name": f"tvc_{pl}_cmd", "units": "degree",
                  "long_name": f"commanded TVC deflection, {pl} plane"})
    f.append({"name": "nav_velocity", "units": "m/s", "long_name": "navigation velocity"})
    f.append({"name": "nav_altitude", "units": "m", "long_name": "navigation altitude"})
    for pl in ("pitch", "yaw"):
        f.append({"name": f"drift_velocity_{pl}", "units": "m/s",
                  "long_name": f"drift velocity w.r.t. the reference trajectory, {pl} plane"})
    return f


def lins_fields() -> list[dict]:
    """Fields of the LINS channel, in payload order."""
    return [{"name": f"rate_{ax}", "units": "degree/s", "long_name": f"LINS {ax} rate"}
            for ax in ("roll", "pitch", "yaw")]


def acc_fields(n_stations: int) -> list[dict]:
    """Fields of the accelerometer channel: ``acc_pitch_1..K`` then ``acc_yaw_1..K``.

    Parameters
    ----------
    n_stations : int
        Number of accelerometer stations K.

    Returns
    -------
    list of dict
        ``name``, ``units`` (m/s2) and ``long_name`` of each field, in frame order.
    """
    return [{"name": f"acc_{pl}_{k}", "units": "m/s2",
             "long_name": f"lateral acceleration, {pl} plane, accelerometer {k}"}
            for pl in ("pitch", "yaw") for k in range(1, n_stations + 1)]


def _spf(rate: float, target: float = 0.1) -> int:
    """Samples per frame: about ``target`` s of data, at least 1."""
    return max(1, int(round(rate * target)))


def default_meta(mission, *, liftoff_utc: str | None = None) -> dict:
    """The meta.yaml mapping for a mission's recorder.

    Parameters
    ----------
    mission : postflight.vehicle.mission.Mission
        Gives the stations (``mission.stations``, m), the LINS and accelerometer rates
        (``sensors.lins_sample_rate``, ``sensors.accelerometer_sample_rate``, Hz) and the GNC
        rate (``control.sample_rate``, Hz).
    liftoff_utc : str, optional
        Lift-off time, ISO 8601 UTC (``"2012-02-13T10:00:00Z"``). ``None`` takes
        ``launch.liftoff_utc`` from the mission file if present (a string or a quantity entry
        whose value is a string), else ``"1970-01-01T00:00:00Z"`` (unknown).

    Returns
    -------
    dict
        Valid meta mapping. Samples per frame: 0.2 s for GNC (5 at 25 Hz), 0.1 s for LINS and
        accelerometers (390 at 3.9 kHz, 65 at 650 Hz).
    """
    if liftoff_utc is None:
        entry = (mission.spec.get("launch") or {}).get("liftoff_utc")
        if isinstance(entry, dict):
            entry = entry.get("value")
        liftoff_utc = str(entry) if entry else "1970-01-01T00:00:00Z"
    st = mission.stations
    gnc_rate = float(mission.q("control", "sample_rate"))
    lins_rate = float(mission.q("sensors", "lins_sample_rate"))
    acc_rate = float(mission.q("sensors", "accelerometer_sample_rate"))
    acc = [float(x) for x in np.atleast_1d(st["acc"])]
    meta = {
        "liftoff_utc": liftoff_utc,
        "stations_m": {"ins": float(st["ins"]), "lins": float(st["lins"]), "acc": acc},
        "channels": {
            "gnc": {"id": 1, "sample_rate_hz": gnc_rate, "samples_per_frame": _spf(gnc_rate, 0.2),
                    "fields": gnc_fields()},
            "lins": {"id": 2, "sample_rate_hz": lins_rate, "samples_per_frame": _spf(lins_rate),
                     "fields": lins_fields()},
            "acc": {"id": 3, "sample_rate_hz": acc_rate, "samples_per_frame": _spf(acc_rate),
                    "fields": acc_fields(len(acc))},
        },
    }
    return validate_meta(meta, "<default_meta>")


def validate_meta(meta: dict, source="meta.yaml") -> dict:
    """Check a meta mapping against ``workflow/schemas/telemetry-meta.schema.yaml`` and for consistency.

    Parameters
    ----------
    meta : dict
        The mapping.
    source : str or Path
        Name used in error messages.

    Returns
    -------
    dict
        ``meta`` itself.

    Raises
    ------
    TelemetryError
        Naming ``source`` and the key: schema violation, duplicate channel id or field name,
        accelerometer fields not matching the stations, payload larger than 65535 bytes.
    """
    from ..config import validate

    try:
        validate(meta, "telemetry-meta", source)
    except ConfigError as e:
        raise TelemetryError(str(e)) from e
    ids = [c["id"] for c in meta["channels"].values()]
    if len(set(ids)) != len(ids):
        raise TelemetryError(f"{source}: key channels: channel ids {ids} are not unique")
    for name, ch in meta["channels"].items():
        names = [f["name"] for f in ch["fields"]]
        if len(set(names)) != len(names):
            raise TelemetryError(f"{source}: key channels.{name}.fields: duplicate field names")
        n = ch["samples_per_frame"] * len(names) * 4
        if n > 0xFFFF:
            raise TelemetryError(f"{source}: key channels.{name}: payload {n} bytes exceeds 65535 "
                                 f"(samples_per_frame x fields x 4)")
    k = len(meta["stations_m"]["acc"])
    want = {f["name"] for f in acc_fields(k)}
    have = {f["name"] for f in meta["channels"]["acc"]["fields"]}
    if want != have:
        raise TelemetryError(f"{source}: key channels.acc.fields: expected acc_pitch_1..{k} and "
                             f"acc_yaw_1..{k} for the {k} stations of stations_m.acc, got "
                             f"{sorted(have)}")
    return meta


def read_meta(directory) -> dict:
    """Read and validate ``DIRECTORY/meta.yaml`` (TelemetryError naming the file on any problem).

    Parameters
    ----------
    directory : path-like
        Telemetry directory.

    Returns
    -------
    dict
        The validated meta mapping (docs/telemetry-format.md).
    """
    path = Path(directory) / "meta.yaml"
    try:
        meta = yaml.safe_load(path.read_text())
    except OSError as e:
        raise TelemetryError(f"{path}: cannot read ({e.strerror})") from e
    except yaml.YAMLError as e:
        raise TelemetryError(f"{path}: invalid YAML ({e})") from e
    if not isinstance(meta, dict):
        raise TelemetryError(f"{path}: expected a mapping at top level")
    return validate_meta(meta, path)


def write_meta(directory, meta: dict) -> Path:
    """Validate ``meta`` and write it to ``DIRECTORY/meta.yaml``; returns the path.

    Parameters
    ----------
    directory : path-like
        Telemetry directory (created if needed).
    meta : dict
        Meta mapping (docs/telemetry-format.md), validated before writing.

    Returns
    -------
    pathlib.Path
        ``DIRECTORY/meta.yaml``.
    """
    validate_meta(meta, "<meta>")
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    path = d / "meta.yaml"
    path.write_text(yaml.safe_dump(meta, sort_keys=False, default_flow_style=None))
    return path


# --------------------------------------------------------------------------- encoder
_HDR = np.dtype([("sync", "u1", (4,)), ("version", "u1"), ("channel", "u1"), ("length", ">u2"),
                 ("counter", ">u4"), ("time_us", ">i8")])


def encode_channel(channel_id: int, counter_start: int, time_us, samples, *, version: int = VERSION
                   ) -> np.ndarray:
    """Encode frames of one channel as a ``(nframes, 22 + N)`` uint8 array.

    Parameters
    ----------
    channel_id : int
        Channel id byte.
    counter_start : int
        Counter of the first frame (wraps at 2**32).
    time_us : array_like of int, µs
        Time of the first sample of each frame, from lift-off.
    samples : array_like, shape (nframes, samples_per_frame, nfields)
        Payload values (stored as big-endian float32).
    version : int
        Version byte (1; other values only to test the decoder).
    """
    samples = np.asarray(samples, np.float32)
    nf = samples.shape[0]
    N = samples[0].size * 4
    hdr = np.zeros(nf, _HDR)
    hdr["sync"] = np.frombuffer(SYNC, np.uint8)
    hdr["version"] = version
    hdr["channel"] = channel_id
    hdr["length"] = N
    hdr["counter"] = (np.int64(counter_start) + np.arange(nf, dtype=np.int64)) % (1 << 32)
    hdr["time_us"] = np.asarray(time_us, np.int64)
    frames = np.empty((nf, HEADER_SIZE + N + CRC_SIZE), np.uint8)
    frames[:, :HEADER_SIZE] = hdr.view(np.uint8).reshape(nf, HEADER_SIZE)
    frames[:, HEADER_SIZE:HEADER_SIZE + N] = samples.astype(">f4").reshape(nf, -1).view(np.uint8)
    crc = np.empty(nf, np.int64)
    _crc_rows(frames, _T, crc)
    frames[:, -2] = crc >> 8
    frames[:, -1] = crc & 0xFF
    return frames


def encode_frame(channel_id: int, counter: int, time_us: int, samples, *, version: int = VERSION
                 ) -> bytes:
    """Encode one PFTM-1 frame.

    Parameters
    ----------
    channel_id : int
        Channel id byte.
    counter : int
        Frame counter (uint32).
    time_us : int, µs
        Time of the first sample from lift-off.
    samples : array_like, shape (samples_per_frame, nfields)
        Payload values (big-endian float32, sample-major).
    version : int
        Version byte.
    """
    s = np.asarray(samples, np.float32)
    return encode_channel(channel_id, counter, [time_us], s[None], version=version).tobytes()


def _channel_frames(meta, name, time_s, samples, counter_start):
    ch = meta["channels"][name]
    spf, fs = ch["samples_per_frame"], float(ch["sample_rate_hz"])
    nfields = len(ch["fields"])
    samples = np.asarray(samples, np.float32)
    if samples.ndim != 2 or samples.shape[1] != nfields:
        raise ValueError(f"channels[{name!r}]: expected samples of shape (n, {nfields}) in meta "
                         f"field order, got {samples.shape}")
    n = samples.shape[0]
    nf = max(1, math.ceil(n / spf))
    pad = np.full((nf * spf, nfields), np.nan, np.float32)
    pad[:n] = samples
    t_us = np.round((float(time_s) + np.arange(nf) * spf / fs) * 1e6).astype(np.int64)
    return encode_channel(ch["id"], counter_start, t_us, pad.reshape(nf, spf, nfields)), t_us


def write_telemetry(directory, meta: dict, channels: dict, *, files: int = 1, faults: dict | None = None,
                    rng=None, counter_start: int = 0) -> dict:
    """Write a PFTM-1 telemetry directory (``*.pftm`` streams and ``meta.yaml``).

    Frames of all channels are interleaved in time order (ties by channel id) and the stream
    is split at frame boundaries into ``files`` files ``telemetry_000.pftm``, ... . A last
    incomplete frame is padded with NaN (the decoder trims trailing all-NaN samples).

    Parameters
    ----------
    directory : str or Path
        Output directory (created).
    meta : dict
        Meta mapping (see :func:`default_meta`), written to ``meta.yaml``.
    channels : dict
        ``{"gnc"|"lins"|"acc": (time_s, samples)}``: time of the first sample (s from
        lift-off) and a ``(n, nfields)`` array in meta field order (stored as float32).
    files : int
        Number of ``*.pftm`` files.
    faults : dict, optional
        Fault rates per frame, keys from :data:`FAULT_KINDS`: ``drop`` (frame omitted),
        ``bitflip`` (one bit flipped), ``truncate`` (frame cut after 1..L-1 bytes),
        ``garbage`` (1-64 bytes without 0x1A inserted before the frame), ``duplicate`` (frame
        written twice), ``swap`` (frame exchanged with the next frame of its channel). The
        rates must sum to at most 1. Faults are isolated (the stream neighbours of a fault are
        intact) and never hit the first or last frame of a channel, so that every one is
        observable and the decoder's quality counts can be predicted exactly.
    rng : numpy.random.Generator, optional
        Source of the fault draws; required when ``faults`` has a non-zero rate.
    counter_start : int
        Counter of every channel's first frame (to exercise the 2**32 wrap).

    Returns
    -------
    dict
        Exact counts of what was written and injected: ``files`` (names), ``frames``,
        ``dropped``, ``bitflip``, ``truncated``, ``duplicated``, ``swapped``, ``lost`` (sum of
        dropped, bitflip, truncated) and ``lost_runs`` (runs of consecutive lost frames), each
        ``{channel: n}``; ``garbage`` (insertions), ``garbage_bytes``; and the stream-level
        counts the decoder must report: ``crc_failures``, ``resyncs``, ``bytes_skipped``.
    """
    validate_meta(meta, "<meta>")
    faults = dict(faults or {})
    unknown = sorted(set(faults) - set(FAULT_KINDS))
    if unknown:
        raise ValueError(f"faults: unknown fault kind {unknown[0]!r} (expected one of {', '.join(FAULT_KINDS)})")
    rates = np.array([float(faults.get(k, 0.0)) for k in FAULT_KINDS])
    if np.any(rates < 0) or rates.sum() > 1:
        raise ValueError(f"faults: rates must be >= 0 and sum to at most 1, got {faults}")
    if rates.sum() > 0 and rng is None:
        raise ValueError("rng: a numpy Generator is required to inject faults")
    if files < 1:
        raise ValueError(f"files: expected >= 1, got {files}")
    unknown = sorted(set(channels) - set(meta["channels"]))
    if unknown:
        raise ValueError(f"channels: unknown channel {unknown[0]!r} (expected {sorted(meta['channels'])})")

    per = {}
    keys = []
    for name, (t0, samples) in channels.items():
        fr, t_us = _channel_frames(meta, name, t0, samples, counter_start)
        per[name] = fr
        cid = meta["channels"][name]["id"]
        keys += [(int(t), cid, name, j) for j, t in enumerate(t_us)]
    keys.sort()
    stream = [(name, j) for _, _, name, j in keys]
    n = len(stream)
    names = list(channels)
    zero = {c: 0 for c in names}
    rep = {"frames": {c: int(per[c].shape[0]) for c in names}, "dropped": dict(zero),
           "bitflip": dict(zero), "truncated": dict(zero), "duplicated": dict(zero),
           "swapped": dict(zero), "garbage": 0, "garbage_bytes": 0, "crc_failures": 0,
           "resyncs": 0, "bytes_skipped": 0}

    # -- plan isolated faults
    plan: list = [None] * n
    if rates.sum() > 0:
        protected = np.zeros(n, bool)
        first, last = {}, {}
        for i, (c, j) in enumerate(stream):
            first.setdefault(c, i)
            last[c] = i
        protected[list(first.values())] = True
        protected[list(last.values())] = True
        reserved = np.zeros(n, bool)
        cum = np.cumsum(rates)
        for i in range(1, n - 1):
            if reserved[i]:
                continue
            u = rng.random()
            kind_i = int(np.searchsorted(cum, u, side="right"))
            if kind_i >= len(FAULT_KINDS):
                continue
            kind = FAULT_KINDS[kind_i]
            if kind == "swap":
                c = stream[i][0]
                j = next((m for m in range(i + 1, n) if stream[m][0] == c), None)
                if j is None or protected[i] or protected[j] or reserved[i:j + 2].any():
                    continue
                plan[i] = ("swap", j)
                plan[j] = ("swapped", i)
                reserved[i - 1:j + 2] = True
                continue
            if kind in ("drop", "bitflip", "truncate") and protected[i]:
                continue
            plan[i] = (kind,)
            reserved[i - 1:i + 2] = True

    # -- build the pieces
    order = list(range(n))
    for i, p in enumerate(plan):
        if p is not None and p[0] == "swap":
            order[i], order[p[1]] = order[p[1]], order[i]
    lost = {c: [] for c in names}
    pieces: list[bytes] = []
    for i in range(n):
        c, j = stream[order[i]]
        frame = per[c][j].tobytes()
        p = plan[i]
        kind = p[0] if p else None
        if kind == "drop":
            rep["dropped"][c] += 1
            lost[c].append(j)
        elif kind == "bitflip":
            b = bytearray(frame)
            off = int(rng.integers(0, len(b)))
            b[off] ^= 1 << int(rng.integers(0, 8))
            pieces.append(bytes(b))
            rep["bitflip"][c] += 1
            lost[c].append(j)
            rep["crc_failures"] += off >= 4
            rep["resyncs"] += 1
            rep["bytes_skipped"] += len(b)
        elif kind == "truncate":
            k = int(rng.integers(1, len(frame)))
            if k == len(frame) - 1 and frame[-1] == _SYNC_BYTE0:
                k -= 1  # else the next frame's first byte would restore the frame exactly
            pieces.append(frame[:k])
            rep["truncated"][c] += 1
            lost[c].append(j)
            rep["crc_failures"] += k >= 4
            rep["resyncs"] += 1
            rep["bytes_skipped"] += k
        elif kind == "garbage":
            g = int(rng.integers(1, 65))
            vals = rng.integers(0, 255, g).astype(np.uint8)
            vals[vals >= _SYNC_BYTE0] += 1  # never 0x1A: no sync marker can start in garbage
            pieces.append(vals.tobytes())
            pieces.append(frame)
            rep["garbage"] += 1
            rep["garbage_bytes"] += g
            rep["resyncs"] += 1
            rep["bytes_skipped"] += g
        elif kind == "duplicate":
            pieces += [frame, frame]
            rep["duplicated"][c] += 1
        else:
            if kind == "swap":
                rep["swapped"][stream[order[i]][0]] += 1
            pieces.append(frame)
    rep["lost"] = {c: len(v) for c, v in lost.items()}
    rep["lost_runs"] = {c: int(np.count_nonzero(np.diff(sorted(v)) != 1)) + 1 if v else 0
                        for c, v in lost.items()}

    # -- write files
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    write_meta(d, meta)
    bounds = np.linspace(0, len(pieces), files + 1).round().astype(int)
    rep["files"] = []
    for f in range(files):
        fname = f"telemetry_{f:03d}.pftm"
        (d / fname).write_bytes(b"".join(pieces[bounds[f]:bounds[f + 1]]))
        rep["files"].append(fname)
    return rep


# --------------------------------------------------------------------------- decoder
class _FileScan:
    """Records of one scanned stream."""

    def __init__(self, name, buf, recs):
        self.name, self.buf, self.recs = name, buf, recs


def _explen(meta) -> np.ndarray:
    e = np.full(256, -1, np.int64)
    for ch in meta["channels"].values():
        e[ch["id"]] = ch["samples_per_frame"] * len(ch["fields"]) * 4
    return e


def _describe_ids(meta) -> dict:
    return {ch["id"]: name for name, ch in meta["channels"].items()}


def _scan_stream(data, meta, filename) -> _FileScan:
    buf = np.frombuffer(data, np.uint8)
    n = buf.size
    if n == 0:
        raise TelemetryError(f"{filename}: offset 0: empty file, expected PFTM-1 frames")
    explen = _explen(meta)
    chunks = []
    pos = 0
    cap = n // (HEADER_SIZE + CRC_SIZE + int(explen[explen >= 0].min())) + 64
    while pos < n:
        recs = np.empty((cap, 4), np.int64)
        k, pos = _scan(buf, pos, explen, _T, recs)
        recs = recs[:k]
        chunks.append(recs)
        if k and recs[-1, 0] in (_BAD_LENGTH, _BAD_VERSION):
            _raise_fatal(recs[-1], buf, meta, filename)
        cap *= 2
    recs = np.concatenate(chunks) if len(chunks) > 1 else chunks[0]
    valid = np.count_nonzero((recs[:, 0] == _GOOD) | (recs[:, 0] == _UNKNOWN))
    if valid == 0:
        bad = recs[recs[:, 0] == _CRC_FAIL]
        if bad.size:
            p = int(bad[0, 1])
            if p + 5 <= n and buf[p + 4] != VERSION:
                raise TelemetryError(f"{filename}: offset {p}: unknown format version {buf[p + 4]} "
                                     f"(expected {VERSION}); no valid PFTM-1 frame in the file")
        head = bytes(buf[:4]).hex(" ")
        raise TelemetryError(f"{filename}: offset 0: not a PFTM-1 stream (no frame with sync marker "
                             f"1a cf fc 1d and a valid CRC in {n} bytes; file starts {head})")
    return _FileScan(filename, buf, recs)


def _raise_fatal(rec, buf, meta, filename):
    kind, p, ch, L = (int(x) for x in rec)
    if kind == _BAD_VERSION:
        raise TelemetryError(f"{filename}: offset {p}: unknown format version {buf[p + 4]} "
                             f"(expected {VERSION})")
    name = _describe_ids(meta)[ch]
    c = meta["channels"][name]
    raise TelemetryError(
        f"{filename}: offset {p}: channel {ch} ({name}) frame has payload length "
        f"{L - HEADER_SIZE - CRC_SIZE} bytes with a valid CRC, but meta.yaml says "
        f"{c['samples_per_frame']} samples x {len(c['fields'])} fields x 4 = "
        f"{c['samples_per_frame'] * len(c['fields']) * 4} bytes")


@numba.njit(cache=True, nogil=True)
def _headers(buf, offsets):  # pragma: no cover - compiled
    """Counters (uint32, as int64) and times (int64 µs) of the frames at offsets."""
    counter = np.empty(offsets.size, np.int64)
    t_us = np.empty(offsets.size, np.int64)
    for i in range(offsets.size):
        h = buf[offsets[i] + 8:offsets[i] + HEADER_SIZE]
        c = np.int64(0)
        for k in range(4):
            c = (c << 8) | h[k]
        t = np.int64(0)
        for k in range(4, 12):
            t = (t << 8) | h[k]  # the first byte ends in the sign bit: two's complement
        counter[i] = c
        t_us[i] = t
    return counter, t_us


def _first_copies(ctr, tus) -> np.ndarray:
    """Mask of the frames whose (counter, time) no earlier frame (in arrival order) carries."""
    order = np.lexsort((ctr, tus))  # stable: equal keys stay in arrival order
    c, t = ctr[order], tus[order]
    first = np.ones(order.size, bool)
    first[1:] = (c[1:] != c[:-1]) | (t[1:] != t[:-1])
    keep = np.zeros(order.size, bool)
    keep[order[first]] = True
    return keep


def _frame_coverage(nsamp, start, spf, time, fs, names):
    """Coverage of one channel from its placed frames (a sample is present where a frame landed)."""
    d = np.zeros(nsamp + 1, np.int64)
    np.add.at(d, np.minimum(start, nsamp), 1)
    np.add.at(d, np.minimum(start + spf, nsamp), -1)
    present = np.cumsum(d[:-1]) > 0
    return channel_coverage(time, present, sample_rate=fs, frame_start=start, frame_file=names)


def _assemble(scans: list[_FileScan], meta: dict, *, source: str = "<stream>", windows=None,
              flight_duration=None):
    files_q = {}
    stream_q = {"frames_read": 0, "crc_failures": 0, "resyncs": 0, "bytes_skipped": 0,
                "unknown_channel_frames": 0, "bytes": 0}
    unknown_ids: dict[str, int] = {}
    good = []  # (file index, offsets, channel ids)
    for fi, s in enumerate(scans):
        r = s.recs
        kinds = r[:, 0]
        fail = (kinds == _CRC_FAIL) | (kinds == _SKIP)
        q = {"bytes": int(s.buf.size),
             "frames_read": int(np.count_nonzero(kinds == _GOOD)),
             "crc_failures": int(np.count_nonzero(kinds == _CRC_FAIL)),
             "resyncs": int(np.count_nonzero(fail)),
             "bytes_skipped": int(r[fail, 3].sum()),
             "unknown_channel_frames": int(np.count_nonzero(kinds == _UNKNOWN))}
        for cid in r[kinds == _UNKNOWN, 2]:
            unknown_ids[str(int(cid))] = unknown_ids.get(str(int(cid)), 0) + 1
        files_q[s.name] = q
        for k in stream_q:
            stream_q[k] += q[k]
        g = kinds == _GOOD
        good.append((r[g, 1], r[g, 2]))
    stream_q["unknown_channel_ids"] = unknown_ids

    groups = {}
    chan_q = {}
    cover = {}
    file_names = np.array([s.name for s in scans])
    for name, ch in meta["channels"].items():
        cid, spf, fs = ch["id"], ch["samples_per_frame"], float(ch["sample_rate_hz"])
        fields = ch["fields"]
        nfields = len(fields)
        fidx, offs, ctr, tus = [], [], [], []
        for fi, (o, c) in enumerate(good):
            o = o[c == cid]
            if o.size:
                cc, tt = _headers(scans[fi].buf, o)
                fidx.append(np.full(o.size, fi)), offs.append(o), ctr.append(cc), tus.append(tt)
        q = {"frames_read": 0, "frames_used": 0, "lost_frames": 0, "duplicates": 0,
             "duplicate_conflicts": 0, "out_of_order": 0, "time_gaps": 0, "overlaps": 0,
             "missing_samples": 0, "samples": 0}
        chan_q[name] = q
        if not offs:
            log.warning("channel %s (id %d): no frame in the telemetry", name, cid)
            groups[name] = _dataset(name, meta, np.zeros(0), np.zeros((0, nfields), np.float32))
            cover[name] = channel_coverage(np.zeros(0), np.zeros(0, bool), sample_rate=fs)
            continue
        fidx, offs, ctr, tus = (np.concatenate(a) for a in (fidx, offs, ctr, tus))
        q["frames_read"] = int(offs.size)
        # duplicates: same counter and time as an earlier frame (arrival order = files, offset)
        keep = _first_copies(ctr, tus)
        dup = np.flatnonzero(~keep)
        q["duplicates"] = int(dup.size)
        if dup.size:
            n_conf = 0
            lookup = {(int(ctr[i]), int(tus[i])): i for i in np.flatnonzero(keep)}
            N = spf * nfields * 4
            for i in dup:
                j = lookup[(int(ctr[i]), int(tus[i]))]
                a = scans[fidx[i]].buf[offs[i] + HEADER_SIZE: offs[i] + HEADER_SIZE + N]
                b = scans[fidx[j]].buf[offs[j] + HEADER_SIZE: offs[j] + HEADER_SIZE + N]
                n_conf += not np.array_equal(a, b)
            q["duplicate_conflicts"] = n_conf
            if n_conf:
                log.warning("channel %s: %d duplicated frames differ from the first copy (kept first)",
                            name, n_conf)
        k_idx = np.flatnonzero(keep)  # arrival order preserved (np.flatnonzero is ascending)
        fidx, offs, ctr, tus = fidx[k_idx], offs[k_idx], ctr[k_idx], tus[k_idx]
        running = np.maximum.accumulate(tus)
        q["out_of_order"] = int(np.count_nonzero(tus[1:] < running[:-1]))
        # place by time; counter gaps give lost frames
        srt = np.lexsort((ctr, tus))
        fidx, offs, ctr, tus = fidx[srt], offs[srt], ctr[srt], tus[srt]
        ref = int(tus[0])
        start = np.round((tus - ref) * (fs * 1e-6)).astype(np.int64)
        dstart = np.diff(start)
        dctr = np.diff(ctr) % (1 << 32)
        step = dstart // spf
        # a counter step that disagrees wildly with time (counter reset) falls back on time
        gaps = np.where((dctr >= 1) & (dctr <= np.maximum(step, 1) * 2 + 1), dctr - 1,
                        np.maximum(step - 1, 0))
        q["lost_frames"] = int(gaps.sum())
        q["time_gaps"] = int(np.count_nonzero(dstart > spf))
        over = dstart < spf
        q["overlaps"] = int(np.count_nonzero(over))
        if q["overlaps"]:
            log.warning("channel %s: %d frames overlap in time an earlier frame (later one wins)",
                        name, q["overlaps"])
        nsamp = int(start[-1]) + spf
        # payloads are byteswapped straight into the output; NaN only where no frame lands
        out = np.empty((nsamp, nfields), np.float32)
        ends = np.maximum.accumulate(start + spf)
        hole = start[1:] > ends[:-1]
        for a, b in zip(ends[:-1][hole], start[1:][hole]):
            out[a:b] = np.nan
        words = out.reshape(-1).view(np.uint32)
        for fi in np.unique(fidx):
            m = fidx == fi
            _place(scans[fi].buf, offs[m], start[m], spf * nfields, nfields, words)
        # trim the NaN padding of the last frame (never inner samples)
        allnan = np.isnan(out[nsamp - spf:]).all(axis=1)
        ntrim = 0
        while ntrim < spf and allnan[spf - 1 - ntrim]:
            ntrim += 1
        out = out[:nsamp - ntrim]
        q["frames_used"] = int(offs.size)
        q["samples"] = int(out.shape[0])
        covered = int(np.minimum(dstart, spf).sum()) + spf - ntrim  # starts are sorted
        q["missing_samples"] = int(out.shape[0] - covered)
        time = _time_axis(ref * 1e-6, fs, out.shape[0])
        groups[name] = _dataset(name, meta, time, out)
        cover[name] = _frame_coverage(out.shape[0], start, spf, time, fs, file_names[fidx])
    quality = {"format": "PFTM-1", "files": files_q, "stream": stream_q, "channels": chan_q}
    quality["coverage"], quality["coverage_warnings"] = coverage_record(
        cover, windows, source=source, flight_duration=flight_duration)
    return groups, quality


def _dataset(name, meta, time, values) -> xr.Dataset:
    ch = meta["channels"][name]
    data_vars = {}
    stations = meta["stations_m"]["acc"]
    for j, f in enumerate(ch["fields"]):
        attrs = {"units": f["units"], "long_name": f["long_name"]}
        if name == "acc":
            k = int(f["name"].rsplit("_", 1)[1])
            attrs["station"] = float(stations[k - 1])
        data_vars[f["name"]] = ("time", values[:, j], attrs)
    ds = xr.Dataset(data_vars, coords={"time": ("time", np.asarray(time, float),
                                                {"units": "s", "long_name": "time from lift-off",
                                                 "standard_name": "time"})})
    ds.attrs.update({"channel": name, "channel_id": ch["id"], "sample_rate_hz": float(ch["sample_rate_hz"]),
                     "liftoff_utc": meta["liftoff_utc"]})
    if name == "lins":
        ds.attrs["station_m"] = float(meta["stations_m"]["lins"])
    if name == "gnc":
        ds.attrs["ins_station_m"] = float(meta["stations_m"]["ins"])
    return ds


def decode_stream(data, meta: dict, filename: str = "<stream>", *, windows=None, flight_duration=None):
    """Decode one PFTM-1 byte stream.

    Parameters
    ----------
    data : bytes-like
        The stream.
    meta : dict
        Validated meta mapping (see :func:`read_meta`).
    filename : str
        Name used in error messages and in the quality record.
    windows, flight_duration
        As in :func:`decode_directory`.

    Returns
    -------
    groups : dict of str to xarray.Dataset
        One dataset per meta channel, float32 variables on a ``time`` coordinate (s from
        lift-off); missing samples are NaN.
    quality : dict
        See :func:`decode_directory`.

    Raises
    ------
    TelemetryError
        The stream holds no valid PFTM-1 frame, a CRC-valid frame carries another version, or
        a CRC-valid frame's payload length disagrees with meta (names file and byte offset).
    """
    return _assemble([_scan_stream(data, meta, filename)], meta, source=filename, windows=windows,
                     flight_duration=flight_duration)


def decode_directory(directory, *, windows=None, flight_duration=None):
    """Decode a telemetry directory (``meta.yaml`` and ``*.pftm`` files, in name order).

    Parameters
    ----------
    directory : str or Path
        Telemetry directory.
    windows : dict, optional
        Analysis windows to check the time coverage against, name -> (start, end), s from
        lift-off (the mission's ``diagnosis.feature_window``, ...); ``None``: no check.
    flight_duration : float, s, optional
        Flight duration from lift-off, the nominal span of the coverage record; ``None`` takes
        the span of the longest channel.

    Returns
    -------
    groups : dict of str to xarray.Dataset
        ``gnc``, ``lins``, ``acc``: one float32 variable per meta field on a ``time``
        coordinate (s from lift-off), ``units``/``long_name`` from meta; accelerometer
        variables carry their ``station`` (m). Missing samples are NaN, never interpolated.
    quality : dict
        ``files`` and ``stream`` (totals): ``bytes``, ``frames_read``, ``crc_failures``,
        ``resyncs``, ``bytes_skipped``, ``unknown_channel_frames`` (and ``unknown_channel_ids``);
        ``channels[name]``: ``frames_read`` (valid frames incl. duplicates), ``frames_used``,
        ``lost_frames`` (counter gaps), ``duplicates``, ``duplicate_conflicts``,
        ``out_of_order``, ``time_gaps``, ``overlaps``, ``missing_samples``, ``samples``;
        ``coverage`` (:func:`postflight.flightdata.coverage.coverage_record`: per channel first
        and last sample time, gaps, covered fraction of the nominal span and of each window) and
        ``coverage_warnings`` (plain-words lines, also logged as WARNING; empty when covered).
        Recoverable data are always returned: a coverage warning never raises.

    Raises
    ------
    TelemetryError
        Missing or invalid meta.yaml, no ``*.pftm`` file, or any error of :func:`decode_stream`.
    """
    d = Path(directory)
    if not d.is_dir():
        raise TelemetryError(f"{d}: not a telemetry directory")
    meta = read_meta(d)
    paths = sorted(d.glob("*.pftm"))
    if not paths:
        raise TelemetryError(f"{d}: no *.pftm file")
    scans = [_scan_stream(p.read_bytes(), meta, str(p)) for p in paths]
    for s, p in zip(scans, paths):
        s.name = p.name
    return _assemble(scans, meta, source=str(d), windows=windows, flight_duration=flight_duration)
