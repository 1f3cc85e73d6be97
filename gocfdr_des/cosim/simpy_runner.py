"""The plan loop of a co-simulated episode as a SimPy process: one control tick per control
period of SimPy time, stops where the stop command arrives, recoveries inserted."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from gocfdr_des.cosim.planners.context import Proposal
from gocfdr_des.world.control import Pick, Place
from gocfdr_des.world.runner import EpisodeHook, PlanRunner, Process, SimPyClock
from gocfdr_des.world.task.plans import PlanStep
from gocfdr_des.world.task.success import SETTLE_S
from gocfdr_des.world.triplets import Triplet
from gocfdr_des.world.twin import held_objects

if TYPE_CHECKING:
    from gocfdr_des.cosim.episode_host import EpisodeHost

__all__ = ["CoupledRunner"]


class CoupledRunner(PlanRunner):
    """A :class:`PlanRunner` on the SimPy clock of its episode, with recovery insertion.

    The episode's callbacks run where the plain runner's no-ops do: ``on_motion_start``
    before a motion's first tick, ``after_physics_step`` after every physics step,
    ``on_step_end`` after every step; a step past ``episode.max_step_s`` is stopped.

    It keeps the two kinds of expected triplets the task-level check of Sec. III-C tests
    (:meth:`expected_now`): ``delivered``, the triplets of every completed place step, and
    ``carried``, the ``grasped by`` triplet of the latest completed pick, which must hold
    until the place motion of that object opens the gripper at its release pose.
    """

    def __init__(self, episode: EpisodeHost, plan: list[PlanStep]) -> None:
        super().__init__(episode.world, plan, SimPyClock(episode.env))
        self.episode = episode
        self.recovery: Proposal | None = None
        self.delivered: tuple[Triplet, ...] = ()  # expected triplets of every completed place
        self.carried: tuple[Triplet, ...] = ()  # the latest completed pick's, until released
        self._carried_obj: str | None = None
        self.next_index = 0  # the plan loop's position: the running step, or the next one
        self.finished = False

    def motion_started(self) -> None:
        """The episode's ``on_motion_start``."""
        self.episode.on_motion_start()

    def physics_stepped(self) -> None:
        """The episode's ``after_physics_step``."""
        self.episode.after_physics_step()

    def step_timed_out(self, step: PlanStep, max_step_s: float) -> None:
        """A step past ``max_step_s`` is stopped (not an error in the co-simulation)."""

    def step_ended(self, step: PlanStep, status: str) -> None:
        """The episode's ``on_step_end``; a completed place step counts as delivered, a
        completed pick as carried (until its object's place lets go)."""
        self.episode.on_step_end(self.step_index, step, status)
        if status == "done" and step.action == "place":
            self.delivered = tuple(dict.fromkeys((*self.delivered, *step.expected)))
        released = isinstance(self.motion, Place) and self.motion.released
        if (
            step.action == "place"
            and step.obj == self._carried_obj
            and (status == "done" or released)
        ):
            self.carried, self._carried_obj = (), None
        if status == "done" and step.action == "pick":
            self.carried, self._carried_obj = step.expected, step.obj

    def carried_now(self) -> tuple[Triplet, ...]:
        """The ``grasped by`` triplets expected at this instant: those of the latest completed
        pick, unless the place motion of its object has released it at its target (a
        release the motion did not make itself, such as a drop, leaves them expected)."""
        motion = self.motion
        if (
            self.carried
            and isinstance(motion, Place)
            and motion.obj == self._carried_obj
            and motion.released
        ):
            return ()
        return self.carried

    def resume_index(self) -> int:
        """The plan index a resume command continues from: the step the stop interrupted,
        restarted, or the next one when it had closed its fingers on its object (a pick:
        restarting would open them) or had released it (a place); such a step then counts
        as done for the checks' expected triplets. Between steps: the next one."""
        index, motion = self.next_index, self.motion
        if index >= len(self.plan) or self.step_index != index or motion is None:
            return index
        step = self.plan[index]
        if isinstance(motion, Pick) and held_objects(self.world).get(step.robot) == step.obj:
            self.carried, self._carried_obj = step.expected, step.obj
            return index + 1
        if isinstance(motion, Place) and motion.released:
            self.delivered = tuple(dict.fromkeys((*self.delivered, *step.expected)))
            if step.obj == self._carried_obj:
                self.carried, self._carried_obj = (), None
            return index + 1
        return index

    def _recover(self, hooks: Sequence[EpisodeHook]) -> Process[int | None]:
        """Stopped: hold until the recovery command arrives (physics keeps running), run the
        recovery motion; returns the plan index to resume from (None: given up)."""
        episode = self.episode
        for arm in self.arms.values():
            arm.command()
        while self.recovery is None and not episode.given_up:
            yield from self.tick(hooks)
        if self.recovery is None:
            return None
        proposal, self.recovery = self.recovery, None
        self.stop_requested = False
        if proposal.resume_only:  # a false alarm's resume command
            return proposal.resume_step
        if episode.timeline.recovery_start_s is None:
            episode.timeline.recovery_start_s = self.world.time_s
        attempt_start_s = self.world.time_s
        for step in proposal.steps:
            yield from self.execute_step(step, hooks, episode.max_step_s)
        if proposal.steps and episode.waits_for_clear_path():
            # the twin holds the robot at its safe waypoint until the way is free
            for arm in self.arms.values():
                arm.command()
            waited_s = 0.0
            while waited_s < episode.max_wait_s and not episode.path_clear():
                for _ in range(10):
                    yield from self.tick(hooks)
                waited_s += 10 * self.world.control_period_s
        episode.timeline.execution_total_s += self.world.time_s - attempt_start_s
        episode.on_recovery_done(proposal, attempt_start_s)
        return proposal.resume_step

    def process(self, hooks: Sequence[EpisodeHook]) -> Process[None]:
        """The plan, recoveries inserted where stops arrive, then a monitoring hold (the
        checks still run, so a fault of the last step is detected and recovered) and the
        settling hold before the success check."""
        episode = self.episode
        index = self.next_index = 0
        while True:
            while index < len(self.plan) and not self.stop_requested:
                self.step_index = index
                status = yield from self.execute_step(self.plan[index], hooks, episode.max_step_s)
                if status == "done":
                    index = self.next_index = index + 1
            if not self.stop_requested:
                yield from self.hold(hooks, episode.monitor_s, until_stop=True)
            if not self.stop_requested:
                break
            resume = yield from self._recover(hooks)
            if resume is None:
                break
            index = self.next_index = resume
        yield from self.hold(hooks, SETTLE_S)
        self.finished = True
        episode.done.succeed()
