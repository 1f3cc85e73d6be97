"""A SIGTERM whose exception a library swallowed (a bare ``except`` during an import) is not
lost: the handler also records it, and a run does not start once it is recorded."""

from __future__ import annotations

import pytest
from sweep_fixtures import make_frame, make_tasks

from gocfdr_des.errors import Terminated, note_termination, termination_requested
from gocfdr_des.studies.executors import run_tasks

from helpers import REPO


def test_a_recorded_termination_stops_a_run_before_its_first_task() -> None:
    ran: list[object] = []

    def fn(payload):
        ran.append(payload)
        return make_frame(payload)

    note_termination()
    try:
        with pytest.raises(Terminated):
            run_tasks(make_tasks(3), fn, executor="serial", progress=False)
    finally:
        note_termination(False)
    assert ran == [] and not termination_requested()
    assert len(run_tasks(make_tasks(3), fn, executor="serial", progress=False)) == 3


def test_a_new_command_starts_without_an_earlier_termination(capsys) -> None:
    """A command run in the same process after a terminated one runs (status 0, not 143)."""
    from gocfdr_des.cli import main

    note_termination()
    assert main(["validate", str(REPO / "scenarios" / "paper" / "table2_rgbd.yaml")]) == 0
    assert not termination_requested()
