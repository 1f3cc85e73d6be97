"""The co-simulation with a language model in the loop: the command is the commander's text,
parsed and executed in physics; invalid text is retried, then handed to the teacher."""

from __future__ import annotations

import pytest

from gocfdr_des.cosim.episode_draws import episode_draws, framework_plan_for
from gocfdr_des.cosim.planners.symbolic import SymbolicReplanner
from gocfdr_des.cosim.simpy_episode import CosimEpisode, EpisodeConfig
from gocfdr_des.slm.dataset import point_spec
from gocfdr_des.slm.recovery import ModelRecovery

pytestmark = pytest.mark.slow  # three co-simulated episodes (~10 s)


def _episode(commander=None, overrides: tuple[str, ...] = (), **options):
    spec = point_spec("task", "workpiece_sorting", overrides)
    draws = episode_draws(spec, 0)
    strategy = None
    if commander is not None:

        def strategy(episode):
            return ModelRecovery(
                episode,
                episode.streams.planner,
                episode.streams.attempt,
                spec.fdr,
                draws.fault_kind,
                lambda prompt, schema: commander(episode, prompt, schema),
                **options,
            )

    episode = CosimEpisode(
        EpisodeConfig.from_spec(spec),
        framework_plan_for(spec, draws.fault_kind),
        draws,
        strategy=strategy,
    )
    return episode, episode.run()


def _teacher_text(episode, prompt, schema):
    context = episode.recovery._open.context
    return SymbolicReplanner().propose(episode.world, context).output_text


def test_the_models_text_is_what_runs_in_physics():
    _, plain = _episode()
    episode, result = _episode(_teacher_text)
    log = episode.recovery.log
    assert plain.success and result.success
    assert len(log.calls) >= 1 and log.invalid == 0 and log.fallbacks == 0
    assert "### Scene graph" in log.calls[0].prompt  # GoC's task-level prompt
    assert result.timeline.proposals[0] == log.calls[0].text
    assert result.sim_time_s == pytest.approx(plain.sim_time_s)  # same command, same physics


def test_invalid_text_is_retried_then_handed_to_the_teacher():
    episode, result = _episode(lambda e, p, s: "I would pick it up.", retries=1)
    log = episode.recovery.log
    assert log.invalid == len(log.calls) >= 2  # every attempt: one try and one retry
    assert log.fallbacks == len(log.calls) // 2
    assert result.success  # the teacher recovered


def test_without_a_teacher_invalid_text_executes_nothing():
    episode, result = _episode(lambda e, p, s: "{}", retries=0, teacher_fallback=False)
    assert episode.recovery.log.invalid == len(episode.recovery.log.calls) >= 1
    assert not result.success


def test_a_named_teacher_is_charged_when_it_takes_over():
    episode, result = _episode(
        lambda e, p, s: "{}", ("fdr.goc.teacher=gpt-4o",), retries=0, teacher_fallback=True
    )
    stages = [r for r in result.timeline.stages if r.stage == "teacher_inference"]
    assert result.success and episode.recovery.log.fallbacks == len(stages) >= 1
    assert {r.resource for r in stages} == {"gpt-4o"} and all(r.end_s > r.start_s for r in stages)
