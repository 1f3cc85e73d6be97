"""The plan loop of a co-simulated episode as a SimPy process: one control tick per control
period of SimPy time, stops where the stop command arrives, recoveries inserted."""

from __future__ import annotations

from collections.abc import Generator
from typing import TYPE_CHECKING

import simpy

from gocfdr_des.cosim.planners.recovery import (
    Proposal,
)
from gocfdr_des.cosim.tasks import (
    SETTLE_S,
    PlanRunner,
    PlanStep,
    StepRecord,
)

if TYPE_CHECKING:
    from gocfdr_des.cosim.bridge import CosimEpisode


class CoupledRunner(PlanRunner):
    """A :class:`PlanRunner` whose loop is a SimPy process, with recovery insertion."""

    def __init__(self, episode: CosimEpisode, plan: list[PlanStep]):
        super().__init__(episode.world, plan)
        self.episode = episode
        self.stop_requested = False
        self.recovery: Proposal | None = None
        self.delivered: tuple = ()  # expected triplets of every completed place step
        self.finished = False

    def _tick(self, hooks) -> Generator[simpy.Event, object, None]:
        """One control tick of physics, after one control period of SimPy time."""
        for hook in hooks:
            hook.on_tick(self)
        yield self.episode.env.timeout(self.world.control_period_s)
        self.world.step_control()
        self.episode.after_physics_step()

    def _run_step(self, step: PlanStep, hooks) -> Generator[simpy.Event, object, str]:
        self.motion = step.make(self.arms[step.robot])
        self.episode.on_motion_start()
        start_s = self.world.time_s
        while True:
            if self.stop_requested:
                self.motion.stop()
                break
            for hook in hooks:
                hook.on_tick(self)
            if self.motion.tick():
                break
            yield self.episode.env.timeout(self.world.control_period_s)
            self.world.step_control()
            self.episode.after_physics_step()
            if self.motion.elapsed_s > self.episode.max_step_s:
                self.motion.stop()
                break
        status = self.motion.status
        self.episode.on_step_end(self.step_index, step, status)
        if status == "done" and step.action == "place":
            self.delivered = tuple(dict.fromkeys((*self.delivered, *step.expected)))
        self.records.append(
            _record(len(self.records), step.label, start_s, self.world.time_s, status)
        )
        return status

    def _hold(self, hooks, duration_s: float) -> Generator[simpy.Event, object, None]:
        for arm in self.arms.values():
            arm.command()
        end_s = self.world.time_s + duration_s
        while self.world.time_s < end_s - 1e-9 and not self.stop_requested:
            yield from self._tick(hooks)

    def _recover(self, hooks) -> Generator[simpy.Event, object, int | None]:
        """Stopped: hold until the recovery command arrives (physics keeps running), run the
        recovery motion; returns the plan index to resume from (None: given up)."""
        episode = self.episode
        for arm in self.arms.values():
            arm.command()
        while self.recovery is None and not episode.given_up:
            yield from self._tick(hooks)
        if self.recovery is None:
            return None
        proposal, self.recovery = self.recovery, None
        self.stop_requested = False
        if episode.timeline.recovery_start_s is None:
            episode.timeline.recovery_start_s = self.world.time_s
        attempt_start_s = self.world.time_s
        for step in proposal.steps:
            yield from self._run_step(step, hooks)
        if proposal.steps and episode.waits_for_clear_path():
            # the twin holds the robot at its safe waypoint until the way is free
            for arm in self.arms.values():
                arm.command()
            waited_s = 0.0
            while waited_s < episode.max_wait_s and not episode.path_clear():
                for _ in range(10):
                    yield from self._tick(hooks)
                waited_s += 10 * self.world.control_period_s
        episode.timeline.execution_total_s += self.world.time_s - attempt_start_s
        episode.on_recovery_done(proposal)
        return proposal.resume_step

    def process(self, hooks) -> Generator[simpy.Event, object, None]:
        """The plan, recoveries inserted where stops arrive, then a monitoring hold (the
        checks still run, so a fault of the last step is detected and recovered) and the
        settling hold before the success check."""
        episode = self.episode
        index = 0
        while True:
            while index < len(self.plan) and not self.stop_requested:
                self.step_index = index
                status = yield from self._run_step(self.plan[index], hooks)
                if status == "done":
                    index += 1
            if not self.stop_requested:
                yield from self._hold(hooks, episode.monitor_s)
            if not self.stop_requested:
                break
            resume = yield from self._recover(hooks)
            if resume is None:
                break
            index = resume
        for arm in self.arms.values():
            arm.command()
        end_s = self.world.time_s + SETTLE_S
        while self.world.time_s < end_s - 1e-9:
            yield from self._tick(hooks)
        self.finished = True
        episode.done.succeed()


def _record(index: int, label: str, start_s: float, end_s: float, status: str) -> StepRecord:
    return StepRecord(index, label, start_s, end_s - start_s, status)
