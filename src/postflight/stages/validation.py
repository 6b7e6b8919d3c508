"""Stage of the validation campaign (``postflight validation synth|analyse|score|report``; workflow/rules/validation.smk).

``synth`` writes one case's scenario and synthesises it (``--reference``: the same flight with the
hidden effects removed); ``analyse`` runs the whole analysis (:func:`postflight.stages.pipeline.run_analysis`)
on a telemetry directory and a mission file only, with the campaign's analysis settings: it never
sees the case; ``score`` compares a verdict with the case's truth; ``report`` writes
``cases.csv`` and ``report.html``.  The scorer is :mod:`postflight.worlds.validation`.

Until ``validation`` is listed in :data:`postflight.cli.COMMANDS`, run it as
``python -m postflight.stages.validation ...`` (same options, same one-line errors).
"""

from __future__ import annotations

import json
import logging
import sys
from pathlib import Path

__all__ = ["register_cli"]

log = logging.getLogger(__name__)


def _case(args):
    from ..errors import ConfigError
    from ..worlds.validation import load_campaign

    camp = load_campaign(args.campaign)
    for c in camp["cases"]:
        if c["id"] == args.case:
            return camp, c
    raise ConfigError(f"{args.campaign}: no case {args.case!r} in key cases")


def _cmd_synth(args) -> int:
    import yaml

    from ..errors import ConfigError
    from ..worlds.synth import synthesize
    from ..worlds.validation import case_scenario

    camp, case = _case(args)
    if args.reference and args.without:
        raise ConfigError("validation synth: --reference and --without exclude each other")
    sc = case_scenario(camp, case, reference=args.reference, without=args.without)
    sp = Path(args.scenario_out)
    sp.parent.mkdir(parents=True, exist_ok=True)
    sp.write_text(yaml.safe_dump(sc, sort_keys=True))
    counts = synthesize(sp, args.out, args.truth)
    tag = " (reference)" if args.reference else (f" (without {args.without})" if args.without else "")
    log.info("case %s%s: wrote %s: %s", case["id"], tag, args.out, counts)
    return 0


def _cmd_analyse(args) -> int:
    from ..errors import ConfigError
    from .pipeline import run_analysis

    try:
        s = json.loads(args.settings)
    except json.JSONDecodeError as e:
        raise ConfigError(f"--settings: invalid JSON ({e.msg})") from e
    if not isinstance(s, dict) or not {"config", "members", "hypotheses"} <= set(s):
        raise ConfigError("--settings: expected a JSON object with keys config, members, hypotheses "
                          "(the analysis section of config/validation.yaml)")
    v = run_analysis(args.mission, args.telemetry, args.workdir, config_path=s["config"],
                     overrides={"hypotheses": s["hypotheses"]}, members=int(s["members"]),
                     verdict_only=args.verdict_only)
    log.info("verdict: %s", v.summary)
    return 0


def _cmd_score(args) -> int:
    from ..errors import ConfigError
    from ..provenance import write_json
    from ..worlds.validation import masking_members, score_case, truth_levels

    camp, case = _case(args)
    try:
        verdict = json.loads(Path(args.verdict).read_text())
    except json.JSONDecodeError as e:
        raise ConfigError(f"{args.verdict}: invalid JSON ({e.msg})") from e
    levels = truth_levels(args.truth)
    ref = truth_levels(args.reference) if args.reference else levels
    without = {}
    for item in args.without or []:
        cause, sep, path = item.partition("=")
        if not sep or not path:
            raise ConfigError(f"validation score: --without {item!r}: expected CAUSE=TRUTH.nc")
        if cause not in masking_members(case):
            raise ConfigError(f"validation score: --without {cause}: case {case['id']} has no such cause beside "
                              f"another (expected one of: {', '.join(masking_members(case)) or 'none'})")
        without[cause] = truth_levels(path)
    write_json(score_case(camp, case, verdict, levels, ref, without or None), args.out)
    return 0


def _cmd_report(args) -> int:
    from ..worlds.validation import load_campaign, read_rows, write_cases_csv, write_report

    camp = load_campaign(args.campaign)
    rows = read_rows(args.scores)
    write_cases_csv(rows, args.csv)
    title = "postflight validation campaign" + (f" (subset {args.subset})" if args.subset else "")
    write_report(rows, args.html, title=title, settings=camp["analysis"])
    return 0


def register_cli(subparsers) -> None:
    """Add ``postflight validation`` and its four subcommands (workflow/rules/validation.smk).

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``postflight`` command's sub-parsers.
    """
    p = subparsers.add_parser("validation", help="the frozen validation campaign (workflow/rules/validation.smk)")
    sub = p.add_subparsers(dest="validation_command", metavar="STEP", required=True)
    s = sub.add_parser("synth", help="write one case's scenario and synthesise its flight")
    s.add_argument("campaign", help="campaign file (config/validation.yaml)")
    s.add_argument("case", help="case id")
    s.add_argument("--scenario-out", required=True, help="scenario YAML to write")
    s.add_argument("--out", required=True, help="telemetry directory to write")
    s.add_argument("--truth", required=True, help="truth NetCDF to write")
    s.add_argument("--reference", action="store_true", help="the same flight without the hidden effects")
    s.add_argument("--without", metavar="CAUSE", help="the same flight without this one hidden cause (pairs: does it show?)")
    s.set_defaults(func=_cmd_synth)
    a = sub.add_parser("analyse", help="the whole analysis of one telemetry directory (never reads the case)")
    a.add_argument("mission", help="mission file (the pre-flight model)")
    a.add_argument("--telemetry", required=True, help="PFTM-1 telemetry directory")
    a.add_argument("--workdir", required=True, help="directory of the stage outputs (verdict.json among them)")
    a.add_argument("--settings", required=True, help="JSON: the analysis section of the campaign file")
    a.add_argument("--verdict-only", action="store_true",
                   help="keep the workdir's earlier stage outputs and run the verdict alone (new verdict settings)")
    a.set_defaults(func=_cmd_analyse)
    c = sub.add_parser("score", help="score one case's verdict against its truth")
    c.add_argument("campaign", help="campaign file")
    c.add_argument("case", help="case id")
    c.add_argument("--verdict", required=True, help="the case's verdict.json")
    c.add_argument("--truth", required=True, help="the case's truth NetCDF")
    c.add_argument("--reference", help="truth NetCDF of the same flight without the effects (default: --truth)")
    c.add_argument("--without", action="append", metavar="CAUSE=TRUTH",
                   help="truth NetCDF of the same flight without one of its causes (repeat per cause of a pair)")
    c.add_argument("--out", required=True, help="score JSON to write")
    c.set_defaults(func=_cmd_score)
    r = sub.add_parser("report", help="cases.csv and report.html from the case scores")
    r.add_argument("campaign", help="campaign file")
    r.add_argument("scores", nargs="+", help="score JSON files")
    r.add_argument("--csv", required=True, help="cases.csv to write")
    r.add_argument("--html", required=True, help="report.html to write")
    r.add_argument("--subset", default="", help="subset name, shown in the title")
    r.set_defaults(func=_cmd_report)


def _main(argv=None) -> int:
    """``python -m postflight.stages.validation [--threads N] validation STEP ...``: the ``postflight`` command's
    behaviour (one-line errors, exit status 2) for this stage alone, until :mod:`postflight.cli` lists it
    (a stage may not import the command line: layer contract)."""
    import argparse
    import os

    from ..errors import PostflightError

    p = argparse.ArgumentParser(prog="postflight")
    p.add_argument("-v", "--verbose", action="store_true", help="log progress to stderr")
    p.add_argument("-j", "--threads", type=int, default=None, metavar="N", help="threads of numba and BLAS")
    register_cli(p.add_subparsers(dest="command", metavar="COMMAND", required=True))
    args = p.parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        if args.threads is not None:
            if args.threads < 1:
                raise PostflightError(f"--threads {args.threads}: expected at least 1")
            for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
                os.environ[var] = str(args.threads)  # before the lazily imported numerics load BLAS
            import numba

            numba.set_num_threads(min(args.threads, numba.config.NUMBA_NUM_THREADS))
        return int(args.func(args) or 0)
    except PostflightError as e:
        print(f"postflight {args.command} {args.validation_command}: error: {e}", file=sys.stderr)
        return 2
    except FileNotFoundError as e:
        print(f"postflight {args.command} {args.validation_command}: error: {e.filename}: file not found",
              file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(_main())
