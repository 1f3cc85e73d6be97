"""``gocfdr``'s entry point: parse, run the subcommand, and turn every failure into one
line and an exit status."""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
from collections.abc import Sequence

from gocfdr_des.cli.failure import (
    DEBUG_VARIABLE,
    Terminated,
    interrupted_message,
    on_sigterm,
    report_failure,
)
from gocfdr_des.cli.parser import build_parser
from gocfdr_des.errors import ScenarioError, note_termination, termination_requested


def main(argv: Sequence[str] | None = None) -> int:
    """The ``gocfdr`` command: exit 0 when done, 2 with one line on bad input (a flag, a
    file, an unwritable output, a closed pipe), 1 with one line on an internal error (its
    traceback only with ``--debug`` or ``GOCFDR_DEBUG=1``)."""
    previous = None
    note_termination(False)  # a new command: no SIGTERM yet
    with contextlib.suppress(ValueError):  # only the main thread may set handlers
        previous = signal.signal(signal.SIGTERM, on_sigterm)  # before the imports of parsing
    args = argparse.Namespace(command="", debug=False)
    try:
        args = build_parser().parse_args(argv)
        if termination_requested():  # a SIGTERM during the imports of parsing
            raise Terminated
        status = args.func(args)
        sys.stdout.flush()  # a closed pipe shows here, not at the interpreter's exit
        return status
    except KeyboardInterrupt as exc:
        print(interrupted_message(exc), file=sys.stderr)
        terminated = isinstance(exc, Terminated) or isinstance(exc.__context__, Terminated)
        return 128 + (signal.SIGTERM if terminated else signal.SIGINT)
    except Exception as exc:
        debug = args.debug or os.environ.get(DEBUG_VARIABLE, "") not in ("", "0")
        if debug and not isinstance(exc, ScenarioError):
            raise
        return report_failure(exc, args.command)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
