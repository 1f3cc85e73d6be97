"""Checks that need more than the schema but no simulation, run by ``validate`` and by
``run`` before the first point (so a bad input fails in seconds, not after the run).

- ``report.reference``: the reference file loads and validates (the same
  :func:`~gocfdr_des.scenario.reference.load_reference` the report uses);
- FDR points: the framework plan is built (:func:`~gocfdr_des.frameworks.build.framework_plan`),
  which checks the model names, the tokenizer file, the tensor-parallel degrees and that
  each model fits the GPUs;
- co-simulated points whose recovery runs a fine-tuned SLM (``cosim.recovery_model``): the
  in-loop engine (``GOCFDR_SLM_ENGINE``), its package, the base GGUF and the adapter;
- latency points (not online): rule — each scheme's analytic mean detection latency
  (Sec. IV-C, :func:`~gocfdr_des.offloading.latency.detection_latency_s`) at the point's
  bandwidth must be within ``simulation.horizon``; otherwise the simulation could not detect
  the fault before the horizon.
"""

from __future__ import annotations

from gocfdr_des.errors import ScenarioError
from gocfdr_des.scenario.loader import Scenario


def preflight(scenario: Scenario) -> None:
    """Raise :class:`ScenarioError` for the first input error a run would meet."""
    spec = scenario.spec
    if spec.report.reference:
        from gocfdr_des.scenario.reference import load_reference

        _with_source(
            lambda: load_reference(scenario.base_dir / spec.report.reference),
            scenario,
            "",
        )
    checked: set[str] = set()
    for point in scenario.points:
        label = ", ".join(f"{k}={v}" for k, v in point.overrides.items())
        where = f"sweep point {point.index} ({label})" if label else ""
        if point.spec.fdr is not None:
            from gocfdr_des.frameworks.registry import framework_plan

            key = point.spec.model_dump_json(exclude={"sweep"})
            if key not in checked:
                checked.add(key)
                _with_source(lambda s=point.spec: framework_plan(s), scenario, where)
            _model_in_loop(point.spec, scenario, where)
        elif point.spec.online is None and point.spec.cosim is None:
            _within_horizon(point.spec, scenario, where)


def _model_in_loop(spec, scenario: Scenario, where: str) -> None:
    """A co-simulated point whose recovery runs a fine-tuned SLM: its engine and files."""
    if spec.cosim is None:
        return
    from gocfdr_des.slm.registry import check_in_loop, in_loop_model

    name = in_loop_model(spec)
    if name is not None:
        _with_source(lambda: check_in_loop(name), scenario, where)


def _within_horizon(spec, scenario: Scenario, where: str) -> None:
    from gocfdr_des.offloading.latency import detection_latency_s

    horizon = spec.simulation.horizon_s
    for scheme in spec.schemes:
        latency = _with_source(lambda s=scheme: detection_latency_s(spec, s), scenario, where)
        if not latency <= horizon:
            bandwidth = spec.channel.uplink.bandwidth_hz
            raise ScenarioError(
                f"{where + ': ' if where else ''}scheme {scheme!r} at {bandwidth:g} Hz takes "
                f"{latency:.3g} s to detect a fault on average, beyond simulation.horizon "
                f"({horizon:g} s); raise the horizon or check the bandwidth and stage costs",
                path="simulation.horizon",
                source=scenario.source,
            )


def _with_source(check, scenario: Scenario, where: str):
    try:
        return check()
    except ScenarioError as exc:
        if exc.source:
            raise
        message = f"{where}: {exc}" if where else str(exc)
        raise ScenarioError(message, source=scenario.source) from None
