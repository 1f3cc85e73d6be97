"""The dataset's prompts are the frameworks' prompts, and the command parser / twin check
accept the teacher's commands and reject broken ones."""

from __future__ import annotations

import json

import pytest

from gocfdr_des.frameworks import prompts
from gocfdr_des.frameworks.recovery_prompts import PromptInputs
from gocfdr_des.frameworks.registry import framework_plan, registered
from gocfdr_des.scenario.loader import load_scenario

from helpers import PAPER


@pytest.fixture(scope="module")
def points():
    return [
        p.spec
        for p in load_scenario(PAPER / "fdr_frameworks.yaml", ["replications.count=1"]).points
    ]


def test_dataset_prompts_equal_the_framework_prompts(points):
    """With the scenario's own observation, the dataset's prompt builder reproduces the
    prompt every framework plan is costed with (all frameworks, tasks and faults)."""
    checked = set()
    for spec in points:
        fdr = spec.fdr
        task, level = fdr.task_config, fdr.level
        plan = framework_plan(spec)
        if fdr.framework == "goc":
            if fdr.goc.scene_graph != "3d":
                continue
            if level == "task":
                observation = prompts.triplet_text(task.triplets)
            else:
                observation = prompts.edge_points_text(task, fdr.goc.prompt_points_per_object)
            feedback = []
            for cost in plan.recovery.rounds:
                inputs = PromptInputs(level, task, fdr, fdr.fault, observation, tuple(feedback))
                built = registered("goc").prompt(inputs)
                assert built == cost.call.prompt
                feedback.append(prompts.twin_feedback(cost.call.output))
        else:
            observation = (
                prompts.keypoints_text(task) if fdr.framework == "spatial_constraint" else "<image>"
            )
            inputs = PromptInputs(level, task, fdr, fdr.fault, observation)
            built = registered(fdr.framework).prompt(inputs)
            assert built == plan.recovery.rounds[0].call.prompt
        checked.add((fdr.framework, level))
    assert len(checked) == 6  # 3 frameworks x 2 levels


@pytest.fixture(scope="module")
def stopped():
    """workpiece_sorting replication 0 at its first stop: world, context, teacher command."""
    from gocfdr_des.slm.execution import context_at_stop

    row = {"task": "workpiece_sorting", "replication": 0}
    world, context = context_at_stop(row)
    from gocfdr_des.cosim.planners.symbolic import SymbolicReplanner

    teacher = SymbolicReplanner().propose(world, context)
    return world, context, teacher


def test_the_teachers_command_passes_and_compiles(stopped):
    from gocfdr_des.slm.command import check_command, parse_command

    world, context, teacher = stopped
    assert teacher.feasible
    check = check_command(world, context, teacher.output_text)
    assert check.valid, check.reason
    proposal = parse_command(world, context, teacher.output_text)
    assert [(s.robot, s.action, s.obj) for s in proposal.steps] == [
        (s.robot, s.action, s.obj) for s in teacher.steps
    ]
    assert proposal.resume_step == teacher.resume_step


@pytest.mark.parametrize(
    ("mutate", "stage"),
    [
        (lambda plan: "plan: pick it up", "parses"),
        (lambda plan: json.dumps({"plan": [{"robot": "arm", "action": "fly"}]}), "schema_valid"),
        (lambda plan: json.dumps({"plan": [{**plan[0], "object": "banana"}]}), "schema_valid"),
        (lambda plan: json.dumps({"plan": plan[1:]}), "twin_ok"),  # places what it never picked
        (lambda plan: json.dumps({"plan": [plan[0], plan[0]]}), "twin_ok"),  # picks twice
    ],
)
def test_broken_commands_fail_at_their_stage(stopped, mutate, stage):
    from gocfdr_des.slm.command import check_command

    world, context, teacher = stopped
    plan = json.loads(teacher.output_text)["plan"]
    check = check_command(world, context, mutate(plan))
    assert not check.valid
    order = ["parses", "schema_valid", "twin_ok"]
    for name in order[: order.index(stage)]:
        assert getattr(check, name), check.reason
    assert not getattr(check, stage)


@pytest.fixture(scope="module")
def two_arms():
    """grocery_packing (arms ``left`` and ``right``) replication 2 at its first stop: world,
    context, teacher command."""
    from gocfdr_des.cosim.planners.symbolic import SymbolicReplanner
    from gocfdr_des.slm.execution import context_at_stop

    world, context = context_at_stop({"task": "grocery_packing", "replication": 2})
    return world, context, SymbolicReplanner().propose(world, context)


def test_a_robot_places_only_what_it_holds(two_arms):
    """The twin tracks what each robot holds, not only that something is held: once ``right``
    has picked the banana, ``left`` placing it is rejected with the reason, though
    ``right`` placing it (the teacher's command) passes."""
    from gocfdr_des.slm.command import check_command

    world, context, teacher = two_arms
    plan = json.loads(teacher.output_text)["plan"]
    assert [(a["robot"], a["action"], a["object"]) for a in plan] == [
        ("right", "pick", "banana"),
        ("right", "place", "banana"),
    ]
    assert check_command(world, context, teacher.output_text).valid
    handed_over = [plan[0], {**plan[1], "robot": "left"}]
    check = check_command(world, context, json.dumps({"plan": handed_over}))
    assert check.parses and check.schema_valid and not check.twin_ok
    assert "left places banana it does not hold" in check.reason


def test_wilson_interval_closed_form():
    """Wilson (1927): 8/10 at z = 1.96 gives [0.490, 0.943]; 0/n starts at 0."""
    from gocfdr_des.slm.eval_report import wilson_interval

    lo, hi = wilson_interval(8, 10)
    assert lo == pytest.approx(0.4902, abs=1e-3) and hi == pytest.approx(0.9433, abs=1e-3)
    assert wilson_interval(0, 20)[0] == 0.0


def test_the_plan_resumes_with_the_begun_job_a_command_leaves_out():
    """After a command, the nominal plan re-runs the job begun at the stop unless the command
    moves that job's object itself (then it resumes after that job's place): the 3D-SG shows
    no plan progress, so a command that fixes the faulty object need not guess it."""
    from types import SimpleNamespace as NS

    from gocfdr_des.slm.command import resume_index

    def step(action, obj):
        return NS(action=action, obj=obj)

    plan = [
        step("pick", "red_workpiece"),
        step("place", "red_workpiece"),
        step("retreat", None),
        step("pick", "green_workpiece"),
        step("place", "green_workpiece"),
        step("retreat", None),
        step("pick", "blue_workpiece"),
        step("place", "blue_workpiece"),
    ]

    def context(index):
        return NS(task="workpiece_sorting", plan=plan, interrupted_step=index)

    green = frozenset({"green_workpiece"})
    # green landed off target; the stop came while the arm went for blue
    assert resume_index(context(6), green) == 6  # blue's job re-runs from its pick
    assert resume_index(context(6), green | {"blue_workpiece"}) == 8  # the command did blue
    assert resume_index(context(7), green) == 6  # stopped mid-place: from blue's pick again
    assert resume_index(context(5), green) == 5  # a retreat is re-run, blue follows
    assert resume_index(context(4), green) == 5  # green's own job: after its place
