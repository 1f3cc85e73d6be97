"""A recovery command executed in the co-simulation, from the held-out row of its scene.

The row names the task and the replication of a GoC task-level episode of the paper cosim
scenario; its episode is re-run from the start (its draws make it the same episode) to the
first stop, where the command's validity is checked against the world and the twin
(:func:`context_at_stop`), or to its end with the command as the one recovery attempt
(:func:`run_with_command`): re-running is how the scene is restored to the state before the
motion (paper Sec. IV-E, footnote on validity).
"""

from __future__ import annotations

import functools
from typing import Any

from gocfdr_des.slm.command import command_schema
from gocfdr_des.slm.dataset import point_spec

__all__ = ["context_at_stop", "run_with_command", "task_schema"]


def _scene(task: str):
    from gocfdr_des.world.task.specs import task_spec
    from gocfdr_des.world.world import World

    return World.from_scene(task_spec(task).scene, 0.01)


@functools.cache
def task_schema(task: str) -> dict[str, Any]:
    """The recovery command's JSON Schema for ``task``: it depends on the scene's names only,
    so it is built once per task, not once per prompt."""
    return command_schema(_scene(task))


def run_with_command(row: dict[str, Any], text: str | None) -> dict[str, Any]:
    """Re-run the row's episode with ``text`` as its one recovery command (None: the
    teacher); returns success, the twin's verdict on the command at the stop, and reasons."""
    from gocfdr_des.cosim.episode_draws import episode_draws, framework_plan_for
    from gocfdr_des.cosim.simpy_episode import CosimEpisode, EpisodeConfig
    from gocfdr_des.slm.recovery import ModelRecovery

    spec = point_spec("task", row["task"], ("fdr.max_attempts=1",))
    draws = episode_draws(spec, row["replication"])
    assert draws.seed == row["scene_seed"] and spec.fdr is not None
    episode = CosimEpisode(
        EpisodeConfig.from_spec(spec), framework_plan_for(spec, draws.fault_kind), draws
    )
    prompts: list[str] = []
    if text is not None:

        def commander(prompt: str, schema: dict) -> str:
            prompts.append(prompt)
            return text

        episode.recovery = ModelRecovery(
            episode,
            draws.streams.planner,
            draws.streams.attempt,
            spec.fdr,
            draws.fault_kind,
            commander,
            retries=0,
            teacher_fallback=False,
        )
    result = episode.run()
    return {
        "success": bool(result.success),
        "reasons": list(result.reasons),
        "prompt_matches": (prompts[0] == row["instruction"]) if prompts else None,
    }


def context_at_stop(row: dict[str, Any]):
    """The world and recovery context of the row's episode at its first stop."""
    from gocfdr_des.cosim.episode_draws import episode_draws, framework_plan_for
    from gocfdr_des.cosim.physics_recovery import PhysicsRecovery
    from gocfdr_des.cosim.simpy_episode import CosimEpisode, EpisodeConfig

    spec = point_spec("task", row["task"])
    draws = episode_draws(spec, row["replication"])
    episode = CosimEpisode(
        EpisodeConfig.from_spec(spec), framework_plan_for(spec, draws.fault_kind), draws
    )
    captured: dict[str, Any] = {}

    class _Stop(PhysicsRecovery):
        def propose(self, protocol, attempt):
            captured["context"] = self._open.context
            episode.done.succeed()  # the run ends before physics steps again
            return (yield from super().propose(protocol, attempt))

    episode.recovery = _Stop(episode, draws.streams.planner, draws.streams.attempt)
    episode.run()
    return episode.world, captured["context"]
