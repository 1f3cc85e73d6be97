"""Headless images of an episode: frames at a fixed rate, keyframes at the FDR events and a
GIF with the FDR timeline drawn over it (``MUJOCO_GL=egl`` renders on the CPU)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from gocfdr_des.cosim.physics.world import World

GIF_MARGIN_S = 1.5
"""The GIF starts this long before the fault and ends this long after the recovery."""
GIF_COLOURS = 64

EVENT_LABELS = {
    "fault_s": "fault",
    "verdict_s": "verdict",
    "stop_arrival_s": "stop",
    "recovery_start_s": "recovery motion",
    "recovery_end_s": "recovered",
    "collision_s": "collision",
}


@dataclass
class EpisodeRecorder:
    """Renders the world every ``1 / fps`` simulated seconds (call :meth:`maybe_capture`
    each control tick)."""

    world: World
    width: int
    height: int
    fps: float
    frames: list[tuple[float, np.ndarray]] = field(default_factory=list)
    _next_s: float = 0.0

    def maybe_capture(self) -> None:
        now = self.world.time_s
        if now + 1e-9 < self._next_s:
            return
        self.frames.append((now, self.world.render(self.width, self.height)))
        self._next_s = now + 1.0 / self.fps

    def frame_at(self, time_s: float) -> np.ndarray | None:
        """The first recorded frame at or after ``time_s`` (a keyframe)."""
        for t, image in self.frames:
            if t >= time_s - 1e-9:
                return image
        return self.frames[-1][1] if self.frames else None


def _overlay(
    image: np.ndarray, now_s: float, events: dict[str, float | None], title: str
) -> Image.Image:
    """Draw the FDR timeline (events so far, elapsed FDR time) under the image."""
    height, width = image.shape[:2]
    bar_px = 54
    canvas = Image.new("RGB", (width, height + bar_px), (20, 20, 20))
    canvas.paste(Image.fromarray(image), (0, 0))
    draw = ImageDraw.Draw(canvas)
    draw.text((6, 4), f"{title}   t = {now_s:6.2f} s", fill=(255, 255, 255))
    fault = events.get("fault_s")
    end = events.get("recovery_end_s")
    span = max(1e-6, (end or now_s) - (fault or 0.0)) if fault is not None else 1.0
    x0, x1, y = 8, width - 8, height + 30
    draw.line((x0, y, x1, y), fill=(120, 120, 120), width=2)
    shown = []
    for key, label in EVENT_LABELS.items():
        t = events.get(key)
        if t is None or t > now_s or fault is None:
            continue
        x = x0 + (x1 - x0) * min(1.0, (t - fault) / span)
        draw.ellipse((x - 4, y - 4, x + 4, y + 4), fill=(255, 200, 40))
        shown.append(f"{label} +{t - fault:.2f}s")
    if fault is not None and now_s >= fault:
        elapsed = (min(now_s, end) if end is not None else now_s) - fault
        xn = x0 + (x1 - x0) * min(1.0, elapsed / span)
        draw.line((x0, y, xn, y), fill=(230, 80, 60), width=4)
        draw.text((6, height + 38), "  ".join(shown)[:110], fill=(230, 230, 230))
    draw.text((6, height + 14), "FDR timeline", fill=(180, 180, 180))
    return canvas


def write_media(
    recorder: EpisodeRecorder, events: dict[str, float | None], out_dir: Path, stem: str, title: str
) -> list[Path]:
    """Keyframe PNGs at each FDR event and a GIF of the whole episode with the overlay."""
    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for key, label in EVENT_LABELS.items():
        t = events.get(key)
        image = recorder.frame_at(t) if t is not None else None
        if image is None:
            continue
        path = out_dir / f"{stem}_{label.replace(' ', '_')}.png"
        _overlay(image, float(t), events, f"{title}: {label}").save(path)
        written.append(path)
    frames = recorder.frames
    fault, end = events.get("fault_s"), events.get("recovery_end_s")
    if fault is not None:  # the GIF shows the FDR: from just before the fault to after it
        last = (end if end is not None else frames[-1][0]) + GIF_MARGIN_S
        frames = [(t, im) for t, im in frames if fault - GIF_MARGIN_S <= t <= last]
    if frames:
        pictures = [_overlay(image, t, events, title).quantize(GIF_COLOURS) for t, image in frames]
        path = out_dir / f"{stem}.gif"
        pictures[0].save(
            path,
            save_all=True,
            append_images=pictures[1:],
            duration=int(1000 / recorder.fps),
            loop=0,
            optimize=True,
        )
        written.append(path)
    return written
