"""``report:`` of a scenario: what the report draws and compares, and how the claims table
takes the run (its column and where its inputs come from)."""

from __future__ import annotations

from typing import Literal

from pydantic import (
    Field,
    SerializationInfo,
    SerializerFunctionWrapHandler,
    field_validator,
    model_serializer,
)

from gocfdr_des.scenario.base import StrictModel
from gocfdr_des.scenario.provenance import INPUT_GROUPS, provenance_class
from gocfdr_des.scenario.quantities import FrequencyHz

__all__ = ["ReportConfig"]


class ReportConfig(StrictModel):
    """What the report draws and compares: the analytic curves' range, published reference
    values, the trace and the bootstrap resamples."""

    curve_min_hz: FrequencyHz | None = Field(None, alias="curve_min", gt=0)
    curve_max_hz: FrequencyHz | None = Field(None, alias="curve_max", gt=0)
    curve_points: int = Field(
        241, ge=2, description="points of the analytic curves; at most 100,000 unless --no-limits"
    )
    reference: str | None = Field(None, description="paper values to compare against (YAML)")
    claims: bool | Literal["replay", "own", "sweep"] = Field(
        True,
        description="the claims table's (CLAIMS.md) column for this run's values of its "
        "reference: replay (true: the paper's measured inputs through this project's "
        "models) or own (every input measured or computed by this project); sweep: a "
        "co-simulation sweep of one baseline input (labelled fdr.variant rows beside one "
        "GoC row per task) whose span of each success gap is that claim's sensitivity "
        "range; false: not judged",
    )
    provenance: dict[str, str] = Field(
        default_factory=dict,
        description="input group -> '<computed|measured|fitted|typed|assumed>: <what>', "
        "where each group of this run's inputs comes from (gocfdr_des/scenario/provenance.py "
        "lists the groups); CLAIMS.md prints the decisive ones",
    )

    claims_variant: str | None = Field(
        None,
        description="the fdr.variant whose rows stand for GoC in the claims table (an "
        "own-system co-simulation that also runs a reference variant); claims: sweep: the "
        "variant at the nominal setting",
    )

    @field_validator("provenance")
    @classmethod
    def _known_provenance(cls, value: dict[str, str]) -> dict[str, str]:
        for name, text in value.items():
            if name not in INPUT_GROUPS:
                raise ValueError(f"unknown input group {name!r} (known: {', '.join(INPUT_GROUPS)})")
            provenance_class(text)
        return value

    trace: bool = Field(True, description="record every frame and stage of replication 0")
    bootstrap: int = Field(
        200,
        ge=0,
        description="bootstrap resamples for B1/B2 under fading; at most 100,000 "
        "unless --no-limits",
    )

    @model_serializer(mode="wrap")
    def _omit_default_claims(
        self, handler: SerializerFunctionWrapHandler, info: SerializationInfo
    ) -> dict[str, object]:
        """Leave ``claims`` out of dumps when true (the default), so the resolved scenario
        and provenance hash of every scenario that does not set it stay as they were."""
        dumped = handler(self)
        if self.claims is True:
            dumped.pop("claims", None)
        if not self.provenance:
            dumped.pop("provenance", None)
        if self.claims_variant is None:
            dumped.pop("claims_variant", None)
        return dumped
