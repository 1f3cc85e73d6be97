"""What happened in one co-simulated episode: the fault's timeline and the episode result."""

from __future__ import annotations

from dataclasses import dataclass, field

from gocfdr_des.results.records import StageRecord


@dataclass
class EpisodeTimeline:
    """What happened to the episode's fault, in simulation seconds."""

    fault_kind: str | None
    fault_level: str | None
    fault_s: float | None = None
    visible_s: float | None = None  # first capture whose scene graph shows it
    verdict_s: float | None = None
    stop_arrival_s: float | None = None
    recovery_start_s: float | None = None  # first recovery motion starts
    recovery_end_s: float | None = None  # last recovery motion ends (FDR end)
    rounds: int = 0
    attempts: int = 0
    collision_s: float | None = None
    collision_with: str = ""
    execution_total_s: float = 0.0  # recovery motions (and GoC's wait for a clear path)
    proposals: list[str] = field(default_factory=list)
    stages: list[StageRecord] = field(default_factory=list)  # the stop and the recoveries
    # each attempt's detecting frame: capture wait, admission, pipeline steps, each with
    # whether it ended by the attempt's verdict
    frame_stages: list[tuple[StageRecord, bool]] = field(default_factory=list)

    @property
    def fdr_s(self) -> float | None:
        if self.fault_s is None or self.recovery_end_s is None:
            return None
        return self.recovery_end_s - self.fault_s

    @property
    def execution_s(self) -> float | None:
        return self.execution_total_s if self.recovery_end_s is not None else None


@dataclass(frozen=True)
class CosimResult:
    success: bool
    reasons: tuple[str, ...]
    sim_time_s: float
    timeline: EpisodeTimeline
    false_alarms: int
    frames_captured: int
    frames_processed: int
    false_alarms_acted: int = 0  # those that stopped the robot (cosim.false_alarms: act)
    false_alarm_halt_s: float = 0.0  # the robot standing for them, summed
