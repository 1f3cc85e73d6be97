"""False alarms of the co-simulation's checks, acted on as the real system acts on them
(paper Sec. III-E).

A check whose scene graph shows a fault the physics does not have (the perception noise of
``cosim.perception_noise``, or the real pipeline's errors) raises a false alarm. Under
``cosim.false_alarms: act`` (the default) the alarm takes the path of
:func:`~gocfdr_des.sim.false_alarms.respond_to_false_alarm`, the FDR DES's rule: at the
frame's verdict the stop command goes down the downlink, and the robot halts where it
arrives. The recovery model's first round runs on the edge GPUs at recovery priority and
finds nothing to recover (the round of the level of the check that raised the alarm: the
task model for a missing expected triplet, the motion model for a robot near the human).
The resume command comes back, and the robot resumes the
interrupted step in physics (:meth:`~gocfdr_des.cosim.simpy_runner.CoupledRunner
.resume_index`). The halt (from the stop's arrival to the resume's) and the stopped motion
are what an alarm costs; the FDR times of the real fault are not touched.

An alarm raised while a fault's attempt is open, or while another alarm is being answered,
is counted only. A real fault detected during an alarm's response takes over the stopped
robot (its own recovery resumes the plan). ``count`` counts every alarm and acts on none.
"""

from __future__ import annotations

from collections.abc import Generator
from typing import TYPE_CHECKING

import numpy as np
import simpy

from gocfdr_des.cosim.episode_draws import framework_plan_for
from gocfdr_des.cosim.planners.context import Proposal
from gocfdr_des.frameworks.serving import CallCost
from gocfdr_des.sim.false_alarms import respond_to_false_alarm
from gocfdr_des.sim.frames import Frame
from gocfdr_des.vocabulary import FAULT_LEVEL

if TYPE_CHECKING:
    from gocfdr_des.cosim.simpy_episode import CosimEpisode

__all__ = ["CosimFalseAlarms"]


class CosimFalseAlarms:
    """The false alarms of one episode: counted, and answered when ``act``.

    Args:
        episode: The episode (its protocol, runner and open attempt).
        act: Whether an alarm stops the robot (``cosim.false_alarms: act``).
        rng: The stream of the alarms' inference times.
    """

    def __init__(self, episode: CosimEpisode, act: bool, rng: np.random.Generator) -> None:
        self.episode = episode
        self.act = act
        self.rng = rng
        self.raised = 0  # every false alarm
        self.acted = 0  # those answered with a stop
        self.halt_s = 0.0  # the robot standing, summed over the answered alarms
        self._marked: dict[float, str] = {}  # capture time -> level of an alarm to answer
        self._answering = False
        self._rounds: dict[str, CallCost] = {}  # the first recovery round per level

    def raise_alarm(self, capture_s: float, level: str) -> None:
        """The capture at ``capture_s`` showed a fault the physics does not have, to the
        check of ``level`` (``task`` or ``motion``)."""
        self.raised += 1
        if self.act and not self._answering and self.episode.des_fault is None:
            self._marked[capture_s] = level

    def on_clear_check(self, frame: Frame) -> None:
        """A processed frame that carried no fault: its verdict, for a marked alarm."""
        level = self._marked.pop(frame.capture_s, None)
        if level is not None and not self._answering and self.episode.des_fault is None:
            self._answering = True
            self.episode.env.process(self._answer(frame, self._first_round(level)))

    def _first_round(self, level: str) -> CallCost:
        """The recovery model's first round at ``level``: the episode plan's, or that of
        the plan for a fault of the other level."""
        if level not in self._rounds:
            plan = self.episode.plan
            if plan.level == level:
                self._rounds[level] = plan.recovery.rounds[0]
            else:
                kind = next(k for k, v in FAULT_LEVEL.items() if v == level)
                other = framework_plan_for(self.episode.config.network, kind)
                self._rounds[level] = other.recovery.rounds[0]
        return self._rounds[level]

    def _answer(self, frame: Frame, first_round: CallCost) -> Generator[simpy.Event, object, None]:
        episode = self.episode
        runner, env = episode.runner, episode.env
        halted: list[float] = []

        def stop_robot() -> None:
            if episode.des_fault is None:  # a real fault's own stop may have come first
                runner.stop_requested = True
                halted.append(env.now)

        yield from respond_to_false_alarm(
            episode.protocol, episode.ue, frame.index, self.rng, stop_robot, first_round
        )
        if halted and episode.des_fault is None:  # no real fault took the robot over
            runner.recovery = Proposal((), "resume", runner.resume_index(), resume_only=True)
            self.acted += 1
            self.halt_s += env.now - halted[0]
        self._answering = False
