"""Stage ``decode_telemetry``: the level-1 file, its decode quality and the sounding of a mission.

``postflight ingest`` runs the rule's stage; ``postflight decode`` decodes one telemetry
directory by hand.
"""

from __future__ import annotations

import logging
import shutil
from pathlib import Path

from ..config import load_yaml, validate
from ..errors import ConfigError, MissionError
from ..flightdata import level1
from ..flightdata.coverage import coverage_record, group_coverage
from ..flightdata.sounding import read_sounding
from ..flightdata.telemetry import decode_directory
from ..provenance import write_json

__all__ = ["telemetry_source", "analysis_windows", "stage_ingest", "register_cli"]

log = logging.getLogger(__name__)


def telemetry_source(mission_path) -> dict:
    """Where a mission's flight data come from.

    Parameters
    ----------
    mission_path : path-like
        ``config/missions/{mission}.yaml`` (validated).

    Returns
    -------
    dict
        ``kind`` ("scenario", "directory" or "level1"), ``path`` (resolved
        :class:`~pathlib.Path`) and ``sounding`` (resolved path of the mission's
        ``sounding`` key, or None).

    Raises
    ------
    MissionError
        A ``level1`` source without a ``sounding`` key.
    """
    mission_path = Path(mission_path)
    spec = load_yaml(mission_path)
    try:
        validate(spec, "mission", mission_path)
    except ConfigError as e:
        raise MissionError(str(e)) from e
    (kind, rel), = spec["telemetry"].items()

    def resolve(r):
        p = Path(r)
        return p if p.is_absolute() else (mission_path.parent / p).resolve()

    snd = resolve(spec["sounding"]) if "sounding" in spec else None
    if kind == "level1" and snd is None:
        raise MissionError(f"{mission_path}: key sounding: required when telemetry is a level-1 file")
    return {"kind": kind, "path": resolve(rel), "sounding": snd}


def analysis_windows(spec: dict) -> tuple[dict, float | None]:
    """The time windows a mission analyses and its flight duration, for the coverage check.

    Parameters
    ----------
    spec : dict
        Mission mapping (validated).

    Returns
    -------
    windows : dict
        ``"diagnosis.<key>"`` -> (start, end), s from lift-off, for every ``diagnosis`` entry
        in seconds with two values (``feature_window``, ``late_window``; a band in Hz such as
        ``elastic_band`` or a single time is not a window).
    flight_duration : float or None, s
        ``trajectory.end_time``, if the mission gives it in seconds.
    """
    windows = {}
    for key, entry in (spec.get("diagnosis") or {}).items():
        v = entry.get("value") if isinstance(entry, dict) else None
        if isinstance(entry, dict) and str(entry.get("unit")) == "s" and isinstance(v, list) and len(v) == 2:
            windows[f"diagnosis.{key}"] = (float(v[0]), float(v[1]))
    end = (spec.get("trajectory") or {}).get("end_time")
    duration = float(end["value"]) if isinstance(end, dict) and str(end.get("unit")) == "s" else None
    return windows, duration


def _directory_sounding(directory: Path) -> Path:
    found = sorted(p for p in directory.glob("sounding.*") if p.is_file())
    if len(found) != 1:
        raise ConfigError(f"{directory}: expected exactly one sounding.* file in the telemetry directory, "
                          f"found {len(found)}")
    return found[0]


def stage_ingest(mission_path, level1_out, quality_out, sounding_out, *, telemetry_dir=None):
    """Stage ``decode_telemetry``: level-1 file, decode quality and the sounding at static paths.

    A ``directory`` or ``scenario`` mission is decoded from ``telemetry_dir`` (default:
    the mission's ``telemetry.directory``); the sounding is the directory's ``sounding.*``
    unless the mission sets ``sounding``. A ``level1`` mission's file is validated
    (:func:`postflight.flightdata.level1.read_level1`) and copied; its quality record is the one
    stored in the file, and the sounding is the mission's ``sounding``.

    Parameters
    ----------
    mission_path : path-like
        Mission file.
    level1_out, quality_out, sounding_out : path-like
        ``level1.nc``, ``decode_quality.json`` and ``sounding.dat`` to write.
    telemetry_dir : path-like, optional
        Telemetry directory to decode (``results/{mission}/raw`` for synthetic missions).

    Returns
    -------
    dict
        The decode quality record, with ``coverage`` and ``coverage_warnings`` checked against
        the mission's analysis windows (:func:`analysis_windows`); a window the data do not
        cover is a logged WARNING and a line in ``coverage_warnings``, never an error.
    """
    src = telemetry_source(mission_path)
    windows, duration = analysis_windows(load_yaml(mission_path))
    level1_out, quality_out, sounding_out = Path(level1_out), Path(quality_out), Path(sounding_out)
    level1_out.parent.mkdir(parents=True, exist_ok=True)
    if src["kind"] == "level1":
        groups = level1.read_level1(src["path"])  # validates, raises Level1Error naming the file
        shutil.copyfile(src["path"], level1_out)
        quality = level1.read_quality(level1_out) or {
            "format": "level-1 NetCDF", "source": src["path"].name,
            "note": "given as level-1: no decoding, no frame counts"}
        if level1.absent_groups(groups):  # a flight without LINS: said in decode_quality.json too
            quality["absent_groups"] = list(level1.absent_groups(groups))
        # coverage measured on the level-1 data themselves (NaN = missing); the copied file keeps its record
        quality["coverage"], quality["coverage_warnings"] = coverage_record(
            {g: group_coverage(ds) for g, ds in groups.items()}, windows, source=str(src["path"]),
            flight_duration=duration)
        write_json(quality, quality_out)
        sounding = src["sounding"]
    else:
        d = Path(telemetry_dir) if telemetry_dir is not None else src["path"]
        if src["kind"] == "scenario" and telemetry_dir is None:
            raise ConfigError(f"{mission_path}: a scenario mission needs --telemetry (the synthesised directory)")
        groups, quality = decode_directory(d, windows=windows, flight_duration=duration)
        level1.write_level1(groups, quality, level1_out, quality_path=quality_out,
                            inputs=sorted(p for p in d.glob("*") if p.is_file()))
        sounding = src["sounding"] or _directory_sounding(d)
    read_sounding(sounding)  # a bad sounding fails here, naming its file and line
    shutil.copyfile(sounding, sounding_out)
    return quality


# ----------------------------------------------------------------------------- CLI
def _cmd_ingest(args) -> int:
    q = stage_ingest(args.mission, args.out, args.quality, args.sounding_out, telemetry_dir=args.telemetry)
    st = q.get("stream", {})
    print(f"{args.out}: {st.get('frames_read', 'n/a')} frames read, {st.get('crc_failures', 'n/a')} CRC failures, "
          f"{len(q.get('coverage_warnings', []))} coverage warnings")
    return 0


def _cmd_decode(args) -> int:
    windows, duration = ({}, None) if args.mission is None else analysis_windows(load_yaml(args.mission))
    groups, quality = decode_directory(args.telemetry_dir, windows=windows, flight_duration=duration)
    level1.write_level1(groups, quality, args.out, quality_path=args.quality,
                        inputs=sorted(Path(args.telemetry_dir).glob("*")))
    st = quality["stream"]
    log.info("decoded %d frames (%d CRC failures, %d resyncs) -> %s", st["frames_read"],
             st["crc_failures"], st["resyncs"], args.out)
    return 0


def _cmd_level1_from_csv(args) -> int:
    from ..flightdata.csv_level1 import read_csv_directory

    groups, quality = read_csv_directory(args.directory)
    files = sorted(str(p) for p in Path(args.directory).glob("*.csv"))
    level1.write_level1(groups, quality, args.out, quality_path=args.quality, inputs=files,
                        source=f"CSV channel groups converted by postflight level1 from-csv ({args.directory})")
    ch = quality["channels"]
    print(f"{args.out}: " + ", ".join(f"{g} {c['samples']} samples ({c['missing_samples']} missing)"
                                      for g, c in ch.items()))
    return 0


def register_cli(subparsers) -> None:
    """Add ``postflight ingest`` (rule ``decode_telemetry``) and ``postflight decode``.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``postflight`` command's sub-parsers.
    """
    p = subparsers.add_parser("ingest", help="level-1 file, decode quality and sounding of a mission "
                              "(rule decode_telemetry)", description=stage_ingest.__doc__.split("\n")[0])
    p.add_argument("mission", type=Path, help="mission file config/missions/{mission}.yaml")
    p.add_argument("--telemetry", type=Path, default=None,
                   help="telemetry directory to decode (default: the mission's telemetry.directory)")
    p.add_argument("--out", type=Path, required=True, help="results/{mission}/level1.nc")
    p.add_argument("--quality", type=Path, required=True, help="results/{mission}/decode_quality.json")
    p.add_argument("--sounding-out", type=Path, required=True, help="results/{mission}/sounding.dat")
    p.set_defaults(func=_cmd_ingest)

    p = subparsers.add_parser("decode", help="decode a PFTM-1 telemetry directory into level-1 NetCDF",
                              description="Decode a PFTM-1 telemetry directory into level-1 NetCDF.")
    p.add_argument("telemetry_dir", metavar="TELEMETRY_DIR")
    p.add_argument("--out", required=True, help="level-1 NetCDF file to write")
    p.add_argument("--quality", default=None, help="decode_quality.json to write")
    p.add_argument("--mission", type=Path, default=None,
                   help="mission file whose analysis windows (diagnosis.*_window) and flight duration "
                        "(trajectory.end_time) the time coverage is checked against (default: no check)")
    p.set_defaults(func=_cmd_decode)

    p = subparsers.add_parser("level1", help="level-1 conversions (postflight level1 from-csv)")
    sub = p.add_subparsers(dest="level1_command", required=True)
    c = sub.add_parser("from-csv", help="level-1 NetCDF from gnc.csv, lins.csv, acc.csv (columns 'name [unit]'; "
                                        "postflight.flightdata.csv_level1, docs/level1.md)")
    c.add_argument("directory", type=Path, help="directory holding gnc.csv, lins.csv and acc.csv")
    c.add_argument("--out", type=Path, required=True, help="level-1 NetCDF file to write")
    c.add_argument("--quality", type=Path, default=None, help="decode_quality.json to write (samples, missing)")
    c.set_defaults(func=_cmd_level1_from_csv)
