"""Stage ``report``: the mission's self-contained HTML report from the files under ``results/{mission}`` (``postflight report``)."""

from __future__ import annotations

import logging
from pathlib import Path

from ..config import settings_from_json
from ..errors import ConfigError
from ..reporting.report_content import build
from ._common import add_settings_args

__all__ = ["stage_report", "stage_check_report", "register_cli"]

log = logging.getLogger(__name__)


def stage_report(mission_path, results_dir, output_path, *, truth_path=None, config_path="config/config.yaml",
                 config=None):
    """Stage ``report``: the mission report from the files under ``results_dir``.

    Thin wrapper of :func:`postflight.reporting.report_content.build` (see there).

    Parameters
    ----------
    mission_path, results_dir, output_path : path-like
        Mission file, ``results/{mission}``, ``report.html``.
    truth_path : path-like, optional
        Scenario truth, read for the scorecard only, and only once ``verdict.json`` exists.
    config_path : path-like
        Workflow configuration file (read, and hashed in the provenance, when ``config`` is not given).
    config : dict, optional
        The workflow configuration (its hash goes in the provenance).

    Returns
    -------
    pathlib.Path
    """
    return build(mission_path, results_dir, output_path, truth_path=truth_path, config_path=config_path,
                 config=config)


def stage_check_report(report_html, out_json, *, screenshot=None, width: int = 1400, require: bool = False) -> dict:
    """Stage ``check_report``: render the report in headless Chromium, check its layout, screenshot its summary.

    Writes ``out_json`` whatever happens: the measurements of
    :func:`postflight.reporting.browser.check_report` (``ok``, ``problems``, overflowing
    elements, images drawn, summary box), or ``{"skipped": reason}`` where no browser is
    installed. Each problem is also a WARNING line in the log.

    Parameters
    ----------
    report_html, out_json : path-like
        ``results/{mission}/report.html`` and ``results/{mission}/report_check.json``.
    screenshot : path-like or None
        ``results/{mission}/figures/summary.png`` (top of the page: title and summary box).
    width : int
        Window width, CSS px.
    require : bool
        A missing browser is an error instead of a skip.

    Returns
    -------
    dict
        What was written.
    """
    from ..reporting.browser import check_report, find_browser
    from ..provenance import write_json

    if find_browser() is None and not require:
        out = {"report": str(report_html), "skipped": "no headless browser installed (apt-get install chromium)"}
        log.warning("%s: layout not checked: %s", report_html, out["skipped"])
    else:
        try:
            r = check_report(report_html, width=width, screenshot=screenshot)
        except ConfigError as e:  # the browser failed: say so in the file too, then stop with the message
            write_json({"report": str(report_html), "error": str(e), "ok": False}, out_json)
            raise
        out = r.to_json()
        for p in r.problems():
            log.warning("%s at %d px: %s", report_html, width, p)
    write_json(out, out_json)
    return out


def _cmd_check_report(args) -> int:
    out = stage_check_report(args.report, args.out, screenshot=args.screenshot, width=args.width,
                             require=args.require)
    if "skipped" in out:
        print(f"{args.report}: skipped: {out['skipped']}")
        return 0
    print(f"{args.report}: {'ok' if out['ok'] else 'layout problems'}; {out['images_loaded']}/{out['images']} "
          f"images drawn; page {out['scroll_width']} px in a {out['viewport']} px window"
          + "".join(f"\n  - {p}" for p in out["problems"]))
    return 0 if out["ok"] or not args.strict else 1


def _cmd_report(args) -> int:
    config = settings_from_json(args.settings, "--settings") if args.settings is not None else None
    print(stage_report(args.mission, args.results, args.out, truth_path=args.truth, config_path=args.config,
                       config=config))
    return 0


def register_cli(subparsers) -> None:
    """Add ``postflight report`` (rule ``report``).

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``postflight`` command's sub-parsers.
    """
    p = subparsers.add_parser("report", help="the mission's self-contained HTML report (rule report)",
                              description=stage_report.__doc__.split("\n")[0])
    p.add_argument("mission", type=Path, help="mission file config/missions/{mission}.yaml")
    add_settings_args(p)
    p.add_argument("--results", type=Path, required=True, help="results/{mission}")
    p.add_argument("--out", type=Path, required=True, help="results/{mission}/report.html")
    p.add_argument("--truth", type=Path, default=None, help="results/{mission}/truth/truth.nc (scorecard)")
    p.set_defaults(func=_cmd_report)

    p = subparsers.add_parser("check-report", help="render a report in headless Chromium and check its layout "
                                                   "(rule check_report)",
                              description=stage_check_report.__doc__.split("\n")[0])
    p.add_argument("report", type=Path, help="results/{mission}/report.html")
    p.add_argument("--out", type=Path, required=True, help="results/{mission}/report_check.json")
    p.add_argument("--screenshot", type=Path, default=None, help="results/{mission}/figures/summary.png")
    p.add_argument("--width", type=int, default=1400, help="window width, CSS px (default 1400)")
    p.add_argument("--require", action="store_true", help="no browser is an error, not a skip")
    p.add_argument("--strict", action="store_true", help="exit 1 when the layout check fails")
    p.set_defaults(func=_cmd_check_report)
