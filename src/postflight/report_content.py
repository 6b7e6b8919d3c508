"""Content of the per-mission report: reads every stage output under results/{mission}/ and fills the nine sections.

Every number comes from a file written by a stage; a stage whose output is missing (not run
yet, or not delivered) gets a "stage not yet available" warning in its section instead of
failing the report. The scenario truth is read only for the scorecard, only for synthetic
missions, and only once ``verdict.json`` exists.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import xarray as xr

__all__ = ["NOT_AVAILABLE", "build"]

log = logging.getLogger(__name__)

#: Text of the warning shown for a stage whose output is missing.
NOT_AVAILABLE = "stage not yet available"

_HYPOTHESES = ("delay", "modal_shape", "modal_frequency", "modal_damping", "backlash", "aeroelastic_wind")


def _missing(section, stage: str, path: Path) -> None:
    section.warning(f"{stage}: {NOT_AVAILABLE} ({path.name} not found).")


def _json(path: Path):
    return json.loads(path.read_text())


def _scalars(d: dict, prefix: str = "") -> dict:
    """Flatten a JSON mapping to its scalar leaves ``a.b.c`` (lists of numbers kept)."""
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_scalars(v, key + "."))
        elif isinstance(v, (str, int, float, bool)) or v is None:
            out[key] = v
        elif isinstance(v, list) and all(isinstance(x, (int, float, str)) for x in v) and len(v) <= 12:
            out[key] = v
    return out


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _figure(rep, fig_id: str, path: Path, stage: str) -> bool:
    if path.is_file():
        rep.named_figure(fig_id, path)
        return True
    _missing(rep[_section_of(fig_id)], stage, path)
    return False


def _section_of(fig_id: str) -> str:
    from .report import FIGURES

    return FIGURES[fig_id][0]


# ----------------------------------------------------------------------------- sections
def _mission_section(rep, mission, res: Path) -> None:
    sec = rep["mission"]
    sec.paragraph(f"Mission {mission.name}: {mission.spec.get('description', '')}. Telemetry source: "
                  f"{next(iter(mission.spec['telemetry']))}.")
    tp = res / "trajectory.nc"
    if tp.is_file():
        with xr.open_dataset(tp) as t:
            a = dict(t.attrs)
        sec.key_values({
            "Mach 1 (s)": a.get("mach1_time"),
            "max dynamic pressure (kPa)": a["max_q"] / 1e3 if "max_q" in a else None,
            "max-q time (s)": a.get("max_q_time"),
            "max-q altitude (km)": a["max_q_altitude"] / 1e3 if "max_q_altitude" in a else None,
            "pdyn/V peak time (s)": a.get("pdyn_over_velocity_peak_time"),
            "burnout time (s)": a.get("burnout_time"),
            "burnout altitude (km)": a["burnout_altitude"] / 1e3 if "burnout_altitude" in a else None,
            "burnout velocity (m/s)": a.get("burnout_velocity"),
            "re-fit kick angle (deg)": float(np.rad2deg(a["fit_kick_angle"])) if "fit_kick_angle" in a else None,
            "re-fit thrust scale (1)": a.get("fit_thrust_scale"),
            "re-fit RMS velocity residual (m/s)": a.get("fit_rms_velocity_residual"),
            "re-fit RMS altitude residual (m)": a.get("fit_rms_altitude_residual"),
        }, caption="Trajectory re-fitted to the navigation data (trajectory.nc)", id="trajectory-events", fmt=".4g")
    else:
        _missing(sec, "compute_trajectory", tp)
    _figure(rep, "trajectory", res / "figures" / "trajectory.png", "compute_trajectory")
    qp = res / "decode_quality.json"
    if qp.is_file():
        q = _json(qp)
        chans = q.get("channels", {})
        if chans:
            rows = [{"channel": c, **{k: v for k, v in d.items() if isinstance(v, (int, float))}}
                    for c, d in sorted(chans.items())]
            sec.table(rows, caption="Decoding quality per channel (decode_quality.json)", id="decode-quality")
        st = q.get("stream", {})
        if st:
            sec.key_values({k: v for k, v in st.items() if isinstance(v, (int, float))},
                           caption="Telemetry stream totals", id="decode-stream")
        if not chans and not st:
            sec.key_values(_scalars(q), caption="Level-1 source", id="decode-quality")
    else:
        _missing(sec, "decode_telemetry", qp)


def _observation_section(rep, res: Path) -> None:
    sec = rep["observation"]
    rp = res / "reconstruction.nc"
    dp = res / "discrepancy.json"
    if rp.is_file() and (res / "level1.nc").is_file():
        _observation_figure(rep, res / "level1.nc", rp)
    else:
        _missing(sec, "reconstruct", rp)
    if dp.is_file():
        sec.key_values(_scalars(_json(dp)), caption="Discrepancy, flight vs nominal reconstruction (discrepancy.json)",
                       id="discrepancy")
    sp = res / "spectra.nc"
    if not sp.is_file():
        _missing(sec, "analyse_spectra", sp)
        return
    _figure(rep, "band_4hz", res / "figures" / "band_4hz.png", "analyse_spectra")
    b = xr.open_dataset(sp, group="bursts").load()
    rows = [{"sensor": str(b["sensor"].values[k]), "plane": str(b["plane"].values[k]),
             "start (s)": float(b["start"].values[k]), "end (s)": float(b["end"].values[k]),
             "peak time (s)": float(b["peak_time"].values[k]),
             "peak (deg/s)": float(b["peak_amplitude"].values[k])} for k in range(b.sizes.get("burst", 0))]
    sec.table(rows, caption="First-mode bursts: smoothed envelope above twice its median (spectra.nc, group bursts)",
              id="bursts", fmt=".3g")
    r = xr.open_dataset(sp, group="ratio").load()
    with np.errstate(invalid="ignore"):
        rows = []
        for plane in ("pitch", "yaw"):
            m = r[f"ratio_{plane}"].values
            p = r["ratio_predicted"].values
            ok = np.isfinite(m) & np.isfinite(p)
            rows.append({"plane": plane, "median measured INS/LINS": float(np.median(m[ok])) if ok.any() else np.nan,
                         "median predicted slope ratio": float(np.median(p[ok])) if ok.any() else np.nan,
                         "median measured / predicted": float(np.median(m[ok] / p[ok])) if ok.any() else np.nan})
    sec.table(rows, caption="INS/LINS first-mode amplitude ratio against the FEM slope ratio (spectra.nc, group ratio)",
              id="ins-lins-ratio", fmt=".3g")
    _figure(rep, "spectrogram", res / "figures" / "spectrogram.png", "analyse_spectra")
    _figure(rep, "tvc_check", res / "figures" / "tvc_check.png", "analyse_spectra")
    tv = xr.open_dataset(sp, group="tvc_check").load()
    rows = []
    for plane in ("pitch", "yaw"):
        ratio = tv[f"gain_ratio_{plane}"].values
        sd = tv[f"gain_ratio_std_{plane}"].values
        coh = tv[f"coherence_{plane}"].values
        ok = np.isfinite(ratio) & np.isfinite(sd) & (sd > 0)
        if ok.any():
            w = 1 / sd[ok] ** 2
            mean = float(np.sum(w * ratio[ok]) / np.sum(w))
            err = float(1 / np.sqrt(np.sum(w)))
        else:
            mean, err = np.nan, np.nan
        scatter = float(np.std(ratio[ok])) if ok.sum() > 1 else np.nan
        rows.append({"plane": plane, "flight / controller gain": mean, "standard error": err,
                     "window scatter": scatter, "median coherence": float(np.nanmedian(coh)),
                     "median phase difference (deg)": float(np.rad2deg(np.nanmedian(tv[f"phase_difference_{plane}"].values))),
                     "windows": int(ok.sum())})
    sec.table(rows, caption="TVC check: 4 Hz TVC-command content relative to the controller's transfer from the "
                            "sensed rate (1 = the loop relays the oscillation through its own law)", id="tvc-check",
              fmt=".3g")
    sec.paragraph("A ratio near 1 with high coherence means the TVC oscillation is what the flight software computes "
                  "from the sensed rate: the loop relays the oscillation. A ratio well above 1 would mean another "
                  "source drives the commands at the mode frequency. The window scatter is the confidence figure.")


def _observation_figure(rep, level1: Path, recon: Path) -> None:
    plt = _plt()
    with xr.open_dataset(level1, group="gnc") as g, xr.open_dataset(recon) as r:
        names = [n for n in r.data_vars if "rate" in n and "est" in n]
        if not names:
            rep["observation"].warning(f"{recon.name}: no estimated-rate variable found for Figure 1.")
            return
        fig, ax = plt.subplots(2, 1, figsize=(7.5, 5.5), sharex=True)
        for j, plane in enumerate(("pitch", "yaw")):
            ax[j].plot(g["time"].values, g[f"rate_{plane}_est"].values, "k", lw=0.6, label="flight")
            for n in names:
                da = r[n]
                if "plane" in da.dims:
                    da = da.sel(plane=plane)
                elif plane not in n:
                    continue
                if "case" in da.dims:
                    da = da.isel(case=0)
                tdim = da.dims[0]
                vals = da.values * (np.rad2deg(1.0) if da.attrs.get("units", "").startswith("rad") else 1.0)
                ax[j].plot(da[tdim].values, vals, lw=0.6, label=f"nominal reconstruction ({n})")
            ax[j].set_ylabel(f"{plane} rate (deg/s)")
            ax[j].grid(alpha=0.3)
        ax[0].legend(fontsize="x-small")
        ax[1].set_xlabel("time from lift-off (s)")
        fig.tight_layout()
        rep.named_figure("observation", fig)
        plt.close(fig)


def _modal_section(rep, mission, res: Path) -> None:
    sec = rep["modal"]
    mp = res / "modes.nc"
    if not mp.is_file():
        _missing(sec, "identify_modes", mp)
        return
    _figure(rep, "modes", res / "figures" / "modes.png", "identify_modes")
    with xr.open_dataset(mp) as m:
        rows = []
        for plane in m["plane"].values:
            for k in m["mode"].values:
                f = m["frequency"].sel(plane=plane, mode=k).values
                ratio = m["frequency_ratio"].sel(plane=plane, mode=k).values if "frequency_ratio" in m else f * np.nan
                z = m["damping"].sel(plane=plane, mode=k).values
                mac = m["mac"].sel(plane=plane, mode=k).values
                ok = np.isfinite(f)
                rows.append({"plane": str(plane), "mode": int(k), "windows identified": f"{int(ok.sum())}/{f.size}",
                             "median frequency (Hz)": float(np.median(f[ok])) if ok.any() else np.nan,
                             "median identified / FEM": float(np.nanmedian(ratio)) if ok.any() else np.nan,
                             "median damping (%)": 100 * float(np.nanmedian(z)) if ok.any() else np.nan,
                             "median MAC vs FEM": float(np.nanmedian(mac)) if np.isfinite(mac).any() else np.nan})
        window = float(m.attrs.get("window_s", np.nan))
    scatter = float(np.atleast_1d(mission.q("scatter", "modal_frequency"))[0])
    sec.table(rows, caption=f"Identified modes ({window:g} s windows) against the FEM prediction; foreseen "
                            f"first-mode frequency scatter +-{100 * scatter:.0f} %", id="modes-summary", fmt=".3g")
    sec.paragraph("The identified damping is the closed-loop damping (the control loop acts on the first mode), "
                  f"so it exceeds the structural damping of the FEM model ({100 * mission.modal_damping()[0]:.2g} %).")
    _figure(rep, "stabilisation", res / "figures" / "stabilisation.png", "identify_modes")


def _control_section(rep, res: Path) -> None:
    sec = rep["control"]
    sp = res / "stability.nc"
    if not sp.is_file():
        _missing(sec, "analyse_stability", sp)
        return
    with xr.open_dataset(sp) as s:
        tdim = "time" if "time" in s.dims else None
        cols = [n for n in s.data_vars if tdim and s[n].dims == (tdim,) and np.issubdtype(s[n].dtype, np.number)]
        cols += [n for n in s.data_vars if tdim and set(s[n].dims) == {tdim, "plane"}
                 and np.issubdtype(s[n].dtype, np.number)]
        rows = []
        if tdim:
            for i, t in enumerate(s[tdim].values):
                row = {"time (s)": float(t)}
                for n in cols:
                    da = s[n]
                    if "plane" in da.dims:
                        for p in da["plane"].values:
                            row[f"{n} {p} ({da.attrs.get('units', '')})"] = float(da.sel(plane=p).values[i])
                    else:
                        row[f"{n} ({da.attrs.get('units', '')})"] = float(da.values[i])
                rows.append(row)
    if rows:
        sec.table(rows, caption="Stability margins and loop data vs time (stability.nc)", id="margins", fmt=".3g")
    _figure(rep, "nichols", res / "figures" / "nichols.png", "analyse_stability")
    mp = res / "figures" / "margins.png"
    if mp.is_file():
        sec.figure(mp, "Gain and phase margins of the pitch and yaw loops versus flight time (stability.nc).",
                   id="margins-vs-time")


def _aeroelastic_section(rep, res: Path) -> None:
    sec = rep["aeroelastic"]
    _figure(rep, "cnaphi", res / "figures" / "cnaphi.png", "analyse_stability")
    wp = res / "wind.nc"
    if wp.is_file():
        with xr.open_dataset(wp) as w:
            rows = []
            for k in ("wind_pitch_meso", "wind_yaw_meso", "wind_pitch", "wind_yaw"):
                if k in w:
                    rows.append({"signal": k, "RMS along the trajectory (m/s)": float(np.sqrt(np.nanmean(w[k].values ** 2)))})
            sec.table(rows, caption=f"Wind seen by the vehicle (wind.nc; meso-scale band RMS "
                                    f"{w.attrs.get('meso_rms_m_s', float('nan')):.3g} m/s, seed {w.attrs.get('seed')})",
                      id="wind", fmt=".3g")
    else:
        _missing(sec, "compute_wind", wp)
    _figure(rep, "wind_efficiency", res / "figures" / "wind_efficiency.png", "compute_wind")
    rp = res / "reconstruction.nc"
    if not rp.is_file():
        _missing(sec, "reconstruct", rp)
        return
    plt = _plt()
    with xr.open_dataset(rp) as r:
        names = [n for n in r.data_vars if "elastic" in n]
        if not names:
            sec.note(f"{rp.name} carries no elastic-rate variable; Figures 9-10 are not drawn.")
            return
        fig, ax = plt.subplots(len(names), 1, figsize=(7.5, 2.4 * len(names)), squeeze=False, sharex=True)
        for a, n in zip(ax[:, 0], names):
            da = r[n]
            for d in [d for d in da.dims if d not in (da.dims[0], "plane")]:
                da = da.isel({d: 0})
            if "plane" in da.dims:
                for p in da["plane"].values:
                    a.plot(da[da.dims[0]].values, da.sel(plane=p).values, lw=0.6, label=str(p))
                a.legend(fontsize="x-small")
            else:
                a.plot(da[da.dims[0]].values, da.values, lw=0.6)
            a.set_ylabel(f"{n}\n({da.attrs.get('units', '')})", fontsize="small")
            a.grid(alpha=0.3)
        ax[-1, 0].set_xlabel("time from lift-off (s)")
        fig.tight_layout()
        rep.named_figure("elastic_rate", fig)
        plt.close(fig)


def _hypotheses_section(rep, res: Path) -> None:
    sec = rep["hypotheses"]
    rows = []
    missing = []
    for h in _HYPOTHESES:
        p = res / "hypotheses" / f"{h}.json"
        if not p.is_file():
            missing.append(h)
            continue
        d = _json(p)
        row = {"hypothesis": h}
        for k in ("fitted_value", "value", "units", "inside_scatter", "reproduces", "status"):
            if k in d:
                row[k.replace("_", " ")] = d[k]
        for k in ("agreements", "contradictions"):
            if k in d:
                v = d[k]
                row[k] = [str(x) if not isinstance(x, dict) else "; ".join(f"{a}: {b}" for a, b in x.items())
                          for x in (v if isinstance(v, list) else [v])]
        if len(row) == 1:
            row.update({k: v for k, v in _scalars(d).items() if not k.startswith("provenance")})
        rows.append(row)
    if missing:
        sec.warning(f"simulate_hypothesis: {NOT_AVAILABLE} for {', '.join(missing)}.")
    if rows:
        sec.table(rows, caption="Hypotheses (hypotheses/*.json)", id="hypotheses", fmt=".3g")


def _verdict_section(rep, res: Path):
    sec = rep["verdict"]
    vp = res / "verdict.json"
    if not vp.is_file():
        _missing(sec, "verdict", vp)
        return None
    v = _json(vp)
    cause = v.get("cause") or []
    disc = v.get("discrepancy", {})
    if cause:
        sec.paragraph(f"Named cause: {', '.join(cause)}.")
    elif disc.get("explained"):
        sec.paragraph("Nothing to explain: the nominal reconstruction agrees with the flight.")
    else:
        sec.paragraph("Unexplained by the listed causes.")
    sec.key_values(_scalars({"discrepancy": disc}), caption="Discrepancy (verdict.json)", id="verdict-discrepancy")
    if isinstance(v.get("hypotheses"), dict):
        rows = [{"hypothesis": h, **(_scalars(d) if isinstance(d, dict) else {"status": d})}
                for h, d in v["hypotheses"].items()]
        sec.table(rows, caption="Status of each hypothesis (verdict.json)", id="verdict-hypotheses", fmt=".3g")
    if isinstance(v.get("gain"), dict):
        sec.key_values(_scalars(v["gain"]), caption="Gain of the extended model (verdict.json)", id="gain")
    ep = res / "extended.nc"
    if ep.is_file() and (res / "level1.nc").is_file():
        plt = _plt()
        with xr.open_dataset(res / "level1.nc", group="gnc") as g, xr.open_dataset(ep) as e:
            fig, ax = plt.subplots(2, 1, figsize=(7.5, 5.5), sharex=True)
            names = [n for n in e.data_vars if "rate" in n]
            for j, plane in enumerate(("pitch", "yaw")):
                ax[j].plot(g["time"].values, g[f"rate_{plane}_est"].values, "k", lw=0.6, label="flight")
                for n in names:
                    da = e[n]
                    if "plane" in da.dims:
                        da = da.sel(plane=plane)
                    elif plane not in n:
                        continue
                    for d in [d for d in da.dims if d != da.dims[0]]:
                        da = da.isel({d: 0})
                    scale = np.rad2deg(1.0) if da.attrs.get("units", "").startswith("rad") else 1.0
                    ax[j].plot(da[da.dims[0]].values, da.values * scale, lw=0.6, label=n)
                ax[j].set_ylabel(f"{plane} rate (deg/s)")
                ax[j].grid(alpha=0.3)
            ax[0].legend(fontsize="x-small")
            ax[1].set_xlabel("time from lift-off (s)")
            fig.tight_layout()
            rep.named_figure("extended", fig)
            plt.close(fig)
    else:
        _missing(sec, "verdict (extended model)", ep)
    return v


def _scorecard_section(rep, res: Path, verdict, truth_path, synthetic: bool) -> list:
    sec = rep["scorecard"]
    if not synthetic:
        return []
    if verdict is None:
        sec.warning(f"verdict: {NOT_AVAILABLE}; the scorecard is written only after the verdict.")
        return []
    if truth_path is None or not Path(truth_path).is_file():
        sec.warning("Synthetic mission but no truth file was given: no scorecard.")
        return []
    with xr.open_dataset(truth_path) as t:
        attrs = dict(t.attrs)
    sc = json.loads(attrs.get("scenario", "{}"))
    effects = sorted((sc.get("effects") or {}).keys())
    cause = sorted(verdict.get("cause") or [])
    sec.table([{"truth: hidden effects": effects or ["none"], "verdict: named cause": cause or ["none"],
                "match": effects == cause}], caption="Verdict against the scenario truth", id="scorecard-cause")
    draws = json.loads(attrs.get("draws", "{}"))
    if draws:
        sec.key_values(_scalars(draws), caption="Truth draws of the scenario (scatter and hidden effects)",
                       id="scorecard-draws", fmt=".4g")
    counts = json.loads(attrs.get("telemetry_counts", "{}"))
    qp = res / "decode_quality.json"
    if counts and qp.is_file():
        q = _json(qp).get("channels", {})
        rows = [{"channel": c, "frames lost (truth)": counts.get("lost", {}).get(c),
                 "lost frames (decoded)": q.get(c, {}).get("lost_frames")} for c in sorted(q)]
        sec.table(rows, caption="Injected telemetry faults against the decoder's count", id="scorecard-telemetry")
    return [truth_path]


def build(mission_path, results_dir, output_path, *, truth_path=None, config_path="config/config.yaml"):
    """Write ``results/{mission}/report.html`` from the stage outputs under ``results_dir``.

    Sections in the paper's order (:data:`postflight.report.SECTIONS`): mission and data
    (trajectory events, Figure 4, decode quality), the observation (Figure 1 when the
    reconstruction exists, Figure 2, bursts, INS/LINS ratio, spectrograms, TVC check),
    modal identification (Figure 3, summary, stabilisation), control loop (margins,
    Nichols), aero-elasticity and wind (CNaPhi, Figure 8, elastic rates), hypotheses,
    verdict (Figure 11 and the gain), the scorecard (synthetic missions, truth read only
    after ``verdict.json`` exists) and provenance.

    Parameters
    ----------
    mission_path : path-like
        Mission file.
    results_dir : path-like
        ``results/{mission}``.
    output_path : path-like
        HTML file to write.
    truth_path : path-like, optional
        Scenario truth NetCDF (synthetic missions).
    config_path : path-like
        Workflow configuration, hashed in the provenance.

    Returns
    -------
    pathlib.Path
        ``output_path``.
    """
    from .config import load_config
    from .mission import load_mission
    from .report import add_provenance, mission_report, provenance_info

    mission = load_mission(mission_path)
    config = load_config(config_path)
    res = Path(results_dir)
    synthetic = "scenario" in mission.spec["telemetry"]
    rep = mission_report(mission.name, description=mission.spec.get("description"), synthetic=synthetic)
    _mission_section(rep, mission, res)
    _observation_section(rep, res)
    _modal_section(rep, mission, res)
    _control_section(rep, res)
    _aeroelastic_section(rep, res)
    _hypotheses_section(rep, res)
    verdict = _verdict_section(rep, res)
    truth_read = _scorecard_section(rep, res, verdict, truth_path, synthetic)
    inputs = [mission_path, config_path] + sorted(
        str(p) for p in res.rglob("*") if p.is_file() and p.suffix in (".nc", ".json", ".dat")
        and "truth" not in p.parts and p.name != Path(output_path).name) + [str(p) for p in truth_read]
    add_provenance(rep["provenance"], provenance_info(config=config, inputs=inputs))
    return rep.write(output_path)
