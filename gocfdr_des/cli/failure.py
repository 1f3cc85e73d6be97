"""How ``gocfdr`` ends on a failure: one line on stderr and an exit status (2 for what the
user can fix, 1 for an internal error, 128 + the signal for an interruption)."""

from __future__ import annotations

import contextlib
import errno
import os
import sys

from gocfdr_des.errors import (
    EXIT_BAD_INPUT,
    EXIT_INTERNAL,
    RunInterrupted,
    ScenarioError,
    Terminated,
    note_termination,
)


def on_sigterm(signum: int, frame: object) -> None:
    note_termination()  # kept, in case a library swallows the exception raised here
    raise Terminated


def interrupted_message(exc: KeyboardInterrupt) -> str:
    what = (
        "terminated"
        if isinstance(exc, Terminated) or isinstance(exc.__context__, Terminated)
        else "interrupted"
    )
    if isinstance(exc, RunInterrupted) and exc.out is not None:
        return (
            f"gocfdr: {what}: {exc.saved} of {exc.total} point(s) are saved in {exc.out}; "
            "run the same command with --resume to continue"
        )
    return f"gocfdr: {what}"


DEBUG_VARIABLE = "GOCFDR_DEBUG"
"""Set to 1 (or pass ``--debug``) for the traceback of an internal error."""


def report_failure(exc: Exception, command: str) -> int:
    """One line on stderr for a failure, and its exit status."""
    if isinstance(exc, BrokenPipeError):
        # the reader went away (``| head``): say so once, and keep the interpreter's final
        # flush of stdout from failing again
        with contextlib.suppress(OSError):
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        print("gocfdr: error: the output was closed early (broken pipe)", file=sys.stderr)
        return EXIT_BAD_INPUT
    user = user_error_text(exc, command)
    if user is not None:
        print(f"gocfdr: error: {bounded(user)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    first = (str(exc).splitlines() or [""])[0][:200]
    print(
        f"gocfdr: internal error: {type(exc).__name__}: {first} (rerun with --debug or "
        f"{DEBUG_VARIABLE}=1 for the traceback)",
        file=sys.stderr,
    )
    return EXIT_INTERNAL


MAX_MESSAGE_LINE_CHARS = 600
"""Longest line of an error message: a huge flag value or path in it is cut in the middle."""


def bounded(message: str) -> str:
    """``message`` with every line longer than :data:`MAX_MESSAGE_LINE_CHARS` cut in the
    middle, so that a path or value of any length is never echoed whole."""
    keep = MAX_MESSAGE_LINE_CHARS // 2
    return "\n".join(
        line
        if len(line) <= MAX_MESSAGE_LINE_CHARS
        else f"{line[:keep]}... ({len(line) - 2 * keep} characters left out) ...{line[-keep:]}"
        for line in message.splitlines()
    )


def user_error_text(exc: Exception, command: str) -> str | None:
    """The message of a failure the user can fix (bad input, an unusable file or output),
    None for an internal one."""
    if isinstance(exc, ScenarioError):
        return str(exc)
    if isinstance(exc, ValueError) and command == "link":  # the link models' own checks
        return str(exc)
    if isinstance(exc, OSError) and exc.errno is not None:
        reason = exc.strerror or os.strerror(exc.errno)
        if exc.filename:
            return f"{exc.filename}: {reason}"
        if exc.errno in (errno.ENOSPC, errno.EIO, errno.EFBIG, errno.EDQUOT):
            return f"cannot write the output: {reason}"
        return reason
    return None
