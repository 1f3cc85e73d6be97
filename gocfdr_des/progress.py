"""Progress of long work: a tqdm bar on a terminal, plain dated lines in a log.

tqdm redraws its bar with carriage returns, which fills a log file (``make reports >
log``) with one long line of redraws. When standard error is not a terminal,
:func:`progress_bar` returns a :class:`LineProgress` instead: the same ``update`` /
``set_postfix_str`` / ``close`` calls, printing one line at most every ``interval_s``
seconds and one at the end. Both estimate the time left from the average rate since the
start (tqdm's ``smoothing=0``), which the units a caller counts make meaningful.
"""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO

from tqdm import tqdm

#: seconds between two lines of a :class:`LineProgress`
LINE_INTERVAL_S = 30.0


def _clock(seconds: float) -> str:
    minutes, secs = divmod(round(seconds), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}" if hours else f"{minutes}:{secs:02d}"


class LineProgress:
    """A progress counter that prints whole lines (see the module docstring)."""

    def __init__(
        self,
        total: float,
        desc: str,
        *,
        initial: float = 0,
        file: TextIO | None = None,
        interval_s: float = LINE_INTERVAL_S,
        disable: bool = False,
    ) -> None:
        self.total, self.n, self.desc = float(total), float(initial), desc
        self.initial = float(initial)
        self.file = file or sys.stderr
        self.interval_s, self.disable = interval_s, disable
        self.postfix = ""
        self._start = self._last = time.monotonic()
        self._printed_n: float | None = None

    def __enter__(self) -> LineProgress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def set_postfix_str(self, text: str, refresh: bool = True) -> None:
        self.postfix = text

    def set_description(self, desc: str, refresh: bool = True) -> None:
        self.desc = desc

    def update(self, amount: float = 1) -> None:
        self.n += amount
        now = time.monotonic()
        if now - self._last >= self.interval_s:
            self._last = now
            self._print(now)

    def refresh(self) -> None:
        pass

    def close(self) -> None:
        if self.disable:
            return
        if self._printed_n != self.n:  # the last state, unless just printed
            self._print(time.monotonic())
        self.disable = True

    def line(self, now: float) -> str:
        """The line printed at monotonic time ``now``."""
        elapsed = now - self._start
        done = self.n - self.initial
        share = self.n / self.total if self.total > 0 else 1.0
        left = ""
        if done > 0 and self.n < self.total:
            left = f", about {_clock(elapsed * (self.total - self.n) / done)} left"
        where = f" ({self.postfix})" if self.postfix else ""
        return f"{self.desc}: {share:.0%} after {_clock(elapsed)}{left}{where}"

    def _print(self, now: float) -> None:
        if not self.disable:
            self._printed_n = self.n
            print(self.line(now), file=self.file, flush=True)


def progress_bar(
    *, total: float, desc: str, unit: str = "it", disable: bool = False, **options: Any
) -> tqdm | LineProgress:
    """A tqdm bar when standard error is a terminal, else a :class:`LineProgress`."""
    if sys.stderr.isatty():
        return tqdm(total=total, desc=desc, unit=unit, disable=disable, smoothing=0, **options)
    return LineProgress(total, desc, initial=options.get("initial", 0), disable=disable)
