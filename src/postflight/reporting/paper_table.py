"""Paper vs postflight: one row per claim of the VV01 paper, its number and the workflow's, from the result files.

"The paper" is *TVC Control, First Bending Mode and Aero-elasticity: Post flight reconstruction
of VEGA LARES mission* (the VV01 post-flight analysis the workflow follows). Each row quotes the
paper (section or figure), states the workflow's number with its units as read from
``results/{mission}/``, the acceptance band and where that band comes from, a status, and the
command that produces the file the number is read from.

Acceptance bands: the paper's range where it gives one; for a single quoted value, the value
+- half a unit of its last quoted digit (the precision it is quoted to), unless the row says
otherwise (each row names its band's origin). The status is ``within`` or ``outside`` the band,
``not computed`` (with the reason: a file or variable missing) or ``not applicable`` (a number
the paper measured on the VV01 flight, for another mission: our number is shown, not judged).

A missing or unreadable result file never raises: its rows say which file and why.
"""

from __future__ import annotations

import json
import logging
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from ..diagnosis.catalogue import MESO_RMS_MEASURED
from ..diagnosis.results import read_hypothesis, read_verdict
from ..provenance import read_group
from ..errors import PostflightError

__all__ = ["WITHIN", "OUTSIDE", "NOT_COMPUTED", "NOT_APPLICABLE", "PAPER_MISSION", "Band", "Row", "paper_rows",
           "input_files", "to_markdown"]

log = logging.getLogger(__name__)

WITHIN = "within"
OUTSIDE = "outside"
NOT_COMPUTED = "not computed"
NOT_APPLICABLE = "not applicable"

#: The flight the paper analyses: its flight-specific numbers are judged for this mission only.
PAPER_MISSION = "VV01"

#: Window of the 4 Hz bursts the paper discusses (bursts at 30 s and 40 s, zoom 25-35 s), s.
_BURST_WINDOW = (25.0, 45.0)


@dataclass(frozen=True)
class Band:
    """Acceptance band of one claim.

    Parameters
    ----------
    lo, hi : float, unit of the row
        Bounds (``-inf`` / ``inf`` for a one-sided band).
    unit : str
        Unit of the bounds (as shown).
    origin : str
        Where the band comes from (the paper's range, its quoting precision, an assumption).
    label : str or None
        The band in words, shown instead of the bounds (a yes/no claim coded as 1).
    """

    lo: float
    hi: float
    unit: str
    origin: str
    label: str | None = None

    def contains(self, value) -> bool:
        """Whether ``value`` lies in ``[lo, hi]`` (every element, for an array: both ends of a range).

        Parameters
        ----------
        value : float or array_like, unit of the band

        Returns
        -------
        bool
        """
        v = np.asarray(value, dtype=float)
        return bool(np.all((self.lo <= v) & (v <= self.hi)))

    def text(self) -> str:
        """The band in words with its origin."""
        if self.label is not None:
            return self.label
        u = f" {self.unit}" if self.unit else ""
        if math.isinf(self.hi):
            b = f">= {self.lo:g}{u}"
        elif math.isinf(self.lo):
            b = f"<= {self.hi:g}{u}"
        else:
            b = f"{self.lo:g} to {self.hi:g}{u}"
        return f"{b} ({self.origin})"


@dataclass(frozen=True)
class Row:
    """One claim of the paper against the workflow.

    Parameters
    ----------
    key : str
        Short identifier of the claim (stable; tests and links use it).
    claim : str
        The claim in a few words.
    paper : str
        The paper's number, quoted, with its section or figure.
    postflight : str
        The workflow's number(s) with units (empty when not computed).
    band : str
        Acceptance band and its origin (empty when the paper gives none to judge by).
    status : str
        :data:`WITHIN`, :data:`OUTSIDE`, :data:`NOT_COMPUTED` or :data:`NOT_APPLICABLE`.
    reason : str
        Why not computed or not applicable, or a note on how the number was read.
    command : str
        The command that produces the file the number is read from.
    value : float or None
        The judged number (unit of the band), for programs.
    """

    key: str
    claim: str
    paper: str
    postflight: str
    band: str
    status: str
    reason: str
    command: str
    value: float | None = None

    def as_dict(self) -> dict:
        """The row as a mapping of display columns (report table)."""
        status = self.status + (f": {self.reason}" if self.reason else "")
        return {"claim": self.claim, "paper": self.paper, "postflight": self.postflight or "-",
                "acceptance band": self.band or "-", "status": status, "command": self.command}


# ----------------------------------------------------------------------------- reading
class _Missing(Exception):
    """A result file or variable the row needs is not there (private: becomes a NOT_COMPUTED row)."""


@dataclass
class _Context:
    res: Path
    mission_name: str
    mission: object | None
    truth_path: Path | None
    # what several rows read or derive (result groups, the wind spectrum, CNaPhi): once per table
    _memo: dict = field(default_factory=dict, repr=False, compare=False)

    def memo(self, key, compute):
        """``compute()`` once per table for ``key``; a :class:`_Missing` it raises is not kept."""
        if key not in self._memo:
            self._memo[key] = compute()
        return self._memo[key]

    def path(self, name: str) -> Path:
        p = self.res / name
        if not p.is_file():
            raise _Missing(f"{self._show(p)} not found")
        return p

    def _show(self, p: Path) -> str:
        return f"results/{self.mission_name}/{p.relative_to(self.res)}" if p.is_relative_to(self.res) else str(p)

    def attrs(self, name: str, *keys) -> dict:
        p = self.path(name)
        try:
            with xr.open_dataset(p) as ds:
                a = dict(ds.attrs)
        except (OSError, ValueError) as e:
            raise _Missing(f"{self._show(p)} unreadable ({e})") from e
        lacking = [k for k in keys if k not in a]
        if lacking:
            raise _Missing(f"{self._show(p)} has no attribute {lacking[0]!r}")
        return a

    def dataset(self, name: str, *variables, group: str | None = None) -> xr.Dataset:
        p = self.path(name)
        try:
            ds = self.memo(("dataset", name, group), lambda: read_group(p, group))
        except (OSError, ValueError) as e:
            where = f" group {group!r}" if group else ""
            raise _Missing(f"{self._show(p)}{where} unreadable ({e})") from e
        lacking = [v for v in variables if v not in ds.variables]
        if lacking:
            where = f", group {group!r}," if group else ""
            raise _Missing(f"{self._show(p)}{where} has no variable {lacking[0]!r}")
        return ds

    def json(self, name: str) -> dict:
        p = self.path(name)
        try:
            return json.loads(p.read_text())
        except (OSError, json.JSONDecodeError) as e:
            raise _Missing(f"{self._show(p)} unreadable ({e})") from e

    def need_mission(self):
        if self.mission is None:
            raise _Missing("no mission file given (it holds the FEM shapes and aerodynamics)")
        return self.mission

    def target(self, name: str, rule: str, command: str) -> str:
        return f"snakemake results/{self.mission_name}/{name} (rule {rule}: postflight {command})"

    @property
    def derived(self) -> str:
        return f"postflight paper-table results/{self.mission_name}"


def _fmt(x, digits: int = 3) -> str:
    return "n/a" if x is None or not np.isfinite(x) else f"{float(x):.{digits}g}"


# ----------------------------------------------------------------------------- the claims
# Each claim: (key, claim, paper quote, band or None, flight-specific?, function(ctx) -> (value, text, note, command))
def _traj_cmd(c):
    return c.target("trajectory.nc", "compute_trajectory", "trajectory-fit")


def _mach1(c):
    a = c.attrs("trajectory.nc", "mach1_time")
    v = float(a["mach1_time"])
    return v, f"{v:.2f} s", "", _traj_cmd(c)


def _max_q_time(c):
    a = c.attrs("trajectory.nc", "max_q_time")
    v = float(a["max_q_time"])
    q = a.get("max_q")
    return v, f"{v:.1f} s" + (f" (max q {q / 1e3:.1f} kPa)" if q is not None else ""), "", _traj_cmd(c)


def _max_q_alt(c):
    a = c.attrs("trajectory.nc", "max_q_altitude")
    v = float(a["max_q_altitude"]) / 1e3
    return v, f"{v:.2f} km", "", _traj_cmd(c)


def _pdyn_v(c):
    a = c.attrs("trajectory.nc", "pdyn_over_velocity_peak_time")
    v = float(a["pdyn_over_velocity_peak_time"])
    return v, f"{v:.1f} s", "", _traj_cmd(c)


def _cnaphi(c):
    return c.memo("cnaphi", lambda: _cnaphi_series(c))


def _cnaphi_series(c):
    from ..vehicle.dynamics import cna_phi_vs_time

    try:  # stability.nc carries it (rule analyse_stability); older results: recompute from the mission
        s = c.dataset("stability.nc", "cnaphi", "cnaphi_mach")
        cn = np.abs(s["cnaphi"].values[:, 0])
        i = int(np.argmax(cn))
        return cn, s["cnaphi_time"].values, s["cnaphi_mach"].values, i, c.target("stability.nc", "analyse_stability",
                                                                                   "stability")
    except _Missing:
        pass
    mission = c.need_mission()
    t = c.dataset("trajectory.nc", "mach")
    cn = np.abs(cna_phi_vs_time(mission, t)[:, 0])
    i = int(np.argmax(cn))
    return cn, t["time"].values, t["mach"].values, i, f"{_traj_cmd(c)}; {c.derived}"


def _cnaphi_max(c):
    cn, time, mach, i, cmd = _cnaphi(c)
    at1 = float(np.interp(1.0, mach[: np.argmax(mach) + 1], cn[: np.argmax(mach) + 1])) if mach.max() >= 1 else np.nan
    return (float(cn[i]), f"{cn[i]:.4f} kg-1/2 rad-1 (mode 1, max over 0-{time[-1]:.0f} s; {_fmt(at1, 3)} at Mach 1)",
            "unit generalised mass, as in the paper", cmd)


def _cnaphi_mach(c):
    cn, time, mach, i, cmd = _cnaphi(c)
    return (float(mach[i]), f"Mach {mach[i]:.2f} at {time[i]:.1f} s", "", cmd)


def _envelope(c):
    b = c.dataset("spectra.nc", "time", "pitch_envelope_smooth", "yaw_envelope_smooth", group="band_ins")
    t = b["time"].values
    sel = (t >= _BURST_WINDOW[0]) & (t <= _BURST_WINDOW[1])
    if not sel.any():
        raise _Missing(f"spectra.nc, group 'band_ins', has no sample in {_BURST_WINDOW[0]:g}-{_BURST_WINDOW[1]:g} s")
    peaks = {p: (float(np.nanmax(b[f"{p}_envelope_smooth"].values[sel])),
                 float(t[sel][np.nanargmax(b[f"{p}_envelope_smooth"].values[sel])])) for p in ("pitch", "yaw")}
    v = max(pk for pk, _ in peaks.values())
    text = "; ".join(f"{p} {pk:.3g} deg/s at {tk:.1f} s" for p, (pk, tk) in peaks.items())
    return v, text, "1 s smoothed first-mode envelope of the estimated rate", \
        c.target("spectra.nc", "analyse_spectra", "spectra")


def _attenuation(c):
    """true / estimated 4 Hz rate: truth of a synthetic flight, else the simulated extended model, else the FSW model."""
    found, cmds, judged = [], [], None
    lo, hi = _BURST_WINDOW
    if c.truth_path is not None:
        try:
            import scipy.signal as sg

            with xr.open_dataset(c.truth_path) as tr:
                tt, tg = tr["time"].values, tr["time_gnc"].values
                true, est = tr["rate_ins_true"].values, tr["rate_est"].values
            band = (2.5, 7.0) if c.mission is None else tuple(float(x) for x in c.mission.q("diagnosis", "elastic_band"))
            # the estimator's amplitude ratio at the first mode: H1 = S_xy / S_xx (x the true rate at the
            # GNC instants, y the estimate), unbiased by the INS noise in the estimate; at the frequency
            # where the true rate's first-mode peak is, in the elastic band, over the window
            sel = (tg >= lo) & (tg <= hi)
            fs = 1.0 / float(np.median(np.diff(tg)))
            ratios, peaks = [], []
            for j in range(true.shape[1]):
                x = np.interp(tg[sel], tt, true[:, j])
                y = est[sel, j]
                f, pxy = sg.csd(x, y, fs=fs, nperseg=int(4 * fs))
                _, pxx = sg.welch(x, fs=fs, nperseg=int(4 * fs))
                inb = (f >= band[0]) & (f <= min(band[1], fs / 2))
                k = np.flatnonzero(inb)[int(np.argmax(pxx[inb]))]
                ratios.append(float(pxx[k] / abs(pxy[k])))
                peaks.append(float(f[k]))
            judged = float(np.mean(ratios))
            found.append(f"{judged:.3g} (truth of the synthetic flight: 1 / |H1| of estimated over true rate at the "
                         f"first-mode peak, {np.mean(peaks):.2f} Hz, {lo:g}-{hi:g} s)")
            cmds.append(c.target("truth/truth.nc", "synthesize_flight", "synth"))
        except (OSError, KeyError, ValueError) as e:
            found.append(f"truth unreadable ({e})")
    try:
        e = c.dataset("extended.nc", "elastic_rate_true", "elastic_rate_est")
        tdim = e["elastic_rate_true"].dims[0]
        t = e[tdim].values
        s = (t >= lo) & (t <= hi)
        tr, es = e["elastic_rate_true"].values[s], e["elastic_rate_est"].values[s]
        r = float(np.sqrt(np.nanmean(tr ** 2)) / np.sqrt(np.nanmean(es ** 2)))
        judged = r if judged is None else judged
        found.append(f"{r:.3g} (one simulated member of the extended model, RMS {lo:g}-{hi:g} s, extended.nc)")
        cmds.append(c.target("extended.nc", "verdict", "verdict"))
    except _Missing as m:
        found.append(f"no simulated value ({m})")
    try:
        r = c.dataset("spectra.nc", "time", "onboard_gain", group="ratio")
        t = r["time"].values
        s = (t >= lo) & (t <= hi)
        g = float(np.nanmedian(1.0 / r["onboard_gain"].values[s]))
        judged = g if judged is None else judged
        found.append(f"{g:.3g} (flight-software model at the tracked f1, median {lo:g}-{hi:g} s, spectra.nc)")
        cmds.append(c.target("spectra.nc", "analyse_spectra", "spectra"))
    except _Missing as m:
        found.append(f"no model value ({m})")
    if judged is None:
        raise _Missing("; ".join(found))
    return judged, "; ".join(found), "judged on the first given of truth, simulation, model", "; ".join(cmds)


def _bursts(c):
    b = c.dataset("spectra.nc", "sensor", "plane", "start", "end", "peak_time", group="bursts")
    ins = np.array([str(s) == "ins" for s in b["sensor"].values], bool)
    start, end, peak = b["start"].values[ins], b["end"].values[ins], b["peak_time"].values[ins]
    planes = b["plane"].values[ins]
    covered = [any(s <= tk <= e for s, e in zip(start, end)) for tk in (30.0, 40.0)]
    near = [(float(p), str(pl)) for p, pl in zip(peak, planes) if 20.0 <= p <= 50.0]
    text = ("INS burst peaks 20-50 s: " + (", ".join(f"{p:.1f} s ({pl})" for p, pl in sorted(near)) or "none")
            + f"; 30 s inside a burst: {'yes' if covered[0] else 'no'}, 40 s: {'yes' if covered[1] else 'no'}")
    return float(sum(covered)), text, "", c.target("spectra.nc", "analyse_spectra", "spectra")


def _f1(c):
    d = c.json("discrepancy.json")
    if d.get("identified_f1_ratio") is None:
        raise _Missing(f"results/{c.mission_name}/discrepancy.json has no key 'identified_f1_ratio'")
    r = float(d["identified_f1_ratio"])
    return 100 * (r - 1), f"{100 * (r - 1):+.1f} % (identified / FEM {r:.4f})", "identified in flight (modes.nc)", \
        c.target("discrepancy.json", "reconstruct", "reconstruct")


def _structural_damping(c):
    m = c.dataset("modes.nc", "damping", "time", group=None)
    s = c.dataset("stability.nc", "time", "mode1_added_damping")
    z = m["damping"].sel(mode=m["mode"].values[0]).values  # (plane, window)
    tw = m["time"].values
    added = np.interp(tw, s["time"].values, s["mode1_added_damping"].values)
    est = z - added[None, :]
    v = 100 * float(np.nanmedian(est))
    text = (f"{v:.2f} % (identified closed-loop {100 * float(np.nanmedian(z)):.2f} % minus loop-added "
            f"{100 * float(np.nanmedian(added)):.2f} %, median over windows and planes)")
    if c.mission is not None:
        text += f"; model structural {100 * float(c.mission.modal_damping()[0]):.2g} % (mission FEM)"
    return v, text, "the in-flight figure keeps the aero-elastic damping", \
        f"{c.target('modes.nc', 'identify_modes', 'modes')}; {c.target('stability.nc', 'analyse_stability', 'stability')}"


def _loop_damping(c):
    s = c.dataset("stability.nc", "time", "mode1_added_damping")
    a = 100 * s["mode1_added_damping"].values
    t = s["time"].values
    v = float(np.nanmedian(a))
    return v, f"median {v:.2f} %, {np.nanmin(a):.2f} to {np.nanmax(a):.2f} % over {t[0]:g}-{t[-1]:g} s", "", \
        c.target("stability.nc", "analyse_stability", "stability")


def _rigid(c):
    s = c.dataset("stability.nc", "time", "rigid_frequency")
    f = s["rigid_frequency"].values
    t = s["time"].values
    lo_v, hi_v = float(np.nanmin(f)), float(np.nanmax(f))
    return np.array([lo_v, hi_v]), f"{lo_v:.2f} to {hi_v:.2f} Hz over {t[0]:g}-{t[-1]:g} s", \
        "judged on both ends", c.target("stability.nc", "analyse_stability", "stability")


def _limit_cycles(c):
    s = c.dataset("stability.nc", "time", "limit_cycle_frequency")
    f = s["limit_cycle_frequency"].values
    return f[np.isfinite(f)], s.attrs.get("backlash_width_deg")


def _lc_rigid(c):
    f, width = _limit_cycles(c)
    cmd = c.target("stability.nc", "analyse_stability", "stability")
    w = "" if width is None else f", backlash {width} deg"
    rigid = f[f < 1.0] * 2 * np.pi
    if rigid.size == 0:
        return math.nan, f"no limit cycle below 1 Hz{w}", "", cmd
    v = float(np.median(rigid))
    return v, (f"{v:.2f} rad/s ({v / (2 * np.pi):.3f} Hz), median of {rigid.size} analysis times, "
               f"{rigid.min():.2f}-{rigid.max():.2f} rad/s{w}"), "", cmd


def _lc_mode(c):
    f, width = _limit_cycles(c)
    band = (2.5, 7.0) if c.mission is None else tuple(float(x) for x in c.mission.q("diagnosis", "elastic_band"))
    n = int(((f >= band[0]) & (f <= band[1])).sum())
    return float(n), f"{n} predicted limit cycle(s) in {band[0]:g}-{band[1]:g} Hz", "", \
        c.target("stability.nc", "analyse_stability", "stability")


def _meso(c):
    from ..vehicle.wind import wind_spectrum

    w = c.dataset("wind.nc", "altitude", "meso_east", "meso_north")
    return c.memo("meso", lambda: wind_spectrum(w["altitude"].values, w["meso_east"].values,
                                                w["meso_north"].values)), w.attrs


def _meso_cmd(c):
    return f"{c.target('wind.nc', 'compute_wind', 'wind')}; {c.derived} (wind_spectrum, 1-20 km)"


def _meso_slope(c):
    r, a = _meso(c)
    v = float(np.mean(list(r.slope.values())))
    text = (f"{v:.2f} measured on the realisation (east {r.slope['east']:.2f}, north {r.slope['north']:.2f}, "
            f"fit {r.fit[0]:g}-{r.fit[1]:g} m)")
    if "meso_slope" in a:
        text += f"; model {float(a['meso_slope']):g}"
    return v, text, "", _meso_cmd(c)


def _meso_rms(c):
    r, a = _meso(c)
    v = float(np.mean(list(r.band_rms.values())))
    text = (f"{v:.2f} m/s measured on the realisation (east {r.band_rms['east']:.2f}, north {r.band_rms['north']:.2f}, "
            f"{r.band[0]:g}-{r.band[1]:g} m)")
    if "meso_rms_m_s" in a:
        text += f"; model {float(a['meso_rms_m_s']):g} m/s"
    return v, text, "", _meso_cmd(c)


def _verdict(c):
    p = c.path("verdict.json")
    try:
        return read_verdict(p)
    except PostflightError as e:
        raise _Missing(f"results/{c.mission_name}/verdict.json unreadable ({e})") from e


def _cause(c):
    v = _verdict(c)
    cmd = c.target("verdict.json", "verdict", "verdict")
    if v.explained:
        return 0.0, f"none: {v.summary}", "", cmd
    if not v.cause:
        return 0.0, f"none named: {v.summary}", "", cmd
    parts = []
    key = "+".join(sorted(v.cause))
    for h in v.cause:
        d = v.hypotheses.get(h, {})
        post = _posterior_interval(v, key, h)
        if post is not None:
            med, (lo, hi) = post
            parts.append(f"{h}: {d.get('parameter')} = {_fmt(med, 4)} {d.get('unit', '')} (80 % credible "
                         f"{_fmt(lo, 4)}-{_fmt(hi, 4)})")
        else:
            iv = d.get("interval") or [math.nan, math.nan]
            parts.append(f"{h}: {d.get('parameter')} = {_fmt(d.get('estimate'), 4)} {d.get('unit', '')} "
                         f"[{_fmt(iv[0], 4)}, {_fmt(iv[1], 4)}]")
    prob = (v.posterior or {}).get(key)
    text = "; ".join(parts) + (f"; posterior probability {prob:.2f}" if prob is not None else "")
    return float(v.cause == ["aeroelastic_wind"]), text, "", cmd


def _posterior_interval(v, model: str, h: str):
    """(posterior median, 80 % credible interval) of hypothesis ``h`` under ``model``, or None (older verdict)."""
    iv = (v.interval or {}).get(model)
    if iv and "+" in model:
        iv = iv.get(h)
    if not iv or "80" not in iv:
        return None
    return float(iv["median"]), (float(iv["80"][0]), float(iv["80"][1]))


def _wind_fit(c):
    v = _hypothesis_entry(c, "aeroelastic_wind")
    try:
        post = _posterior_interval(_verdict(c), "aeroelastic_wind", "aeroelastic_wind")
    except _Missing:
        post = None
    if post is not None:
        med, (lo, hi) = post
        return (med, f"{med:.3g} m/s, 80 % credible {_fmt(lo)}-{_fmt(hi)} (posterior median; {v.get('status')})", "",
                c.target("verdict.json", "verdict", "verdict"))
    iv = v.get("interval") or [math.nan, math.nan]
    est = v.get("estimate")
    if est is None:
        raise _Missing("aeroelastic_wind has no fitted value")
    return (float(est), f"{float(est):.3g} m/s [{_fmt(iv[0])}, {_fmt(iv[1])}] ({v.get('status')})", "",
            c.target("hypotheses/aeroelastic_wind.json", "simulate_hypothesis", "hypothesis aeroelastic_wind"))


def _hypothesis_entry(c, h: str) -> dict:
    """The verdict's entry of ``h`` (final status), else the hypothesis' own file."""
    try:
        v = _verdict(c)
        if h in v.hypotheses:
            return dict(v.hypotheses[h])
    except _Missing:
        pass
    p = c.path(f"hypotheses/{h}.json")
    try:
        return read_hypothesis(p).summary()
    except PostflightError as e:
        raise _Missing(f"results/{c.mission_name}/hypotheses/{h}.json unreadable ({e})") from e


def _discarded(h: str):
    def measure(c):
        d = _hypothesis_entry(c, h)
        iv = d.get("interval") or [math.nan, math.nan]
        unit = d.get("unit") or ""
        unit = "" if unit == "1" else f" {unit}"
        inside = d.get("inside_foreseen_scatter")
        text = (f"{d.get('status')}; {d.get('parameter')} = {_fmt(d.get('estimate'), 4)}{unit} "
                f"[{_fmt(iv[0], 4)}, {_fmt(iv[1], 4)}], foreseen {d.get('foreseen_scatter')} "
                f"({'inside' if inside else 'outside'}); "
                f"{'reproduces' if d.get('reproduces_discrepancy') else 'does not reproduce'} the discrepancy")
        post = [n for n in (d.get("notes") or []) if n.startswith("posterior probability")]
        why = post + list(d.get("contradictions") or []) + [n for n in (d.get("notes") or []) if n not in post]
        if why:
            text += f"; {why[0]}"
        return (float(d.get("status") == "discarded"), text, "",
                c.target(f"hypotheses/{h}.json", "simulate_hypothesis", f"hypothesis {h}")
                + f"; {c.target('verdict.json', 'verdict', 'verdict')}")
    return measure


def _half(v, step, unit, quote):
    return Band(v - step / 2, v + step / 2, unit, f"{quote} +- half its last digit")


_YES = Band(1.0, 1.0, "", "paper's conclusion", label="discarded, as in the paper")

#: key, claim, paper quote, band, flight-specific, measure.
_CLAIMS = (
    ("mach1_time", "Mach 1 (transonic) time", "31 s, remarkable instant (3.2, Fig. 4); public 30.7 s",
     Band(30.0, 32.0, "s", "paper 31 s +- 1 s (project acceptance)"), True, _mach1),
    ("max_q_time", "max dynamic pressure time", "around 55 s (3.2, 5.1, Fig. 4); public 53 s",
     Band(51.0, 57.0, "s", "54 s +- 3 s between public 53 s and paper 55 s (project acceptance)"), True, _max_q_time),
    ("max_q_altitude", "max dynamic pressure altitude", "public: above 12.2 km (not in the paper)",
     Band(12.0, math.inf, "km", "above 12 km (project acceptance; public 12.2 km)"), True, _max_q_alt),
    ("pdyn_v_peak_time", "pdyn/Vrel peak time", "peak around 30 s (5.1, Fig. 8)",
     Band(27.0, 33.0, "s", "paper 30 s +- 3 s (project acceptance)"), True, _pdyn_v),
    ("cnaphi_max", "aero-elastic coefficient CNaPhi, mode 1, maximum",
     "between 0.02 and 0.03 (5.1, eq. 3, Fig. 7)", Band(0.02, 0.03, "kg-1/2 rad-1", "paper's range"), False,
     _cnaphi_max),
    ("cnaphi_peak_mach", "Mach at the CNaPhi maximum", "important increase at the transonic instant, Mach close to 1 (5.1, Fig. 7)",
     Band(0.9, 1.2, "", "project acceptance: transonic is Mach 0.9-1.2"), False, _cnaphi_mach),
    ("envelope_peak", f"4 Hz envelope peak, estimated rate, {_BURST_WINDOW[0]:g}-{_BURST_WINDOW[1]:g} s",
     "up to 0.1 deg/s (2.3, Fig. 1); 0.1 deg/s at 30 s and 40 s (2.4, Fig. 2)",
     Band(0.07, 0.13, "deg/s", "paper 0.1 deg/s, 0.07-0.13 (project acceptance)"), True, _envelope),
    ("attenuation", "true / estimated 4 Hz rate (on-board estimator attenuation)",
     "factor greater than 2 (5.3, Fig. 10); 0.1 deg/s estimated means 0.2 deg/s real (2.3)",
     Band(2.0, math.inf, "", "paper: greater than 2"), False, _attenuation),
    ("burst_times", "4 Hz bursts at 30 s and 40 s", "bursts specially around 30 s (2.3); 0.1 deg/s at 30 s and 40 s (2.4)",
     Band(2.0, 2.0, "", "paper", label="30 s and 40 s each inside an INS burst"), True, _bursts),
    ("f1_vs_fem", "identified first-mode frequency vs FEM", "8 % higher than the prediction (4.3)",
     Band(6.0, 10.0, "%", "paper +8 % +- 2 % (project acceptance)"), True, _f1),
    ("structural_damping", "first-mode structural damping", "estimated at 0.8 % (4.4)",
     _half(0.8, 0.1, "%", "paper 0.8 %"), False, _structural_damping),
    ("loop_damping", "first-mode damping added by the closed loop", "about +2 % (4.4)",
     _half(2.0, 1.0, "%", "paper 2 %"), False, _loop_damping),
    ("rigid_frequency", "rigid closed-loop frequency", "around 0.2-0.5 Hz (3.2)",
     Band(0.2, 0.5, "Hz", "paper's range"), False, _rigid),
    ("limit_cycle_rigid", "backlash limit cycle on the rigid mode (describing function)",
     "intersection at the rigid mode, 0.5 Hz = 3 rad/s (4.5, Fig. 6)",
     Band(2.0, 4.0, "rad/s", "paper about 3 rad/s, 2-4 (project acceptance)"), False, _lc_rigid),
    ("limit_cycle_mode1", "no backlash limit cycle at the first mode",
     "no intersection at the 1st mode resonance, 4 Hz = 25 rad/s (4.5, Fig. 6)",
     Band(0.0, 0.0, "", "paper", label="none (paper)"), False, _lc_mode),
    ("meso_slope", "meso-scale wind spectrum slope", "power law of slope -3 vs spatial frequency (5.2)",
     _half(-3.0, 1.0, "", "paper -3"), False, _meso_slope),
    ("meso_rms", "meso-scale band RMS (50-2000 m), per component",
     "not in the paper; public: 1.1-1.6 m/s measured on 1-s radiosondes (mission file, wind.meso_rms)",
     Band(*MESO_RMS_MEASURED, "m/s", "public radiosonde range"), False, _meso_rms),
    ("verdict_cause", "cause of the 4 Hz discrepancy",
     "meso-scale wind through the aero-elastic forcing term (5.3, Conclusion)",
     Band(1.0, 1.0, "", "paper", label="the verdict names aeroelastic_wind alone"), True, _cause),
    ("wind_fit", "meso-scale band RMS the wind hypothesis needs",
     "a real-winds meso-scale component reproduces the 0.1 deg/s (5.3); public radiosonde range 1.1-1.6 m/s",
     Band(*MESO_RMS_MEASURED, "m/s", "public radiosonde range"), True, _wind_fit),
    ("delay", "hypothesis: extra loop delay",
     "discarded: a delay large enough would first excite the rigid mode at 0.5 Hz, not observed (4.1)",
     _YES, True, _discarded("delay")),
    ("modal_shape", "hypothesis: larger first-mode slope at the INS",
     "discarded: needs twice the nominal slope, outside the scatter; identified shapes slightly lower (4.2)",
     _YES, True, _discarded("modal_shape")),
    ("modal_frequency", "hypothesis: first-mode frequency shift",
     "discarded: the +8 % shift is inside the notch's coverage and cannot explain the amplitude (4.3)",
     _YES, True, _discarded("modal_frequency")),
    ("modal_damping", "hypothesis: lower first-mode damping",
     "discarded: needs zero damping; structural 0.8 % plus about +2 % from the loop (4.4)",
     _YES, True, _discarded("modal_damping")),
    ("backlash", "hypothesis: actuator backlash limit cycle",
     "discarded: the backlash limit cycle is on the rigid mode, none at 4 Hz (4.5)",
     _YES, True, _discarded("backlash")),
)


def _row(ctx: _Context, key, claim, paper, band, flight, measure) -> Row:
    try:
        value, text, note, command = measure(ctx)
    except _Missing as e:
        return Row(key, claim, paper, "", band.text() if band else "", NOT_COMPUTED, str(e),
                   _fallback_command(ctx, key))
    if flight and ctx.mission_name != PAPER_MISSION:
        text = f"{text} ({note})" if note else text
        return Row(key, claim, paper, text, band.text() if band else "", NOT_APPLICABLE,
                   f"the paper's number is for the {PAPER_MISSION} flight, not {ctx.mission_name}", command,
                   None if value is None else float(np.median(value)))
    if value is None or not np.all(np.isfinite(value)):
        return Row(key, claim, paper, text, band.text(), NOT_COMPUTED, "no number to judge", command, None)
    status = WITHIN if band.contains(value) else OUTSIDE
    text = f"{text} ({note})" if note else text
    return Row(key, claim, paper, text, band.text(), status, "", command, float(np.median(value)))


_FILES = {
    "mach1_time": ("trajectory.nc",), "max_q_time": ("trajectory.nc",), "max_q_altitude": ("trajectory.nc",),
    "pdyn_v_peak_time": ("trajectory.nc",), "cnaphi_max": ("trajectory.nc",), "cnaphi_peak_mach": ("trajectory.nc",),
    "envelope_peak": ("spectra.nc",), "attenuation": ("extended.nc", "spectra.nc"), "burst_times": ("spectra.nc",),
    "f1_vs_fem": ("discrepancy.json",), "structural_damping": ("modes.nc", "stability.nc"),
    "loop_damping": ("stability.nc",), "rigid_frequency": ("stability.nc",), "limit_cycle_rigid": ("stability.nc",),
    "limit_cycle_mode1": ("stability.nc",), "meso_slope": ("wind.nc",), "meso_rms": ("wind.nc",),
    "verdict_cause": ("verdict.json",), "wind_fit": ("verdict.json", "hypotheses/aeroelastic_wind.json"),
    **{h: ("verdict.json", f"hypotheses/{h}.json")
       for h in ("delay", "modal_shape", "modal_frequency", "modal_damping", "backlash")},
}


def _fallback_command(ctx: _Context, key: str) -> str:
    return "; ".join(f"snakemake results/{ctx.mission_name}/{f}" for f in _FILES[key]) + f"; {ctx.derived}"


def input_files() -> tuple[str, ...]:
    """Result files the table reads, relative to ``results/{mission}`` (the report rule's inputs include them).

    Returns
    -------
    tuple of str
    """
    return tuple(sorted({f for fs in _FILES.values() for f in fs}))


def paper_rows(results_dir, mission=None, *, truth_path=None) -> list[Row]:
    """The paper-vs-postflight rows of one mission, computed from its result files.

    Parameters
    ----------
    results_dir : path-like
        ``results/{mission}``: trajectory.nc, stability.nc, spectra.nc, modes.nc, wind.nc,
        extended.nc, discrepancy.json, verdict.json, hypotheses/*.json (any may be missing).
    mission : Mission or path-like or None
        The mission (a :class:`postflight.vehicle.mission.Mission` or its file); needed for the
        CNaPhi rows (FEM shapes, normal-force distribution) and the elastic band. None: those
        rows are not computed, and the mission name is the directory's name.
    truth_path : path-like, optional
        Truth of a synthetic flight (``truth/truth.nc``); when given, the attenuation row is
        judged on it (true vs estimated rate in the first-mode band).

    Returns
    -------
    list of Row
        One row per claim, in the paper's order; a missing or unreadable file gives rows with
        status :data:`NOT_COMPUTED` and the file named in the reason.
    """
    res = Path(results_dir)
    if mission is not None and not hasattr(mission, "cna_phi"):
        from ..vehicle.mission import load_mission

        mission = load_mission(mission)
    name = mission.name if mission is not None else res.name
    ctx = _Context(res, name, mission, Path(truth_path) if truth_path is not None else None)
    return [_row(ctx, *claim) for claim in _CLAIMS]


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def to_markdown(rows) -> str:
    """The rows as a GitHub-flavoured markdown table (status and its reason in one column).

    Parameters
    ----------
    rows : list of Row
        From :func:`paper_rows`.

    Returns
    -------
    str
        The table, one line per row, ending with a newline.
    """
    cols = ["claim", "paper", "postflight", "acceptance band", "status", "command"]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        d = r.as_dict()
        lines.append("| " + " | ".join(_cell(d[c]) for c in cols) + " |")
    return "\n".join(lines) + "\n"
