"""Stage ``campaign``: the summary table of several missions' verdicts (``postflight campaign``)."""

from __future__ import annotations

from ..reporting.campaign import write_campaign

__all__ = ["register_cli"]


def _cmd_campaign(args) -> int:
    print(write_campaign(args.verdicts, args.out, missions=args.missions))
    return 0


def register_cli(subparsers) -> None:
    """Add ``postflight campaign`` (rule ``campaign``).

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``postflight`` command's sub-parsers.
    """
    p = subparsers.add_parser("campaign", help="summary table of several missions' verdicts, HTML (rule campaign)")
    p.add_argument("verdicts", nargs="+", metavar="VERDICT.json", help="verdict files, one per mission")
    p.add_argument("--out", required=True, help="HTML summary to write (e.g. results/campaign.html)")
    p.add_argument("--missions", nargs="*", default=(), metavar="MISSION.yaml",
                   help="mission files (analysis windows and sources of the foreseen ranges in the summaries)")
    p.set_defaults(func=_cmd_campaign)
