"""The distillation teacher: given the observation, the task and the student's failed answer,
a corrected recovery command and a short reason (paper Sec. IV-E, "Knowledge Distillation").

The paper's teacher is GPT-4o. This project's is the symbolic replanner of
:mod:`gocfdr_des.cosim.planners.symbolic` on the physics state at the stop
(:class:`SymbolicTeacher`): the command the dataset recorded for that very state, with a
reason written from why the student's answer failed. An LLM teacher plugs in behind the
same :class:`Teacher` interface: :class:`PromptedTeacher` writes the paper's correction
prompt (observation and task as the student saw them, the failed answer, the failure) and
reads the command and the reason from the model's JSON reply; ``complete`` is any callable
text -> text (an HTTP client of a served model, for instance; nothing here reaches a network).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

__all__ = [
    "FAILURE_KINDS",
    "Correction",
    "Failure",
    "PromptedTeacher",
    "SymbolicTeacher",
    "Teacher",
    "correction_prompt",
]

FAILURE_KINDS = ("format", "twin", "no_progress")
"""Why a student's recovery failed: not a command of the schema; refused by the digital
twin's check (an unknown object, an arm that cannot reach it, an order that cannot hold);
executed in physics without the task's success check passing."""


@dataclass(frozen=True)
class Failure:
    """A student's failed recovery: the row it answered (its prompt is the observation and
    the task), its answer, the kind of failure and what the check or the physics said."""

    row: dict[str, Any]
    answer: str
    kind: str
    detail: str


@dataclass(frozen=True)
class Correction:
    """The teacher's corrected command (compact JSON) and its short reason."""

    command: str
    reason: str


class Teacher(Protocol):
    name: str

    def correct(self, failure: Failure) -> Correction: ...


def _reason(failure: Failure) -> str:
    """Why the failed answer was wrong, in one sentence."""
    if failure.kind == "format":
        return f"The answer is not a recovery command of the required format ({failure.detail})."
    if failure.kind == "twin":
        return f"The digital twin refuses the plan: {failure.detail}."
    return f"Executed in the simulator, the plan made no task progress ({failure.detail})."


@dataclass(frozen=True)
class SymbolicTeacher:
    """The symbolic replanner's command for the state of the stop (the row's ``output``:
    the dataset recorded it on that physics state) with the failure's reason."""

    name: str = "symbolic_replanner"

    def correct(self, failure: Failure) -> Correction:
        return Correction(command=failure.row["output"], reason=_reason(failure))


def correction_prompt(failure: Failure) -> str:
    """The teacher's prompt: the student's own prompt (observation and task), its failed
    answer and the failure, asking for a corrected command and the reason as JSON."""
    return (
        f"{failure.row['instruction']}\n\n### A small model answered\n{failure.answer}\n\n"
        f"### That answer failed\n{_reason(failure)}\n\n### Your reply\nReply with a JSON "
        'object {"command": <the corrected recovery plan, same format>, "reason": <one '
        "sentence on why the first answer was wrong>}."
    )


@dataclass(frozen=True)
class PromptedTeacher:
    """An LLM teacher: ``complete(prompt) -> reply`` answers :func:`correction_prompt`."""

    complete: Callable[[str], str]
    name: str = "llm"

    def correct(self, failure: Failure) -> Correction:
        reply = json.loads(self.complete(correction_prompt(failure)))
        if not isinstance(reply, dict) or not isinstance(reply.get("command"), dict | str):
            raise ValueError("the teacher's reply is not {'command': ..., 'reason': ...}")
        command = reply["command"]
        text = command if isinstance(command, str) else json.dumps(command, separators=(",", ":"))
        return Correction(command=text, reason=str(reply.get("reason", "")))
