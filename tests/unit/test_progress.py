"""Progress in a log: whole lines, no carriage returns, a time left from the average rate."""

from __future__ import annotations

import io

from gocfdr_des.progress import LineProgress, progress_bar


def test_line_progress_prints_whole_lines_with_the_time_left() -> None:
    out = io.StringIO()
    bar = LineProgress(100, "reports", file=out, interval_s=0.0)
    bar._start -= 60.0  # a minute of work so far
    bar.set_postfix_str("paper/table2_rgbd")
    bar.update(25)  # a quarter done in 60 s: 180 s left at the average rate
    bar.close()
    text = out.getvalue()
    assert "\r" not in text and text.endswith("\n")
    first = text.splitlines()[0]
    assert first.startswith("reports: 25% after 1:00, about 3:00 left")
    assert "(paper/table2_rgbd)" in first
    assert len(text.splitlines()) == 1  # close does not repeat the line just printed


def test_line_progress_is_quiet_between_intervals_and_when_disabled() -> None:
    out = io.StringIO()
    bar = LineProgress(10, "x", file=out, interval_s=3600.0)
    for _ in range(10):
        bar.update(1)
    assert out.getvalue() == ""
    bar.close()
    assert out.getvalue().startswith("x: 100% after")
    quiet = io.StringIO()
    LineProgress(10, "x", file=quiet, disable=True).close()
    assert quiet.getvalue() == ""


def test_progress_bar_without_a_terminal_is_line_progress(capsys) -> None:
    assert isinstance(progress_bar(total=3, desc="t"), LineProgress)  # pytest captures stderr
