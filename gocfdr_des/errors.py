"""Error types that separate bad user input (exit status 2) from internal faults (exit 1)."""

from __future__ import annotations


class ScenarioError(ValueError):
    """Bad user input: a scenario file, an override, or a CLI argument.

    The message names the offending value, the rule it breaks, and where it came from
    (a YAML path such as ``channel.uplink.bandwidth`` or a file name).
    """

    def __init__(self, message: str, *, path: str | None = None, source: str | None = None):
        self.path = path
        self.source = source
        where = ""
        if source:
            where += f"{source}: "
        if path:
            where += f"{path}: "
        super().__init__(where + message)
