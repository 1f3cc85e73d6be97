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
    assert first.startswith("reports: 25/100 it (25%) after 1:00, about 3:00 left")
    assert "(paper/table2_rgbd)" in first
    assert len(text.splitlines()) == 1  # close does not repeat the line just printed


def test_line_progress_is_quiet_between_intervals_and_when_disabled() -> None:
    out = io.StringIO()
    bar = LineProgress(10, "x", file=out, interval_s=3600.0)
    for _ in range(10):
        bar.update(1)
    assert out.getvalue() == ""
    bar.close()
    assert out.getvalue().startswith("x: 10/10 it (100%) after")
    quiet = io.StringIO()
    LineProgress(10, "x", file=quiet, disable=True).close()
    assert quiet.getvalue() == ""


def test_progress_bar_without_a_terminal_is_line_progress(capsys) -> None:
    assert isinstance(progress_bar(total=3, desc="t"), LineProgress)  # pytest captures stderr


def test_an_expected_rate_steadies_the_first_estimate() -> None:
    # 16 core-seconds finished after 34 s of a 646 core-second batch on 2 cores: the plain
    # average says 22 min left, the blend with 60 s at 2 per second about 7
    out = io.StringIO()
    bar = LineProgress(646, "reports", file=out, interval_s=0.0, prior_rate=2.0)
    bar._start -= 34.0
    bar.update(16)
    assert "about 7:" in out.getvalue()
    plain = LineProgress(646, "reports", file=io.StringIO(), interval_s=0.0)
    plain._start -= 34.0
    plain.update(16)
    assert "about 22:" in plain.file.getvalue()
