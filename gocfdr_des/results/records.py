"""Flat, immutable result records; analysis happens downstream in pandas."""

from __future__ import annotations

from typing import NamedTuple


class StageRecord(NamedTuple):
    """One step of one frame: queued at ``request_s``, served from ``start_s`` to ``end_s``."""

    frame: int
    stage: str
    location: str
    resource: str
    request_s: float
    start_s: float
    end_s: float
    payload_bytes: float | None
    representation: str | None
    ue: int = 0


class FrameRecord(NamedTuple):
    """One camera capture and its fate (``dropped`` captures never enter the pipeline)."""

    frame: int
    capture_s: float
    shows_fault: bool
    admitted_s: float | None
    done_s: float | None
    dropped: bool
    ue: int = 0
