"""``postflight oma``: operational modal analysis of any multichannel record, outside any mission.

The same identification as the workflow's modal stage (:mod:`postflight.analysis.modal`:
SSI-COV, LSCE and poly-reference CE on NExT correlations, a stabilisation diagram per method,
Au's uncertainty bound), on a record given as

* ``.npy``: a 2-D array, one row per sample, one column per channel (``--fs`` required);
* ``.csv``: a header line of channel names, one row per sample; a column named ``time``
  (or ``time_s``, s) gives the sampling rate when ``--fs`` is not given;
* ``.nc``: the numeric variables on one common dimension; its coordinate, in s, gives the
  rate when ``--fs`` is not given.

NaN samples are gaps: the correlations are averaged over the pairs of samples present
(:func:`postflight.analysis.modal.output_correlations` with ``gaps=True``), nothing is
interpolated, and the number of missing samples is stated in the output.

Example
-------
``postflight oma record.csv --channels a1,a2,a3 --band 0.5 20 --out modes.nc --figure stab.png``
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import xarray as xr

from ..errors import ConfigError
from ..flightdata.csv_level1 import csv_rows, numeric_rows

__all__ = ["read_record", "run_oma", "register_cli"]

METHODS = ("ssi", "lsce", "prce")


def read_record(path, *, fs=None, channels=None) -> tuple[np.ndarray, float, list[str]]:
    """The samples (n, channels), the sampling rate (Hz) and the channel names of a record file.

    Parameters
    ----------
    path : path-like
        ``.npy``, ``.csv`` or ``.nc`` (module docstring).
    fs : float or None, Hz
        Sampling rate; None reads it from the file's time column or coordinate.
    channels : sequence of str or None
        Channels to keep, by name (``.npy``: ``"0"``, ``"1"``, ... column numbers); None keeps all.

    Returns
    -------
    y : ndarray (n_samples, n_channels)
    fs : float
    names : list of str

    Raises
    ------
    ConfigError
        Unreadable file, unknown format or channel, no sampling rate, a non-uniform time base.
    """
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: record not found")
    t = None
    suffix = path.suffix.lower()
    try:
        if suffix == ".npy":
            a = np.load(path, allow_pickle=False)
            if a.ndim == 1:
                a = a[:, None]
            if a.ndim != 2:
                raise ConfigError(f"{path}: expected a 2-D array (samples, channels), got shape {a.shape}")
            names = [str(i) for i in range(a.shape[1])]
            y = a.astype(float)
        elif suffix == ".csv":
            numbered = csv_rows(path, ConfigError)
            # names without a trailing "[unit]" (the level1 from-csv convention)
            names = [re.sub(r"\s*\[[^\]]*\]\s*$", "", h.strip()) for h in numbered[0][1]]
            names[0] = names[0].lstrip("#").strip()
            a = numeric_rows(path, numbered[1:], names, ConfigError)
            for tname in ("time", "time_s"):
                if tname in names:
                    j = names.index(tname)
                    t = a[:, j]
                    a = np.delete(a, j, axis=1)
                    names.pop(j)
                    break
            y = a
        elif suffix in (".nc", ".nc4", ".netcdf"):
            with xr.open_dataset(path) as ds:
                ds = ds.load()
            vars_ = [v for v in ds.data_vars if ds[v].ndim == 1 and np.issubdtype(ds[v].dtype, np.number)]
            if not vars_:
                raise ConfigError(f"{path}: no numeric 1-D variable")
            dim = ds[vars_[0]].dims[0]
            vars_ = [v for v in vars_ if ds[v].dims == (dim,)]
            names = [str(v) for v in vars_]
            y = np.stack([ds[v].values.astype(float) for v in vars_], axis=1)
            if dim in ds.coords:
                t = ds[dim].values.astype(float)
        else:
            raise ConfigError(f"{path}: unknown record format {suffix!r} (expected .npy, .csv or .nc)")
    except ConfigError:
        raise
    except (OSError, ValueError) as e:
        raise ConfigError(f"{path}: cannot read the record ({e})") from e
    if channels:
        missing = [c for c in channels if c not in names]
        if missing:
            raise ConfigError(f"{path}: no channel {missing[0]!r} (channels: {', '.join(names)})")
        idx = [names.index(c) for c in channels]
        y, names = y[:, idx], [names[i] for i in idx]
    if fs is None:
        if t is None:
            raise ConfigError(f"{path}: no time column or coordinate: give --fs (Hz)")
        dt = np.diff(t)
        if dt.size == 0 or not np.all(dt > 0) or np.ptp(dt) > 1e-6 * np.median(dt):
            raise ConfigError(f"{path}: the time base is not uniform (steps {dt.min():g}-{dt.max():g} s): give --fs "
                              "and resample, or mark missing samples as NaN on a uniform base")
        fs = 1.0 / float(np.median(dt))
    if not fs > 0:
        raise ConfigError(f"--fs {fs}: expected a positive sampling rate in Hz")
    if y.shape[0] < 100:
        raise ConfigError(f"{path}: {y.shape[0]} samples, too short for modal identification")
    return y, float(fs), names


def run_oma(y, fs, names, *, methods=METHODS, band=None, lag_s=None, orders=None,
            min_stable=None, lag_step=None) -> tuple[xr.Dataset, dict]:
    """Identify the modes of a record with each method; the modes, their spread and Au's bound as a Dataset.

    Parameters
    ----------
    y : ndarray (n_samples, n_channels)
        Samples (NaN: gaps).
    fs : float, Hz
        Sampling rate.
    names : list of str
        Channel names.
    methods : sequence of {"ssi", "lsce", "prce"}
        Methods run.
    band : (float, float) or None, Hz
        Frequency band of the physical modes (default 1/(lag span) to 0.45 fs).
    lag_s : float or None, s
        Correlation lag span: SSI block rows ``lag_s fs`` and NExT lags ``4 lag_s`` (default:
        a twentieth of the record, at most 200 block rows).
    orders : sequence of int or None
        Model orders of SSI (default 2 to 2 * 5 * n_channels, step 2; capped by the block rows);
        the CE methods use orders 2 n_channels ... 8 n_channels.
    min_stable : int or None
        Stable poles a mode needs (default: :func:`postflight.analysis.modal.stabilisation`'s).
    lag_step : int or None
        Lag stride of the CE recurrences (default: a lag rate of about 4 times the highest
        SSI mode, or the band's top without SSI: the CE fits need the lags oversampled only
        that much, not to the record's rate).

    Returns
    -------
    modes : xarray.Dataset
        ``frequency``, ``frequency_std``, ``damping``, ``damping_std``, ``n_poles`` on (algorithm,
        mode); ``shape`` (algorithm, mode, channel) real part, unit norm; ``au_cov_frequency``,
        ``au_cov_damping``: Au's lower bound of the coefficient of variation for the record's
        length. NaN where a method found fewer modes.
    stabilisations : dict
        ``{method: postflight.analysis.modal.Stabilisation}`` (the diagrams).
    """
    from ..analysis import modal

    y = np.asarray(y, float)
    n, nch = y.shape
    gaps = bool(np.any(~np.isfinite(y)))
    empty = [names[j] for j in range(nch) if not np.any(np.isfinite(y[:, j]))]
    if empty:
        raise ConfigError(f"channel {empty[0]!r} has no sample: leave it out (--channels)")
    duration = float(np.sum(np.all(np.isfinite(y), axis=1))) / fs  # the time with data, for Au's bound
    if lag_s is None:
        lag_s = min(n / fs / 20.0, 200.0 / fs)
    if not lag_s > 0:
        raise ConfigError(f"--lag {lag_s}: expected a positive lag span in s")
    rows = max(int(round(lag_s * fs)), 4)
    if 2 * rows >= n or 4 * lag_s * fs >= n:
        raise ConfigError(f"--lag {lag_s:g} s is too long for a record of {n / fs:g} s (at most {n / fs / 8:g} s: the "
                          "NExT correlations reach 4 lags)")
    band = tuple(band) if band is not None else (1.0 / lag_s, 0.45 * fs)
    if orders is None:
        orders = list(range(2, min(2 * 5 * nch, nch * (rows - 1)) + 1, 2))
    out = {}
    unknown = [m for m in methods if m not in METHODS]
    if unknown:
        raise ConfigError(f"--methods: unknown method {unknown[0]!r} (expected {', '.join(METHODS)})")
    methods = sorted(methods, key=lambda m: m != "ssi")  # SSI first: it sets the CE lag stride
    for meth in methods:
        if meth != "ssi" and lag_step is None:
            top = float(np.max(out["ssi"].modes.frequency)) if "ssi" in out and len(out["ssi"].modes) else band[1]
            lag_step = max(1, int(fs // (4.0 * top)))
        if meth == "ssi":
            ps = modal.ssi_cov(y, fs, block_rows=rows, orders=orders, gaps=gaps)
        elif meth in ("lsce", "prce"):
            corr = modal.next_correlations(y, fs, list(range(nch)) if meth == "prce" else 0, 4.0 * lag_s, gaps=gaps)
            ce_orders = range(2 * nch, 8 * nch + 1, 2) if meth == "prce" else range(10, 41, 2)
            ps = modal.ce_sweep(corr, fs, ce_orders, method=meth, lag_step=lag_step)
        kw = {"freq_band": band}
        if min_stable is not None:
            kw["min_stable"] = int(min_stable)
        out[meth] = modal.stabilisation(ps, **kw)
    nmode = max((len(st.modes) for st in out.values()), default=0)
    shp = (len(out), nmode)
    data = {k: np.full(shp, np.nan) for k in ("frequency", "frequency_std", "damping", "damping_std", "n_poles")}
    shape = np.full((*shp, nch), np.nan)
    for i, st in enumerate(out.values()):
        md = st.modes
        k = len(md)
        data["frequency"][i, :k], data["frequency_std"][i, :k] = md.frequency, md.frequency_std
        data["damping"][i, :k], data["damping_std"][i, :k] = md.damping, md.damping_std
        data["n_poles"][i, :k] = md.n_poles
        if k:
            shape[i, :k] = np.real(md.shape)
    cf, cz = modal.au_uncertainty(data["frequency"], np.where(data["damping"] > 0, data["damping"], np.nan), duration)
    d = ("algorithm", "mode")
    ds = xr.Dataset(
        {"frequency": (d, data["frequency"], {"units": "Hz", "long_name": "natural frequency (median over stable poles)"}),
         "frequency_std": (d, data["frequency_std"], {"units": "Hz", "long_name": "spread over model orders"}),
         "damping": (d, data["damping"], {"units": "1", "long_name": "damping ratio"}),
         "damping_std": (d, data["damping_std"], {"units": "1", "long_name": "spread over model orders"}),
         "n_poles": (d, data["n_poles"], {"units": "1", "long_name": "stable poles in the cluster"}),
         "shape": ((*d, "channel"), shape, {"units": "1", "long_name": "mode shape, real part, unit norm"}),
         "au_cov_frequency": (d, cf, {"units": "1", "long_name": "Au's lower bound, c.o.v. of the frequency"}),
         "au_cov_damping": (d, cz, {"units": "1", "long_name": "Au's lower bound, c.o.v. of the damping"})},
        coords={"algorithm": ("algorithm", list(out), {"units": "1", "long_name": "identification method"}),
                "mode": ("mode", np.arange(1, nmode + 1), {"units": "1", "long_name": "mode, by frequency"}),
                "channel": ("channel", list(names), {"units": "1", "long_name": "channel"})},
        attrs={"fs_hz": fs, "duration_s": duration, "missing_samples": int(np.sum(~np.isfinite(y))),
               "block_rows": rows, "lag_s": float(lag_s), "band_hz": json.dumps(list(map(float, band))),
               "ssi_orders": json.dumps([int(o) for o in orders]), "ce_lag_step": int(lag_step or 0)})
    return ds, out


def _figure(stabs: dict, path) -> Path:
    from ..reporting.figures._style import styled
    from ..reporting.report import save_figure

    @styled
    def draw():
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(len(stabs), 1, figsize=(9.0, 3.2 * len(stabs)), squeeze=False)
        for a, (m, st) in zip(ax[:, 0], stabs.items()):
            st.plot(a)
            a.set_title(f"stabilisation diagram ({m}): {len(st.modes)} modes")
            a.legend(fontsize=9, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        fig.tight_layout()
        return fig

    fig = draw()
    out = save_figure(fig, path)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return out


def _cmd_oma(args) -> int:
    from ..provenance import write_dataset

    chans = [c.strip() for c in args.channels.split(",")] if args.channels else None
    y, fs, names = read_record(args.data, fs=args.fs, channels=chans)
    methods = [m.strip() for m in args.methods.split(",")]
    try:
        ds, stabs = run_oma(y, fs, names, methods=methods, band=args.band, lag_s=args.lag,
                            min_stable=args.min_stable, lag_step=args.lag_step)
    except ValueError as e:  # the identification's own checks (gaps leaving no lag pair, orders): a user's setting
        raise ConfigError(f"{args.data}: {e}") from e
    if args.figure:
        _figure(stabs, args.figure)
    write_dataset(ds, args.out, title=f"operational modal analysis of {Path(args.data).name}",
                  source="postflight oma (postflight.analysis.modal)", inputs=[args.data])
    for m in ds.algorithm.values:
        f = ds.frequency.sel(algorithm=m).values
        z = ds.damping.sel(algorithm=m).values
        ok = np.isfinite(f)
        print(f"{m}: " + ", ".join(f"{a:.4g} Hz ({100 * b:.2g} %)" for a, b in zip(f[ok], z[ok])))
    if ds.attrs["missing_samples"]:
        print(f"{args.data}: {ds.attrs['missing_samples']} missing samples (gaps), correlations over the pairs present")
    print(args.out)
    return 0


def register_cli(subparsers) -> None:
    """Add ``postflight oma``.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``postflight`` command's sub-parsers.
    """
    p = subparsers.add_parser("oma", help="operational modal analysis of any multichannel record (SSI-COV, LSCE, "
                                          "PRCE; stabilisation diagrams)", description=__doc__.split("\n")[0])
    p.add_argument("data", type=Path, help="record: .npy (samples x channels), .csv (header of names) or .nc")
    p.add_argument("--fs", type=float, default=None, help="sampling rate, Hz (default: from the time column)")
    p.add_argument("--channels", default=None, help="comma-separated channel names (default: all)")
    p.add_argument("--methods", default=",".join(METHODS), help="comma-separated subset of ssi,lsce,prce")
    p.add_argument("--band", type=float, nargs=2, default=None, metavar=("LO", "HI"), help="modal band, Hz")
    p.add_argument("--lag", type=float, default=None, help="correlation lag span, s (SSI block rows = lag x fs)")
    p.add_argument("--min-stable", type=int, default=None, help="stable poles a mode needs")
    p.add_argument("--lag-step", type=int, default=None, help="lag stride of LSCE/PRCE (default: from the SSI modes)")
    p.add_argument("--out", type=Path, required=True, help="modes NetCDF to write")
    p.add_argument("--figure", type=Path, default=None, help="stabilisation-diagram PNG to write")
    p.set_defaults(func=_cmd_oma)
