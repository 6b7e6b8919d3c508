"""The ``postflight`` command line: one subcommand per workflow stage; user mistakes print one line."""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import sys

from . import __version__
from .errors import ConfigError, PostflightError

__all__ = ["main", "set_threads", "COMMANDS"]

# Subcommand -> stage module (postflight.stages.<module>) defining ``register_cli(subparsers)``.
# Only the module of the subcommand that runs is imported, so a job runs the code its stage
# module imports and nothing else (the workflow's code inputs rely on it).
COMMANDS = {
    "synth": "synth",
    "flown-wind": "synth",
    "ingest": "decode",
    "decode": "decode",
    "level1": "decode",
    "trajectory-fit": "trajectory",
    "trajectory": "trajectory",
    "wind": "wind",
    "wind-spectrum": "wind",
    "modes": "modes",
    "spectra": "spectra",
    "stability": "stability",
    "reconstruct": "reconstruct",
    "reconstruct-wind": "wind_reconstruction",
    "reconstruct-modal-force": "modal_force",
    "hypothesis": "hypothesis",
    "verdict": "verdict",
    "report": "report",
    "check-report": "report",
    "paper-table": "paper_table",
    "archive": "archive",
    "verify": "archive",
    "campaign": "campaign",
    "validation": "validation",
    "mission": "mission",
    "export-flight-software": "mission",
    "oma": "oma",
}

_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "VECLIB_MAXIMUM_THREADS",
                     "NUMEXPR_NUM_THREADS")


def _requested(argv) -> list[str]:
    """Stage modules to import: the one of the subcommand in ``argv``, every one for help."""
    for a in argv:
        if a in COMMANDS:
            return [COMMANDS[a]]
    return list(dict.fromkeys(COMMANDS.values()))


def _parser(modules) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="postflight", description=__doc__)
    p.add_argument("--version", action="version", version=f"postflight {__version__}")
    p.add_argument("-v", "--verbose", action="store_true", help="log progress to stderr")
    p.add_argument("-j", "--threads", type=int, default=None, metavar="N",
                   help="threads of the numerical kernels (numba) and of BLAS (default: numba's and BLAS' own)")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    for name in modules:
        importlib.import_module(f"postflight.stages.{name}").register_cli(sub)
    return p


def _threads_from_argv(argv) -> int | None:
    """``--threads N`` / ``-j N`` before the subcommand, read before numpy loads BLAS."""
    for i, a in enumerate(argv):
        if a in COMMANDS:
            return None
        if a in ("-j", "--threads") and i + 1 < len(argv):
            try:
                return int(argv[i + 1])
            except ValueError:
                return None
        if a.startswith("--threads="):
            try:
                return int(a.split("=", 1)[1])
            except ValueError:
                return None
    return None


def set_threads(n: int) -> None:
    """Use ``n`` threads in numba's parallel kernels and in BLAS.

    BLAS reads its thread count when numpy is first imported: the environment variables
    are set for a fresh process (the ``postflight`` command sets them before importing any
    stage); numba's count is set directly.

    Parameters
    ----------
    n : int
        Number of threads (at least 1).
    """
    if n < 1:
        raise ConfigError(f"--threads {n}: expected at least 1")
    for var in _THREAD_VARIABLES:
        os.environ[var] = str(n)
    import numba

    numba.set_num_threads(min(n, numba.config.NUMBA_NUM_THREADS))


def main(argv=None) -> int:
    """Entry point of the ``postflight`` console script.

    Parameters
    ----------
    argv : list of str, optional
        Arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status: 0, or 2 after a one-line error.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    early = _threads_from_argv(argv)
    if early is not None and early >= 1:
        for var in _THREAD_VARIABLES:
            os.environ[var] = str(early)
    parser = _parser(_requested(argv))
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        if args.threads is not None:
            set_threads(args.threads)
        return int(args.func(args) or 0)
    except PostflightError as e:
        print(f"postflight {args.command}: error: {e}", file=sys.stderr)
        return 2
    except FileNotFoundError as e:
        print(f"postflight {args.command}: error: {e.filename}: file not found", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
