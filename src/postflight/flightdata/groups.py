"""Reading one group of a level-1 file as arrays, with one-line errors naming file, group and variable."""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..errors import Level1Error
from ..provenance import read_group

__all__ = ["has_group", "open_group", "variable", "uniform_rate"]


def has_group(path, group: str) -> bool:
    """Does the level-1 NetCDF ``path`` hold ``group``? (``lins`` is optional, docs/level1.md.)

    Parameters
    ----------
    path : path-like
        Level-1 NetCDF file.
    group : str
        Group name.

    Returns
    -------
    bool

    Raises
    ------
    Level1Error
        The file cannot be opened as NetCDF-4.
    """
    import netCDF4

    try:
        with netCDF4.Dataset(path) as nc:
            return group in nc.groups
    except OSError as e:
        raise Level1Error(f"{path}: not a readable NetCDF-4 file ({e})") from e


def open_group(path, group: str) -> xr.Dataset:
    """Group ``group`` of the level-1 NetCDF ``path``.

    Parameters
    ----------
    path : path-like
        Level-1 NetCDF file.
    group : str
        Group name (``gnc``, ``lins``, ``acc``; docs/conventions.md).

    Returns
    -------
    xarray.Dataset

    Raises
    ------
    Level1Error
        The file or the group cannot be opened.
    """
    try:
        return read_group(path, group)
    except (OSError, ValueError) as e:
        raise Level1Error(f"{path}: cannot open group {group!r} ({e})") from e


def variable(ds: xr.Dataset, name: str, path, group: str) -> np.ndarray:
    """Variable ``name`` of a level-1 group as a float array (its own unit).

    Parameters
    ----------
    ds : xarray.Dataset
        The group, from :func:`open_group`.
    name : str
        Variable name.
    path : path-like
        The level-1 file (for the error message).
    group : str
        The group name (for the error message).

    Returns
    -------
    ndarray

    Raises
    ------
    Level1Error
        The group has no such variable.
    """
    if name not in ds:
        raise Level1Error(f"{path}: group {group!r} has no variable {name!r} (docs/conventions.md)")
    return ds[name].values.astype(float)


def uniform_rate(t: np.ndarray, what: str) -> float:
    """Sampling rate (Hz) of the increasing time axis ``t`` (s): inverse of the median step.

    Parameters
    ----------
    t : ndarray, s
        Time axis.
    what : str
        Where the axis comes from (for the error message).

    Returns
    -------
    float, Hz

    Raises
    ------
    Level1Error
        Fewer than 16 samples, or not increasing.
    """
    dt = np.diff(t)
    if t.size < 16 or not np.all(dt > 0):
        raise Level1Error(f"{what}: expected at least 16 increasing time samples")
    return 1.0 / float(np.median(dt))
