"""The edge server as a queue: Poisson faults, deterministic service, one GPU -> M/D/1."""

from __future__ import annotations

import numpy as np
import pytest

from gocfdr_des.scenario.schema import ScenarioSpec
from gocfdr_des.sim import run_cell

SERVICE_S = 0.1


def _spec(rate_hz: float, duration_s: float, **cell) -> ScenarioSpec:
    return ScenarioSpec.model_validate(
        {
            "name": "md1",
            "seed": 2024,
            "channel": {
                "uplink": {
                    "carrier": "3.5 GHz",
                    "distance": "50 m",
                    "tx_power": "24 dBm",
                    "bandwidth": "100 MHz",
                    "path_loss": "inf_dl_own",
                }
            },
            # an event-triggered camera with empty frames: the edge queue is all there is
            "camera": {
                "width": 1,
                "height": 1,
                "fps": "30 Hz",
                "rgb_bytes_per_pixel": 0,
                "depth_bytes_per_pixel": 0,
                "trigger": "fault",
            },
            "hardware": {
                "ue": {"stages": {}},
                "edge": {
                    "servers": 1,
                    "stages": {
                        "segmentation": f"{SERVICE_S} s",
                        "back_projection": 0,
                        "sg_extraction": 0,
                        "edge_point_extraction": 0,
                    },
                },
            },
            "representations": {
                "scene_graph": {"example_triplets": [["a", "on", "b"]]},
                "edge_points": {"objects": 1, "bytes_per_point": 12},
            },
            "schemes": ["edge"],
            "simulation": {"max_in_flight": 100000, "horizon": "1000 s"},
            "cell": {
                "faults": {"process": "poisson", "rate": f"{rate_hz} Hz", **cell},
                "duration": f"{duration_s} s",
            },
        }
    )


def _waits_s(spec: ScenarioSpec) -> tuple[np.ndarray, list]:
    cell = run_cell(spec, "edge", 0, record_frames=False)
    assert not cell.undetected
    waits = []
    for fault in cell.faults:
        frame = fault.frame
        edge = [t for t in frame.steps if t.location == "edge"]
        waits.append(edge[0].start_s - edge[0].request_s)
    return np.asarray(waits), cell.faults


@pytest.mark.slow
@pytest.mark.parametrize("load", [0.5, 0.8])
def test_md1_mean_wait_is_pollaczek_khinchine(load: float) -> None:
    rate_hz = load / SERVICE_S
    waits, faults = _waits_s(_spec(rate_hz, duration_s=16_000))
    expected = load * SERVICE_S / (2 * (1 - load))  # P-K for deterministic service
    assert len(faults) == pytest.approx(rate_hz * 16_000, rel=0.02)
    assert waits.mean() == pytest.approx(expected, rel=0.03)


def test_priority_queue_serves_motion_faults_first() -> None:
    fifo, _ = _waits_s(_spec(8.0, 2_000, motion_fraction=0.5))
    spec = _spec(8.0, 2_000, motion_fraction=0.5)
    spec = spec.model_copy(update={"cell": spec.cell.model_copy(update={"edge_queue": "priority"})})
    waits, faults = _waits_s(spec)
    levels = np.array([f.level for f in faults])
    motion, task = waits[levels == "motion"].mean(), waits[levels == "task"].mean()
    assert motion < 0.5 * task
    # work-conserving: the overall mean wait is the same as FIFO's (same arrivals)
    assert waits.mean() == pytest.approx(fifo.mean(), rel=0.05)


def test_triggered_frames_dropped_by_a_busy_pipeline_lose_no_fault() -> None:
    spec = _spec(5.0, 200)
    sim = spec.simulation.model_copy(update={"max_in_flight": 1, "frame_policy": "skip"})
    spec = spec.model_copy(update={"simulation": sim})
    cell = run_cell(spec, "edge", 0, record_frames=True)
    dropped = [f for f in cell.ues[0].frames if f.dropped]
    assert dropped, "the 0.1 s service at 5 Hz must drop some triggered frames"
    assert not cell.undetected
