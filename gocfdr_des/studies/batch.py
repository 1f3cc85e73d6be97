"""Run many scenarios into one report tree (``make reports``): cheapest study kind first, the
co-simulation batches last, with one progress bar across the whole batch; then the claims
table (``CLAIMS.md``) of every group with published reference values.

Each scenario ``<group>/<name>.yaml`` is written to ``<out_root>/<group>/<name>/``. The
order is by study kind (latency, then fdr, then cosim) and, within a kind, by the number of
simulated units (points x replications), so the paper's tables are done within the first
minute and the long MuJoCo batches come at the end. The batch bar counts those units, so
its rate and time left reflect the work, not the number of files.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from tqdm import tqdm

from gocfdr_des.scenario.loader import Scenario, load_scenario
from gocfdr_des.studies.registry import STUDY_KINDS, kind_of

#: how much one replication of one point costs, relative to the latency kind (measured
#: order of magnitude on 2 cores: a DES replication ~ms, an FDR replication ~10 ms, a
#: MuJoCo episode ~seconds)
KIND_UNIT_COST = {"latency": 1, "fdr": 10, "sensitivity": 10, "cosim": 1000}


def planned_order(scenarios: Sequence[Scenario]) -> list[Scenario]:
    """Cheapest first: by study kind in registry order, then by simulated units."""
    rank = {name: i for i, name in enumerate(STUDY_KINDS)}
    return sorted(scenarios, key=lambda s: (rank[kind_of(s.spec).name], units_of(s), str(s.source)))


def units_of(scenario: Scenario) -> int:
    """Cost units of a scenario: points x replications x its kind's unit cost."""
    kind = kind_of(scenario.spec).name
    config = scenario.spec.sensitivity
    if config is not None:  # evaluations x (points x reduced replications, or a closed form)
        per = len(scenario.points) * config.replications * KIND_UNIT_COST["fdr"]
        return config.evaluations * (per if scenario.spec.fdr is not None else 1)
    return len(scenario.points) * scenario.spec.replications.count * KIND_UNIT_COST[kind]


def run_batch(
    paths: Sequence[str | Path],
    out_root: str | Path,
    *,
    force: bool = False,
    progress: bool = True,
) -> list[Path]:
    """Run every scenario file into ``out_root`` (see the module docstring); returns the
    run folders in the order they ran."""
    from gocfdr_des.studies.run import run

    scenarios = planned_order([load_scenario(p) for p in paths])
    root = Path(out_root)
    done: list[Path] = []
    total = sum(units_of(s) for s in scenarios)
    with tqdm(total=total, desc="reports", unit="unit", disable=not progress, position=0) as bar:
        for scenario in scenarios:
            source = Path(scenario.source)
            out = root / source.parent.name / source.stem
            bar.set_postfix_str(f"{source.parent.name}/{source.stem}")
            run(scenario, out, progress=progress, force=force)  # its points bar below
            bar.update(units_of(scenario))
            done.append(out)
    write_group_claims(scenarios, root)
    return done


def write_group_claims(scenarios: Sequence[Scenario], root: Path) -> list[Path]:
    """After the batch: ``CLAIMS.md`` in every report group whose scenario folder has a
    ``reference/`` folder of published values (``reports/paper``)."""
    from gocfdr_des.reporting.claims import write_claims

    groups = {Path(s.source).resolve().parent for s in scenarios}
    return [
        write_claims(root / folder.name, folder)
        for folder in sorted(groups)
        if (folder / "reference").is_dir() and (root / folder.name).is_dir()
    ]
