"""Level-1 flight data from one CSV file per channel group (``postflight level1 from-csv``).

For a team whose telemetry is not PFTM-1: export each group of channels as a CSV file in one
directory, ``gnc.csv``, ``lins.csv`` and ``acc.csv``, and convert them to the level-1 NetCDF file
every stage reads (docs/level1.md). Each file has

* one header line of column names, each with its unit in square brackets:
  ``time [s], rate_pitch [degree/s], ...``; the names and units are those of
  :data:`postflight.flightdata.level1.SCHEMA` (accepted spellings: ``deg`` for ``degree``,
  ``m s-1`` for ``m/s`` and so on), and ``time`` is seconds from lift-off, strictly increasing;
* accelerometer columns named ``acc_pitch@X`` and ``acc_yaw@X`` with ``X`` the station in m
  from the nozzle exit plane (the same stations in both planes);
* one row per sample; an empty cell (or ``nan``) is a missing sample, kept as NaN and
  counted in the quality record; columns beyond the schema are kept as extra variables.

Every problem is a :class:`~postflight.errors.Level1Error` naming the file, the line or the
column, and what was expected.

Example
-------
>>> groups, quality = read_csv_directory("flight_csv/")      # doctest: +SKIP
>>> write_level1(groups, quality, "level1.nc")                # doctest: +SKIP
"""

from __future__ import annotations

import csv
import re
from pathlib import Path

import numpy as np
import xarray as xr

from ..errors import Level1Error
from .level1 import GROUPS, OPTIONAL_GROUPS, SCHEMA, _units_ok, validate_level1

__all__ = ["read_csv_directory", "read_csv_group", "csv_rows", "numeric_rows"]

_HEADER = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)(?:@([-+0-9.eE]+))?\s*\[([^\]]*)\]\s*$")


def _parse_header(path: Path, line: list[str]) -> list[tuple[str, float | None, str]]:
    out = []
    for j, cell in enumerate(line):
        m = _HEADER.match(cell)
        if m is None:
            raise Level1Error(f"{path}: line 1, column {j + 1}: header {cell!r} is not 'name [unit]' "
                              "(or 'acc_pitch@STATION [m/s2]' for an accelerometer)")
        name, station, unit = m.group(1), m.group(2), m.group(3).strip()
        try:
            st = float(station) if station is not None else None
        except ValueError:
            raise Level1Error(f"{path}: line 1, column {j + 1}: station {station!r} of {name} is not a number "
                              "(expected e.g. acc_pitch@3.0 [m/s2])") from None
        out.append((name, st, unit))
    names = [(n, s) for n, s, _ in out]
    dup = {x for x in names if names.count(x) > 1}
    if dup:
        raise Level1Error(f"{path}: line 1: column {sorted(dup)[0][0]!r} given twice")
    return out


def csv_rows(path, error=Level1Error) -> list[tuple[int, list[str]]]:
    """The non-blank rows of a CSV file with their line numbers (blank lines skipped, not renumbered).

    Parameters
    ----------
    path : path-like
        The file (a spreadsheet's UTF-8 byte-order mark is dropped).
    error : type
        Exception raised for an unreadable file or one without a header and a row of data.

    Returns
    -------
    list of (int, list of str)
        ``(line number, cells)``, the header first.
    """
    path = Path(path)
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:  # utf-8-sig: a spreadsheet's BOM is not a name
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError) as e:
        raise error(f"{path}: cannot read ({getattr(e, 'strerror', None) or e})") from e
    numbered = [(i, r) for i, r in enumerate(rows, start=1) if r and not (len(r) == 1 and not r[0].strip())]
    if len(numbered) < 2:
        raise error(f"{path}: expected a header line and at least one row of samples")
    return numbered


def numeric_rows(path, numbered, names, error=Level1Error) -> np.ndarray:
    """The cells of numbered CSV rows as floats, an empty cell (or ``nan``) as NaN.

    Parameters
    ----------
    path : path-like
        The file (named in the messages).
    numbered : list of (int, list of str)
        Data rows with their line numbers (:func:`csv_rows` without the header).
    names : list of str
        Column names, one per cell (named in the messages).
    error : type
        Exception raised for a row with the wrong number of cells or a cell that is not a number.

    Returns
    -------
    ndarray (rows, columns)
    """
    n = len(names)
    data = np.full((len(numbered), n), np.nan)
    for k, (i, r) in enumerate(numbered):
        if len(r) != n:
            raise error(f"{path}: line {i}: {len(r)} cells, expected {n} (one per header column)")
        for j, cell in enumerate(r):
            c = cell.strip()
            if c == "" or c.lower() == "nan":
                continue
            try:
                data[k, j] = float(c)
            except ValueError:
                raise error(f"{path}: line {i}, column {names[j]}: {cell!r} is not a number") from None
    return data


def read_csv_group(path, group: str) -> tuple[xr.Dataset, dict]:
    """One group's dataset in level-1 layout, and its counts.

    Parameters
    ----------
    path : path-like
        ``{group}.csv`` (module docstring for the format).
    group : {"gnc", "lins", "acc"}
        The level-1 group it holds.

    Returns
    -------
    dataset : xarray.Dataset
        Variables with ``units``, coordinate ``time`` (s) (and ``station``, m, for ``acc``).
    counts : dict
        ``samples`` (rows), ``missing_samples`` (empty cells of schema variables).

    Raises
    ------
    Level1Error
        Unreadable file, bad header, a missing column, a wrong unit, a cell that is not a number.
    """
    path = Path(path)
    numbered = csv_rows(path, Level1Error)
    cols = _parse_header(path, numbered[0][1])
    names = [c[0] for c in cols]
    data = numeric_rows(path, numbered[1:], names, Level1Error)
    if "time" not in names:
        raise Level1Error(f"{path}: no 'time [s]' column (seconds from lift-off)")
    jt = names.index("time")
    if not _units_ok(cols[jt][2], "s"):
        raise Level1Error(f"{path}: column time has unit {cols[jt][2]!r}, expected 's' (seconds from lift-off)")
    t = data[:, jt]
    if not np.all(np.isfinite(t)):
        i = int(np.flatnonzero(~np.isfinite(t))[0])
        raise Level1Error(f"{path}: line {numbered[i + 1][0]}: time is empty (every row needs its time)")
    schema = SCHEMA[group]
    variables, missing = {}, 0
    if group == "acc":
        for plane in ("pitch", "yaw"):
            idx = [j for j, c in enumerate(cols) if c[0] == f"acc_{plane}" and c[1] is not None]
            if not idx:
                raise Level1Error(f"{path}: no 'acc_{plane}@STATION [m/s2]' column")
            unit = cols[idx[0]][2]
            for j in idx:
                if not _units_ok(cols[j][2], "m/s2"):
                    raise Level1Error(f"{path}: column acc_{plane}@{cols[j][1]:g} has unit {cols[j][2]!r}, "
                                      "expected 'm/s2'")
            idx.sort(key=lambda j: cols[j][1])
            st = np.array([cols[j][1] for j in idx])
            if plane == "pitch":
                station = st
            elif not np.array_equal(st, station):
                raise Level1Error(f"{path}: acc_yaw stations {list(st)} differ from acc_pitch's {list(station)}")
            block = data[:, idx]
            missing += int(np.sum(~np.isfinite(block)))
            variables[f"acc_{plane}"] = (("time", "station"), block,
                                         {"units": unit, "long_name": f"lateral acceleration, {plane} plane"})
        used = {j for j, c in enumerate(cols) if c[0] in ("acc_pitch", "acc_yaw")}
    else:
        used = set()
        for name, (_, unit) in schema.items():
            if name not in names:
                raise Level1Error(f"{path}: missing column '{name} [{unit}]' (level-1 group {group}, docs/level1.md)")
            j = names.index(name)
            if not _units_ok(cols[j][2], unit):
                raise Level1Error(f"{path}: column {name} has unit {cols[j][2]!r}, expected {unit!r}")
            missing += int(np.sum(~np.isfinite(data[:, j])))
            variables[name] = (("time",), data[:, j], {"units": cols[j][2]})
            used.add(j)
    for j, (name, st, unit) in enumerate(cols):   # extra columns are kept, with their units
        if j in used or j == jt:
            continue
        key = name if st is None else f"{name}_at_{st:g}".replace(".", "p")
        variables[key] = (("time",), data[:, j], {"units": unit or "1"})
    coords = {"time": ("time", t, {"units": "s", "long_name": "time from lift-off"})}
    if group == "acc":
        coords["station"] = ("station", station, {"units": "m",
                                                  "long_name": "accelerometer station from the nozzle exit plane"})
    ds = xr.Dataset(variables, coords=coords, attrs={"source_file": path.name})
    return ds, {"samples": int(t.size), "missing_samples": missing}


def read_csv_directory(directory) -> tuple[dict, dict]:
    """The level-1 groups of a directory of ``gnc.csv``, ``lins.csv``, ``acc.csv``, and a quality record.

    ``lins.csv`` may be absent (a flight without LINS): the groups then have no ``lins``.

    Parameters
    ----------
    directory : path-like
        The directory.

    Returns
    -------
    groups : dict of str to xarray.Dataset
        Validated against :data:`postflight.flightdata.level1.SCHEMA`.
    quality : dict
        ``{"source": "csv", "channels": {group: {"samples", "missing_samples"}}}``: what
        ``decode_quality.json`` holds for a decoded recording.

    Raises
    ------
    Level1Error
        A missing file, or any problem of :func:`read_csv_group`.
    """
    d = Path(directory)
    if not d.is_dir():
        raise Level1Error(f"{d}: not a directory (expected gnc.csv, lins.csv, acc.csv in it)")
    groups, quality = {}, {"source": "csv", "directory": str(d), "channels": {}}
    for g in GROUPS:
        p = d / f"{g}.csv"
        if not p.is_file():
            if g in OPTIONAL_GROUPS:  # a flight without LINS: the analysis marks its features unavailable
                continue
            raise Level1Error(f"{d}: missing {g}.csv (level-1 group {g}; columns in docs/level1.md)")
        groups[g], quality["channels"][g] = read_csv_group(p, g)
    validate_level1(groups, d)
    return groups, quality
