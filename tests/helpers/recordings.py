"""Small PFTM-1 recordings of a whole VV01-length flight (0-116 s), intact, cut short or with one lost frame.

Frames last 0.2 s (GNC, 5 samples at 25 Hz) and 0.1 s (LINS 40 samples at 400 Hz,
accelerometers 10 at 100 Hz), as the default recorder's; about 0.9 MB in all.
"""

import shutil
import struct
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
SOUNDING = ROOT / "resources" / "soundings" / "20110522_OUN_12Z.txt"
DURATION = 116.0  # s, the VV01 mission's trajectory.end_time


def recording_meta():
    """Meta of the test recorder: the real field lists, two accelerometer stations, real frame durations."""
    from postflight.flightdata import telemetry as tm

    return tm.validate_meta({
        "liftoff_utc": "2012-02-13T10:00:00Z",
        "stations_m": {"ins": 26.0, "lins": 12.8, "acc": [3.0, 22.0]},
        "channels": {
            "gnc": {"id": 1, "sample_rate_hz": 25.0, "samples_per_frame": 5, "fields": tm.gnc_fields()},
            "lins": {"id": 2, "sample_rate_hz": 400.0, "samples_per_frame": 40, "fields": tm.lins_fields()},
            "acc": {"id": 3, "sample_rate_hz": 100.0, "samples_per_frame": 10, "fields": tm.acc_fields(2)},
        },
    })


def frames(data: bytes):
    """(offset, channel id, time µs) of every frame of an intact stream."""
    out, p = [], 0
    while p < len(data):
        ch, n = data[p + 5], struct.unpack(">H", data[p + 6:p + 8])[0]
        out.append((p, ch, struct.unpack(">q", data[p + 12:p + 20])[0]))
        p += 20 + n + 2
    return out


def write_recording(directory, *, seed=0):
    """An intact recording of 0-116 s in ``directory`` (one ``telemetry_000.pftm``), with a sounding."""
    from postflight.flightdata import telemetry as tm

    meta = recording_meta()
    rng = np.random.default_rng(seed)
    channels = {n: (0.0, rng.standard_normal((int(round(DURATION * c["sample_rate_hz"])), len(c["fields"])))
                    .astype(np.float32)) for n, c in meta["channels"].items()}
    d = Path(directory)
    tm.write_telemetry(d, meta, channels)
    shutil.copyfile(SOUNDING, d / "sounding.txt")
    return d / "telemetry_000.pftm"


def cut_at(path, t_s, *, extra=10):
    """Cut the stream before its first frame at or after ``t_s`` (s), keeping ``extra`` bytes of that frame."""
    data = Path(path).read_bytes()
    off = next(p for p, _, t in frames(data) if t >= round(t_s * 1e6))
    Path(path).write_bytes(data[:off + extra])
    return off + extra


def drop_frame(path, channel_id, t_s):
    """Remove the frame of ``channel_id`` starting at ``t_s`` (s) from the stream."""
    data = Path(path).read_bytes()
    fr = frames(data)
    i = next(i for i, (p, c, t) in enumerate(fr) if c == channel_id and t == round(t_s * 1e6))
    end = fr[i + 1][0] if i + 1 < len(fr) else len(data)
    Path(path).write_bytes(data[:fr[i][0]] + data[end:])
