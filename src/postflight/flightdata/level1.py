"""Level-1 flight data: the NetCDF file the decoder writes and every analysis reads (docs/level1.md)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import xarray as xr

from ..errors import Level1Error
from ..provenance import read_group, write_dataset, write_json

__all__ = ["GROUPS", "REQUIRED_GROUPS", "OPTIONAL_GROUPS", "SCHEMA", "to_level1", "validate_level1", "write_level1",
           "read_level1", "read_quality", "absent_groups"]

GROUPS = ("gnc", "lins", "acc")
#: Groups every level-1 file has: the on-board GNC data and the accelerometers.
REQUIRED_GROUPS = ("gnc", "acc")
#: Groups a flight may lack (a launcher without a LINS, or whose LINS was lost): the analysis runs
#: without them and marks the features that need them unavailable (docs/level1.md, docs/verdict.md).
OPTIONAL_GROUPS = ("lins",)

# group -> variable -> (dims, units); the documented schema (docs/conventions.md, docs/level1.md)
SCHEMA: dict[str, dict[str, tuple[tuple[str, ...], str]]] = {
    "gnc": {
        **{f"ins_q{i}": (("time",), "1") for i in range(4)},
        **{f"rate_{a}_est": (("time",), "degree/s") for a in ("roll", "pitch", "yaw")},
        "attitude_error_pitch": (("time",), "degree"),
        "attitude_error_yaw": (("time",), "degree"),
        "tvc_pitch_cmd": (("time",), "degree"),
        "tvc_yaw_cmd": (("time",), "degree"),
        "nav_velocity": (("time",), "m/s"),
        "nav_altitude": (("time",), "m"),
        "drift_velocity_pitch": (("time",), "m/s"),
        "drift_velocity_yaw": (("time",), "m/s"),
    },
    "lins": {f"rate_{a}": (("time",), "degree/s") for a in ("roll", "pitch", "yaw")},
    "acc": {"acc_pitch": (("time", "station"), "m/s2"), "acc_yaw": (("time", "station"), "m/s2")},
}
# Accepted spellings of the same UDUNITS unit.
_ALIASES = {
    "1": {"1", ""},
    "degree/s": {"degree/s", "deg/s", "degree s-1", "degrees/s"},
    "degree": {"degree", "deg", "degrees"},
    "m/s": {"m/s", "m s-1"},
    "m/s2": {"m/s2", "m s-2", "m/s^2"},
    "m": {"m"},
    "s": {"s", "second", "seconds"},
}


def to_level1(groups: dict) -> dict:
    """Reshape decoder output to the level-1 layout.

    Accelerometer variables ``acc_pitch_k``/``acc_yaw_k`` (each with a ``station`` attribute,
    m) become ``acc_pitch(time, station)`` and ``acc_yaw(time, station)`` with a ``station``
    coordinate (m), stations in increasing k. Groups already in level-1 layout pass through.

    Parameters
    ----------
    groups : dict of str to xarray.Dataset
        Output of :func:`postflight.flightdata.telemetry.decode_directory`.

    Returns
    -------
    dict of str to xarray.Dataset
    """
    out = dict(groups)
    acc = groups.get("acc")
    if acc is not None and "acc_pitch" not in acc:
        new = {}
        station = None
        for plane in ("pitch", "yaw"):
            names = sorted((v for v in acc.data_vars if v.startswith(f"acc_{plane}_")),
                           key=lambda v: int(v.rsplit("_", 1)[1]))
            if not names:
                raise Level1Error(f"acc group: no acc_{plane}_k variables to stack")
            st = np.array([float(acc[v].attrs["station"]) for v in names])
            if station is None:
                station = st
            elif not np.array_equal(station, st):
                raise Level1Error("acc group: pitch and yaw accelerometers are not at the same stations")
            units = acc[names[0]].attrs.get("units", "m/s2")
            new[f"acc_{plane}"] = (("time", "station"), np.stack([acc[v].values for v in names], axis=1),
                                   {"units": units,
                                    "long_name": f"lateral acceleration, {plane} plane"})
        ds = xr.Dataset(new, coords={
            "time": acc["time"],
            "station": ("station", station, {"units": "m",
                                             "long_name": "accelerometer station from the nozzle exit plane"})})
        ds.attrs.update(acc.attrs)
        out["acc"] = ds
    return out


def _units_ok(have, want) -> bool:
    return have is not None and str(have).strip() in _ALIASES.get(want, {want})


def absent_groups(groups) -> tuple[str, ...]:
    """The optional level-1 groups (:data:`OPTIONAL_GROUPS`) a flight does not have.

    Parameters
    ----------
    groups : dict or iterable of str
        Level-1 groups (as :func:`read_level1` returns them) or their names.

    Returns
    -------
    tuple of str
        In :data:`GROUPS` order; empty when every group is there.
    """
    return tuple(g for g in OPTIONAL_GROUPS if g not in groups)


def validate_level1(groups: dict, source="<level-1>") -> dict:
    """Check level-1 datasets against :data:`SCHEMA` (docs/level1.md).

    The groups of :data:`REQUIRED_GROUPS` must be there; an optional group
    (:data:`OPTIONAL_GROUPS`, the LINS) may be absent and is checked when present.

    Parameters
    ----------
    groups : dict of str to xarray.Dataset
        One dataset per group.
    source : str or Path
        Name used in error messages.

    Returns
    -------
    dict
        ``groups`` itself.

    Raises
    ------
    Level1Error
        Naming the file, group and variable: missing required group, variable, coordinate or
        ``units``; wrong units or dimensions; non-finite or non-increasing ``time``.
    """
    for g in GROUPS:
        if g not in groups:
            if g in OPTIONAL_GROUPS:
                continue
            raise Level1Error(f"{source}: missing group {g!r} (required groups {', '.join(REQUIRED_GROUPS)}; "
                              f"optional {', '.join(OPTIONAL_GROUPS)})")
        ds = groups[g]
        if "time" not in ds.coords:
            raise Level1Error(f"{source}: group {g}: missing coordinate 'time' (s from lift-off)")
        t = ds["time"]
        if not _units_ok(t.attrs.get("units"), "s"):
            raise Level1Error(f"{source}: group {g}: coordinate time has units "
                              f"{t.attrs.get('units')!r}, expected 's' (seconds from lift-off)")
        tv = np.asarray(t.values, float)
        if tv.size and not np.all(np.isfinite(tv)):
            i = int(np.flatnonzero(~np.isfinite(tv))[0])
            raise Level1Error(f"{source}: group {g}: time[{i}] is not finite")
        bad = np.flatnonzero(np.diff(tv) <= 0)
        if bad.size:
            i = int(bad[0])
            raise Level1Error(f"{source}: group {g}: time is not strictly increasing at index {i + 1} "
                              f"({tv[i]!r} s then {tv[i + 1]!r} s)")
        for name, (dims, units) in SCHEMA[g].items():
            if name not in ds.data_vars:
                raise Level1Error(f"{source}: group {g}: missing variable {name!r} ({units}, dims {dims})")
            v = ds[name]
            if tuple(v.dims) != dims:
                raise Level1Error(f"{source}: group {g}: variable {name} has dims {tuple(v.dims)}, "
                                  f"expected {dims}")
            if "units" not in v.attrs:
                raise Level1Error(f"{source}: group {g}: variable {name} has no 'units' (expected {units!r})")
            if not _units_ok(v.attrs["units"], units):
                raise Level1Error(f"{source}: group {g}: variable {name} has units {v.attrs['units']!r}, "
                                  f"expected {units!r}")
        if g == "acc":
            if "station" not in ds.coords:
                raise Level1Error(f"{source}: group acc: missing coordinate 'station' (m)")
            if not _units_ok(ds["station"].attrs.get("units"), "m"):
                raise Level1Error(f"{source}: group acc: coordinate station has units "
                                  f"{ds['station'].attrs.get('units')!r}, expected 'm'")
    return groups


def write_level1(groups: dict, quality: dict, path, *, config=None, inputs=(), quality_path=None,
                 source: str = "PFTM-1 telemetry decoded by postflight.flightdata.telemetry") -> Path:
    """Write the level-1 NetCDF file (and optionally ``decode_quality.json``).

    Parameters
    ----------
    groups : dict of str to xarray.Dataset
        Decoder output (:func:`postflight.flightdata.telemetry.decode_directory`) or level-1 datasets.
    quality : dict
        Decoder quality record; stored as JSON in the root attribute ``decode_quality`` (with
        ``absent_groups`` added when an optional group is absent).
    path : str or Path
        Output NetCDF file (overwritten).
    config : dict, optional
        Configuration hashed into the provenance attributes.
    inputs : sequence of path
        Input files hashed into the provenance attributes.
    quality_path : str or Path, optional
        Where to write the quality record as JSON (``results/{mission}/decode_quality.json``).
    source : str
        The ``source`` attribute (where the samples come from).

    Returns
    -------
    Path
        ``path``.
    """
    lv = validate_level1(to_level1(groups), "<decoded>")
    path = Path(path)
    common = dict(title="postflight level-1 flight data",
                  source=source, config=config,
                  inputs=inputs)
    absent = absent_groups(lv)
    present = [g for g in GROUPS if g in lv]
    if absent:  # said twice: in the file's attributes and in the quality record (decode_quality.json)
        quality = {**quality, "absent_groups": list(absent)}
    root = xr.Dataset(attrs={"decode_quality": json.dumps(quality, sort_keys=True),
                             "groups": " ".join(present)})
    if absent:
        root.attrs["absent_groups"] = " ".join(absent)
    liftoff = lv["gnc"].attrs.get("liftoff_utc")
    if liftoff:
        root.attrs["liftoff_utc"] = liftoff
    write_dataset(root, path, mode="w", **common)
    for g in present:
        ds = lv[g]
        for name in ds.variables:
            ds[name].attrs.setdefault("long_name", name.replace("_", " "))
        write_dataset(ds, path, group=g, mode="a", **common)
    if quality_path is not None:
        write_json(quality, quality_path)
    return path


def read_level1(path) -> dict:
    """Read and validate a level-1 NetCDF file.

    Parameters
    ----------
    path : str or Path
        Level-1 file (docs/level1.md).

    Returns
    -------
    dict of str to xarray.Dataset
        ``gnc``, ``lins``, ``acc`` loaded into memory; ``lins`` only when the file has it (an
        optional group: :func:`absent_groups` names what is missing).

    Raises
    ------
    Level1Error
        Unreadable file or any violation of the schema (see :func:`validate_level1`).
    """
    import netCDF4

    path = Path(path)
    if not path.is_file():
        raise Level1Error(f"{path}: file not found")
    try:
        with netCDF4.Dataset(path) as nc:
            present = set(nc.groups)
    except OSError as e:
        raise Level1Error(f"{path}: not a readable NetCDF-4 file ({e})") from e
    for g in REQUIRED_GROUPS:
        if g not in present:
            raise Level1Error(f"{path}: missing group {g!r} (required groups {', '.join(REQUIRED_GROUPS)}; "
                              f"found {', '.join(sorted(present)) or 'none'})")
    return validate_level1({g: read_group(path, g) for g in GROUPS if g in present}, path)


def read_quality(path) -> dict:
    """The decoder quality record stored in a level-1 file (``{}`` if absent).

    Parameters
    ----------
    path : path-like
        Level-1 NetCDF file (its global attribute ``decode_quality``, JSON).

    Returns
    -------
    dict
    """
    with xr.open_dataset(path) as ds:
        text = ds.attrs.get("decode_quality")
    return json.loads(text) if text else {}
