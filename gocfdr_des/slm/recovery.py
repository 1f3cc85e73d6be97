"""The co-simulation's recovery with a language model in the loop (paper Sec. IV-D, III-E).

:class:`ModelRecovery` is the co-simulation's
:class:`~gocfdr_des.cosim.physics_recovery.PhysicsRecovery` whose task-level proposal is the
model's own text: the GoC prompt is built on the physics state at the stop (the same
function as the dataset's, :attr:`~gocfdr_des.frameworks.registry.RegisteredFramework.prompt`), the
``commander`` answers it, and :func:`~gocfdr_des.slm.command.parse_command` turns the answer
into motions that run in physics. An answer the twin's check rejects is asked again up to
``retries`` times (greedy decoding gives the same answer, so a retry only helps a sampled or
constrained commander), and then handed to the teacher (the symbolic replanner, standing in
for the API teacher; the plan's ``fdr.goc.teacher`` call is charged when it names one) or,
without one, nothing is executed (the fault stays visible and re-opens, its next attempt
asked again). Motion-level faults keep the waypoint replanner. The edge time charged for every
round stays the inference cost model of the scenario's hardware
(:mod:`gocfdr_des.sim.recovery`); the generation time measured on this machine is recorded
beside it in :attr:`ModelRecovery.log`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Generator
from dataclasses import dataclass, field

import simpy

from gocfdr_des.cosim.physics_recovery import PhysicsRecovery
from gocfdr_des.frameworks.recovery_prompts import PromptInputs
from gocfdr_des.frameworks.registry import registered
from gocfdr_des.scenario.fdr_schema import FdrConfig
from gocfdr_des.sim.recovery import Attempt, RecoveryProtocol
from gocfdr_des.slm.command import check_command, command_schema, proposal_of

__all__ = ["Commander", "ModelCall", "ModelRecovery"]

Commander = Callable[[str, dict], str]
"""``(prompt, json_schema) -> answer text``."""


@dataclass
class ModelCall:
    """One model answer in an episode: validity, whether the teacher took over, wall time."""

    prompt: str
    text: str
    valid: bool
    reason: str
    retry: int
    wall_s: float
    teacher_fallback: bool = False


@dataclass
class ModelLog:
    calls: list[ModelCall] = field(default_factory=list)

    @property
    def invalid(self) -> int:
        return sum(not c.valid for c in self.calls)

    @property
    def fallbacks(self) -> int:
        return sum(c.teacher_fallback for c in self.calls)

    @property
    def generation_s(self) -> float:
        return sum(c.wall_s for c in self.calls)


class ModelRecovery(PhysicsRecovery):
    """Task-level proposals from ``commander``; invalid ones retried, then the teacher."""

    def __init__(
        self,
        episode,
        planner_rng,
        attempt_rng,
        fdr: FdrConfig,
        fault: str,
        commander: Commander,
        *,
        retries: int = 1,
        teacher_fallback: bool = True,
    ):
        super().__init__(episode, planner_rng, attempt_rng)
        self.fdr = fdr
        self.fault = fault
        self.commander = commander
        self.retries = retries
        self.teacher_fallback = teacher_fallback
        self.log = ModelLog()

    def propose(
        self, protocol: RecoveryProtocol, attempt: Attempt
    ) -> Generator[simpy.Event, object, bool]:
        planning = self._open
        assert planning is not None
        if planning.context.level != "task":
            return (yield from super().propose(protocol, attempt))
        yield from ()
        world, fdr = self.episode.world, self.fdr
        framework = registered(fdr.framework)
        observation = framework.observe("task", world, fdr.task_config, fdr)
        prompt = framework.prompt(
            PromptInputs("task", fdr.task_config, fdr, self.fault, observation)
        )
        schema = command_schema(world)
        for retry in range(self.retries + 1):
            start = time.perf_counter()
            text = self.commander(prompt, schema)
            wall_s = time.perf_counter() - start
            check = check_command(world, planning.context, text)
            call = ModelCall(prompt, text, check.valid, check.reason, retry, wall_s)
            self.log.calls.append(call)
            if check.valid:
                planning.proposal = proposal_of(world, planning.context, text, check)
                self.episode.timeline.proposals.append(text)
                return False
        if self.teacher_fallback:
            call.teacher_fallback = True
            if protocol.plan.teacher is not None:  # the API teacher's time (Sec. III-E)
                yield from protocol.call(protocol.plan.teacher, "teacher_inference", attempt)
            return (yield from super().propose(protocol, attempt))
        planning.proposal = proposal_of(world, planning.context, text, check)  # infeasible
        self.episode.timeline.proposals.append(text)
        return False
