"""Error types that separate bad user input (exit status 2) from internal faults (exit 1)."""

from __future__ import annotations

EXIT_OK, EXIT_INTERNAL, EXIT_BAD_INPUT = 0, 1, 2
"""Exit status of the command line: done, an internal error, bad input (a user error)."""


class ScenarioError(ValueError):
    """Bad user input: a scenario file, an override, or a CLI argument.

    The message names the offending value, the rule it breaks, and where it came from
    (a YAML path such as ``channel.uplink.bandwidth`` or a file name).
    """

    def __init__(self, message: str, *, path: str | None = None, source: str | None = None):
        self.message = message  # without the source and path in front
        self.path = path
        self.source = source
        where = ""
        if source:
            where += f"{source}: "
        if path:
            where += f"{path}: "
        super().__init__(where + message)


class RunInterrupted(KeyboardInterrupt):
    """A run stopped by SIGINT or SIGTERM; ``saved`` of ``total`` points are in ``out``."""

    def __init__(self, saved: int, total: int, out: str | None):
        self.saved, self.total, self.out = saved, total, out
        super().__init__(f"{saved} of {total} point(s) saved")


EXCERPT_CHARS = 40


def excerpt(value: object, limit: int = EXCERPT_CHARS) -> str:
    """A short, printable, quoted excerpt of ``value`` for an error message: for values a
    person typed (a scenario key, a ``--set`` or a command-line argument), never for the
    contents of a file (:func:`described` says what those are instead).

    It quotes at most ``limit`` characters of the value, with non-printable characters
    escaped (``\\n``, ``\\x00``) and ``...`` plus the full length when it was cut.
    """
    text = value if isinstance(value, str) else repr(value)
    shown = "".join(
        ch if ch.isprintable() and ch != "'" else ch.encode("unicode_escape").decode("ascii")
        for ch in text[:limit]
    ).replace("'", "\\'")[:limit]
    if isinstance(value, str):
        shown = f"'{shown}'"
    if len(text) > limit:
        return f"{shown}... ({len(text)} characters)"
    return shown


def described(value: object) -> str:
    """What ``value`` is, without any of its contents, for a message about a file that is
    not what it should be: ``a string of 31 characters``, ``a list of 3 items``, ``a
    mapping of 2 keys``, ``a number``, ``a boolean``, ``null``."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int | float):
        return "a number"
    if isinstance(value, str):
        return f"a string of {len(value)} characters"
    if isinstance(value, dict):
        return f"a mapping of {len(value)} key(s)"
    if isinstance(value, list | tuple):
        return f"a list of {len(value)} item(s)"
    return f"a {type(value).__name__}"


class Terminated(KeyboardInterrupt):
    """SIGTERM, handled like Ctrl-C (SIGINT): workers stopped, finished points kept."""


_TERMINATION = {"requested": False}


def note_termination(requested: bool = True) -> None:
    """Record that SIGTERM arrived (the CLI's handler calls it before raising; a new
    command clears it)."""
    _TERMINATION["requested"] = requested


def termination_requested() -> bool:
    """Whether SIGTERM arrived: a library that caught the handler's exception (a bare
    ``except`` during an import) cannot hide it from the checks that read this."""
    return _TERMINATION["requested"]
